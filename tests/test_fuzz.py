"""Property-based fuzzing: random meshes of every kind x random curves of every kind.

Every case must end as a valid result (the contract check of
:func:`~pvcurveinsert.core.validate.check_result`, the input untouched, no
stray numpy warning) or a :class:`CurveInsertError` with a message -- never an
invalid mesh, a crash or a hang.  The one exception: an invalid result that
shows one of the open engine bugs listed in ``fuzzcases.KNOWN_BUGS`` (each has
a strict xfail reproducer in ``tests/test_known_bugs.py``) is counted as an
event, not a failure, so that these tests keep guarding everything else while
the bugs are open.  Any other invalid result fails.  Hypothesis draws the case's parameters
(:class:`fuzzcases.Case`), so a failure shrinks to a small mesh kind, a
simple transform and round numbers; its printed ``Case(...)`` replays it with
``fuzzcases.run_case``.  ``benchmarks/fuzz.py`` runs the same cases by the
thousand.
"""

from __future__ import annotations

import re

from fuzzcases import CURVE_KINDS, MESH_KINDS, THEN, TRANSFORMS, Case, run_case
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

OPTIONS = (
    {},
    {"length_scale_factor": 0.5},
    {"length_scale_factor": 2.0},
    {"min_angle": 30.0},
    {"equidistribution": "exact"},
    {"smooth": False},
    {"removal_factor": 0.0},
)
INSIDE = tuple(k for k in CURVE_KINDS if k != "outside")
OTHER_GENERATORS = ("delaunay", "pv_plane", "pv_disc", "gmsh", "triangle_other", "rotated")
AWKWARD = ("tangent", "hug", "corner", "float32_line", "through_vertices", "sharp")


def fuzz(examples: int) -> settings:
    return settings(
        max_examples=examples,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        print_blob=True,
    )


@st.composite
def cases(draw, curves=CURVE_KINDS, transforms=TRANSFORMS, meshes=MESH_KINDS, then=("",)):
    return Case(
        mesh=draw(st.sampled_from(meshes)),
        h=draw(st.sampled_from((0.14, 0.1, 0.07))),
        mesh_seed=draw(st.integers(0, 10_000)),
        transform=draw(st.sampled_from(transforms)),
        curve=draw(st.sampled_from(curves)),
        u=draw(st.lists(st.floats(0.0, 1.0), min_size=24, max_size=24)),
        options=draw(st.sampled_from(OPTIONS)),
        reverse=draw(st.booleans()),
        then=draw(st.sampled_from(then)),
    )


def _assert_sound(case: Case) -> None:
    outcome = run_case(case)
    label = f"known bug: {outcome.known}" if outcome.known else outcome.error_type
    event(f"{outcome.verdict} {label}".strip())  # --hypothesis-show-statistics
    assert outcome.verdict in ("valid", "error") or outcome.known, (
        f"{outcome.verdict}: {outcome.message}\nreplay: run_case({case!r})"
    )
    if outcome.verdict == "error":
        assert outcome.error_type.endswith("Error") and len(outcome.message) > 20


@fuzz(120)
@given(cases(curves=INSIDE, transforms=("unit",)))
def test_curves_inside_meshes_of_every_kind(case):
    _assert_sound(case)


@fuzz(60)
@given(cases(curves=("outside", "boundary", "closed", "wiggly"), transforms=("unit",)))
def test_curves_crossing_the_domain_boundary(case):
    _assert_sound(case)


@fuzz(70)
@given(cases(transforms=("far", "tiny")))
def test_meshes_far_from_the_origin_or_tiny(case):
    _assert_sound(case)


@fuzz(60)
@given(cases(meshes=OTHER_GENERATORS, transforms=("unit", "far")))
def test_meshes_from_other_generators(case):
    """Delaunay of random points, PyVista planes and discs, gmsh, other Triangle switches."""
    _assert_sound(case)


@fuzz(50)
@given(cases(curves=AWKWARD, transforms=("unit",)))
def test_curves_hugging_the_boundary_sharp_corners_float32_lines(case):
    _assert_sound(case)


@fuzz(30)
@given(cases(curves=("open", "closed", "wiggly", "corner"), transforms=("unit",), then=THEN[1:]))
def test_a_second_curve_close_to_or_across_the_first(case):
    _assert_sound(case)


def test_a_known_case_replays_as_valid():
    """The fuzz machinery itself: a plain case is valid, deterministically."""
    case = Case("uniform", 0.1, 0, "unit", "open", [0.0, 0.1, 0.2, 0.9, 0.7] + [0.5] * 19)
    first, second = run_case(case), run_case(case)
    assert first.verdict == second.verdict == "valid", first.message


def test_the_fuzz_script_counts_known_bugs_apart(tmp_path, capsys):
    """benchmarks/fuzz.py end to end on a few cases: the tally line, known bugs counted apart,
    the exit status 0 only without new invalid results or crashes."""
    from test_benchmarks import load_script

    fuzz_script = load_script("fuzz")
    status = fuzz_script.main(
        ["--cases", "6", "--seed", "3", "--quiet", "--failures", str(tmp_path)]
    )
    out = capsys.readouterr().out
    tally = out.strip().splitlines()[-1]
    m = re.fullmatch(
        r"6 cases, (\d+) valid, (\d+) clear errors, (\d+) invalid \((\d+) of them known bugs\), "
        r"(\d+) crashes",
        tally,
    )
    assert m, tally
    valid, errors, invalid, known, crashes = map(int, m.groups())
    assert valid + errors + invalid + crashes == 6
    assert status == (0 if invalid == known and crashes == 0 else 1)
    assert len(list(tmp_path.glob("*.json"))) == invalid + crashes
