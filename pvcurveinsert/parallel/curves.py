"""The curves of a parallel run: every rank's curve input, and its per-curve options, as one list.

ParaView gives each rank its own piece of the curve input (often all of it on
rank 0 and nothing elsewhere, or the same curves on every rank), and the
filter turns a ``CurveKind`` cell array into a per-curve ``kind`` of that
rank's curves only.  The engine needs one list of curves and one value per
curve, the same on every rank, so each rank sends its curves with its
per-curve options and every rank merges them by the same rule.
"""

from __future__ import annotations

import dataclasses
from collections import Counter

import numpy as np

from ..core import errors
from ..core.options import OPTIONS, Options

# kind and closed: the options that may hold one value per curve.
_PER_CURVE = tuple(spec.name for spec in OPTIONS if spec.per_curve)


def local_share(curves: list[np.ndarray], options: Options) -> dict:
    """What this rank sends: its curves and its per-curve options as they are."""
    return {"curves": curves, "per_curve": {k: getattr(options, k) for k in _PER_CURVE}}


def merged_curves(shares: list[dict], options: Options) -> tuple[list[np.ndarray], Options]:
    """The curves of all ranks (rank order, a curve several ranks hold once) and
    ``options`` with the per-curve values that go with them (the same on every rank).

    Per option: when each rank's sequence has one value per curve of that rank
    (a rank may hold a single value), the values travel with their curves;
    otherwise every rank must hold the same value, which then applies to the
    merged list as a serial run would apply it.  A curve several ranks hold
    (same coordinates, same per-curve values) counts as many times as the rank
    holding it most often holds it: twice on one rank is two curves, as serially.

    Raises
    ------
    InvalidCurveError
        No rank has a curve.
    InvalidOptionError
        The ranks' per-curve values neither go with their curves nor agree.

    Examples
    --------
    >>> a, b = np.array([[0.0, 0], [1, 1]]), np.array([[0.0, 1], [1, 0]])
    >>> shares = [local_share([a, b], Options(kind=("spline", "polyline"))),
    ...           local_share([], Options())]
    >>> curves, opt = merged_curves(shares, Options())
    >>> len(curves), opt.kind
    (2, ('spline', 'polyline'))
    """
    local = {k: _travels(shares, k) for k in _PER_CURVE}
    for k, travels in local.items():
        if not travels and len({repr(s["per_curve"][k]) for s in shares}) > 1:
            msg = (
                f"{k} differs between the MPI ranks ("
                + "; ".join(f"rank {r}: {s['per_curve'][k]!r}" for r, s in enumerate(shares))
                + "): give the same value on every rank, or one value per curve of the "
                "rank's own curve input"
            )
            raise errors.InvalidOptionError(msg)
    keys, items, need = [], {}, Counter()
    for share in shares:
        held = Counter()
        for i, c in enumerate(share["curves"]):
            values = tuple(_value(share, k, i) for k, travels in local.items() if travels)
            key = (c.shape, c.tobytes(), values)
            held[key] += 1
            if key not in items:
                keys.append(key)
                items[key] = (c, values)
        for key, n in held.items():
            need[key] = max(need[key], n)
    if not keys:
        raise errors.InvalidCurveError("the curve input has no points on any MPI rank")
    order = [key for key in keys for _ in range(need[key])]
    curves = [items[key][0] for key in order]
    travelling = [k for k, travels in local.items() if travels]
    changes = {k: tuple(items[key][1][j] for key in order) for j, k in enumerate(travelling)}
    fixed = {k: shares[0]["per_curve"][k] for k, travels in local.items() if not travels}
    return curves, dataclasses.replace(options, **changes, **fixed)


def _travels(shares: list[dict], name: str) -> bool:
    """Whether option ``name`` goes with the curves: some rank with curves holds one
    value per curve, and no rank holds a sequence of another length."""
    per = False
    for s in shares:
        value, n = s["per_curve"][name], len(s["curves"])
        if isinstance(value, tuple):
            if len(value) != n:
                return False
            per = per or n > 0
    return per


def _value(share: dict, name: str, i: int):
    value = share["per_curve"][name]
    return value[i] if isinstance(value, tuple) else value
