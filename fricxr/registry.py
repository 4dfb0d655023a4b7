"""The registry of every quantity fricxr accepts: a leaf module (standard library and numpy only).

One table per question, read by the one input rule (:mod:`fricxr.rules`), by the data model
(:mod:`fricxr.schema`), by the parameter check (:mod:`fricxr.ranges`) and by the options classes:

* :data:`VARIABLES` — canonical name -> (canonical unit, long name) of every variable and coordinate;
* :data:`KINDS` — the required variables, dims and attrs of each kind of dataset;
* :data:`PHYSICAL_RANGES` / :data:`PARAMETER_UNITS` — the physical range and unit of each model parameter;
* :data:`ENTRIES` — every input the package accepts (arguments, options fields, attrs): kind of value
  (number, whole number, bool, choice, pair, mapping ...), canonical unit, physical range, whether it
  may be None, the order a coordinate must have and the dims along which two labelled inputs must align.

Nothing here imports fricxr: the schema, the quantity rule, the ranges and the constructors all sit
above it, so there is no circle among them.
"""

from __future__ import annotations

import dataclasses

__all__ = ["VARIABLES", "KINDS", "PSD_UNITS", "NON_NEGATIVE", "DEFORMATIONS", "MAX_PROFILE_HEIGHT", "LABELS",
           "PHYSICAL_RANGES", "PARAMETER_UNITS", "PLAUSIBLE_RANGES", "MU_BOUND", "Entry", "ENTRIES", "ORDERED",
           "ALIGNED_DIMS", "QUANTITY_ATTRS", "entry"]

