"""The analysis stages: labelled data in, a dict of labelled Datasets out (one per product).

They only call the public functions of :mod:`fricxr.dma`, :mod:`fricxr.surface`
and :mod:`fricxr.friction`; nothing here is physics.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from .. import schema
from ..datasets.study import PRESSURE as STUDY_PRESSURE, REFERENCE_TEMPERATURE as STUDY_TEMPERATURE

#: Conditions of the reference study (THEORY.md §0.1; :mod:`fricxr.datasets.study`, light, so the CLI does not
#: load the virtual laboratory): ``STUDY_PRESSURE`` nominal pressure [Pa], ``STUDY_TEMPERATURE`` test temperature
#: [degC].
_STUDY = {"STUDY_PRESSURE": STUDY_PRESSURE, "STUDY_TEMPERATURE": STUDY_TEMPERATURE}


def _study(name, value):
    """``value``, or the study's condition ``name`` when it is None."""
    return _STUDY[name] if value is None else value


def nearest_isotherm(sweeps, target: float | None = None) -> float:
    """The measured temperature [degC] closest to ``target`` (default: the study's 20 °C)."""
    target = _study("STUDY_TEMPERATURE", target)
    temps = np.asarray(sweeps["temperature"].values, dtype=float)
    return float(temps[np.argmin(np.abs(temps - target))])


def dma_stage(sweeps: xr.Dataset, reference_temperature: float | None = None, *, vertical=True,
              horizontal_from=None, wlf_range=None, arrhenius_range=None, shift_options=None,
              spectrum_window=None) -> dict:
    """DMA sweeps → shifts, WLF/Arrhenius laws, master curves, Prony fit, spectrum, m, n, E∞/E0.

    Parameters
    ----------
    sweeps : Dataset
        DMA sweep (optionally over ``filler``).
    reference_temperature : float, optional
        [degC]; default the study's 20 °C (:func:`nearest_isotherm` gives the measured one nearest to it).
    horizontal_from : dict, optional
        Selection of the compound whose horizontal shifts serve all compounds
        (the chapter used the unfilled S0K: ``{"filler": 0.0}``); the others
        then get only law-constrained vertical shifts.
    shift_options : ShiftOptions or dict, optional
        How the shifts are found (:class:`fricxr.dma.ShiftOptions`; e.g. ``{"quantities": ("storage",)}`` for
        materials that are not thermo-rheologically simple in G''); ``refine`` defaults to False here
        (the pairwise network solution), ``fixed`` is set by ``horizontal_from``.
    spectrum_window : (float, float), optional
        Flank window of the spectrum slope [s] (default: found automatically).
        Where m cannot be determined it is NaN and ``m.attrs["message"]`` says why.
    """
    from .. import dma

    reference_temperature = _study("STUDY_TEMPERATURE", reference_temperature)
    opts = dma.ShiftOptions(refine=False) if shift_options is None else shift_options
    if isinstance(opts, dict):
        opts = {"refine": False, **opts}
    if horizontal_from:
        base = dma.shift_factors(sweeps.sel(horizontal_from), reference_temperature, options=opts)
        shifts = dma.shift_factors(sweeps, reference_temperature, vertical=vertical, options=opts, refine=True,
                                   fixed=base["log_aT"].values)
        shifts["log_aT_stderr"] = base["log_aT_stderr"].broadcast_like(shifts["log_aT"])
        shifts["overlap_residual_horizontal"] = base["overlap_residual"]
    else:
        shifts = dma.shift_factors(sweeps, reference_temperature, vertical=vertical, options=opts)
        base = shifts
    products = {"shifts": shifts}
    if horizontal_from:
        products["shifts_horizontal"] = base     # the reference compound's own fitted shifts
    products.update(_laws(base, reference_temperature, wlf_range, arrhenius_range))
    master = dma.master_curve(sweeps, shifts)
    spectrum = dma.relaxation_spectrum(master)
    # m, n and the f-sweep E_inf/E_0 once, by characterise (NaN m with its message when no flank is found)
    prony = dma.characterise(dma.fit_prony(master), master, spectrum_window=spectrum_window, spectrum=spectrum)
    params = xr.Dataset({"m": prony["m"], "n": prony["n"], "modulus_ratio_tsweep": dma.modulus_ratio(sweeps),
                         "modulus_ratio_fsweep": prony["modulus_ratio"]})
    products.update(master=master, prony=prony, spectrum=spectrum, material_parameters=params)
    return products


