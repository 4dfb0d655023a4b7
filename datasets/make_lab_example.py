"""Regenerate the bundled SYNTHETIC lab-example files in datasets/lab_example/.

    python datasets/make_lab_example.py

Four small text files shaped like a tyre lab's own exports (a tensile master curve
with a '#' header and no reference temperature, its shift table with linear aT, a
replica road profile with a metadata preamble and dropouts, dry friction as
log10 v and mu).  The friction is made with ``fricxr.friction.simulate`` from what
the fricxr chain derives from the other three files (read back through the
readers), with known b, tau0, v_c at 20 degC and 3 % noise, so fitting the files
recovers b, tau0, v_c up to the noise.  Seeds are fixed: a run reproduces the files.
SOURCE.md is written too, with the generating truth.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from fricxr import io, schema
from fricxr.dma import characterise, evaluate, fit_prony, synthetic_compound
from fricxr.friction import simulate
from fricxr.surface import fit_bifractal, fit_s_parameter, hdc, level, synthetic_profile

OUT = Path(__file__).resolve().parent / "lab_example"
SEED = 20261216
TREF = 40.0                    # degC, reference temperature of the master curve (not written in it)
WLF = (8.86, 101.6)            # C1 [1], C2 [K] at TREF (Ferry form)
COMPOUND = dict(modulus_ratio=300.0, m=0.6, equilibrium_modulus=3e6, tau_g=1e-10, tau_c=3e-6)
ROAD = dict(D1=2.37, D2=2.14, xi_perp=310e-6, xi_par=2490e-6, lambda2=93e-6)  # granite-like
N_POINTS, DX = 5000, 8e-6      # profile: 40 mm at 8 um
DROPOUTS = 25                  # profile points lost by the instrument (NaN)
TEST_TEMPERATURE = 20.0        # degC of the friction test
PRESSURE = 12.3e3              # Pa
VELOCITY = np.logspace(-2, np.log10(25.0), 25)  # m/s: about a decade either side of v_c
TRUTH = dict(b=6.0, tau0=2.5e4, vc=0.1)  # [1], [Pa], [m/s]
NOISE = 0.03                   # relative, on mu (and 1 % on the moduli)

FILES = {"master": "tread_master_curve.txt", "shifts": "tread_shifts.txt",
         "profile": "replica_road_profile.txt", "friction": "dry_friction_20C.txt"}


def log_aT(temperature):
    c1, c2 = WLF
    return -c1 * (temperature - TREF) / (c2 + temperature - TREF)


def write_master_curve(rng):
    material = synthetic_compound(**COMPOUND, deformation="tensile", reference_temperature=TREF)
    f = np.logspace(-3, 12, 121)
    ev = evaluate(material, f)
    e1 = ev.storage_modulus.values * (1 + 0.01 * rng.standard_normal(f.size))
    e2 = ev.loss_modulus.values * (1 + 0.01 * rng.standard_normal(f.size))
    lines = ["# tread compound T1 \u2013 tensile master curve, DMA lab export", "# freq (Hz)  E' (Pa)  E'' (Pa)"]
    lines += [f"{a:.6e}  {b:.6e}  {c:.6e}" for a, b, c in zip(f, e1, e2)]
    (OUT / FILES["master"]).write_bytes(("\r\n".join(lines) + "\r\n").encode("cp1252"))


def write_shifts():
    t = np.arange(-30.0, 81.0, 10.0)
    rows = [f"{a:g}\t{10 ** log_aT(a):.6g}" for a in t]
    (OUT / FILES["shifts"]).write_text("T (\u00b0C)\taT\n" + "\n".join(rows) + "\n", encoding="utf-8-sig")


def write_profile(rng):
    prof = synthetic_profile(**ROAD, n=N_POINTS, dx=DX, seed=SEED)
    x = prof.x.values * 1e6
    h = (prof.height.values - prof.height.values.mean()) * 1e6 + 0.002 * x  # um, a slight tilt
    lost = rng.choice(np.arange(10, N_POINTS - 10), DROPOUTS, replace=False)
    cells = [f"{a:.0f}\t{b:.2f}" for a, b in zip(x, h)]
    for i in lost:
        cells[i] = f"{x[i]:.0f}\tNaN"
    head = ["Name: replica road R1 (silicone replica, laser scan)", f"N: {N_POINTS}", f"dx: {DX * 1e6:g} \u00b5m",
            "x unit: \u00b5m", "height unit: \u00b5m", "x\th"]
    (OUT / FILES["profile"]).write_text("\n".join(head + cells) + "\n", encoding="utf-8")


def derived_inputs():
    """What the fricxr chain derives from the three files (the same steps as the notebook)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        master = io.read_master_curve(OUT / FILES["master"])
        shifts = io.read_shift_table(OUT / FILES["shifts"])
        material = characterise(fit_prony(master), master)
        road = level(io.read_profile(OUT / FILES["profile"]))
        surface = fit_bifractal(hdc(road))[list(ROAD)]
        surface["s"] = fit_s_parameter(road)["s"]
    return material, surface, shifts


