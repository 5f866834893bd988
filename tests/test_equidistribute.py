"""Initial placement and equidistribution of the curve vertices (paper §3.2, eq. 4)."""

from __future__ import annotations

import bisect

import numpy as np
import pytest
import triangle

from pvcurveinsert.core.curve import Curve
from pvcurveinsert.core.equidistribute import (
    CurveLengthScale,
    exact,
    gauss_seidel,
    initial_placement,
    interval_ratios,
    place_curve_points,
)
from pvcurveinsert.core.errors import CurveInsertError, InvalidCurveError, InvalidOptionError
from pvcurveinsert.core.lengthscale import LengthScaleField, vertex_length_scale

EXAMPLE1 = np.array([[0.0, 0.5], [0.3, 0.4], [0.7, 0.6], [1.0, 0.5]])


def constant(h: float):
    return lambda p: np.full(len(p), h)


def linear_x(a: float, b: float):
    return lambda p: a + b * p[:, 0]


def sweep_movement(curve, field, s):
    """Relative movement of one more Gauss–Seidel sweep from s."""
    s1, _ = gauss_seidel(curve, field, s, tol=0.0, max_sweeps=1)
    return np.sum(np.abs(s1 - s)) / (s[-1] - s[0])


# ------------------------------------------------------------ the LS table
def test_table_reproduces_field_along_curve():
    c = Curve(EXAMPLE1)
    f = linear_x(0.05, 0.1)
    t = CurveLengthScale(c, f)
    s = np.linspace(0, c.length, 97)
    np.testing.assert_allclose(t(s), f(c.xy(s)), rtol=1e-6)
    assert t.at(0.3) == pytest.approx(float(t(0.3)), rel=1e-14)
    # The cumulative integral of 1/LS and its inverse.
    np.testing.assert_allclose(t.inverse_integral(t.integral(s)), s, atol=1e-12)


def test_table_rejects_non_positive_length_scale():
    c = Curve([[0, 0], [1, 0]], kind="polyline")
    with pytest.raises(CurveInsertError, match="must be positive"):
        CurveLengthScale(c, lambda p: 0.5 - p[:, 0])


# ------------------------------------------------------- initial placement
def test_initial_placement_uniform_field():
    c = Curve([[0, 0], [1.05, 0]], kind="polyline")
    s = initial_placement(c, constant(0.1))
    np.testing.assert_allclose(np.diff(s)[:-1], 0.1, rtol=1e-12)
    assert len(s) - 1 == int(np.ceil(1.05 / 0.1))  # N = ceil(L / h)
    assert s[0] == 0.0 and s[-1] == c.length
    # Exactly divisible: no sliver interval at the end.
    s = initial_placement(Curve([[0, 0], [1, 0]], kind="polyline"), constant(0.125))
    assert len(s) - 1 == 8 and np.diff(s).min() > 0.12


def test_initial_placement_steps_by_the_previous_points_ls():
    c = Curve(EXAMPLE1)
    f = linear_x(0.05, 0.1)
    t = CurveLengthScale(c, f)
    s = initial_placement(c, t)
    np.testing.assert_allclose(np.diff(s)[:-1], t(s[:-2]), rtol=1e-12)
    assert s[-1] - s[-2] <= t.at(c.length) * (1 + 1e-9) or s[-2] + t.at(s[-2]) >= c.length


def test_initial_placement_short_curve_has_one_interval():
    c = Curve([[0, 0], [0.05, 0]], kind="polyline")
    np.testing.assert_array_equal(initial_placement(c, constant(1.0)), [0.0, 0.05])


def test_initial_placement_on_a_sub_range():
    c = Curve([[0, 0], [4, 0]], kind="polyline")
    s = initial_placement(c, constant(0.5), 1.0, 3.0)
    np.testing.assert_allclose(s, np.arange(1.0, 3.01, 0.5))
    with pytest.raises(InvalidCurveError):
        initial_placement(c, constant(0.5), 3.0, 1.0)