#: name -> (canonical unit, long_name)
VARIABLES: dict[str, tuple[str, str]] = {
    # coordinates
    "temperature": ("degC", "temperature"),
    "frequency": ("Hz", "frequency"),
    "omega": ("rad/s", "angular frequency"),
    "x": ("m", "position along the profile"),
    "y": ("m", "position across the profile"),
    "line": ("1", "profile line index"),
    "lag": ("m", "lateral lag"),
    "velocity": ("m/s", "sliding velocity"),
    "filler": ("phr", "filler content"),
    "substrate": ("1", "substrate"),
    "condition": ("1", "test condition (wet or dry)"),
    "sample": ("1", "sample label"),
    "relaxation_time": ("s", "relaxation time"),
    # DMA
    "storage_modulus": ("Pa", "storage modulus"),
    "loss_modulus": ("Pa", "loss modulus"),
    "complex_modulus": ("Pa", "magnitude of the complex modulus"),
    "tan_delta": ("1", "loss factor tan delta"),
    "measured_temperature": ("degC", "measured temperature"),
    "log_aT": ("1", "horizontal shift factor log10 a_T (reduced frequency = a_T f)"),
    "log_bT_storage": ("1", "vertical shift factor log10 b_T of the storage modulus"),
    "log_bT_loss": ("1", "vertical shift factor log10 b_T of the loss modulus"),
    "relaxation_strength": ("Pa", "Prony relaxation strength"),
    "equilibrium_modulus": ("Pa", "equilibrium modulus"),
    "relaxation_spectrum": ("Pa", "relaxation spectrum H(tau) per d ln tau"),
    "m": ("1", "negative slope of the relaxation spectrum"),
    "n": ("1", "adhesion exponent n = (1 - m)/(2 - m)"),
    "modulus_ratio": ("1", "modulus step E_inf/E_0"),
    # surface
    "height": ("m", "height"),
    "hdc": ("m^2", "height-difference correlation"),
    "pair_count": ("1", "number of valid pairs"),
    "psd": ("m^3", "one-sided power spectral density of height"),
    "wavenumber": ("1/m", "wavenumber"),
    "D1": ("1", "fractal dimension of the mesoscopic range"),
    "D2": ("1", "fractal dimension of the microscopic range"),
    "xi_perp": ("m", "vertical cut-off length"),
    "xi_par": ("m", "lateral cut-off length"),
    "lambda2": ("m", "cross-over length between the two scaling ranges"),
    "s": ("1", "affine summit parameter"),
    "sigma_hd": ("m", "standard deviation of the height distribution"),
    "z_max": ("m", "fixed point of the summit map"),
    # friction
    "mu": ("1", "friction coefficient"),
    "mu_hys": ("1", "hysteresis friction coefficient"),
    "mu_adh": ("1", "adhesion friction coefficient"),
    "mu_simulated": ("1", "simulated friction coefficient"),
    "residual": ("1", "measured minus simulated friction coefficient"),
    "pressure": ("Pa", "nominal pressure"),
    "lambda_min": ("m", "cut-off length"),
    "gap_distance": ("m", "gap distance"),
    "penetration_depth": ("m", "mean penetration depth"),
    "excitation_depth": ("m", "excitation depth b <z_p> (Eq. 10)"),
    "asperities_above_gap": ("1", "expected number of macro-asperities above the gap in the nominal area"),
    "t": ("1", "gap distance over sigma of the height distribution"),
    "t_s": ("1", "gap distance over sigma of the summit distribution"),
    "contact_area_ratio": ("1", "real over nominal contact area"),
    "shear_strength": ("Pa", "interfacial shear strength"),
    "b": ("1", "excitation-depth factor"),
    "tau0": ("Pa", "interfacial shear strength at low velocity"),
    "vc": ("m/s", "critical velocity of adhesion"),
    # derived quantities of the stages (units set here once, not by hand in each module)
    "log_aT_stderr": ("1", "standard error of log10 a_T"),
    "overlap_residual": ("1", "rms log-log mismatch of an isotherm to its neighbours"),
    "shift_flag": ("1", "shift-factor flags (bit mask)"),
    "source_temperature": ("degC", "temperature of the isotherm a master-curve point comes from"),
    "activation_energy": ("J/mol", "activation energy"),
    "modulus_ratio_tsweep": ("1", "modulus step E_inf/E_0 from the temperature sweep"),
    "modulus_ratio_fsweep": ("1", "modulus step E_inf/E_0 from the frequency sweep"),
    "z": ("m", "height (distribution grid)"),
    "height_pdf": ("1/m", "probability density of the heights"),
    "summit_pdf": ("1/m", "probability density of the summit heights"),
    "height_pdf_transformed": ("1/m", "s-transformed height density (Eq. 7)"),
    "hdc_fit": ("m^2", "fitted height-difference correlation"),
    "velocity_spectrum": ("s", "velocity-frame spectrum S(omega) of z/xi_par"),
    "log10_vc": ("1", "log10 of v_c in m/s"),
    "tau0_vc_correlation": ("1", "correlation of tau0 and v_c estimates"),
    "fit_flag": ("1", "fit flags of the friction fit (bit mask)"),
    "wlf_flag": ("1", "WLF fit flags (bit mask)"),
    "roughness_flag": ("1", "roughness fit flags (bit mask)"),
    "mu_lower": ("1", "lower bound of the friction confidence band"),
    "mu_upper": ("1", "upper bound of the friction confidence band"),
    "eq13_residual": ("1", "relative residual of Eq. (13) against Eq. (14) (DIK contact check)"),
    "flags": ("1", "DIK model flags (bit mask)"),
    "persson_flags": ("1", "Persson model flags (bit mask)"),
    # --- dma additions (names added by the DMA stage)
    "parameter_flag": ("1", "DMA material-parameter flags (bit mask)"),
    "no_glassy_plateau": ("1", "no glassy plateau in the data (modulus ratio is a lower bound)"),
    "outside_range": ("1", "parameter outside its model range"),
    # --- surface additions (levelling, HDC, summits, roughness fits)
    "summit_height": ("m", "summit height"),
    "summit_x": ("m", "summit position"),
    "summit_line": ("1", "flat index of the line of a summit"),
    "rms_height": ("m", "root-mean-square height"),
    "rms_slope": ("1", "root-mean-square slope"),
    # --- psd and persson additions (power spectra, Persson's theory)
    "mu_visc": ("1", "viscoelastic (hysteresis) friction coefficient of Persson's theory"),
    "mu_visc_q": ("1", "Persson's mu_visc from the wavenumbers up to q"),
    "contact_area_ratio_q": ("1", "P(q): contact area ratio at magnification q (Persson)"),
    "persson_G": ("1", "G(q) of Persson's contact theory"),
    "count": ("1", "number of periodogram values averaged in a wavenumber bin"),
    "roll_off_wavenumber": ("1/m", "roll-off wavenumber q0 of a bifractal PSD"),
    "crossover_wavenumber": ("1/m", "cross-over wavenumber q2 of a bifractal PSD"),
    "hurst1": ("1", "Hurst exponent of the mesoscopic range (3 - D1)"),
    "hurst2": ("1", "Hurst exponent of the microscopic range (3 - D2)"),
    "mu_dik": ("1", "DIK hysteresis friction coefficient mu_hys"),
    "mu_persson": ("1", "Persson viscoelastic friction coefficient mu_visc"),
    "mu_ratio": ("1", "mu_hys (DIK) over mu_visc (Persson)"),
    "contact_area_dik": ("1", "DIK real contact area ratio A_c/A_0"),
    "contact_area_persson": ("1", "Persson contact area ratio P(q1)"),
    "mean_separation": ("m", "mean interfacial separation (Persson)"),
    "contact_stiffness": ("Pa/m", "normal contact stiffness -d sigma0/d u_bar per nominal area"),
    "separation_decay_length": ("m", "u0 of sigma0 ~ exp(-u_bar/u0) at small load (Persson)"),
    # --- io additions (readers and archives)
    # --- friction model additions (simulate)
    # --- fit additions (friction fits)
    "b_grid": ("1", "grid of the excitation-depth factor b of the profile"),
    "b_profile_chisqr": ("1", "profile of b: chi-square with tau0 and v_c re-optimised at each b"),
    "b_profile_lower": ("1", "lower limit of the profile-likelihood interval of b"),
    "b_profile_upper": ("1", "upper limit of the profile-likelihood interval of b"),
    "measured_velocity": ("m/s", "sliding velocity at which a friction master-curve point was measured"),
    "chisqr": ("1", "chi-square of the fit"),
    "redchi": ("1", "reduced chi-square"),
    "rmse": ("1", "root-mean-square residual"),
    "aic": ("1", "Akaike information criterion"),
    "bic": ("1", "Bayesian information criterion"),
    "velocity_min": ("m/s", "lowest velocity used in the fit"),
    "velocity_max": ("m/s", "highest velocity used in the fit"),
    "ndata": ("1", "number of points used"),
    "nvarys": ("1", "number of fitted parameters"),
    "fit_success": ("1", "lmfit success flag"),
    "fit_message": ("1", "what went wrong and what to do ('' for a clean fit)"),
    "fit_mask": ("1", "1 where the point was used in the fit"),
    # --- pipeline additions (demo, report)
}

