"""Stored fit parameters are rebuilt from plain data: a crafted archive runs no code (issue 12)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from fricxr import constructors, schema
from fricxr.errors import FitWarning, FricxrError
from fricxr.friction import fitting as F

V = np.logspace(-6, 0, 16)
MU1, AC = 0.1 * (V / 1e-3) ** 0.15, 2e-3 * (V / 1e-3) ** -0.1


@pytest.fixture(scope="module")
def fitted():
    mu = np.stack([7.0 * MU1, F.friction_model(V, MU1, AC, 7.0, 15e3, 2e-3, 400.0, 0.3, 12.3e3)[0]])
    meas = constructors.friction_dataset(V, mu, dims=("condition", "velocity"), coords={"condition": ["wet", "dry"]})
    basis = xr.Dataset({"mu_hys": ("velocity", MU1), "contact_area_ratio": ("velocity", AC)}, coords={"velocity": V})
    return F.fit(meas, pressure=12.3e3, basis=basis, modulus_ratio=400.0, n=0.3)


def crafted(fitted, text):
    out = fitted.copy()
    out["lmfit_params"] = out["lmfit_params"].copy(data=np.array([text, text], dtype=object)).astype(str)
    return out


def test_parameters_round_trip_as_plain_json(fitted):
    text = str(fitted["lmfit_params"].sel(condition="dry").values)
    state = json.loads(text)
    assert "unique_symbols" not in state and all(isinstance(p, dict) for p in state["params"])
    p = F.fit_parameters(fitted, "dry")
    assert p["vc"].value == pytest.approx(float(fitted["vc"]), rel=1e-12)
    assert p["tau0"].stderr == pytest.approx(float(fitted["tau0_stderr"]), rel=1e-12)


def test_crafted_expression_is_refused(fitted, tmp_path):
    marker = tmp_path / "pwned"
    state = json.loads(str(fitted["lmfit_params"].sel(condition="dry").values))
    state["params"][0]["expr"] = f"__import__('os').system('touch {marker}')"
    with pytest.warns(FitWarning, match="not plain arithmetic"):
        p = F.fit_parameters(crafted(fitted, json.dumps(state)), "dry")
    assert not marker.exists() and not p["tau0"].vary


def test_pickled_symbols_are_ignored(fitted, tmp_path, pickled_symbol):
    """lmfit's own loads would decode dill-encoded callables from unique_symbols (a live payload that creates
    a file, see tests/io/test_archive_safety.py); fit_parameters never reads them."""
    marker = tmp_path / "pwned"
    state = json.loads(str(fitted["lmfit_params"].sel(condition="dry").values))
    state["params"] = [[p["name"], p["value"], p["vary"], p["expr"], p["min"], p["max"], None, p["stderr"],
                        p["correl"], p["init_value"]] for p in state["params"]]  # lmfit's dumps() layout
    state["unique_symbols"] = {"evil": pickled_symbol(marker)}
    with pytest.warns(FitWarning, match="pickled"):
        p = F.fit_parameters(crafted(fitted, json.dumps(state)), "dry")
    assert not marker.exists()
    assert "evil" not in p and p["tau0"].value == pytest.approx(float(fitted["tau0"]), rel=1e-15)


@pytest.mark.parametrize("text", ["not json", "{}", json.dumps({"params": [["tau0"]]}),
                                  json.dumps({"params": [["tau0", "x", True, None, 0, 1]]})])
def test_damaged_parameters_are_fricxr_errors(fitted, text):
    with pytest.raises(FricxrError):
        F.fit_parameters(crafted(fitted, text), "dry")
