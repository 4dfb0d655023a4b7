"""Execute every notebook in notebooks/ and check the numbers it computes (outputs are stripped in git).

Each notebook (built by notebooks/build_notebooks.py) collects its key results in a dict and prints
it as one ``RESULTS {json}`` line in its last cell; the checks below compare those numbers with the
truth they should reproduce: the generating laws of the virtual laboratory, Table 1 and Table 4 of the
reference study, exact identities of the model (THEORY.md §4.5, §7) and the real files' known facts.
Tolerances are a few times what the fixed-seed runs achieve.

Speed (issue 29): all notebooks of this module run in ONE Jupyter kernel (the module-scoped ``kernel``
fixture; each notebook starts with ``%reset -f`` and a ``chdir`` to its own temporary folder), so the kernel's
start and the imports are paid once, and the tests carry ``xdist_group("notebooks")`` so that pytest-xdist
(``--dist loadgroup`` in pyproject's addopts) sends them to one worker. nbclient and nbformat are imported
inside the tests (not at collection: their jsonschema import costs seconds in every worker).
"""

from __future__ import annotations

import json
import re
import signal
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.xdist_group("notebooks")

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
TUTORIALS = ("01", "02", "03", "04")  # built by notebooks/build_notebooks.py, checked one by one below
CHECKED = TUTORIALS + ("06",)  # 06 (build_lab_notebook.py) has its own test below
OTHERS = [p for p in NOTEBOOKS if p.stem[:2] not in CHECKED]  # e.g. 05, built by build_persson_notebook.py
GRANITE = {"D1": 2.37, "D2": 2.14, "xi_perp": 310e-6, "xi_par": 2490e-6, "lambda2": 93e-6}  # Table 1


def test_the_four_tutorials_exist():
    assert [p.stem[:2] for p in NOTEBOOKS if p.stem[:2] in TUTORIALS] == list(TUTORIALS), [p.name for p in NOTEBOOKS]


def test_notebooks_are_numbered_without_gaps():
    numbers = [p.stem[:2] for p in NOTEBOOKS]
    assert len(numbers) >= 5 and numbers == [f"{i:02d}" for i in range(1, len(numbers) + 1)], [p.name for p in NOTEBOOKS]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_outputs_are_stripped(path):
    import nbformat

    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, f"{path.name}: strip outputs before committing"


class _KeptSignals:
    """Restore the SIGINT/SIGTERM handlers on exit: the Jupyter client's event loop installs its own, which would
    otherwise outlive the notebook tests in this worker (a later test's SIGINT must raise KeyboardInterrupt)."""

    def __enter__(self):
        self.saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def __exit__(self, *exc):
        for s, handler in self.saved.items():
            signal.signal(s, handler)


@pytest.fixture(scope="module")
def kernel():
    """One python3 kernel (matplotlib on Agg) shared by every notebook of this module."""
    from jupyter_client.manager import KernelManager

    km = KernelManager(kernel_name="python3")
    with pytest.MonkeyPatch.context() as mp, _KeptSignals():
        mp.setenv("MPLBACKEND", "Agg")
        km.start_kernel()
    yield km
    with _KeptSignals():
        km.shutdown_kernel(now=True)


def execute(path, tmp_path, kernel) -> list[str]:
    """Execute a notebook in the shared kernel (nbclient raises on any failing cell); return the printed lines.

    A first cell (removed again before the checks) clears the previous notebook's names and moves into
    ``tmp_path``, as a fresh kernel started there would be.
    """
    import nbclient
    import nbformat

    nb = nbformat.read(path, as_version=4)
    nb.cells.insert(0, nbformat.v4.new_code_cell(f"%reset -f\nimport os\nos.chdir({str(tmp_path)!r})"))
    client = nbclient.NotebookClient(nb, km=kernel, timeout=600, kernel_name="python3")
    with _KeptSignals():
        try:
            client.execute()
        finally:
            if client.kc is not None:
                client.kc.stop_channels()
    nb.cells.pop(0)
    assert all(c.execution_count for c in nb.cells if c.cell_type == "code"), f"{path.name}: a cell did not run"
    return [line for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "stream"
            for line in o.text.splitlines()]