#: Required variables and dims of each kind.
KINDS: dict[str, dict] = {
    "dma_sweep": {"vars": ("storage_modulus", "loss_modulus"), "dims": ("temperature", "frequency"), "positive": ("frequency",)},
    "master_curve": {"vars": ("storage_modulus", "loss_modulus"), "dims": ("frequency",), "positive": ("frequency",), "attrs": ("reference_temperature",)},
    "shifts": {"vars": ("log_aT",), "dims": ("temperature",), "attrs": ("reference_temperature",)},
    "profile": {"vars": ("height",), "dims": ("x",), "min_points": 16},
    "hdc": {"vars": ("hdc",), "dims": ("lag",), "positive": ("lag",)},
    "descriptors": {"vars": ("D1", "D2", "xi_perp", "xi_par", "lambda2"), "dims": ()},
    "friction": {"vars": ("mu",), "dims": ("velocity",), "positive": ("velocity",)},
    "prony": {"vars": ("relaxation_strength", "equilibrium_modulus"), "dims": ("relaxation_time",),
              "positive": ("relaxation_time",), "attrs": ("reference_temperature",)},
    "psd": {"vars": ("psd",), "dims": ("wavenumber",), "positive": ("wavenumber",), "attrs": ("psd_dimension",)},
}

#: Canonical unit of ``psd`` by ``attrs["psd_dimension"]``: a profile (1-D) PSD in m^3,
#: an isotropic areal (2-D) PSD in m^4.
PSD_UNITS = {1: "m^3", 2: "m^4"}

