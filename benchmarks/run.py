"""One runner for every speed budget: ratios measured in one run, written to benchmarks/RESULTS.md.

    python -m benchmarks [--base /path/to/old/checkout] [--repeat 3] [--quick]

Every measurement runs in a fresh interpreter (``benchmarks/_cases.py`` or the
``fricxr`` command line), with ``PYTHONPATH`` set to the checkout being timed.
With ``--base`` the previous code is timed too, the two taken in turn process by
process (today, base, today, base, ...), so that a busy moment of this shared
machine hits both; each number is the median over ``--repeat`` processes and the
table gives ratios against a peer measured in the same run: ``import xarray``
for the command line, the warm call for the first call, the isothermal run for
the flash temperature, the previous code for the engines, SurfaceTopography and
mastercurves for the surface and TTS kernels.  Absolute times are given beside
the ratios only as context (they vary about 2x over a day here).

``--python-nodask PY``: also time the command line with another interpreter (a
venv with ``pip install .`` only, the README's install, where dask is absent);
with dask installed xarray imports ``dask.array`` at the first DataArray
(its duck-array check), which fricxr does not patch.

The budgets (issue 29) are in :data:`BUDGETS`; no test asserts on time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: name -> (what is compared, goal as text, predicate on the ratio)
BUDGETS = {
    "cli": ("command / `import xarray` (+ seconds above it)", "<= import xarray + 1.0 s", lambda extra: extra <= 1.0),
    "first_call": ("first / warm call", "<= 2", lambda r: r <= 2.0),
    "flash": ("flash / isothermal, 1e-5..30 m/s", "<= 3", lambda r: r <= 3.0),
    "dik_engine": ("points/s today / base", ">= 3", lambda r: r >= 3.0),
    "figures": ("demo figures stage today / base", "<= 0.5", lambda r: r <= 0.5),
    "tts": ("TTS time today / base", "<= 0.8", lambda r: r <= 0.8),
    "uncertainty": ("points/s along draw / the engine's on as many points", ">= 0.8", lambda r: r >= 0.8),
}

#: cases timed on today's code only (the previous code lacks the capability); as in _cases.TODAY_ONLY
TODAY_ONLY = {"uncertainty"}


def _env(root: Path) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root)
    env.pop("PYTHONSTARTUP", None)
    return env


def _run(argv, root, python=sys.executable, cwd=None) -> float:
    t = time.perf_counter()
    done = subprocess.run([python, *argv], env=_env(root), capture_output=True, text=True, cwd=cwd)
    elapsed = time.perf_counter() - t
    if done.returncode:
        raise SystemExit(f"{' '.join(map(str, argv))} failed under {root}:\n{done.stderr[-3000:]}")
    return elapsed, done.stdout


def case(name, root, *extra) -> dict:
    _, out = _run([str(HERE / "_cases.py"), name, *extra], root, cwd=tempfile.gettempdir())
    return json.loads(out.strip().splitlines()[-1])


def cli_commands(out: Path, data: Path) -> dict:
    mc, rough = out / "mc", out / "rough"
    prony = mc / "test_frequency_sweep_tts_ARES_prony.nc"
    return {
        "mastercurve ARES-G2": ["mastercurve", str(data / "ares_3m468mp/test_frequency_sweep_tts_ARES.txt"),
                                "--out", str(mc)],
        "roughness Dektak": ["roughness", str(data / "dektak/dektak-1.csv"), "--resample", "--out", str(rough)],
        "simulate": ["simulate", "--material", str(prony), "--surface", str(rough / "dektak-1_descriptors.nc"),
                     "--temperature", "20", "--out", str(out / "sim")],
        "persson": ["persson", str(prony), str(rough / "dektak-1_roughness.nc"), "--pressure", "12.3e3",
                    "--temperature", "20", "--out", str(out / "persson")],
    }


def cli_times(roots: dict, repeat: int, pythons: dict) -> dict:
    """{(label, row): [seconds]} for import xarray, its first DataArray and every command, taken in turn."""
    times: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        cmds = {}
        for label, (root, python) in _variants(roots, pythons).items():
            cmds[label] = cli_commands(Path(tmp) / label.replace(" ", "_"), ROOT / "datasets")
            for argv in cmds[label].values():          # untimed: numba cache, file-system cache, the inputs
                _run(["-m", "fricxr.cli", *argv, "--overwrite"], root, python)
        rows = {"import xarray": ["-c", "import xarray"],
                "import xarray + first DataArray": ["-c", "import xarray as xr; xr.DataArray([1.0])"]}
        for _ in range(repeat):
            for label, (root, python) in _variants(roots, pythons).items():
                every = dict(rows, **{k: ["-m", "fricxr.cli", *a, "--overwrite"] for k, a in cmds[label].items()})
                for row, argv in every.items():
                    times.setdefault((label, row), []).append(_run(argv, root, python)[0])
    return times


def _variants(roots, pythons):
    out = {label: (root, sys.executable) for label, root in roots.items()}
    for label, py in pythons.items():
        out[label] = (roots["today"], py)
    return out


def medians(runs: list[dict]) -> dict:
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def measure(roots: dict, repeat: int, quick: bool, pythons: dict, only=None) -> dict:
    res = {}
    names = [n for n in ("first_simulate", "first_persson", "flash", "dik_engine", "figures", "tts", "surface_peers",
                         "uncertainty") if not only or n in only]
    for name in names:
        extra = ("--quick",) if quick and name == "figures" else ()
        timed = {"today": roots["today"]} if name in TODAY_ONLY else roots
        for root in timed.values():
            case(name, root, *extra)                  # untimed: fills numba's on-disk cache
        runs = {label: [] for label in timed}
        for _ in range(repeat):
            for label, root in timed.items():
                runs[label].append(case(name, root, *extra))
        res[name] = {label: medians(r) for label, r in runs.items()}
        print(f"  {name}: {res[name]}", file=sys.stderr, flush=True)
    if not only or "cli" in only:
        t = cli_times(roots, repeat, pythons)
        res["cli"] = {k: statistics.median(v) for k, v in t.items()}
    return res


def _fmt(x, digits=2):
    return "—" if x is None else f"{x:.{digits}f}"


def table(res: dict, roots: dict, pythons: dict) -> list[str]:
    cols = list(roots) + list(pythons)
    head = "| budget | measure | goal | " + " | ".join(cols) + (" | today / base |" if "base" in roots else " |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]

    def row(budget, measure_, goal, vals, met=None, cmp=None):
        cells = [vals.get(c, "—") for c in cols]
        if "base" in roots:
            cells.append(cmp if cmp is not None else "")
        mark = "" if met is None else (" ✔" if met else " ✘")
        lines.append(f"| {budget}{mark} | {measure_} | {goal} | " + " | ".join(cells) + " |")

    cli = res.get("cli")
    if cli:
        for cmd in ["import xarray + first DataArray", "mastercurve ARES-G2", "roughness Dektak", "simulate", "persson"]:
            vals, ratio = {}, {}
            for c in cols:
                x0, x = cli.get((c, "import xarray")), cli.get((c, cmd))
                if x0 is None or x is None:
                    continue
                ratio[c] = x / x0
                vals[c] = f"{x / x0:.2f}× (+{x - x0:.2f} s)"
            met = None if cmd.startswith("import") else BUDGETS["cli"][2](cli[("today", cmd)] - cli[("today", "import xarray")])
            cmp = f"{cli[('today', cmd)] / cli[('base', cmd)]:.2f}" if "base" in roots else None
            row(f"CLI {cmd}", BUDGETS["cli"][0], BUDGETS["cli"][1] if met is not None else "(dask import, context)",
                vals, met, cmp)
    for fn in ("simulate", "persson"):
        fc = res.get(f"first_{fn}")
        if fc:
            r = {c: fc[c]["first"] / fc[c]["warm"] for c in roots}
            row(f"first call {fn} (5×2×200, own process)", BUDGETS["first_call"][0], BUDGETS["first_call"][1],
                {c: f"{v:.2f}" for c, v in r.items()}, BUDGETS["first_call"][2](r["today"]))
    fl = res.get("flash")
    if fl:
        r = {c: fl[c]["flash"] / fl[c]["isothermal"] for c in roots}
        cmp = f"{fl['today']['flash'] / fl['base']['flash']:.2f} (flash time)" if "base" in roots else None
        row("flash temperature (5×2×200)", BUDGETS["flash"][0], BUDGETS["flash"][1],
            {c: f"{v:.2f}" for c, v in r.items()}, BUDGETS["flash"][2](r["today"]), cmp)
    dk = res.get("dik_engine")
    if dk:
        vals = {c: f"{dk[c]['points_per_s']:.3g} pts/s" for c in roots}
        if "base" in roots:
            r = dk["today"]["points_per_s"] / dk["base"]["points_per_s"]
            row("DIK engine (2e5 points)", BUDGETS["dik_engine"][0], BUDGETS["dik_engine"][1], vals,
                BUDGETS["dik_engine"][2](r), f"{r:.2f}")
        else:
            row("DIK engine (2e5 points)", "points/s (no base given)", "", vals)
    fg = res.get("figures")
    if fg:
        vals = {c: f"{fg[c]['figures'] / fg[c]['demo']:.2f} of the demo" for c in roots}
        if "base" in roots:
            r = fg["today"]["figures"] / fg["base"]["figures"]
            row("figures stage (demo)", BUDGETS["figures"][0], BUDGETS["figures"][1], vals,
                BUDGETS["figures"][2](r), f"{r:.2f}")
            ra = fg["today"]["archives"] / max(fg["base"]["archives"], 1e-9)
            whole = fg["today"]["demo"] / fg["base"]["demo"]
            row("archives stage (demo)", "archives today / base", "", {c: f"{fg[c]['archives']/fg[c]['demo']:.2f} of the demo" for c in roots},
                None, f"{ra:.2f}")
            row("whole demo", "demo today / base", "", {c: "" for c in roots}, None, f"{whole:.2f}")
    ts = res.get("tts")
    if ts:
        vals = {c: (f"mastercurves {ts[c]['mastercurves'] / ts[c]['fricxr']:.0f}× slower" if "mastercurves" in ts[c]
                    else "") for c in roots}
        if "base" in roots:
            r = ts["today"]["fricxr"] / ts["base"]["fricxr"]
            row("TTS, ARES-G2 (real, ragged)", BUDGETS["tts"][0], BUDGETS["tts"][1], vals, BUDGETS["tts"][2](r), f"{r:.2f}")
        else:
            row("TTS, ARES-G2 (real, ragged)", "mastercurves time / fricxr time", "", vals)
    uq = res.get("uncertainty")
    if uq:
        for sub, r in uq["today"].items():
            row(f"uncertainty bands, {sub} (1000 draws)", BUDGETS["uncertainty"][0], BUDGETS["uncertainty"][1],
                {"today": f"{r:.2f}"}, BUDGETS["uncertainty"][2](r))
    sp = res.get("surface_peers")
    if sp:
        for k, label in (("hdc", "HDC 2^18 points"), ("areal_psd", "areal PSD 512²")):
            if f"{k}_st" not in sp["today"]:
                continue
            vals = {c: f"{sp[c][k + '_st'] / sp[c][k]:.1f}×" for c in roots}
            cmp = f"{sp['today'][k] / sp['base'][k]:.2f}" if "base" in roots else None
            row(label, "SurfaceTopography time / fricxr time", "(peer, context)", vals, None, cmp)
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--today", type=Path, default=ROOT, help="checkout timed as today's (default: this one)")
    ap.add_argument("--base", type=Path, default=None, help="checkout of the previous code to time beside today's")
    ap.add_argument("--repeat", type=int, default=3, help="processes per measurement (medians)")
    ap.add_argument("--quick", action="store_true", help="the figures case on `demo --quick`")
    ap.add_argument("--python-nodask", default=None, help="interpreter of an install without dask (CLI rows only)")
    ap.add_argument("--only", nargs="*", default=None, help="cases to run (cli first_simulate first_persson flash dik_engine figures tts uncertainty "
                                                           "surface_peers)")
    ap.add_argument("--output", type=Path, default=HERE / "RESULTS.md")
    args = ap.parse_args(argv)
    roots = {"today": args.today.resolve()}
    if args.base:
        roots["base"] = args.base.resolve()
    pythons = {"today, no dask": args.python_nodask} if args.python_nodask else {}
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    res = measure(roots, args.repeat, args.quick, pythons, args.only)
    lines = table(res, roots, pythons)
    text = "\n".join([
        "# Speed budgets (issue 29), measured by `python -m benchmarks`", "",
        f"Run {started} on this machine ({os.cpu_count()} cores, shared; today = `{roots['today']}`), {args.repeat} processes per number "
        "(medians), the columns taken in turn process by process. Ratios are against a peer timed in the same run; "
        "✔/✘: the budget met or not (for today's code)." +
        (f" base = `{roots['base']}`." if "base" in roots else ""), "",
        *lines, "",
        "Raw medians [s]:", "", "```", json.dumps({k: (v if k != "cli" else {" / ".join(kk): vv for kk, vv in v.items()})
                                                  for k, v in res.items()}, indent=1), "```", ""])
    args.output.write_text(text, encoding="utf-8")
    print("\n".join(lines))
    print(f"written {args.output}")


if __name__ == "__main__":
    main()
