"""The progress bar: it moves by the measured stage weights; warnings come after it."""

from __future__ import annotations

import io
import warnings

import pytest
from shapes import EXAMPLE1_CUBIC, square_mesh

from pvcurveinsert.core import pipeline
from pvcurveinsert.core.errors import QualityWarning
from pvcurveinsert.progress import ProgressBar


def test_the_progress_table_is_the_stage_list():
    table = pipeline.progress_table()
    assert list(table) == [s.name for s in pipeline.STAGES]
    values = list(table.values())
    assert values[0] == 0.0 and values == sorted(values) and values[-1] < 1.0
    total = sum(s.weight for s in pipeline.STAGES)
    # Each stage's share of the bar is its weight.
    for a, b in zip(pipeline.STAGES, pipeline.STAGES[1:], strict=False):
        assert table[b.name] - table[a.name] == pytest.approx(a.weight / total)
    assert all(s.weight > 0 for s in pipeline.STAGES)


def test_a_run_reports_every_stage_in_order():
    points, tris = square_mesh("pq30a0.01")
    seen = []
    pipeline.run(points, tris, [EXAMPLE1_CUBIC], progress=lambda f, s: seen.append((f, s)))
    names = [s for _, s in seen]
    assert names == [s.name for s in pipeline.STAGES] + ["done"]
    assert [f for f, _ in seen] == sorted(f for f, _ in seen) and seen[-1][0] == 1.0


def _plain_bar(stream):
    bar = ProgressBar(stream=stream)
    bar.__enter__()
    bar._tqdm = None  # the plain bar, whether or not tqdm is installed
    return bar


def test_warnings_are_shown_after_the_bar(monkeypatch):
    stream = io.StringIO()
    shown = []
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        monkeypatch.setattr(warnings, "showwarning", lambda *a, **k: shown.append(stream.tell()))
        bar = _plain_bar(stream)
        bar(0.3, "removal")
        warnings.warn("poor cells", QualityWarning, stacklevel=1)
        bar(0.9, "refinement")
        assert shown == []  # held back while the bar is drawn
        bar.__exit__(None, None, None)
    text = stream.getvalue()
    assert text.endswith("\n") and "refinement" in text
    assert shown == [len(text)]  # shown once, after the bar's last line


def test_a_disabled_bar_leaves_warnings_alone():
    with pytest.warns(QualityWarning), ProgressBar(enabled=False) as bar:
        bar(0.5, "smoothing")
        warnings.warn("poor cells", QualityWarning, stacklevel=1)


def test_held_warnings_reach_an_outer_recorder():
    with pytest.warns(QualityWarning, match="poor"):
        bar = _plain_bar(io.StringIO())
        warnings.warn("poor cells", QualityWarning, stacklevel=1)
        bar.__exit__(None, None, None)