#: Variables that must not be negative where finite.
NON_NEGATIVE = {"storage_modulus", "hdc", "pair_count", "xi_perp", "xi_par", "lambda2", "mu", "velocity", "lag",
                "relaxation_strength", "equilibrium_modulus", "psd", "pressure"}

DEFORMATIONS = ("shear", "tensile")

#: Largest |height| a profile may have [m]: beyond it the unit is wrong (and squares overflow).
MAX_PROFILE_HEIGHT = 1e3


#: canonical coordinates that are labels: text allowed (every other canonical name holds numbers)
LABELS = frozenset({"substrate", "condition", "sample", "line"})


# ----------------------------------------------------------------------------------------------------
# parameter ranges
# ----------------------------------------------------------------------------------------------------

_INF = float("inf")

#: name -> (low, high, low_inclusive, high_inclusive, meaning); every parameter must
#: also be finite.  One table for every model and fit of fricxr.
PHYSICAL_RANGES: dict[str, tuple[float, float, bool, bool, str]] = {
    "b": (0.0, _INF, False, False, "excitation-depth factor (THEORY.md §4.2)"),
    "tau0": (0.0, _INF, False, False, "interfacial shear strength [Pa]"),
    "vc": (0.0, _INF, False, False, "critical velocity of adhesion [m/s]"),
    "modulus_ratio": (0.0, _INF, False, False, "modulus step E_inf/E_0"),
    "n": (0.0, 0.5, False, True, "adhesion exponent n = (1 - m)/(2 - m)"),
    "m": (0.0, 1.0, False, False, "slope of the relaxation spectrum"),
    "storage_modulus": (0.0, _INF, False, False, "storage modulus [Pa]"),
    "equilibrium_modulus": (0.0, _INF, False, False, "equilibrium modulus [Pa]"),
    "relaxation_strength": (0.0, _INF, True, False, "Prony relaxation strength [Pa]"),
    "relaxation_time": (0.0, _INF, False, False, "relaxation time [s]"),
    "temperature": (-273.15, _INF, False, False, "temperature [degC]"),
    "reference_temperature": (-273.15, _INF, False, False, "reference temperature [degC]"),
    "pressure": (0.0, _INF, False, False, "nominal pressure [Pa]"),
    "velocity": (0.0, _INF, False, False, "sliding velocity [m/s]"),
    "D1": (2.0, 3.0, True, False, "fractal dimension of the mesoscopic range"),
    "D2": (2.0, 3.0, True, False, "fractal dimension of the microscopic range"),
    "D": (2.0, 3.0, True, False, "fractal dimension"),
    "xi_perp": (0.0, _INF, False, False, "vertical cut-off length [m]"),
    "xi_par": (0.0, _INF, False, False, "lateral cut-off length [m]"),
    "lambda2": (0.0, _INF, False, False, "cross-over length [m]"),
    "s": (0.0, _INF, False, False, "affine summit parameter"),
    "sigma_hd": (0.0, _INF, False, False, "standard deviation of the height distribution [m]"),
    "poisson": (0.0, 0.5, True, True, "Poisson ratio"),
    "wavenumber": (0.0, _INF, False, False, "wavenumber [1/m]"),
    "gamma": (0.0, 1.0, True, True, "weight of Persson's area correction S = gamma + (1 - gamma) P^2"),
    # surface: sampling, lags and the fixed point of the summit map
    "rms_slope": (0.0, _INF, False, False, "rms slope of the surface [1]"),
    "dx": (0.0, _INF, False, False, "sampling step [m]"),
    "lag": (0.0, _INF, False, False, "lateral lag [m]"),
    "z_max": (-_INF, _INF, False, False, "fixed point of the summit map [m]"),
    "max_fraction": (0.0, 1.0, False, True, "largest lag as a fraction of the line length"),
}


