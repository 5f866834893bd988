"""Run a whole-mesh numpy pass on the second core while the caller does another.

numpy releases the GIL inside its large loops (sorts, ufuncs, gathers), so
two independent whole-mesh passes -- the conformity check's sort of the edge
keys and the chunked measuring pass -- overlap almost perfectly on two cores.
Only numpy-heavy work belongs here: a thread running pure Python would just
take turns with the caller.

Small inputs run inline: starting a thread costs more than it saves, and the
inline path keeps small runs strictly sequential (easy to debug and profile).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

# Below this many cells a pass takes well under a millisecond: run it inline.
INLINE_BELOW = 50_000


class Job:
    """A call running in a background thread (or already done, inline).

    :meth:`result` waits for it and returns its value or raises its exception;
    :meth:`wait` only waits (for a caller that has a better error to raise).

    Examples
    --------
    >>> job = Job(sum, [1, 2, 3], inline=False)
    >>> job.result()
    6
    >>> Job(int, "x", inline=True).wait()  # the error stays in the job until result()
    """

    def __init__(self, fn: Callable[..., Any], *args: Any, inline: bool) -> None:
        self._value: Any = None
        self._error: BaseException | None = None
        self._thread: threading.Thread | None = None
        if inline:
            self._run(fn, args)
            return
        self._thread = threading.Thread(
            target=self._run, args=(fn, args), name="pvcurveinsert-check", daemon=True
        )
        self._thread.start()

    def _run(self, fn: Callable[..., Any], args: tuple) -> None:
        try:
            self._value = fn(*args)
        except BaseException as exc:  # handed to the caller by result()
            self._error = exc

    def wait(self) -> None:
        """Block until the call has finished."""
        if self._thread is not None:
            self._thread.join()
            self._thread = None

    def result(self) -> Any:
        """The call's return value; re-raises its exception in the caller's thread."""
        self.wait()
        if self._error is not None:
            raise self._error
        return self._value