def write_friction(rng, material, surface, shifts):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim = simulate(material, surface, VELOCITY, PRESSURE, **TRUTH, temperature=TEST_TEMPERATURE, shifts=shifts)
    if int(sim.flags.max()):
        raise RuntimeError("the simulated friction is flagged; change the velocities")
    mu = sim.mu.values * (1 + NOISE * rng.standard_normal(VELOCITY.size))
    head = [f"# dry friction, {TEST_TEMPERATURE:g} \u00b0C, replica road R1, {PRESSURE / 1e3:g} kPa",
            "# log10 v [m/s]\tmu"]
    rows = [f"{np.log10(v):.5f}\t{m:.5f}" for v, m in zip(VELOCITY, mu)]
    (OUT / FILES["friction"]).write_text("\n".join(head + rows) + "\n", encoding="utf-8")
    return sim


def write_source(material, surface, sim):
    derived = {k: float(material[k]) for k in ("modulus_ratio", "m", "n")}
    desc = {k: float(surface[k]) for k in surface.data_vars}
    truth = {**TRUTH, "test_temperature_degC": TEST_TEMPERATURE, "pressure_Pa": PRESSURE,
             "reference_temperature_degC": TREF, "wlf_C1": WLF[0], "wlf_C2_K": WLF[1]}
    hashes = "\n".join(f"* `{name}`: SHA-256 {schema.file_sha256(OUT / name)}" for name in FILES.values())
    text = f"""# lab_example: SYNTHETIC tyre-lab files (not measurements)

Made by `datasets/make_lab_example.py` (seed {SEED}) with the fricxr public API, to show the
chain from a lab's raw exports to a fitted friction curve (notebook 06). **Every number here
is synthetic.**

| file | what | format |
|---|---|---|
| `{FILES['master']}` | tensile master curve E', E'' [Pa] over reduced frequency [Hz] at {TREF:g} degC | CP1252, CRLF, `#` comment header, no reference temperature stated |
| `{FILES['shifts']}` | shift factors, linear aT over T [degC], aT = 1 at {TREF:g} degC | UTF-8 with BOM, tab separated |
| `{FILES['profile']}` | replica road profile x, h [um], {N_POINTS} points at dx = {DX * 1e6:g} um, {DROPOUTS} dropouts (NaN), slight tilt | UTF-8, metadata preamble (name, N, dx, units) |
| `{FILES['friction']}` | dry friction at {TEST_TEMPERATURE:g} degC, {PRESSURE / 1e3:g} kPa, {VELOCITY.size} velocities 0.01-25 m/s | UTF-8, columns `log10 v [m/s]`, `mu` |

## How it was made

* Master curve: `fricxr.dma.synthetic_compound({', '.join(f'{k}={v:g}' for k, v in COMPOUND.items())},
  deformation='tensile', reference_temperature={TREF:g})` evaluated at 121 frequencies 1e-3 to 1e12 Hz,
  1 % Gaussian noise on each modulus.
* Shift table: WLF (Ferry) log10 aT = -C1 (T - Tr) / (C2 + T - Tr), C1 = {WLF[0]}, C2 = {WLF[1]} K,
  Tr = {TREF:g} degC, written as linear aT at -30 ... 80 degC.
* Profile: `fricxr.surface.synthetic_profile({', '.join(f'{k}={v:g}' for k, v in ROAD.items())},
  n={N_POINTS}, dx={DX:g})`, shifted to zero mean, a tilt of 0.002 (80 um over the 40 mm) added, {DROPOUTS} random points set to NaN.
* Friction: the three files read back with the fricxr readers; `fit_prony` + `characterise` of the master
  curve (E_inf/E_0, m, n attached), `level` + `hdc` + `fit_bifractal` + `fit_s_parameter` of the profile;
  then `fricxr.friction.simulate(material, descriptors, v, {PRESSURE:g} Pa, b={TRUTH['b']:g}, tau0={TRUTH['tau0']:g},
  vc={TRUTH['vc']:g}, temperature={TEST_TEMPERATURE:g}, shifts=shift table)` (no flags raised) and 3 % Gaussian
  noise on mu.

## Generating truth (SI: Pa, m/s, m; temperatures degC)

```json
{json.dumps(truth, indent=1)}
```

What the chain derives from the files and the simulation used (so a fit of the friction file
with these inputs should return the truth within the noise):

```json
{json.dumps({**derived, **desc}, indent=1)}
```

The noiseless mu ranged from {float(sim.mu.min()):.3f} to {float(sim.mu.max()):.3f}
(mu_hys {float(sim.mu_hys.min()):.3f} to {float(sim.mu_hys.max()):.3f}).  The velocities reach a decade
below v_c so that the adhesion term's rise is seen: over 20 other noise draws the dry-only fit
(b profiled) gave b within 4 %, tau0 within 7 % and v_c within x1.6 of the truth in 90 % of
the draws (with data only at 0.05-25 m/s: 4 %, 11 %, x2.4).

## Files (SHA-256)

{hashes}

License: MIT (see `LICENSE`).
"""
    (OUT / "SOURCE.md").write_text(text, encoding="utf-8")


def main() -> None:
    OUT.mkdir(exist_ok=True)
    rng = np.random.default_rng(SEED)
    write_master_curve(rng)
    write_shifts()
    write_profile(rng)
    material, surface, shifts = derived_inputs()
    sim = write_friction(rng, material, surface, shifts)
    write_source(material, surface, sim)
    for path in sorted(OUT.iterdir()):
        print(f"wrote {path} ({path.stat().st_size / 1e3:.1f} kB)")


if __name__ == "__main__":
    main()
