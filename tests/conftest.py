"""Shared test fixtures: the real external measurements, or their bundled copies on a fresh clone.

The tests address the real files by their place in ``shared/datasets/external`` (the layout of the
upstream repositories). Beside this workspace that tree is ``../shared/datasets/external``; on a fresh
clone it is absent, and the ``external`` fixture builds the same layout in a session temporary directory
from the byte-identical copies bundled in ``datasets/`` (table ``BUNDLED``) and, for files only the tests
use, in ``tests/data/external/`` (table ``TEST_BUNDLED``), all checked by SHA-256 in
``tests/test_datasets.py``. A test whose file is not bundled then fails (a missing bundled file is a
defect, not a reason to skip).

``FRICXR_EXTERNAL_DATA=DIR`` points the fixture at another external tree; a directory that does not exist
(e.g. ``FRICXR_EXTERNAL_DATA=/nonexistent``) simulates a fresh clone and selects the bundled copies.

Speed mechanisms for every test (issue 29; the suite's budget is ~120 s on 2 cores):

* **No drawing unless a test looks at figures.** The autouse fixture ``_figures_as_placeholders`` replaces
  :func:`fricxr.pipeline.figures.render` (what the CLI runners and the demo call) by one that writes a small
  placeholder file under each figure's name, through the same safe writer (so names, the no-overwrite rule
  and the output listings are checked as before) without building the figure. A test that inspects the
  PNGs (size, content) or the drawing itself carries ``@pytest.mark.figures`` and draws for real;
  module- or session-scoped fixtures (set up before it) always draw for real.
* **Heavy imports inside the tests that need them** (nbclient, ContactMechanics, SurfaceTopography): a
  module-level import is paid at collection in every xdist worker.
* **Notebooks share one kernel** (tests/test_notebooks.py) and ``xdist_group("notebooks")`` keeps them on
  one worker (``--dist loadgroup`` in addopts); a group name is the mechanism for any set of tests that
  shares an expensive fixture.
* **Fresh interpreters** (``subprocess`` of ``python -c``) cost ~1 s each: check several things in one.
* **numba's compilation is paid once**: on a cold cache (a fresh clone) ``pytest_configure`` of the xdist
  controller runs ``tests/_precompile.py`` (the friction and the surface kernels, one process per core)
  before the workers start, instead of every worker compiling the kernels it meets first. A new compiled
  kernel belongs in that script.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DATASETS = REPO / "datasets"

#: external path (relative to shared/datasets/external) -> (bundled path relative to datasets/, SHA-256)
BUNDLED = {
    "hermes-3m468mp-ares-tts/test_frequency_sweep_tts_ARES.txt":
        ("ares_3m468mp/test_frequency_sweep_tts_ARES.txt",
         "4a2d1d4ac4a91a94ef787a448818e82ee4d2d5a2449b6908e880e42e9e966aa1"),
    "pyvisco-eplexor-tts/examples/freq_Eplexor_raw.xls":
        ("eplexor_raw/freq_Eplexor_raw.xls",
         "60ce5205c820699ef1f7ecdb03d31cb0f58ff105495a728ed2292ffe259b995c"),
    "pyvisco-eplexor-tts/examples/freq_Eplexor_master.xls":
        ("eplexor_master/freq_Eplexor_master.xls",
         "6769981e3e5b25bfe3f91b17078a51ada1511399c94ef7ea0a8fe346c85bfe58"),
    "captif-slp-road-profiles/20211011_aylesbury_dec_station_0.dat":
        ("captif_station0/20211011_aylesbury_dec_station_0.dat",
         "ea097ad417d64eeb9dd7db2ad5eb7ed5f1f4410d57a00ea336ae76a7fd88f52a"),
    "surfacetopography-dektak-profile/dektak-1.csv":
        ("dektak/dektak-1.csv",
         "8f62160151af4401e09b2e478e40e53cb31548d7348d06a1db04b77ba753b79f"),
}


#: test-only copies in tests/data/external (same relative paths as the external tree, with each source's
#: LICENSE and SOURCE.md; not installed with the package): external path -> SHA-256
TEST_DATA = REPO / "tests" / "data" / "external"
TEST_BUNDLED = {
    "captif-slp-road-profiles/20211011_aylesbury_dec_station_1.dat":
        "2f0170a7b92b7efa080b8b45ea69c05b14f470e7a60d3c1b6b5e89af7990efc5",
    "captif-slp-road-profiles/20211011_aylesbury_dec_station_10.dat":
        "07ff322005cdb6936aeb5ae37c977e37a2c58acda4a69b8a2d42b25f653950e4",
    "pyvisco-eplexor-tts/examples/freq_Eplexor_master_shear.xls":
        "0183690a8edc23378a44c4b6c6d7d91572d79e25696b42e75cc7677ff1391bf3",
    "pyvisco-eplexor-tts/examples/freq_user_master.csv":
        "bd8d877ba95bba874ec927afcc5ddc64373688738acb03b6ae661497dc764810",
    "pyvisco-eplexor-tts/examples/freq_user_master__shift_factors.csv":
        "61347b02bf8ea0f77c8fc110487c7fa8627d851c5eddb4073cb49677ab2fc3d5",
    "pyvisco-eplexor-tts/examples/freq_user_raw.csv":
        "313a663bcb8c0602773902f06cddf8e5150028d29577e717d70ea932bb708a1d",
    "pyvisco-eplexor-tts/verification/freq_raw/freq_Eplexor_raw.xls":
        "f50c5a911490666ccb99fd0977595c8f02dc3f2f640af9c3971e64dbddbd37de",
    "pyvisco-eplexor-tts/verification/freq_raw/freq_Eplexor_raw__shift_factors.csv":
        "31b6650af016bf9fccb8839bd911ca057017551a57bad6111a6fff837b556a02",
}


def _external_root() -> Path:
    env = os.environ.get("FRICXR_EXTERNAL_DATA")
    if env:
        return Path(env)
    # ../shared/datasets/external beside the checkout (developers and CI)
    for base in (REPO.parent, REPO.parent.parent):
        cand = base / "shared" / "datasets" / "external"
        if cand.is_dir():
            return cand
    return REPO.parent / "shared" / "datasets" / "external"


EXTERNAL = _external_root()


def bundled_tree(root: Path) -> Path:
    """Lay out the bundled copies (datasets/ and tests/data/external) under ``root`` with the external tree's
    relative paths."""
    sources = {rel: DATASETS / src for rel, (src, _sha) in BUNDLED.items()}
    sources.update({rel: TEST_DATA / rel for rel in TEST_BUNDLED})
    for rel, src in sources.items():
        dst = root / rel
        dst.parent.mkdir(parents=True, exist_ok=True)
        try:
            dst.symlink_to(src)
        except OSError:  # no symlinks on this file system
            shutil.copyfile(src, dst)
    return root


@pytest.fixture(scope="session")
def external(tmp_path_factory):
    """Root of the external measurement tree (the real one, or the bundled copies in its layout)."""
    if EXTERNAL.is_dir():
        return EXTERNAL
    root = bundled_tree(tmp_path_factory.mktemp("external_bundled"))
    return root


def _placeholder_render(specs, folder, *, overwrite=False, timings=None, workers=None):
    """Stand-in for :func:`fricxr.pipeline.figures.render`: each figure's file, written safely, undrawn."""
    from fricxr.io._files import atomic_write
    from fricxr.pipeline.output import _prepared

    paths = []
    for name, _make in specs:
        path = _prepared(Path(folder) / name, overwrite)
        paths.append(atomic_write(path, lambda tmp: tmp.write_bytes(b"placeholder: figure not drawn in this test\n"),
                                  overwrite=overwrite))
        if timings is not None:
            timings[name] = 0.0
    return paths


