"""Progress lines of the demo and the CLI runners, and the warning filter of a demo step."""

from __future__ import annotations

import contextlib
import sys
import time
import warnings

from ..errors import FricxrWarning


class Progress:
    """Numbered progress lines with the time each step took.

    ``with progress.step("label"):`` prints ``[i/n] label ...`` on entry and
    ``[i/n] label: done in x s (total y s)`` on success, to ``stream``
    (default stderr), or nothing when ``enabled`` is false.
    """

    def __init__(self, total: int, enabled: bool = True, stream=None):
        self.total, self.enabled, self.stream = total, enabled, stream or sys.stderr
        self.index, self.t0 = 0, time.perf_counter()

    def step(self, label: str):
        return _Step(self, label)

    def say(self, text: str) -> None:
        """Print one line (when enabled)."""
        if self.enabled:
            print(text, file=self.stream, flush=True)


class _Step:
    def __init__(self, progress, label):
        self.progress, self.label = progress, label

    def __enter__(self):
        p = self.progress
        p.index += 1
        self.start = time.perf_counter()
        p.say(f"[{p.index}/{p.total}] {self.label} ...")
        return self

    def __exit__(self, *exc):
        p = self.progress
        if exc[0] is None:
            now = time.perf_counter()
            p.say(f"[{p.index}/{p.total}] {self.label}: done in {now - self.start:.1f} s (total {now - p.t0:.1f} s)")
        return False


@contextlib.contextmanager
def quiet():
    """Silence fricxr warnings inside a demo step: their flags stay in the results and the summary."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FricxrWarning)
        yield
