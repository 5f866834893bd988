"""Quality on independently made meshes (issue 17): a fast subset of
``examples/independent_meshes.py`` and the truthful QualityWarning."""

from __future__ import annotations

import importlib.util
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from pvcurveinsert import datasets
from pvcurveinsert.core.diagnose import forcing_place, quality_message
from pvcurveinsert.core.errors import QualityWarning
from pvcurveinsert.core.options import Options
from pvcurveinsert.core.pipeline import run
from pvcurveinsert.core.trimesh import CURVE, TriMesh

pytest.importorskip("triangle")

_PATH = Path(__file__).resolve().parents[1] / "examples" / "independent_meshes.py"
_SPEC = importlib.util.spec_from_file_location("independent_meshes", _PATH)
im = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(im)


def _insert(points, tris, curve, kind):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = run(points, tris, [curve], Options(kind=kind))
    texts = [str(w.message) for w in caught if issubclass(w.category, QualityWarning)]
    return res.statistics, texts


@pytest.mark.parametrize(
    ("example", "size", "grading"),
    [(1, "medium", "uniform"), (1, "medium", "graded"), (3, "coarse", "uniform")],
)
def test_independent_mesh_reaches_the_target(example, size, grading):
    """Rows that fell below min(input, paper) before polishing (28.70°, 28.67°, 24.53°)."""
    points, tris = im.mesh_for(example, size, grading)
    if example < 3:
        curve, kind = datasets.example_curve("example1").points, "spline"
    else:
        curve, kind = np.vstack([im.another_leaf(), im.another_leaf()[:1]]), "polyline"
    stats, texts = _insert(points, tris, curve, kind)
    paper = datasets.PAPER_TABLE1[f"example{example}-{size}"]["FinalMinAngle"]
    assert stats["FinalMinAngle"] >= min(stats["InitialMinAngle"], paper), texts
    assert not texts


@pytest.fixture(scope="module")
def medium():
    return im.uniform_mesh(im.UNIFORM_H[1][1])


# At 20.0-20.1 degrees a crossing sits on the close-approach rule's fence
# (closeapproach.SHARP): only some of the curve's samples near the wall count as
# close, the spacing there is capped in patches and 5 cells end at 19.20 degrees,
# below the crossing's own angle (the warning names the crossing).  Open (issue 17).
ON_THE_FENCE = pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="issue 17: a 20.0 degree boundary crossing on the close-approach fence: 19.20 deg",
)


@pytest.mark.parametrize(
    "angle", [2.0, 5.0, 10.0, 15.0, 19.9, 22.0, pytest.param(20.0, marks=ON_THE_FENCE)]
)
def test_shallow_crossing_is_named_in_the_warning(medium, angle):
    points, tris = medium
    a = math.radians(angle)
    d = np.array([math.cos(a), math.sin(a)])
    cross = np.array([0.3, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the clipped-curve notice
        stats, texts = _insert(
            points, tris, np.array([cross - 0.05 * d, cross + 0.6 * d]), "polyline"
        )
    assert stats["FinalMinAngle"] >= 0.99 * angle  # 0.31°, 1.66°, 6.47°, 15.96° before shells
    assert len(texts) == 1
    assert f"forced by the boundary crossing at {angle:.2f}° at (0.3, 0)" in texts[0]
    assert "own geometry" not in texts[0]


def test_point_near_a_boundary_vertex_is_not_blamed_on_the_curve(medium):
    """The 5.7 % case: the boundary is split under it (2.21° before) and the text is truthful."""
    points, tris = medium
    from pvcurveinsert.core.measure import eq1_length_scale

    ls = eq1_length_scale(points, tris)
    bottom = np.flatnonzero((points[:, 1] == 0.0) & (points[:, 0] > 0.3) & (points[:, 0] < 0.7))
    v = int(bottom[np.argmin(np.abs(points[bottom, 0] - 0.5))])
    end = points[v] + [0.0, 0.057 * ls[v]]
    stats, texts = _insert(points, tris, np.array([end, end + [0.05, 0.4]]), "polyline")
    assert stats["FinalMinAngle"] > 20.0
    for text in texts:
        assert "not forced by any curve corner or boundary crossing" in text
        assert "own geometry" not in text and "forced by the" not in text


def _wedge_mesh(angle):
    """One cell at the origin between two edges meeting at ``angle`` degrees."""
    c = (math.cos(math.radians(angle)), math.sin(math.radians(angle)))
    return TriMesh([[0, 0], [1, 0], c], [[0, 1, 2]])


def test_curve_corner_is_named_with_its_angle():
    m = _wedge_mesh(12.0)
    m.mark_edge(1, CURVE, 0)
    m.mark_edge(2, CURVE, 0)
    assert forcing_place(m, 0, 25.65)[0::2] == ("corner", pytest.approx(12.0))
    assert "curve corner of 12.00° at (0, 0)" in quality_message(m, [0], 25.65)


def test_boundary_crossing_and_junction_are_told_apart():
    m = _wedge_mesh(8.0)
    m.mark_edge(2, CURVE, 0)  # 0-1 a curve edge, 2-0 stays a boundary edge
    assert "boundary crossing at 8.00°" in quality_message(m, [0], 25.65)
    j = _wedge_mesh(8.0)
    j.mark_edge(1, CURVE, 1)
    j.mark_edge(2, CURVE, 0)
    assert "curve junction of 8.00°" in quality_message(j, [0], 25.65)


def test_a_poor_cell_in_wide_corners_is_not_forced():
    """An interior vertex 0.05 above the bottom edge: no wedge below 25.65° (63.4° corners)."""
    m = TriMesh([[0, 0], [1, 0], [0.5, 0.05], [0.5, 1]], [[0, 1, 2], [1, 3, 2], [2, 3, 0]])
    m.mark_edge(5, CURVE, 0)  # the side 1-3 is a curve edge: a crossing of 63.4° at 1
    assert forcing_place(m, 0, 25.65) is None
    text = quality_message(m, [0], 25.65)
    assert "not forced by any curve corner or boundary crossing" in text
    assert "own geometry" not in text and "forced by the" not in text


def test_two_wedges_at_one_crossing_vertex():
    """Fuzz replay: shells for one wedge split cells of the vertex's other wedge (was a crash)."""
    from fuzzcases import Case, run_case

    case = Case(
        mesh="islands",
        h=0.14,
        mesh_seed=0,
        transform="unit",
        curve="wiggly",
        u=[0.375, 0.0, 0.0, 0.0, 0.625] + [0.0] * 19,
        options={"length_scale_factor": 0.5},
        reverse=False,
        then="",
    )
    outcome = run_case(case)
    assert outcome.verdict == "valid", outcome.message
