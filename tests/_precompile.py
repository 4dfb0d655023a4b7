"""Fill numba's on-disk cache once before the xdist workers start (run by tests/conftest.py on a cold cache).

``python tests/_precompile.py friction|surface`` calls the public functions on inputs that take their
compiled paths, so that each kernel is compiled (and cached) once instead of once in every worker that
meets it first (on a fresh clone that is 35-45 s of compilation per worker). The two groups run side by
side, one per core. Nothing is checked here: the tests check the results.
"""

from __future__ import annotations

import sys
import warnings

import numpy as np


def friction():
    import fricxr
    import fricxr.friction as F
    from fricxr.dma.synthetic import busse2010_series

    mat, surf = busse2010_series(), fricxr.datasets.load("busse2010_surfaces")
    v = np.logspace(-5, -1.5, 200)
    F.simulate(mat, surf, v, 12.3e3, b=10.0, tau0=2e4, vc=1e-3, temperature=20.0, options={"engine": "numba"})
    F.persson(mat, fricxr.surface.bifractal_psd(surf, np.logspace(2, 7, 101)), v, 12.3e3, temperature=20.0)


def surface():
    import fricxr.surface as S
    from fricxr import constructors

    z = np.random.default_rng(0).normal(size=2**18)
    S.hdc(constructors.profile_dataset(z, dx=1e-6))
    z[::7] = np.nan
    S.hdc(constructors.profile_dataset(z, dx=1e-6))


if __name__ == "__main__":
    warnings.simplefilter("ignore")
    {"friction": friction, "surface": surface}[sys.argv[1]]()