# ------------------------------------------------------------ Gauss–Seidel
def test_gauss_seidel_uniform_field_gives_uniform_spacing():
    c = Curve([[0, 0], [1, 0]], kind="polyline")
    s0 = np.array([0.0, 0.05, 0.1, 0.2, 0.5, 0.6, 1.0])
    s, sweeps = gauss_seidel(c, constant(0.2), s0, tol=1e-12)
    np.testing.assert_allclose(s, np.linspace(0, 1, 7), atol=1e-10)
    assert 1 < sweeps < 10_000
    assert s[0] == 0.0 and s[-1] == 1.0


def test_gauss_seidel_graded_field_spacing_follows_ls():
    c = Curve([[0, 0], [2, 0]], kind="polyline")
    f = linear_x(0.05, 0.2)
    t = CurveLengthScale(c, f)
    s0 = initial_placement(c, t)
    s, _ = gauss_seidel(c, t, s0, tol=1e-10, max_sweeps=100_000)
    d = np.diff(s)
    mids = t(0.5 * (s[1:] + s[:-1]))
    # Eq. (4)'s fixed point: every interval has the same length / LS(midpoint) ...
    r = d / mids
    assert np.ptp(r) / r.mean() < 1e-6
    # ... so neighbouring intervals grow like the LS at their midpoints.
    np.testing.assert_allclose(d[1:] / d[:-1], mids[1:] / mids[:-1], rtol=1e-6)
    assert np.all(np.diff(d) > 0)


def test_gauss_seidel_stopping_rule_is_the_papers():
    c = Curve(EXAMPLE1)
    t = CurveLengthScale(c, linear_x(0.03, 0.1))
    s0 = initial_placement(c, t)
    for tol in (0.01, 1e-3):
        s, k = gauss_seidel(c, t, s0, tol=tol)
        assert k >= 1
        before, _ = gauss_seidel(c, t, s0, tol=0.0, max_sweeps=k - 1)
        # Sweep k moved less than tol (relative to the length), sweep k - 1 did not.
        assert sweep_movement(c, t, before) < tol
        if k > 1:
            prev, _ = gauss_seidel(c, t, s0, tol=0.0, max_sweeps=k - 2)
            assert sweep_movement(c, t, prev) >= tol
        np.testing.assert_allclose(gauss_seidel(c, t, before, tol=0.0, max_sweeps=1)[0], s)


def test_gauss_seidel_sweeps_capped_and_order_kept():
    c = Curve([[0, 0], [1, 0]], kind="polyline")
    s0 = np.concatenate([np.linspace(0, 0.1, 40), [1.0]])
    s, k = gauss_seidel(c, constant(0.02), s0, tol=1e-14, max_sweeps=7)
    assert k == 7
    assert np.all(np.diff(s) > 0)
    s, k = gauss_seidel(c, constant(0.02), s0, max_sweeps=0)
    assert k == 0 and np.array_equal(s, s0)
    s, k = gauss_seidel(c, constant(0.02), [0.0, 1.0])
    assert k == 0
    with pytest.raises(InvalidCurveError, match="strictly increasing"):
        gauss_seidel(c, constant(0.02), [0.0, 0.5, 0.5, 1.0])


# ------------------------------------------------------------------ exact
def test_exact_uniform_and_graded():
    c = Curve([[0, 0], [2, 0]], kind="polyline")
    np.testing.assert_allclose(exact(c, constant(1.0), 8), np.linspace(0, 2, 9), atol=1e-12)
    # LS = 0.1 (1 + s): equal steps of ln(1 + s) -> geometric points.
    s = exact(c, linear_x(0.1, 0.1), 6)
    np.testing.assert_allclose(s, 3.0 ** (np.arange(7) / 6) - 1, atol=1e-6)
    with pytest.raises(InvalidOptionError):
        exact(c, constant(1.0), 0)


