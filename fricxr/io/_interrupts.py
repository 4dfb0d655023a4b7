"""Interrupts during writes: SIGINT and SIGTERM remove the temporary file and never leave a lock held.

Python runs a signal handler in the main thread between two bytecodes, so a
``KeyboardInterrupt`` can surface inside a lock's ``__enter__`` after the lock was
taken and before the ``with`` block that releases it has begun.  xarray's netCDF
library lock is a chain of such Python-level locks: an interrupt there left it
held, and the ``close()`` that followed waited for it forever.  SIGTERM, whose
default action ends the process at once, left the temporary file behind.

While :func:`deferred_interrupts` is active (fricxr's atomic writes), SIGINT and
SIGTERM are caught by one handler.  Outside a :class:`CriticalLock` it acts at
once: it calls the handler that was installed before (``KeyboardInterrupt`` for
SIGINT), or, for a signal whose default action ends the process, raises
:class:`Terminated` so that the temporary file is removed, then restores the
default and re-sends the signal to the process.  Inside a :class:`CriticalLock`
held by the main thread it only records the signal, which is acted on the moment
the lock is released.  A library call that holds the lock (one variable written
by the netCDF library) therefore finishes before the interrupt takes effect.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

_SIGNALS = tuple(getattr(signal, name) for name in ("SIGINT", "SIGTERM") if hasattr(signal, name))


class Terminated(BaseException):
    """A signal whose default action ends the process, raised first so that clean-up code runs."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


class _Guard:
    """State shared by the handler and the critical locks (touched by the main thread only)."""

    def __init__(self):
        self.depth = 0        # critical locks held by the main thread
        self.pending = []     # signals received meanwhile
        self.previous = {}    # handlers installed before ours
        self.active = 0       # nested deferred_interrupts() blocks

    def handler(self, signum, frame):
        if self.depth:
            self.pending.append(signum)
            return
        self.act(signum, frame)

    def act(self, signum, frame):
        previous = self.previous.get(signum, signal.SIG_DFL)
        if callable(previous):
            previous(signum, frame)
        elif previous == signal.SIG_DFL:
            raise Terminated(signum)

    def enter(self):
        if threading.current_thread() is threading.main_thread():
            self.depth += 1

    def leave(self):
        if threading.current_thread() is not threading.main_thread():
            return
        self.depth -= 1
        if self.depth == 0 and self.pending and self.active:
            signum, self.pending = self.pending[0], []
            self.act(signum, None)


GUARD = _Guard()


class CriticalLock:
    """A lock during whose holding by the main thread SIGINT/SIGTERM are deferred (see the module)."""

    def __init__(self, base=None):
        self._base = base if base is not None else threading.Lock()

    def acquire(self, blocking=True, timeout=-1):
        GUARD.enter()
        try:
            ok = self._base.acquire(blocking)
        except BaseException:
            GUARD.leave()
            raise
        if not ok:
            GUARD.leave()
        return ok

    def release(self):
        try:
            self._base.release()
        finally:
            GUARD.leave()

    def __enter__(self):
        self.acquire()
        return self

    def __exit__(self, *exc):
        self.release()


@contextlib.contextmanager
def deferred_interrupts():
    """Handle SIGINT/SIGTERM as the module describes for the duration of the block (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if GUARD.active:  # nested: the outer block's handlers stay
        GUARD.active += 1
        try:
            yield
        finally:
            GUARD.active -= 1
        return
    previous = {s: signal.getsignal(s) for s in _SIGNALS}
    ours = [s for s, h in previous.items() if h is not None and h != signal.SIG_IGN]
    GUARD.previous, GUARD.pending, GUARD.active = previous, [], 1
    for s in ours:
        signal.signal(s, GUARD.handler)
    terminated = None
    try:
        yield
    except Terminated as exc:
        terminated = exc.signum
    finally:
        for s in ours:
            signal.signal(s, previous[s])
        GUARD.active, GUARD.pending = 0, []
    if terminated is not None:  # the clean-up has run: end the process as the signal would have
        signal.signal(terminated, signal.SIG_DFL)
        os.kill(os.getpid(), terminated)
        raise SystemExit(128 + terminated)