#: canonical unit of each parameter of :data:`PHYSICAL_RANGES` (what a plain number means;
#: a labelled scalar, a DataArray with ``attrs["units"]`` or a string such as ``"12.3 kPa"``
#: is converted to it by :func:`check_parameter`).
PARAMETER_UNITS: dict[str, str] = {
    "b": "1", "tau0": "Pa", "vc": "m/s", "modulus_ratio": "1", "n": "1", "m": "1",
    "storage_modulus": "Pa", "equilibrium_modulus": "Pa", "relaxation_strength": "Pa", "relaxation_time": "s",
    "temperature": "degC", "reference_temperature": "degC", "pressure": "Pa", "velocity": "m/s",
    "D1": "1", "D2": "1", "D": "1", "xi_perp": "m", "xi_par": "m", "lambda2": "m", "s": "1", "sigma_hd": "m",
    "poisson": "1", "wavenumber": "1/m", "gamma": "1", "dx": "m", "lag": "m", "z_max": "m", "max_fraction": "1",
}

#: Plausible ranges of fitted parameters (low, high) [canonical unit]: a best value outside
#: them is physically possible but implausible for rubber on a road or lab track and is
#: flagged (``parameter_implausible``) with a warning.  b: Table 4 of the reference study
#: spans 4.5-70 (THEORY.md §0.1); tau0: 5.9e3-4.2e5 Pa there, and no interfacial shear
#: strength of rubber exceeds its ~100 MPa glassy modulus; vc: 2e-5-9e-3 m/s there.
PLAUSIBLE_RANGES: dict[str, tuple[float, float]] = {
    "b": (1.0, 300.0),
    "tau0": (10.0, 1e8),
    "vc": (1e-12, 100.0),
}

#: Largest friction coefficient fricxr reports without a flag (every model and fit).
MU_BOUND = 10.0


# ----------------------------------------------------------------------------------------------------
# every input: arguments, options fields and attrs
# ----------------------------------------------------------------------------------------------------

#: the kinds of value an entry can take (``Entry.types``)
TYPES = ("number", "integer", "bool", "choice", "pair", "mapping", "none", "callable", "dataset", "text")


@dataclasses.dataclass(frozen=True)
class Entry:
    """One input quantity: what it is, in which unit, within which bounds, of which type and order.

    Attributes
    ----------
    name : str
        The name the user writes (argument, options field or attrs key).
    unit : str
        Canonical unit a plain number is taken in ('1': dimensionless).
    low, high : float
        Physical range; ``low_inclusive``/``high_inclusive`` say whether the ends belong to it.
    types : tuple of str
        Allowed kinds of value (:data:`TYPES`); a bool is never a number, a string never a tuple.
    choices : tuple of str
        The allowed words of a 'choice' (or of the text alternative of a number, e.g. z_max='mode').
    items : tuple of str
        For a 'pair': the entries of its two members (e.g. wlf -> wlf_C1, wlf_C2).
    keys : str
        For a 'mapping': the registry table its keys must belong to ('PHYSICAL_RANGES', 'VARIABLES').
    order : str or None
        'ascending': a coordinate of this name is sorted on entry (the data with it).
    meaning : str
        What it is (for messages), with a reference where the sign or the convention matters.
    """

    name: str
    unit: str = "1"
    low: float = -float("inf")
    high: float = float("inf")
    low_inclusive: bool = False
    high_inclusive: bool = False
    types: tuple = ("number",)
    choices: tuple = ()
    items: tuple = ()
    keys: str = ""
    order: str | None = None
    meaning: str = ""


