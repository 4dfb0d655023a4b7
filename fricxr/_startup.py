"""When numba is started: with the stage packages in a Python session, on first need at the command line.

Starting numba (its import and the initialisation of its CPU target) costs
about 0.3 s once per process; the compiled kernels themselves come from the
on-disk cache.  In a Python session :mod:`fricxr.friction` and
:mod:`fricxr.surface` start it when they are imported, so that their first
large call runs at warm speed.  The command line sets :data:`PRELOAD_COMPILED`
to False before importing them: its inputs are usually small and take the
numpy paths, and a large one starts numba when it reaches a compiled kernel.
"""

from __future__ import annotations

#: start numba at the import of fricxr.friction / fricxr.surface (the CLI sets False)
PRELOAD_COMPILED = True


def preload_compiled() -> None:
    """Start numba now (once per process), unless :data:`PRELOAD_COMPILED` is False."""
    if PRELOAD_COMPILED:
        from . import _numba_start  # noqa: F401