@pytest.fixture(autouse=True)
def _figures_as_placeholders(request):
    """Figures are not drawn in tests that do not inspect them (mark those that do with ``figures``)."""
    if request.node.get_closest_marker("figures") is not None:
        yield
        return
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr("fricxr.pipeline.figures.render", _placeholder_render)
        yield


#: (group of tests/_precompile.py, package folder, a kernel's cache-file prefix there): a missing index is a cold cache
_KERNELS = [("friction", "friction", "_numba.hysteresis_integral_nb-"), ("surface", "surface", "_hdc_numba._sums_dense-")]


def _cold_groups() -> list[str]:
    from importlib.util import find_spec

    spec = find_spec("fricxr")
    if spec is None or not spec.submodule_search_locations:
        return []
    package = Path(list(spec.submodule_search_locations)[0])
    custom = os.environ.get("NUMBA_CACHE_DIR")
    cold = []
    for group, folder, prefix in _KERNELS:
        where = Path(custom) if custom else package / folder / "__pycache__"
        if not any(where.rglob(f"{prefix}*.nbi")) if where.is_dir() else True:
            cold.append(group)
    return cold


def pytest_configure(config):
    """On a cold numba cache, compile the kernels once in the xdist controller (see the module docstring)."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    groups = _cold_groups()
    script = Path(__file__).with_name("_precompile.py")
    procs = [subprocess.Popen([sys.executable, str(script), g], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for g in groups]
    for p in procs:
        p.wait()


class _FileCreatingPayload:
    """Unpickling this object creates the file ``target`` (what a crafted archive would do)."""

    def __init__(self, target):
        self.target = str(target)

    def __reduce__(self):
        return (open, (self.target, "w"))


@pytest.fixture
def pickled_symbol():
    """``make(target)`` -> an lmfit ``unique_symbols`` entry whose dill/pickle blob would create ``target``.

    The tests never unpickle it: ``tests/io/test_archive_safety.py`` shows that lmfit's own loader
    would hand the blob to ``dill.loads`` (intercepted there), and every fricxr reader must leave
    ``target`` absent.
    """
    import base64
    import pickle

    def make(target):
        blob = base64.b64encode(pickle.dumps(_FileCreatingPayload(target))).decode()
        return {"__class__": "Callable", "__name__": "evil", "pyversion": "3.11", "value": blob, "importer": None}

    return make