def _positive(name, unit, meaning, *, none=False, **kw):
    return Entry(name, unit, 0.0, _INF, types=("number", "none") if none else ("number",), meaning=meaning, **kw)


def _count(name, low, high, meaning):
    return Entry(name, "1", low, high, True, True, ("integer",), meaning=meaning)


def _choice(name, choices, meaning, *, extra=()):
    return Entry(name, types=("choice",) + tuple(extra), choices=tuple(choices), meaning=meaning)


_OPTION_ENTRIES = [
    # shared by both theories
    Entry("wlf", types=("pair",), items=("wlf_C1", "wlf_C2"),
          meaning="Ferry's WLF constants (C1 [1], C2 [K]) of log10 a_T = -C1 (T - T_ref)/(C2 + T - T_ref)"),
    Entry("wlf_C1", "1", 0.0, _INF, meaning="WLF C1 in Ferry's sign convention: log10 a_T = -C1 (T - T_ref)/"
          "(C2 + T - T_ref), so C1 > 0 makes rubber softer when heated (THEORY.md §3.2); a negative C1 is the other "
          "sign convention: give -C1"),
    Entry("wlf_C2", "K", 0.0, _INF, meaning="WLF C2 [K] (Ferry's convention, THEORY.md §3.2)"),
    _choice("material_representation", ("tabulated", "prony"), "how a tabulated master curve enters", extra=("none",)),
    _positive("material_smoothing", "1", "robust smoothing width of a tabulated curve [decades]", none=True),
    # DIK (SimulateOptions)
    _choice("closure", ("chapter", "persson"), "closure for the gap distance (A10/A28)", extra=("callable",)),
    Entry("s_exponents", types=("pair",), items=("s_exponent", "s_exponent"),
          meaning="exponents of s in Eqs. (11) and (14)"),
    Entry("s_exponent", "1", -_INF, _INF, meaning="exponent of s in Eqs. (11) and (14)"),
    _choice("penetration", ("nominal", "conditional", "summit"), "mean penetration depth (A9)"),
    Entry("z_max", "1", -_INF, _INF, types=("number", "choice"), choices=("mode",),
          meaning="fixed point of Eq. (7): 'mode' or z_max/sigma_HD"),
    _choice("modulus_ratio_source", ("tsweep", "fsweep"), "which E_inf/E_0 enters Eq. (16) (A12)"),
    _positive("lambda_floor", "m", "numerical floor of lambda_min [m]"),
    _positive("resolution", "m", "profile resolution lambda_c [m]", none=True),
    _count("scan_per_decade", 1, 4096, "nodes per decade of the Eq. (11) scan"),
    _count("hysteresis_per_decade", 1, 4096, "nodes per decade of the Eq. (9) Simpson rule"),
    _count("table_per_decade", 1, 1024, "nodes per decade of a table"),
    _choice("engine", ("auto", "numba", "numpy"), "compiled loops, numpy arrays or by size"),
    Entry("allow", types=("mapping", "none"), keys="PHYSICAL_RANGES",
          meaning="explicitly allowed ranges replacing the physical ones, e.g. {'n': (0, 1)}"),
    # Persson (PerssonOptions)
    _count("q_per_decade", 2, 2048, "Gauss-Legendre panels per decade of the wavenumber integrals"),
    _count("angle_nodes", 2, 512, "nodes of the angular integrals"),
    _count("angle_per_decade", 2, 128, "extra angular nodes per decade"),
    _count("modulus_per_decade", 2, 1024, "nodes per decade of the modulus table"),
    _positive("q1_from_slope", "1", "rms slope that sets q1 [1]", none=True),
    Entry("flash_temperature", types=("bool",), meaning="include the flash temperature (THEORY.md §16.7)"),
    _positive("thermal_conductivity", "W/(m K)", "rubber's thermal conductivity kappa [W/(m K)]"),
    _positive("density", "kg/m^3", "rubber's density rho [kg/m^3]"),
    _positive("heat_capacity", "J/(kg K)", "rubber's specific heat capacity c [J/(kg K)]"),
    _positive("flash_tolerance", "K", "fixed-point tolerance of the flash temperature [K]"),
    _count("flash_max_iterations", 1, 100_000, "iteration cap of the flash temperature"),
    _positive("flash_max_rise", "K", "cap of the flash temperature rise [K]"),
    Entry("strain_softening", types=("dataset", "none"), meaning="f(strain), g(strain) of E' and E''"),
    # fits (FitOptions)
    _choice("residual", ("log", "linear"), "residuals ln mu_meas - ln mu_model or mu_meas - mu_model"),
    Entry("joint", types=("bool",), meaning="fit b, tau0, v_c together"),
    Entry("propagate_b", types=("bool",), meaning="add the uncertainty of b into the errors of tau0, v_c"),
    _count("grid_per_decade", 1, 1000, "grid points per decade of the log10 v_c profile"),
    Entry("min_signal", "1", 0.0, _INF, True, meaning="standard errors tau0 must exceed for an adhesion signal"),
    Entry("band", "1", 0.0, 1.0, types=("number", "none"), meaning="confidence level of the band"),
    _choice("errors", ("warn", "raise"), "what an undeterminable fit does"),
    Entry("b_range", types=("pair",), items=("b", "b"), meaning="search range of b [1]"),
    Entry("vc_bounds", types=("pair", "none"), items=("vc", "vc"), meaning="search interval of v_c [m/s]"),
    Entry("units", types=("mapping", "none"), keys="VARIABLES", meaning="units of the columns or variables"),
]