def test_exact_and_gauss_seidel_agree():
    c = Curve(EXAMPLE1)
    t = CurveLengthScale(c, linear_x(0.02, 0.15))
    s0 = initial_placement(c, t)
    gs, _ = gauss_seidel(c, t, s0, tol=1e-9, max_sweeps=100_000)
    ex = exact(c, t, len(s0) - 1)
    np.testing.assert_allclose(gs, ex, atol=5e-4 * c.length)  # exact()'s quadrature error
    # With the paper's 1 % rule they are still close, relative to the local LS.
    gs, _ = gauss_seidel(c, t, s0, tol=0.01)
    assert np.max(np.abs(gs - ex) / t(ex)) < 0.5


# ----------------------------------------------------------------- driver
def test_place_uniform_field():
    c = Curve([[0, 0], [1, 0]], kind="polyline")
    for method in ("gauss-seidel", "exact"):
        r = place_curve_points(c, constant(0.07), method=method, tol=1e-8)
        # 14 steps reach 0.98; the 0.02 left is under half an LS, so it merges
        # into the last step: 14 intervals.
        assert len(r.s_final) == len(r.s_initial) == 15
        np.testing.assert_allclose(np.diff(r.s_final), 1 / 14, rtol=1e-5)
        assert (r.sweeps == 0) == (method == "exact")
    with pytest.raises(InvalidOptionError):
        place_curve_points(c, constant(0.07), method="newton")


def test_place_keeps_polyline_corners():
    p = np.array([[0, 0], [1, 0], [1, 0.35], [2.2, 0.35]])
    c = Curve(p, kind="polyline")
    r = place_curve_points(c, constant(0.1))
    np.testing.assert_array_equal(r.s_final[r.corner_index], c.corner_s)
    np.testing.assert_array_equal(r.s_initial[r.corner_index], c.corner_s)
    np.testing.assert_array_equal(c.xy(r.s_final[r.corner_index]), p)
    assert len(r.piece_sweeps) == 3 and r.sweeps == sum(r.piece_sweeps)
    assert np.all(np.diff(r.s_final) > 0)


def test_place_closed_curves_return_the_start_once():
    th = np.linspace(0, 2 * np.pi, 17)[:-1]
    c = Curve(np.c_[np.cos(th), np.sin(th)], closed=True)
    r = place_curve_points(c, constant(0.5), tol=1e-9)
    assert r.closed and r.s_final[0] == 0.0 and r.s_final[-1] < c.length
    gaps = np.diff(np.concatenate([r.s_final, [c.length]]))
    np.testing.assert_allclose(gaps, c.length / len(r.s_final), rtol=1e-4)
    # Too coarse a field still gives a triangle.
    r = place_curve_points(c, constant(10.0))
    assert len(r.s_final) == 3
    sq = Curve([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], kind="polyline")
    r = place_curve_points(sq, constant(0.25))
    assert len(r.s_final) == 16 and r.corner_index.tolist() == [0, 4, 8, 12]


def mesh_unit_square(max_area: float):
    v = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    seg = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])
    m = triangle.triangulate({"vertices": v, "segments": seg}, f"pq34a{max_area}")
    return m["vertices"], m["triangles"].astype(np.int64)


def test_example1_on_uniform_mesh():
    """Paper Example 1: ~104-vertex uniform mesh of the unit square (h ~ 0.12)."""
    pts, tris = mesh_unit_square(0.01)
    assert 90 <= len(pts) <= 120
    ls = vertex_length_scale(pts, tris)
    c = Curve(EXAMPLE1)
    counts = {}
    for factor in (1.0, 1.0 / 0.7425):
        f = LengthScaleField(pts, tris, ls, factor=factor)
        r = place_curve_points(c, f)
        counts[factor] = len(r.s_final)
        assert r.sweeps < 50
        # After equidistribution every interval is within ~15 % of its LS.
        ratio = interval_ratios(r.s_final, CurveLengthScale(c, f))
        assert 0.85 < ratio.min() and ratio.max() < 1.15
    assert 13 <= counts[1.0] <= 17  # eq. (1) exactly: LS ~ 0.74 h
    assert 10 <= counts[1.0 / 0.7425] <= 12  # LS ~ h: the paper's eleven points