def run(path, tmp_path, kernel) -> dict:
    """Execute a tutorial notebook and return its RESULTS dict."""
    lines = [line for line in execute(path, tmp_path, kernel) if line.startswith("RESULTS ")]
    assert len(lines) == 1, f"{path.name}: expected one RESULTS line, got {len(lines)}"
    return json.loads(lines[0][len("RESULTS "):])


def notebook(stem):
    return next(p for p in NOTEBOOKS if p.stem.startswith(stem))


def test_dma_notebook(tmp_path, kernel):
    r = run(notebook("01"), tmp_path, kernel)
    # real ARES sweeps: shifts unflagged, monotonic, zero at 20 degC, master curve through Tg
    t, la = np.array(r["ares_temperature"]), np.array(r["ares_log_aT"])
    assert r["ares_flags"] == 0 and np.all(np.diff(la) < 0)
    assert abs(np.interp(20.0, t, la)) < 1e-6
    assert r["ares_decades"] > 12 and r["ares_prony_rms_log"] < 0.04
    # the WLF law fitted over 0-150 degC reproduces the shifts there (Ferry form, THEORY.md §3.2)
    C1, C2 = r["ares_C1"], r["ares_C2"]
    sel = (t >= 0) & (t <= 150)
    wlf = -C1 * (t[sel] - 20.0) / (C2 + t[sel] - 20.0)
    assert C1 > 0 and C2 > 0 and np.sqrt(np.mean((wlf - la[sel]) ** 2)) < 0.3
    # synthetic S4K: generating Arrhenius slopes 60 K / 120 K and WLF law, Table 3 m = 0.594
    assert r["s4k_A_storage"] == pytest.approx(60.0, rel=0.12)
    assert r["s4k_A_loss"] == pytest.approx(120.0, rel=0.06)
    assert r["s4k_log_aT_rms"] < 0.015
    assert 0.0 < r["s4k_m"] - 0.594 < 0.09  # the steepest-slope rule is biased upwards (THEORY.md §3.4)
    assert r["s4k_n"] == pytest.approx((1 - r["s4k_m"]) / (2 - r["s4k_m"]), abs=1e-12)  # Eq. (17)
    assert 100 < r["s4k_modulus_ratio"] < 1000
    assert r["roundtrip_identical"] is True


def test_surface_notebook(tmp_path, kernel):
    r = run(notebook("02"), tmp_path, kernel)
    # bundled CAPTIF station 0 after the plate trim: 48 229 points, 4.8 % dropouts, levelled to zero mean
    assert r["captif_points"] == 48229
    assert r["captif_dropout_fraction"] == pytest.approx(0.0483, abs=5e-4)
    assert abs(r["captif_mean"]) < 1e-12 and 1e-3 < r["captif_rms_height"] < 5e-3
    assert 2 < r["captif_D2"] < 3 and r["captif_lambda2"] < r["captif_xi_par"]
    assert r["psd_units"] == "m^3"
    # synthetic granite-like profile: Table 1 recovered (one seed, 2 lines of 2^14 points)
    assert abs(r["synthetic_D1"] - GRANITE["D1"]) < 0.06
    assert abs(r["synthetic_D2"] - GRANITE["D2"]) < 0.03
    for k in ("xi_perp", "xi_par", "lambda2"):
        assert r[f"synthetic_{k}"] == pytest.approx(GRANITE[k], rel=0.3), k
    assert r["synthetic_s"] == pytest.approx(1.0, abs=0.05)  # Gaussian heights: s ~ 1, not 1.25 (THEORY.md §2.7)


def test_friction_notebook(tmp_path, kernel):
    r = run(notebook("03"), tmp_path, kernel)
    assert r["sim_total_minus_parts"] < 1e-12       # Eq. (8)
    assert r["sim_eq13_residual"] < 1e-10           # Eq. (13) holds by construction (THEORY.md §4.5)
    assert r["sim_area_falls_with_v"] and r["sim_gap_rises_with_v"]  # THEORY.md §14 trends
    assert 5 < r["sim_wet_mu_max_30mm"] < 15        # asphalt S8K: the asphalt excess of THEORY.md §10 (A25, A30)
    assert r["sim_wet_mu_max_granite"] < 1.5        # granite: order 1 on the virtual lab's curves (A30)
    assert r["sim_excitation_depth_s0k_mm"] > 2.0   # b<z_p> of S0K thicker than the 2 mm sample (THEORY.md §5)
    b = np.array(r["b_ratio"], dtype=float)         # fitted / generating b (S0K asphalt has no value)
    assert np.isnan(b[0, 1]) and np.nanmax(np.abs(b - 1)) < 0.04
    tau0 = np.array(r["tau0_ratio"], dtype=float)
    assert np.nanmax(np.abs(tau0 - 1)) < 0.15


