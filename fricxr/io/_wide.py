"""Wide DMA tables: one column group (G', G'' or E', E'') per temperature, the temperatures in a row above
the column names.

::

    ;-20 °C;;0 °C;;20 °C;
    Frequency [Hz];G' [Pa];G'' [Pa];G' [Pa];G'' [Pa];G' [Pa];G'' [Pa]
    0.1;...

A group starts at the column of its temperature cell and ends before the next
one; the frequency is the group's own frequency column, else the shared one
left of the first group.  The table is rewritten in the long layout
(temperature, frequency, storage, loss, one row per point, the column names and
units kept) and read by the long-table reader, so units rows, log columns and
the checks are the same.  :func:`is_wide` tells the layout from the content
(``layout='wide'`` forces it, ``layout='long'`` refuses it).
"""

from __future__ import annotations

import re

from ..errors import ReadError
from . import _columns, _table
from ._cells import split

_STORAGE = ("g'", "e'", "g_", "e_stor", "g_stor", "storage_modulus", "e_storage", "g_storage")
_LOSS = ("g''", "e''", 'g"', 'e"', "e_loss", "g_loss", "loss_modulus", "e_loss_modulus")
_FREQ = ("f", "frequency", "freq", "omega", "angular_frequency", "w", "ω")


def _role(name):
    d = _columns.describe_column(name)
    k = d.key.replace("\u2032", "'").replace("\u2033", "''")
    if k in _LOSS or k.endswith("''") or k.endswith('"'):
        return "loss"
    if k in _STORAGE or k.endswith("'"):
        return "storage"
    if k in _FREQ or k.startswith("freq") or "frequency" in k:
        return "frequency"
    return None


def _temperature(cell):
    """(value, unit) of a temperature cell ('20 °C', '-20', 'T = 40 °C', '313.15 K'), else None."""
    c = re.sub(r"(?i)^\s*(t|temp\.?|temperature)\s*[=:]?\s*", "", cell.strip())
    value, unit = _columns.number_and_unit(c)
    if value is None or (unit is not None and unit.replace("°", "").replace("deg", "").strip().upper() not in
                         ("C", "K", "F", "DEGC", "CELSIUS")):
        return None
    return value, unit or "degC"


def _groups(table):
    """[(temperature cell value, unit, {role: column})] and the shared frequency column, or None."""
    if not table.preamble:
        return None
    names = table.names
    above = split(table.preamble[-1], table.delimiter)
    above = (above + [""] * len(names))[: len(names)]
    starts = [(j, t) for j, c in enumerate(above) if c and (t := _temperature(c)) is not None]
    if len(starts) < 2:
        return None
    roles = [_role(n) for n in names]
    shared = next((j for j in range(starts[0][0]) if roles[j] == "frequency"), None)
    groups = []
    for g, (j0, t) in enumerate(starts):
        j1 = starts[g + 1][0] if g + 1 < len(starts) else len(names)
        cols = {}
        for j in range(j0, j1):
            if roles[j] and roles[j] not in cols:
                cols[roles[j]] = j
        if shared is not None and "frequency" not in cols:
            cols["frequency"] = shared
        # the first group may start one column left of its storage column, on the shared frequency
        groups.append((t, cols))
    if all({"storage", "loss", "frequency"} <= set(c) for _, c in groups):
        return groups
    return _groups_in_order(starts, roles)


def _groups_in_order(starts, roles):
    """The i-th temperature with the i-th storage/loss pair when the temperature cells do not sit over the
    first column of their group (centred or right-aligned over merged cells), each pair with the nearest
    frequency column left of it; None unless the counts agree."""
    storage = [j for j, r in enumerate(roles) if r == "storage"]
    loss = [j for j, r in enumerate(roles) if r == "loss"]
    freq = [j for j, r in enumerate(roles) if r == "frequency"]
    if not (len(storage) == len(loss) == len(starts) >= 2) or not freq or freq[0] > storage[0]:
        return None
    groups = []
    for (_, t), js, jl in zip(starts, storage, loss):
        jf = max(j for j in freq if j < js)
        groups.append((t, {"storage": js, "loss": jl, "frequency": jf}))
    return groups


def is_wide(text, path) -> bool:
    """True when the table has temperature cells above two or more storage/loss column groups."""
    try:
        table = _table.read_table(text, path)
    except ReadError:
        return False
    return _groups(table) is not None


def as_long(text, path) -> str:
    """The wide table rewritten in the long layout (tab separated, names and units kept)."""
    table = _table.read_table(text, path)
    groups = _groups(table)
    if groups is None:
        raise ReadError(f"{path}: layout='wide' needs a row of temperatures (e.g. '20 °C') above the column names, "
                        "one over each G'/G'' (or E'/E'') column group, and a frequency column; none found. Leave "
                        "layout out to read a long table (temperature, frequency, storage, loss columns).")
    (t0, u0), cols0 = groups[0]
    names = table.names
    unit_of = (lambda j: table.units[j] if table.units and table.units[j] else "")

    def name(j):
        u = unit_of(j)
        return f"{names[j]} [{u}]" if u and not _columns.describe_column(names[j]).unit else names[j]
    header = [f"temperature [{u0}]", name(cols0["frequency"]), name(cols0["storage"]), name(cols0["loss"])]
    rows = []
    cells = table.cells()
    for (t, unit), cols in groups:
        value = t if unit == u0 else _to(t, unit, u0, path)
        for r in cells:
            if any(r[cols[k]] for k in ("storage", "loss")) and r[cols["frequency"]]:
                rows.append("\t".join([repr(value), r[cols["frequency"]], r[cols["storage"]], r[cols["loss"]]]))
    pre = [ln for ln in table.preamble[:-1]]
    note = f"# wide layout: {len(groups)} temperature groups ({', '.join(f'{t:g} {u}' for (t, u), _ in groups)})"
    return "\n".join(pre + [note, "\t".join(header)] + rows) + "\n"


def _to(value, unit, target, path):
    from .. import units as _units

    return float(_units.convert(value, unit, target, what=f"{path}: temperature row"))