def test_table_of_another_curve_is_refused():
    a = Curve([[0, 0], [1, 0]], kind="polyline")
    b = Curve([[0, 0], [2, 0]], kind="polyline")
    with pytest.raises(InvalidCurveError, match="another curve"):
        initial_placement(b, CurveLengthScale(a, constant(0.1)))


# ------------------------------------------------- fast lookups, same numbers
def plain_gauss_seidel(table, s, tol):
    """Eq. (4) swept exactly as the paper says, every LS from table.at (the reference)."""
    x = list(map(float, s))
    for sweep in range(1, 10_001):
        moved, left = 0.0, x[0]
        for i in range(1, len(x) - 1):
            ls_l, ls_r = table.at(0.5 * (left + x[i])), table.at(0.5 * (x[i] + x[i + 1]))
            new = (ls_l * x[i + 1] + ls_r * left) / (ls_l + ls_r)
            moved += abs(new - x[i])
            x[i] = left = new
        if moved / (x[-1] - x[0]) < tol:
            return np.array(x), sweep
    return np.array(x), 10_000


def test_vectorised_and_scalar_lookups_are_at_bit_for_bit():
    c = Curve(EXAMPLE1)
    rng = np.random.default_rng(9)
    t = CurveLengthScale(c, lambda p: 0.03 + 0.05 * p[:, 0] ** 2 + 0.01 * np.sin(40 * p[:, 1]))
    s = np.concatenate([rng.uniform(-0.1, c.length + 0.1, 3000), t.s[:50], [0.0, c.length]])
    ref = np.array([t.at(float(v)) for v in s])
    # at() itself: the interpolation formula of the table, constant beyond its ends.
    i = np.clip(np.searchsorted(t.s, s, side="right") - 1, 0, len(t.s) - 2)
    w = (s - t.s[i]) / (t.s[i + 1] - t.s[i])
    inner = (s >= 0.0) & (s < t.s[-1])
    np.testing.assert_allclose(ref[inner], (t.ls[i] + w * (t.ls[i + 1] - t.ls[i]))[inner])
    assert np.all(ref[s < 0] == t.ls[0]) and np.all(ref[s >= t.s[-1]] == t.ls[-1])
    np.testing.assert_array_equal(t.values(s), ref)
    f = t.scalar_interpolator()
    np.testing.assert_array_equal([f(float(v)) for v in s], ref)


@pytest.mark.parametrize("tol", [0.01, 1e-6])
def test_gauss_seidel_is_the_plain_sweep_bit_for_bit(tol):
    c = Curve(EXAMPLE1)
    t = CurveLengthScale(c, lambda p: 0.004 + 0.01 * p[:, 0] + 0.001 * np.cos(90 * p[:, 0]))
    s0 = initial_placement(c, t)
    assert len(s0) > 100
    s, k = gauss_seidel(c, t, s0, tol=tol)
    ref, k_ref = plain_gauss_seidel(t, s0, tol)
    assert k == k_ref
    np.testing.assert_array_equal(s, ref)


def plain_at(table):
    """LS at one arc length from Python lists of the table (the reference for at())."""
    sl, ll = table.s.tolist(), table.ls.tolist()

    def at(s):
        i = bisect.bisect_right(sl, s) - 1
        if i < 0 or i >= len(sl) - 1:
            return ll[0] if i < 0 else ll[-1]
        return ll[i] + (s - sl[i]) / (sl[i + 1] - sl[i]) * (ll[i + 1] - ll[i])

    return at


def plain_initial_placement(table, a, b):
    """The march of initial_placement with its guard computed up front (the reference)."""
    at = plain_at(table)
    ls_end = at(b)
    limit = 4 * int(float(table.integral(b) - table.integral(a))) + 16
    out, cur = [a], a
    while b - cur > ls_end * (1.0 + 1e-9):
        nxt = cur + at(cur)
        if nxt >= b or len(out) > limit:
            break
        out.append(nxt)
        cur = nxt
    if len(out) > 1 and b - out[-1] < 0.5 * ls_end:
        out.pop()
    out.append(b)
    return np.array(out)


