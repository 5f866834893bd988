"""The opt-in process tuning: huge-page advice off and the collector paused inside the
block only, and never by the library itself."""

from __future__ import annotations

import sys
import threading

import pytest
from shapes import EXAMPLE1_CUBIC, square_mesh

from pvcurveinsert.core import pages, pipeline

pytestmark = pytest.mark.skipif(
    sys.platform != "linux", reason="numpy advises huge pages on Linux only"
)


@pytest.fixture(autouse=True)
def _no_user_choice(monkeypatch):
    monkeypatch.delenv("NUMPY_MADVISE_HUGEPAGE", raising=False)


def test_numpy_has_the_switch_on_linux():
    assert pages._SET_ADVICE is not None
    assert pages.huge_page_advice() in (True, False)


@pytest.mark.parametrize("before", [True, False])
def test_advice_is_off_inside_and_restored_after(before):
    old = pages._SET_ADVICE(before)
    try:
        with pages.ordinary_pages():
            assert pages.huge_page_advice() is False
            with pages.ordinary_pages():
                assert pages.huge_page_advice() is False
            assert pages.huge_page_advice() is False  # the inner block does not restore
        assert pages.huge_page_advice() is before
    finally:
        pages._SET_ADVICE(old)


def test_restored_after_an_error():
    before = pages.huge_page_advice()
    with pytest.raises(KeyError), pages.ordinary_pages():
        raise KeyError("x")
    assert pages.huge_page_advice() is before


def test_the_last_thread_out_restores():
    before = pages.huge_page_advice()
    inside, leave = threading.Event(), threading.Event()

    def other():
        with pages.ordinary_pages():
            inside.set()
            leave.wait(10)

    th = threading.Thread(target=other)
    th.start()
    inside.wait(10)
    with pages.ordinary_pages():
        pass
    assert pages.huge_page_advice() is False  # the other thread is still inside
    leave.set()
    th.join()
    assert pages.huge_page_advice() is before


def test_the_users_explicit_choice_is_kept(monkeypatch):
    monkeypatch.setenv("NUMPY_MADVISE_HUGEPAGE", "1")
    old = pages._SET_ADVICE(True)
    try:
        with pages.ordinary_pages():
            assert pages.huge_page_advice() is True
    finally:
        pages._SET_ADVICE(old)


@pytest.mark.parametrize("before", [True, False])
def test_the_engine_leaves_the_advice_alone(before):
    """A library call changes no process state (ParaView's other threads share it)."""
    seen = []
    points, tris = square_mesh("pq30a0.01")
    old = pages._SET_ADVICE(before)
    try:
        pipeline.run(
            points,
            tris,
            [EXAMPLE1_CUBIC],
            progress=lambda f, s: seen.append(pages.huge_page_advice()),
        )
        assert seen and all(a is before for a in seen)
        assert pages.huge_page_advice() is before
    finally:
        pages._SET_ADVICE(old)


def test_the_batch_opt_in_switches_both_off_and_back():
    import gc

    seen = []
    points, tris = square_mesh("pq30a0.01")
    before, collecting = pages.huge_page_advice(), gc.isenabled()

    def spy(f, s):
        seen.append((pages.huge_page_advice(), gc.isenabled()))

    with pages.batch_process():
        pipeline.run(points, tris, [EXAMPLE1_CUBIC], progress=spy)
    assert seen and all(s == (False, False) for s in seen)
    assert pages.huge_page_advice() is before and gc.isenabled() == collecting


def test_the_command_line_opts_in(monkeypatch):
    from pvcurveinsert import cli

    entered = []

    class Spy:
        def __enter__(self):
            entered.append("in")

        def __exit__(self, *exc):
            entered.append("out")

    monkeypatch.setattr(cli, "batch_process", Spy)
    assert cli.main(["insert", "no-such-mesh.vtu", "curve.csv", "-o", "out.vtu"]) == 2
    assert entered == ["in", "out"]
