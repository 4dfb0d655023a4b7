"""One meaning per public name, and no public function over 10 parameters (issue 25).

Every public module of fricxr (no part of its dotted path starts with ``_``) is imported and its
public names listed: ``__all__`` where the module declares it, else what it defines itself.
A name may be exported by many modules (a package re-exporting its modules' functions), but it
must be the same object everywhere, or an equal plain value.  The one convention allowed: a plot
function in ``fricxr.plot.*`` is named after the function whose result it draws
(``fricxr.plot.dma.shift_factors`` draws ``fricxr.dma.shift_factors``), so it may share that
name with one function outside ``fricxr.plot`` (never with another plot).

The same listing gives the public functions and classes; none takes more than 10 parameters
(``*args``/``**kwargs`` not counted); the exceptions below say why and who removes them.
"""

from __future__ import annotations

import collections
import importlib
import inspect
import pkgutil
import types

import pytest

import fricxr

#: functions over 10 parameters that another change removes (name -> the reason)
KNOWN_LONG = {
    "fricxr.friction.dik.reference.simulate_point": "the scalar reference of the DIK wing: one scalar per kernel "
                                                    "input by design (the independent check of the kernel)",
    "fricxr.friction.persson.reference.persson_point": "the scalar reference of Persson's wing (as simulate_point)",
    "fricxr.friction.persson.reference.persson_point_tabulated": "the scalar reference of Persson's wing",
    "fricxr.friction.persson.reference.persson_point_modulus": "the scalar reference of Persson's wing",
    "fricxr.friction.persson.flash.flash_solve": "array kernel of Persson's wing; its settings are PerssonOptions "
                                                 "fields (to be passed as the options object, not done here)",
    "fricxr.friction.persson.kernel.phi_tables": "array kernel of Persson's wing (as flash_solve)",
}


def _public_modules():
    names = ["fricxr"] + [m.name for m in pkgutil.walk_packages(fricxr.__path__, "fricxr.")
                          if not any(part.startswith("_") for part in m.name.split("."))]
    return {name: importlib.import_module(name) for name in sorted(names)}


def _public_names(module) -> list[str]:
    declared = getattr(module, "__all__", None)
    if declared is not None:
        return list(declared)
    return [k for k, v in vars(module).items() if not k.startswith("_") and not isinstance(v, types.ModuleType)
            and (not callable(v) or getattr(v, "__module__", None) == module.__name__)]


def _kind(obj) -> str:
    if inspect.isclass(obj):
        return "class"
    if callable(obj):
        return "function"
    return type(obj).__name__


@pytest.fixture(scope="module")
def listing():
    """name -> {module: object} over every public module (modules themselves are namespaces, left out)."""
    import matplotlib

    matplotlib.use("Agg")
    out = collections.defaultdict(dict)
    for mod_name, module in _public_modules().items():
        for name in _public_names(module):
            obj = getattr(module, name, None)
            if obj is None or isinstance(obj, types.ModuleType) or name.startswith("_"):
                continue
            out[name][mod_name] = obj
    return out


def _same(a, b) -> bool:
    if a is b:
        return True
    if callable(a) or callable(b) or type(a) is not type(b):
        return False
    try:
        return bool(a == b)
    except Exception:  # noqa: BLE001 - arrays and Datasets have no plain equality
        return False


def test_the_listing_covers_the_api(listing):
    kinds = {name: {_kind(o) for o in where.values()} for name, where in listing.items()}
    assert kinds["simulate"] == {"function"} and kinds["SimulateOptions"] == {"class"}
    assert kinds["ShiftOptions"] == {"class"} and kinds["FIT_FLAGS"] == {"Flags"}
    assert {"fricxr.friction", "fricxr.friction.dik", "fricxr.friction.dik.model"} <= set(listing["simulate"])
    assert len(listing) > 300


def test_each_public_name_has_one_meaning(listing):
    clashes = []
    for name, where in sorted(listing.items()):
        plots = {m: o for m, o in where.items() if m.startswith("fricxr.plot")}
        rest = {m: o for m, o in where.items() if not m.startswith("fricxr.plot")}
        for group in (plots, rest):
            objs = list(group.values())
            if any(not _same(objs[0], o) for o in objs[1:]):
                clashes.append(f"{name}: " + ", ".join(f"{m} ({_kind(o)})" for m, o in sorted(group.items())))
    assert not clashes, "names with two meanings:\n" + "\n".join(clashes)


def test_a_name_with_two_meanings_is_caught():
    """The check itself: two different functions of one name are a clash, a re-export is not."""
    assert not _same(fricxr.dma.shift_factors, fricxr.surface.psd)
    assert _same(fricxr.friction.simulate, fricxr.friction.dik.model.simulate)
    assert not _same(("trios",), ("captif",)) and _same((1, 2), (1, 2))


def _parameter_count(obj) -> int:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return 0
    return sum(p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in sig.parameters.values()
               if p.name not in ("self", "cls"))


def test_no_public_function_takes_more_than_10_parameters(listing):
    long = {}
    for name, where in listing.items():
        for obj in where.values():
            if inspect.isfunction(obj) or (inspect.isclass(obj) and not _is_options_class(obj)):
                target = obj if inspect.isfunction(obj) else obj.__init__
                count = _parameter_count(target)
                if count > 10:
                    long[f"{obj.__module__}.{obj.__qualname__}"] = count
    unexpected = {k: v for k, v in long.items() if k not in KNOWN_LONG}
    assert not unexpected, f"public functions over 10 parameters: {unexpected}"
    removed = sorted(set(KNOWN_LONG) - set(long))
    assert not removed, f"no longer over 10 parameters, drop from KNOWN_LONG: {removed}"


def _is_options_class(cls) -> bool:
    """Options and record dataclasses: their fields are the parameters (grouping them is the point)."""
    import dataclasses

    return dataclasses.is_dataclass(cls) or issubclass(cls, tuple)


def test_the_grouped_signatures():
    """The three functions the issue named now fit in 10 parameters; their choices live in options objects."""
    assert _parameter_count(fricxr.friction.simulate) == 10
    assert _parameter_count(fricxr.friction.fit) == 9
    assert _parameter_count(fricxr.dma.shift_factors) == 4
