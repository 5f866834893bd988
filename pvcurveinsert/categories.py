"""The categorical output arrays: each value's label and colour, in one table.

Used by the PyVista pictures (:mod:`pvcurveinsert.panels`) and by the ParaView
plugin's default colour maps, so both show the same categories in the same
colours; stdlib and the core only, so that it imports in ParaView's Python.

Examples
--------
>>> [label for _, label, _ in CATEGORIES["PointStatus"]]
['unchanged', 'moved', 'on curve', 'refinement']
>>> region_categories([4, 2, 4])
((2, 'region 2', '#8dd3c7'), (4, 'region 4', '#fdb462'))
"""

from __future__ import annotations

from .core import names

REGION = getattr(names, "REGION", "Region")
STATUS_COLORS = ("#d9d9d9", "#ff7f00")  # CellStatus 0 unchanged, 1 new or modified

CATEGORIES = {
    names.CELL_STATUS: (
        (names.CELL_UNCHANGED, "unchanged", STATUS_COLORS[0]),
        (names.CELL_MODIFIED, "new or modified", STATUS_COLORS[1]),
    ),
    names.POINT_STATUS: (
        (names.UNCHANGED, "unchanged", "#bdbdbd"),
        (names.MOVED, "moved", "#377eb8"),
        (names.ON_CURVE, "on curve", "#000000"),
        (names.REFINED, "refinement", "#4daf4a"),
    ),
}
"""The categorical arrays with a fixed meaning: (value, label, colour) of every category."""

REGION_COLORS = (
    "#8dd3c7", "#fdb462", "#bebada", "#80b1d3", "#b3de69",
    "#fccde5", "#ffffb3", "#bc80bd", "#ccebc5", "#fb8072",
)  # fmt: skip
"""One light colour per region id (cycled), so that the red curve and dark edges stay visible."""


def region_categories(ids) -> tuple[tuple[int, str, str], ...]:
    """``(id, label, colour)`` of each distinct region id, in increasing order."""
    unique = sorted({int(v) for v in ids})
    return tuple(
        (v, f"region {v}", REGION_COLORS[k % len(REGION_COLORS)]) for k, v in enumerate(unique)
    )


def hex_rgb(color: str) -> list[float]:
    """``"#rrggbb"`` as three floats in 0..1.

    Examples
    --------
    >>> hex_rgb("#ff8000")
    [1.0, 0.5019607843137255, 0.0]
    """
    return [int(color[i : i + 2], 16) / 255.0 for i in (1, 3, 5)]