FIELDS = [
    lambda p: 0.004 + 0.01 * p[:, 0] + 0.001 * np.cos(90 * p[:, 0]),
    lambda p: 0.002 + 0.2 * p[:, 0] ** 4,  # LS from 0.002 to 0.2: the guard's integral is needed
    lambda p: 0.03 + 0.02 * np.sin(25 * p[:, 1]),
]
CURVES = [
    Curve(EXAMPLE1),
    Curve([[0.0, 0.0], [1.0, 0.0], [1.0, 0.013], [0.2, 0.6]], kind="polyline"),  # a short piece
    Curve(
        np.c_[
            0.5 + 0.3 * np.cos(np.arange(16) / 8 * np.pi),
            0.5 + 0.3 * np.sin(np.arange(16) / 8 * np.pi),
        ],
        closed=True,
    ),
]


@pytest.mark.parametrize("k", range(len(FIELDS)))
def test_march_and_sweeps_are_the_plain_ones_bit_for_bit(k):
    for c in CURVES:
        t = CurveLengthScale(c, FIELDS[k])
        # The table's lookups read the same numbers as lists of it.
        at, ref = t.scalar_interpolator(), plain_at(t)
        q = np.concatenate([t.s[::97], np.linspace(-0.1, c.length + 0.1, 1001)])
        assert [at(v) for v in q.tolist()] == [ref(v) for v in q.tolist()]
        bounds = [*c.corner_s.tolist(), *([c.length] if c.closed else [])]
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            s0 = initial_placement(c, t, a, b)
            np.testing.assert_array_equal(s0, plain_initial_placement(t, a, b))
            if len(s0) < 3:  # no interior point to sweep
                continue
            for tol in (0.01, 1e-4):
                s, n = gauss_seidel(c, t, s0, tol=tol)
                s_ref, n_ref = plain_gauss_seidel(t, s0, tol)
                assert n == n_ref
                np.testing.assert_array_equal(s, s_ref)


def test_march_guard_lower_bound_is_below_the_guard():
    from pvcurveinsert.core.equidistribute import _march_limit, _march_limit_below

    rng = np.random.default_rng(12)
    for c in CURVES:
        for f in FIELDS:
            t = CurveLengthScale(c, f)
            for _ in range(200):
                a, b = np.sort(rng.uniform(0.0, c.length, 2))
                if rng.random() < 0.2:  # tiny spans, where the integral is near 0
                    b = a + (b - a) * 1e-6
                assert _march_limit_below(t, a, b) <= _march_limit(t, a, b)
    # Cumulative integral made on demand: the trapezoid rule on the table.
    t = CurveLengthScale(CURVES[0], FIELDS[1])
    inv = 1.0 / t.ls
    plain = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(t.s))])
    np.testing.assert_array_equal(t.cumulative, plain)


# --------------------------------------------- chords kept inside the domain
def plain_chords_outside(curve, s, dom):
    """Every chord against every boundary edge, every midpoint located (the reference)."""
    p = curve.xy(s)
    q = np.concatenate([p[1:], p[:1]]) if curve.closed else p[1:]
    p = p if curve.closed else p[:-1]
    return (dom.crossings(p, q) > 0) | ~dom.contains(0.5 * (p + q))


def plain_keep_chords_inside(curve, s_initial, s_final, dom, rounds=24):
    s, total = s_final, curve.length
    cap = 4 * len(s) + 64
    for _ in range(rounds):
        ends = np.append(s, total) if curve.closed else s
        a, b = ends[:-1], ends[1:]
        out = plain_chords_outside(curve, s, dom) & ((b - a) > 1e-12 * total)
        if not out.any() or len(s) + np.count_nonzero(out) > cap:
            break
        s = np.sort(np.concatenate([s, 0.5 * (a[out] + b[out])]))
    if len(s) == len(s_final):
        return s_initial, s_final
    return np.interp(s, s_final, s_initial), s


