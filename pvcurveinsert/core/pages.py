"""Opt-in tuning of the whole process for batch runs: ordinary pages, no cyclic collector.

Nothing in the library enters these blocks: a library call (``insert_curve``,
``pipeline.run``, the VTK filter in ParaView) changes no state of the
process, so it is safe beside other threads.  A program that owns its
process -- the ``pvcurveinsert`` command line and the scripts in
``benchmarks/`` -- opts in with :func:`batch_process` around its work; both
settings are process-wide while the block runs.

numpy asks Linux to back every large array with 2 MiB transparent huge pages
(``madvise(MADV_HUGEPAGE)``).  Where the kernel's THP ``defrag`` setting is
``madvise`` -- the default of many distributions -- the first touch of such a
page may stall in direct memory compaction until a free 2 MiB block exists.
An insertion into a 1 M-vertex mesh touches about 250 MB of fresh memory
(the conformity check's edge keys, the output's arrays), and on a machine
whose memory is fragmented by earlier work those stalls can cost more than
everything else together: on the benchmark machine a first call in a fresh
process took 0.59-0.95 s with the advice and 0.47-0.57 s without
(``benchmarks/pages.py`` compares the two; see docs/benchmarks.md, "fourth
round").  In a loop that keeps reusing the same memory huge pages win a
little, by fewer TLB misses; a call in ParaView or a script is the other case.

So :func:`ordinary_pages` switches the advice off while a block runs and
restores it afterwards, unless the user chose it explicitly with numpy's
``NUMPY_MADVISE_HUGEPAGE`` variable.  Arrays allocated during the block, the
results included, live in 4 KiB pages; nothing else changes (numpy's flag only
decides whether it calls ``madvise``).  The switch is numpy's private
``_set_madvise_hugepage``; where numpy has none, the block does nothing.

The band surgery allocates many small lists and tuples; none of them form
reference cycles, but each allocation burst triggers a collection that walks
every tracked object of the process (about a tenth of a run at 1 M
vertices).  :func:`collector_paused` pauses Python's cyclic collector for a
block (reference counting still frees everything at once).
"""

from __future__ import annotations

import gc
import os
import threading
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

_multiarray = getattr(np, "_core", None) or np.core  # numpy 2 / numpy 1
_SET_ADVICE = getattr(getattr(_multiarray, "multiarray", None), "_set_madvise_hugepage", None)

_lock = threading.Lock()
_depth = 0  # calls inside the context, over all threads
_saved = True  # numpy's setting before the outermost call


def huge_page_advice() -> bool | None:
    """numpy's current setting (None where numpy has none: not Linux, or too old).

    Examples
    --------
    >>> with ordinary_pages():
    ...     huge_page_advice() in (False, None)
    True
    """
    if _SET_ADVICE is None:
        return None
    with _lock:
        state = _SET_ADVICE(True)
        _SET_ADVICE(state)
    return bool(state)


def _user_chose() -> bool:
    return "NUMPY_MADVISE_HUGEPAGE" in os.environ


@contextmanager
def ordinary_pages() -> Iterator[None]:
    """Allocate without numpy's huge-page advice inside the block (reentrant, thread-safe).

    The outermost block of all threads restores numpy's setting.

    Examples
    --------
    >>> before = huge_page_advice()
    >>> with ordinary_pages():
    ...     with ordinary_pages():
    ...         pass
    >>> huge_page_advice() == before
    True
    """
    global _depth, _saved
    active = _SET_ADVICE is not None and not _user_chose()
    if active:
        with _lock:
            if _depth == 0:
                _saved = bool(_SET_ADVICE(False))
            _depth += 1
    try:
        yield
    finally:
        if active:
            with _lock:
                _depth -= 1
                if _depth == 0:
                    _SET_ADVICE(_saved)


@contextmanager
def collector_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector inside the block (process-wide).

    The collector resumes, as it was, when the block ends or raises.  Not for
    library code: another thread's cycles wait as long as the block runs.

    Examples
    --------
    >>> import gc
    >>> was = gc.isenabled()
    >>> with collector_paused():
    ...     gc.isenabled()
    False
    >>> gc.isenabled() == was
    True
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


@contextmanager
def batch_process() -> Iterator[None]:
    """:func:`collector_paused` and :func:`ordinary_pages`: the opt-in of a program that
    owns its process (the command line, the benchmarks), never of the library.

    Examples
    --------
    >>> import gc
    >>> with batch_process():
    ...     gc.isenabled(), huge_page_advice() in (False, None)
    (False, True)
    """
    with collector_paused(), ordinary_pages():
        yield