#: coordinates sorted on entry (data with them): an input over one of these in another order is
#: sorted (a profile's x, a PSD's wavenumber, an amplitude sweep's strain, a master curve's frequency)
ORDERED = ("frequency", "wavenumber", "strain", "velocity", "temperature", "relaxation_time", "lag", "x", "y")

#: attrs that hold quantities -> (canonical unit, must be finite): read from files and archives as numbers
#: or quantity strings ('20 degC', '2 um') and converted on entry (:func:`fricxr.schema.conform`)
QUANTITY_ATTRS = {"reference_temperature": ("degC", True), "sampling_step": ("m", True),
                  "frequency_min": ("Hz", False), "frequency_max": ("Hz", False), "wlf_C1": ("1", True),
                  "wlf_C2": ("K", True)}

#: label dims along which two labelled inputs of one call must carry the same labels (in any order)
ALIGNED_DIMS = ("substrate", "condition", "filler", "sample", "temperature")


def _from_ranges():
    out = {}
    for name, (low, high, low_inc, high_inc, meaning) in PHYSICAL_RANGES.items():
        out[name] = Entry(name, PARAMETER_UNITS.get(name, "1"), low, high, low_inc, high_inc,
                          order="ascending" if name in ORDERED else None, meaning=meaning)
    return out


#: name -> :class:`Entry` of every input quantity (model parameters, options fields)
ENTRIES: dict[str, Entry] = {**_from_ranges(), **{e.name: e for e in _OPTION_ENTRIES}}
ENTRIES["strain"] = Entry("strain", "1", 0.0, _INF, True, order="ascending", meaning="strain amplitude [1]")


def entry(name: str) -> Entry:
    """The :class:`Entry` of ``name`` (KeyError listing the known names otherwise)."""
    try:
        return ENTRIES[name]
    except KeyError:
        raise KeyError(f"{name!r} is not in the registry; known are {sorted(ENTRIES)}") from None