def _laws(shifts, reference_temperature, wlf_range, arrhenius_range) -> dict:
    """WLF over the range :func:`fricxr.dma.fit_wlf` finds above the glass transition, Arrhenius below it
    when ≥ 3 isotherms are left (either range can be given)."""
    from .. import dma

    temps = shifts["temperature"].values
    wlf = dma.fit_wlf(shifts, temperature_range=wlf_range or "auto")
    out = {"wlf": wlf}
    low = float(np.min(wlf.attrs["temperature_min"])) if "temperature_min" in wlf.attrs else temps.min()
    if arrhenius_range is None and np.count_nonzero(temps <= low) >= 3:
        arrhenius_range = (temps.min(), low)
    if arrhenius_range is not None:
        out["arrhenius"] = dma.fit_arrhenius(shifts, temperature_range=arrhenius_range)
    return out



def surface_stage(profiles: xr.Dataset, *, fit_options: dict | None = None) -> dict:
    """Profiles → levelled heights, HDC, PSD, bifractal descriptors and summit parameter s.

    Scans (``line``) are pooled; cases such as ``substrate`` stay separate.
    ``fit_options`` (``lag_min``, ``lag_max`` [m]) go to :func:`fricxr.surface.fit_bifractal`.
    """
    from .. import surface

    levelled = surface.level(profiles)
    hdc = surface.hdc(levelled)
    bifractal = surface.fit_bifractal(hdc, **(fit_options or {}))
    summit = surface.fit_s_parameter(levelled)
    names = ["D1", "D2", "xi_perp", "xi_par", "lambda2"]
    descriptors = xr.Dataset({k: bifractal[k] for k in names + [f"{k}_stderr" for k in names] if k in bifractal})
    for k in ("s", "s_stderr", "sigma_hd"):
        descriptors[k] = summit[k]
    descriptors = schema.annotate(descriptors)
    descriptors.attrs = {"source": "fricxr.surface.fit_bifractal + fit_s_parameter",
                         **({"sampling_step": hdc.attrs["sampling_step"]} if "sampling_step" in hdc.attrs else {})}
    return {"levelled": levelled, "hdc": hdc, "psd": surface.psd(levelled), "bifractal": bifractal,
            "summits": summit, "descriptors": descriptors}


def friction_stage(material, descriptors, velocity, pressure=None, **parameters) -> dict:
    """Material + descriptors → DIK simulation over all broadcast dims (``parameters`` go to simulate).

    ``pressure`` [Pa] defaults to the study's 12.3 kPa.
    """
    from ..friction import simulate

    return {"simulation": simulate(material, descriptors, velocity, _study("STUDY_PRESSURE", pressure), **parameters)}


def fit_stage(measured, material, descriptors, pressure=None, **options) -> dict:
    """Measured wet/dry friction → b, τ0, v_c with simulation beside measurement (``options`` go to fit).

    ``pressure`` [Pa] defaults to the measurement's ``pressure`` coordinate (e.g. read
    from the file's preamble), else to the study's 12.3 kPa.
    """
    from ..friction.fitting import fit

    if pressure is None and "pressure" not in getattr(measured, "coords", {}):
        pressure = _study("STUDY_PRESSURE", None)
    return {"fit": fit(measured, material, descriptors, pressure, **options)}


def persson_stage(material, descriptors, levelled, velocity, pressure=None, *, b, temperature=None,
                  psd_bins: int = 10) -> dict:
    """Persson's theory beside the DIK model on the same compounds and surfaces.

    Persson's μ_visc is computed on two areal spectra of each surface: the one of
    the bifractal ``descriptors`` (:func:`fricxr.surface.bifractal_psd`) and the
    one of the ``levelled`` profiles (profile PSD, log-binned, inverse Abel
    transform :func:`fricxr.surface.psd_2d`), stacked over a ``spectrum`` dim.
    The DIK μ_hys (wet: no adhesion) uses the excitation-depth factor ``b``
    (e.g. the fitted one).  ``pressure`` [Pa] and ``temperature`` [degC]
    default to the study's 12.3 kPa and 20 °C.
    """
    from .. import surface
    from ..friction import compare_theories, persson, simulate

    pressure = _study("STUDY_PRESSURE", pressure)
    temperature = _study("STUDY_TEMPERATURE", temperature)
    measured_psd = surface.psd_2d(surface.psd(levelled, bins=psd_bins))
    model_psd = surface.bifractal_psd(descriptors, measured_psd["wavenumber"].values)
    spectra = xr.concat([model_psd[["psd"]], measured_psd[["psd"]]], dim="spectrum", join="override",
                        combine_attrs="drop_conflicts")
    spectra = spectra.assign_coords(spectrum=("spectrum", ["descriptors", "profiles"],
                                              {"long_name": "source of the areal PSD"}))
    spectra.attrs["psd_dimension"] = 2
    theory = persson(material, spectra, velocity, pressure, temperature=temperature)
    dik = simulate(material, descriptors, velocity, pressure, b=b, temperature=temperature)
    comparison = compare_theories(dik, theory, velocities=(1e-5, 1e-3, 3e-2))
    return {"spectra": spectra, "persson": theory, "dik_wet": dik, "comparison": comparison}


