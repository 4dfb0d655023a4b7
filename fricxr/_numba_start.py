"""Importing this module starts numba: its import and its CPU target, by loading one trivial cached kernel."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def _trivial(x):  # pragma: no cover - compiled
    return x + 1.0


_trivial(1.0)
