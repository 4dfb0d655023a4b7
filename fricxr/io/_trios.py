"""TA Instruments text exports of DMA sweeps: TRIOS (one block per temperature step) and Universal Analysis
(``Sig1  Temperature (°C)`` lines, then ``StartOfData``)."""

from __future__ import annotations

import json
import re
import warnings

import numpy as np

from .. import units as _units
from ..errors import DataQualityWarning, ReadError, UnitError
from . import _table
from ._sweep import _round


# --------------------------------------------------------------------------
# format parsers -> list of blocks {temperature, frequency, storage, loss, measured}
# (already in canonical units: degC, Hz, Pa)
# --------------------------------------------------------------------------

def _trios_blocks(p, text, resolution):
    lines = text.split("\n")
    meta = {"source_format": "trios", "instrument": "TA Instruments TRIOS export"}
    for ln in lines:
        if ln.startswith("[Step]"):
            break
        key, _, value = ln.partition("\t")
        if key in ("Instrument type", "Trios version", "Run date", "Name", "Company name") and value.strip():
            meta.setdefault("trios_" + key.lower().replace(" ", "_"), value.strip())
    starts = [i for i, ln in enumerate(lines) if ln.strip() == "[Step]"]
    if not starts:
        raise ReadError(f"{p}: no [Step] block found; this is not a TRIOS multi-step text export "
                        "(export 'LIMS text' with all steps, or pass format='csv').")
    instrument = meta.get("trios_instrument_type", "")
    meta["deformation"] = "tensile" if re.search(r"RSA|DMA", instrument, re.I) else "shear"
    blocks, skipped = [], []
    for k, s in enumerate(starts):
        end = starts[k + 1] if k + 1 < len(starts) else len(lines)
        block = _trios_step(p, lines[s + 1:end], s + 1, resolution)
        if block is None:
            skipped.append(k)
        else:
            blocks.append(block)
    if not blocks:
        raise ReadError(f"{p}: none of the {len(starts)} [Step] blocks has storage and loss modulus columns.")
    if skipped:
        meta["skipped_steps"] = json.dumps(skipped)
    return blocks, meta


def _trios_step(p, lines, line0, resolution):
    info, var_row, unit_row, rows = {}, None, None, []
    for i, ln in enumerate(lines):
        cells = ln.split("\t")
        key = cells[0].strip()
        if key == "Variables":
            var_row = [c.strip() for c in cells[1:]]
        elif key == "Units":
            unit_row = [c.strip() for c in cells[1:]]
        elif key == "Data point":
            rows.append((line0 + i + 1, cells[1:]))
        elif key:
            info[key] = "\t".join(cells[1:]).strip()
    name = info.get("Step name", "")
    if var_row is None:
        return None
    if unit_row is None:
        raise UnitError(f"{p}: [Step] at line {line0} ({name!r}) has a Variables row but no Units row; "
                        "re-export with units.")
    need = {"storage_modulus": "Storage modulus", "loss_modulus": "Loss modulus", "measured": "Temperature"}
    idx = {}
    for role, col in need.items():
        if col not in var_row:
            return None
        idx[role] = var_row.index(col)
    if "Frequency" in var_row:
        idx["frequency"] = var_row.index("Frequency")
    elif "Angular frequency" in var_row:
        idx["frequency"] = var_row.index("Angular frequency")
    else:
        return None
    if not rows:
        return None
    short = [lineno for lineno, cells in rows if len(cells) < len(var_row)]
    expected = info.get("Number of points", "")
    vals = {}
    for role, j in idx.items():
        col = np.full(len(rows), np.nan)
        for r, (lineno, cells) in enumerate(rows):
            cell = cells[j].strip() if j < len(cells) else ""
            try:
                col[r] = _table.to_float(cell)
            except ValueError:
                raise ReadError(f"{p}: line {lineno}, column {var_row[j]!r}: {cell!r} is not a number.") from None
        unit = unit_row[j] if j < len(unit_row) else ""
        canon = {"frequency": "Hz", "measured": "degC"}.get(role, "Pa")
        if unit == "":
            raise UnitError(f"{p}: step {name!r}: column {var_row[j]!r} has an empty unit; expected a unit like {canon!r}.")
        vals[role] = _units.to_canonical(col, unit, canon, what=f"{p}: {var_row[j]!r}")
    no_f = ~np.isfinite(vals["frequency"])
    if short or no_f.any() or (expected.isdigit() and int(expected) != len(rows)):
        warnings.warn(
            f"{p}: step {name!r}: {len(rows)} data rows for {expected or '?'} announced points"
            + (f"; row(s) at line(s) {short[:3]} have missing cells (read as NaN)" if short else "")
            + (f"; {int(no_f.sum())} row(s) without a frequency left out" if no_f.any() else "")
            + "; the file looks truncated.", DataQualityWarning, stacklevel=5)
        vals = {k: v[~no_f] for k, v in vals.items()}
        if not vals["frequency"].size:
            return None
    m = re.search(r"\(\s*([-+]?\d+(?:\.\d+)?)\s*(°\s*C|degC|C|K)\s*\)", name)
    if m:
        nominal = float(m.group(1))
        if m.group(2) == "K":
            nominal = float(_units.convert(nominal, "K", "degC"))
    else:
        if not np.isfinite(vals["measured"]).any():
            raise ReadError(f"{p}: step {name!r} (line {line0}) states no temperature in its name and has no "
                            "measured temperature; cannot place the isotherm.")
        nominal = _round(np.nanmean(vals["measured"]), resolution or 1.0)
    return {"temperature": nominal, "frequency": vals["frequency"], "storage": vals["storage_modulus"],
            "loss": vals["loss_modulus"], "measured": vals["measured"], "label": name or f"step at line {line0}"}


_UA_SIGNAL = re.compile(r"^\s*Sig(\d+)\s+(.+?)\s*$")


def universal_analysis_table(text):
    """A TA Universal Analysis text export rewritten as a plain table (header of signal names, then the data),
    or None when ``text`` is not one.

    UA writes its signals as ``Sig1<TAB>Time (min)``, ``Sig2<TAB>Temperature (°C)`` …
    lines in the header and the numbers after a line ``StartOfData``; the header's
    other lines (``Instrument``, ``Sample`` …) are kept as a preamble.
    """
    lines = text.split("\n")
    start = next((i for i, ln in enumerate(lines) if ln.strip().lower() == "startofdata"), None)
    if start is None:
        return None
    signals = {}
    preamble = []
    for ln in lines[:start]:
        m = _UA_SIGNAL.match(ln)
        if m:
            signals[int(m.group(1))] = m.group(2)
        elif ln.strip():
            preamble.append(ln.strip())
    if not signals or sorted(signals) != list(range(1, len(signals) + 1)):
        return None
    header = "\t".join(signals[k] for k in sorted(signals))
    body = ["\t".join(ln.split()) for ln in lines[start + 1:] if ln.strip()]
    return "\n".join(preamble + [header] + body) + "\n"