#: the Persson variants the demo puts side by side (label -> persson keywords; THEORY.md §16.3, §16.6-16.8)
PERSSON_VARIANTS = {
    "basic": {},
    "flash temperature": {"flash_temperature": True},
    "q1 from rms slope": {"q1_from_slope": None},           # filled in: half the rms slope of the PSD
    "strain softening (Kraus)": {"strain_softening": "kraus"},
    "all three": {"flash_temperature": True, "q1_from_slope": None, "strain_softening": "kraus"},
}


def persson_options_stage(material, spectrum, *, pressure=0.3e6, temperature=None, velocities=25) -> xr.Dataset:
    """Persson's μ_visc(v) at 1e-5 … 30 m/s with each option of :data:`PERSSON_VARIANTS` side by side.

    One compound and one areal PSD (``spectrum``) at a tyre-like pressure (default 0.3 MPa):
    the basic theory, the flash temperature, q1 where the rms slope reaches half the PSD's
    own, strain softening by Kraus' law (filled SBR parameters of
    :func:`fricxr.friction.persson.strain_softening.kraus_softening`) and all three.  Returns
    ``mu_visc`` and ``flash_temperature`` over (``variant``, ``velocity``).
    """
    import numpy as np

    from ..friction import persson
    from ..friction.persson.strain_softening import kraus_softening

    temperature = _study("STUDY_TEMPERATURE", temperature)
    velocity = np.logspace(-5, np.log10(30.0), velocities)
    base = persson(material, spectrum, velocity[:1], pressure, temperature=temperature)
    target = round(0.5 * float(base["rms_slope"].min()), 3)
    mus, temps = [], []
    for label, options in PERSSON_VARIANTS.items():
        kw = dict(options)
        if "q1_from_slope" in kw:
            kw["q1_from_slope"] = target
        if kw.get("strain_softening") == "kraus":
            kw["strain_softening"] = kraus_softening()
        res = persson(material, spectrum, velocity, pressure, temperature=temperature, **kw)
        mus.append(res["mu_visc"])
        temps.append(res["flash_temperature"] if "flash_temperature" in res else xr.full_like(res["mu_visc"],
                                                                                                temperature))
    variant = ("variant", list(PERSSON_VARIANTS), {"long_name": "Persson option"})
    out = xr.Dataset({"mu_visc": xr.concat(mus, "variant", coords="minimal", compat="override"),
                      "flash_temperature": xr.concat(temps, "variant", coords="minimal", compat="override")})
    out = out.assign_coords(variant=variant)
    out["flash_temperature"].attrs.update(units="degC", long_name="flash temperature T(q1) (background where off)")
    out.attrs.update(pressure=pressure, temperature=temperature, q1_from_slope=target)
    return out


def uncertainty_stage(material, descriptors, fitted, velocity, pressure=None, *, draws=100, seed=0,
                      temperature=None) -> dict:
    """The fitted dry μ(v) with its bands from all three sources, and each source's share of the variance.

    ``material`` (a Prony fit, its residuals give the master curve's level uncertainty), ``descriptors``
    (with standard errors; a ``correlation`` from the bifractal fit is used when attached) and
    ``fitted`` (a :func:`fricxr.friction.fit` result) go to :func:`fricxr.uncertainty.propagate`;
    ``draws`` per run (modest: the demo makes four runs).  ``pressure`` [Pa] and ``temperature``
    [degC] default to the study's.
    """
    from ..uncertainty import propagate, variance_shares

    pressure = _study("STUDY_PRESSURE", pressure)
    temperature = _study("STUDY_TEMPERATURE", temperature)
    kw = dict(draws=draws, seed=seed, temperature=temperature)
    band = propagate(material, descriptors, velocity, pressure, fitted, **kw)
    shares = variance_shares(material, descriptors, velocity, pressure, fitted, **kw)
    return {"band": band, "shares": shares}
