"""What the stage packages load when imported: what first calls wait for in a session, nothing at the CLI.

Two start-up costs do not depend on the data: numba's (its import and CPU
target, ~0.3 s; the compiled kernels come from the on-disk cache) and lmfit's
(with scipy.stats and scipy.optimize, ~0.5 s).  In a Python session
:mod:`fricxr.friction` and :mod:`fricxr.surface` pay both when imported, and
:mod:`fricxr.dma` (which has no compiled kernels) pays lmfit's, so that their
functions' first calls run at warm speed.  The command line sets
:data:`PRELOAD` to False before it imports them: a command then loads only
what its input needs (small inputs take the numpy paths and never start
numba; a command without fits never imports lmfit).
"""

from __future__ import annotations

#: load numba and lmfit at the import of a stage package (the CLI sets False)
PRELOAD = True


def preload(*, numba: bool = True) -> None:
    """Import lmfit and (``numba=True``) start numba now, once per process, unless :data:`PRELOAD` is False."""
    if PRELOAD:
        import lmfit  # noqa: F401

        if numba:
            from . import _numba_start  # noqa: F401
