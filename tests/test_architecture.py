"""The architecture of fricxr as a test (issue 25, docs/ARCHITECTURE.md): the import graph, read with ast.

friction/ has no circle and nothing imports upward (the wings never import each other); the whole package,
grouped by folder, has no circle; every friction/ module has at most 500 lines; the wings' faces export only
their model, options and flags; the public names of fricxr.friction stay.  The analyser itself is checked on
a small package with a known circle and a known upward import, so these checks can fail.
"""

import textwrap
from pathlib import Path

import pytest

import import_graph as ig

# the circle the registry leaf of issue 26 removes (schema's variables and units importing nothing of fricxr)
REGISTRY_CIRCLE = {"fricxr.constructors", "fricxr.quantity", "fricxr.ranges", "fricxr.schema"}


@pytest.fixture(scope="module")
def edges():
    return ig.imports()


def _friction(edges):
    return ig.graph({k: v for k, v in edges.items() if k.startswith("fricxr.friction")})


def test_friction_has_no_circle(edges):
    g = _friction(edges)
    assert len(g) > 40                      # the graph was read (46 modules at issue 25)
    assert ig.circles(g) == []
    assert ig.back_edges(g) == []


def test_nothing_in_friction_imports_upward_or_across_the_wings(edges):
    assert ig.upward_imports(edges) == []


def test_every_friction_folder_has_a_declared_layer():
    root = ig.PACKAGE / "friction"
    folders = {p.name for p in root.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    modules = {p.stem for p in root.glob("*.py")} - {"__init__"}
    assert folders <= set(ig.FRICTION_LAYERS), folders - set(ig.FRICTION_LAYERS)
    for stem in modules:
        ig.friction_layer(f"fricxr.friction.{stem}")       # raises for an undeclared module


def test_stages_import_only_from_the_stages_below(edges):
    # the drawing of docs/ARCHITECTURE.md: cli/pipeline, plot, uncertainty, virtual lab, friction, dma|surface,
    # the package face, io|datasets, the data model
    assert ig.stage_violations(edges) == []
    assert ig.stage("fricxr.friction.dik.model") == (4, "fricxr.friction")
    assert ig.stage("fricxr.datasets.virtual_lab") == (5, "fricxr.datasets.virtual_lab")
    assert ig.stage("fricxr.schema") == (0, "data model")


def test_package_has_no_circle_outside_the_registry(edges):
    g = ig.graph(edges, ig.by_folder)
    assert len(g) > 30
    extra = [c for c in ig.circles(g) if not set(c) <= REGISTRY_CIRCLE]
    assert extra == []


def test_package_has_no_circle(edges):
    assert ig.circles(ig.graph(edges, ig.by_folder)) == []


def test_no_friction_module_over_500_lines():
    long = {str(p.relative_to(ig.PACKAGE)): n for p in (ig.PACKAGE / "friction").rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 500}
    assert long == {}


def test_wing_faces_export_their_model_options_and_flags_only():
    from fricxr.friction import dik, persson as _  # noqa: F401  (the package, not the function)
    import sys

    dik_face, persson_face = sys.modules["fricxr.friction.dik"], sys.modules["fricxr.friction.persson"]
    assert sorted(dik_face.__all__) == ["FLAGS", "SimulateOptions", "simulate"]
    assert sorted(persson_face.__all__) == ["PERSSON_FLAGS", "PerssonOptions", "persson"]
    import fricxr.friction as F

    assert dik_face.simulate is F.simulate and persson_face.persson is F.persson
    assert dik_face.SimulateOptions is F.SimulateOptions and persson_face.PerssonOptions is F.PerssonOptions


def test_public_names_of_friction_stay():
    import fricxr.friction as F

    before = {"simulate", "SimulateOptions", "FLAGS", "flag_names", "persson", "PerssonOptions", "PERSSON_FLAGS",
              "mean_separation", "compare_theories", "fit", "FitOptions", "confidence_band", "confidence_intervals",
              "fit_parameters", "fit_result", "friction_master_curve", "resolve_material", "greenwood_williamson",
              "shear_strength", "adhesion_friction"}
    assert before <= set(F.__all__)
    assert all(callable(getattr(F, name)) or name.endswith("FLAGS") for name in before)


def _package(tmp_path: Path, files: dict) -> Path:
    root = tmp_path / "fricxr"
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
    return root


def test_the_analyser_finds_a_circle_through_a_function_level_import(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a.py": "from . import b\n",
        "b.py": "def f():\n    from .c import g\n    return g\n",
        "c.py": "import fricxr.a\n",
        "d.py": "from .a import b  # into the circle, not part of it\n",
    })
    e = ig.imports(root)
    assert e["fricxr.b"] == [("fricxr.c", 2, False)]           # found inside the function, marked as such
    g = ig.graph(e)
    assert ig.circles(g) == [["fricxr.a", "fricxr.b", "fricxr.c"]]
    assert len(ig.back_edges(g)) == 1
    assert ig.layers(g) == 2                                    # d -> {a, b, c}


def test_the_analyser_finds_upward_and_cross_wing_imports(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "friction/__init__.py": "from .dik.model import simulate\n",
        "friction/options.py": "",
        "friction/material/__init__.py": "",
        "friction/material/inputs.py": "from ..dik import model\n",                      # upward
        "friction/dik/__init__.py": "",
        "friction/dik/model.py": "from ..material import inputs\nfrom ..options import x\n",  # fine
        "friction/persson/__init__.py": "",
        "friction/persson/model.py": "def f():\n    from ..dik.model import simulate\n",  # across the wings
        "io/__init__.py": "",
        "io/reader.py": "from ..friction.dik import model\n",                           # a stage upward
        "surface/__init__.py": "from ..dma import x\n",                                 # across one rank
        "dma/__init__.py": "",
    })
    up = {(a, b) for a, b, _ in ig.upward_imports(ig.imports(root))}
    assert up == {("fricxr.friction.material.inputs", "fricxr.friction.dik.model"),
                  ("fricxr.friction.persson.model", "fricxr.friction.dik.model")}
    assert {(a, b) for a, b, _ in ig.stage_violations(ig.imports(root))} == {
        ("fricxr.io.reader", "fricxr.friction.dik.model"), ("fricxr.surface", "fricxr.dma")}
    # grouped by folder, each __init__ its own node: material <-> dik is a circle of two folders
    assert ig.circles(ig.graph(ig.imports(root), lambda m: ig.by_folder(m, root))) == [
        ["fricxr.friction.dik", "fricxr.friction.material"]]
