"""A progress bar for long insertions: tqdm when installed, else a plain stderr bar.

The bar moves by the stages' measured shares of the time (the weights of
``core.pipeline.STAGES``), so it advances evenly.  Warnings raised while it
is drawn are held back and shown after it, so that none lands in the middle
of its line.
"""

from __future__ import annotations

import sys
import warnings


class ProgressBar:
    """Callable ``(fraction, stage)`` that draws a bar; a no-op when disabled.

    While an enabled bar's block runs, warnings are recorded (through
    :class:`warnings.catch_warnings`, so the filters in force still apply)
    and shown once the bar is closed, in the order they came.

    Examples
    --------
    >>> with ProgressBar(enabled=False) as bar:
    ...     bar(0.5, "removal")
    """

    def __init__(self, enabled: bool = True, stream=None) -> None:
        self.enabled = enabled
        self.stream = stream or sys.stderr
        self._tqdm = None
        self._last = 0.0
        self._held = None  # the warnings.catch_warnings of an enabled bar
        self._caught: list = []

    def __enter__(self) -> ProgressBar:
        if self.enabled:
            self._held = warnings.catch_warnings(record=True)
            self._caught = self._held.__enter__()
            try:
                from tqdm import tqdm

                self._tqdm = tqdm(
                    total=100,
                    desc="curve insertion",
                    file=self.stream,
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {postfix}",
                )
            except ImportError:
                self._tqdm = None
        return self

    def __call__(self, fraction: float, stage: str) -> None:
        if not self.enabled:
            return
        pct = max(0.0, min(100.0, 100.0 * fraction))
        if self._tqdm is not None:
            self._tqdm.update(pct - self._last)
            self._tqdm.set_postfix_str(stage)
        else:
            width = 30
            done = int(width * pct / 100)
            self.stream.write(
                f"\rcurve insertion [{'#' * done}{'.' * (width - done)}] {pct:3.0f}% {stage:<14}"
            )
            self.stream.flush()
        self._last = pct

    def __exit__(self, *exc) -> None:
        if not self.enabled:
            return
        if self._tqdm is not None:
            self._tqdm.close()
        else:
            self.stream.write("\n")
            self.stream.flush()
        held, self._held = self._held, None
        if held is not None:
            held.__exit__(*exc)
            for w in self._caught:  # now below the bar, through the restored handlers
                warnings.showwarning(w.message, w.category, w.filename, w.lineno, w.file, w.line)
            self._caught = []