def test_comparison_notebook(tmp_path, kernel):
    r = run(notebook("04"), tmp_path, kernel)
    assert r["case_mu_minus_parts"] < 1e-12
    assert r["rms_log_misfit_max"] < 0.06           # 3 % noise gives ~0.03
    assert np.max(np.abs(np.array(r["b_ratio"]) - 1)) < 0.04
    assert r["roundtrip_identical"] is True
    assert r["dask_was_lazy"] is True and r["dask_max_rel_diff"] < 1e-12


def test_lab_files_notebook(tmp_path, kernel):
    """Raw synthetic lab files to a dry-only fit (datasets/lab_example/SOURCE.md: b = 6, tau0 = 25 kPa, vc = 0.1 m/s).

    The fixed-seed run gives b -2.2 %, tau0 +2.0 %, vc x1.14; tolerances about 3x that."""
    r = run(notebook("06"), tmp_path, kernel)
    assert r["fit_flag"] == 0
    assert r["b"] == pytest.approx(r["truth_b"], rel=0.07)
    assert r["tau0"] == pytest.approx(r["truth_tau0"], rel=0.08)
    assert 1 / 1.5 < r["vc"] / r["truth_vc"] < 1.5
    assert abs(r["b"] - r["truth_b"]) < 3 * r["b_stderr"]  # an honest interval


@pytest.mark.parametrize("path", OTHERS, ids=[p.stem for p in OTHERS])
def test_other_notebooks(path, tmp_path, kernel):
    """Notebooks built elsewhere: they run, and the numbers they print are checked where we know them."""
    lines = execute(path, tmp_path, kernel)
    if path.stem == "05_dik_and_persson":
        # "q1 = 1e+05 1/m: mu_visc(1 mm/s) = 0.123, P(q1) = 0.0045" for three rising q1 from 1e5
        rows = [re.search(r"q1 = (\S+) 1/m: mu_visc\(1 mm/s\) = (\S+), P\(q1\) = (\S+)", line) for line in lines]
        q1, mu, area = np.array([[float(g) for g in r.groups()] for r in rows if r]).T
        assert len(q1) == 3 and np.all(np.diff(q1) > 0) and q1[0] == 1e5
        assert np.all(np.diff(mu) > 0) and np.all(np.diff(area) < 0)  # more roughness: more friction, less area
        assert 0.02 < mu[0] and mu[-1] < 1.0                         # order of measured wet friction (THEORY.md §16)
        assert 0 < area[-1] and area[0] < 0.05
        # "closure=chapter: d/sigma = 1.08, mu_hys(30 mm/s) = 3.790, ..." then closure=persson
        gaps = {m.group(1): (float(m.group(2)), float(m.group(3))) for m in
                (re.search(r"closure=(\w+): d/sigma = (\S+), mu_hys\(30 mm/s\) = ([^,]+),", line) for line in lines) if m}
        assert set(gaps) == {"chapter", "persson"}
        assert gaps["persson"][0] > gaps["chapter"][0] + 0.5      # the physical gap is wider (THEORY.md §15)
        assert gaps["persson"][1] < 0.2 * gaps["chapter"][1]
    if path.stem == "07_uncertainty_bands":
        # "granite: 95 % band holds the generating curve at 19 of 19 velocities, the measurement at 18 of 19"
        held = [re.search(r"generating curve at (\d+) of (\d+) velocities, the measurement at (\d+) of", line)
                for line in lines]
        held = np.array([[int(g) for g in m.groups()] for m in held if m])
        assert held.shape == (2, 3) and np.all(held[:, 0] >= 0.8 * held[:, 1]) and np.all(held[:, 2] >= 0.7 * held[:, 1])
        # "granite at 0.85 mm/s: dma 4 %, surface 87 %, parameters 8 %; additivity 1.04"
        add = [float(m.group(1)) for m in (re.search(r"additivity (\S+)$", line) for line in lines) if m]
        assert len(add) == 2 and all(0.8 < a < 1.25 for a in add)