def ring(n, r, c=(0.5, 0.5), start=0):
    th = 2 * np.pi * np.arange(n) / n
    return np.c_[c[0] + r * np.cos(th), c[1] + r * np.sin(th)], start + np.c_[
        np.arange(n), (np.arange(n) + 1) % n
    ]


def domains():
    """Concave, holed, far from the origin, and one with many boundary edges."""
    from pvcurveinsert.core.clip import Domain

    sq = np.array([[0.0, 0], [1, 0], [1, 1], [0, 1]])
    cyc = np.c_[np.arange(4), (np.arange(4) + 1) % 4]
    lshape = np.array([[0.0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]]) / 2
    lcyc = np.c_[np.arange(6), (np.arange(6) + 1) % 6]
    hole, hcyc = ring(7, 0.12, start=4)
    fine, fcyc = ring(4000, 0.49)
    yield Domain(sq, cyc)
    yield Domain(lshape, lcyc)
    yield Domain(np.vstack([sq, hole]), np.vstack([cyc, hcyc]))
    yield Domain(np.vstack([sq, hole]) + 1e6, np.vstack([cyc, hcyc]))
    yield Domain(fine, fcyc)


def test_chord_test_is_the_plain_one():
    from pvcurveinsert.core.clip import _chords_outside, keep_chords_inside

    rng = np.random.default_rng(13)
    kinds = 0
    for dom in domains():
        off = 1e6 if dom.a.min() > 1e5 else 0.0
        for _ in range(12):
            # Curves round the hole and the inner corner, along and across the
            # boundary, partly outside; points from very coarse to fine.
            r = rng.uniform(0.1, 0.55)
            pts = ring(int(rng.integers(5, 12)), r)[0] + rng.normal(0, 0.02, (1, 2)) + off
            c = (
                Curve(pts, closed=True)
                if rng.random() < 0.5
                else Curve(pts[: int(rng.integers(2, 5))])
            )
            n = int(rng.choice([3, 8, 30, 200, 2000]))
            s = np.sort(rng.uniform(0.0, c.length, n))
            s = np.unique(np.concatenate([[0.0], s] if c.closed else [[0.0], s, [c.length]]))
            s = s[s < c.length] if c.closed else s
            got = _chords_outside(c, s, dom)
            ref = plain_chords_outside(c, s, dom)
            np.testing.assert_array_equal(got, ref)
            kinds |= 1 if got.any() else 2
            s0 = s * 0.999
            for a, b in zip(
                keep_chords_inside(c, s0, s, dom),
                plain_keep_chords_inside(c, s0, s, dom),
                strict=True,
            ):
                np.testing.assert_array_equal(a, b)
    assert kinds == 3  # chords outside and curves inside both seen


def test_near_pairs_are_every_pair_of_meeting_boxes():
    from pvcurveinsert.core.clip import _near_pairs

    rng = np.random.default_rng(14)
    for dom in domains():
        lo0, hi0 = dom.lo.min(axis=0), dom.hi.max(axis=0)
        c = rng.uniform(lo0 - 0.1, hi0 + 0.1, (3000, 2))
        w = rng.exponential(0.02 * (hi0 - lo0), (3000, 2)) * (rng.random((3000, 1)) < 0.9)
        lo, hi = c - w, c + w
        box, edge = _near_pairs(dom, lo, hi)
        got = set(zip(box.tolist(), edge.tolist(), strict=True))
        tol = dom.on_tol
        meet = np.ones((len(lo), len(dom.edges)), dtype=bool)
        for k in (0, 1):
            meet &= (dom.lo[None, :, k] - tol <= hi[:, None, k]) & (
                lo[:, None, k] <= dom.hi[None, :, k] + tol
            )
        want = set(zip(*(v.tolist() for v in np.nonzero(meet)), strict=True))
        assert got == want
