"""Writes that keep what they replace (issue 21 item 7): modes, owners, symbolic links, name limits,
``~``, and SIGINT/SIGTERM during a write (a subprocess and a signal, bounded in time)."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from fricxr.errors import OutputExistsError
from fricxr.io import open_dataset, to_netcdf
from fricxr.pipeline.output import write_text

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _interactive_sigint():
    """SIGINT as a terminal delivers it. A test run started in the background of a non-interactive shell
    inherits SIGINT ignored (POSIX), and Python then installs no KeyboardInterrupt handler; these tests
    check fricxr's handling of a real interrupt, so they restore Python's default for their duration."""
    old = signal.getsignal(signal.SIGINT)
    if old is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def _ds(value=1.0):
    return xr.Dataset({"mu": ("velocity", [value, 2.0])}, coords={"velocity": [0.1, 1.0]})


@pytest.mark.parametrize("mode", [0o600, 0o640, 0o444, 0o755])
def test_overwrite_keeps_the_mode(tmp_path, mode):
    p = to_netcdf(_ds(), tmp_path / "a.nc")
    os.chmod(p, mode)
    to_netcdf(_ds(5.0), p, overwrite=True)
    assert stat.S_IMODE(os.stat(p).st_mode) == mode
    assert float(open_dataset(p).mu[0]) == 5.0


def test_new_files_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        p = to_netcdf(_ds(), tmp_path / "a.nc")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o640


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="changing owners needs root")
def test_overwrite_keeps_the_owner_as_root(tmp_path):
    p = to_netcdf(_ds(), tmp_path / "a.nc")
    os.chown(p, 12345, 23456)
    to_netcdf(_ds(5.0), p, overwrite=True)
    st = os.stat(p)
    assert (st.st_uid, st.st_gid) == (12345, 23456)


def _links(tmp_path):
    target = tmp_path / "target.nc"
    to_netcdf(_ds(), target)
    os.chmod(target, 0o600)
    made = {}
    for kind in ("to_file", "dangling", "looping"):
        link = tmp_path / f"{kind}.nc"
        if kind == "to_file":
            link.symlink_to(target)
        elif kind == "dangling":
            link.symlink_to(tmp_path / "missing.nc")
        else:
            link.symlink_to(link)
        made[kind] = link
    return target, made


@pytest.mark.parametrize("kind", ["to_file", "dangling", "looping"])
def test_a_symbolic_link_counts_as_an_existing_file(tmp_path, kind):
    target, links = _links(tmp_path)
    before = target.read_bytes()
    with pytest.raises(OutputExistsError, match="symbolic link"):
        to_netcdf(_ds(5.0), links[kind])
    with pytest.raises(OutputExistsError, match="exists"):
        write_text("x", links[kind])
    assert links[kind].is_symlink() and target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dangling.nc", "looping.nc", "target.nc", "to_file.nc"]


@pytest.mark.parametrize("kind", ["to_file", "dangling", "looping"])
def test_overwrite_replaces_the_link_not_its_target(tmp_path, kind):
    target, links = _links(tmp_path)
    before = target.read_bytes()
    p = to_netcdf(_ds(5.0), links[kind], overwrite=True)
    assert not p.is_symlink() and p.is_file()
    assert float(open_dataset(p).mu[0]) == 5.0
    assert target.read_bytes() == before and not (tmp_path / "missing.nc").exists()
    # the file that was replaced through the link was private: so is the new one
    expected = 0o600 if kind == "to_file" else 0o666 & ~_umask()
    assert stat.S_IMODE(os.stat(p).st_mode) == expected


def _umask():
    old = os.umask(0)
    os.umask(old)
    return old


def test_longest_legal_name_is_writable(tmp_path):
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    for length in (246, limit):
        name = "n" * (length - 3) + ".nc"
        p = to_netcdf(_ds(), tmp_path / name)
        assert len(os.fsencode(p.name)) == length and open_dataset(p).identical(_ds())
    multibyte = "é" * ((limit - 3) // 2) + ".nc"   # 2 bytes per character: the cut falls between characters
    p = to_netcdf(_ds(), tmp_path / multibyte)
    assert p.exists()
    assert sorted(os.listdir(tmp_path)) == sorted([p.name, "n" * 243 + ".nc", "n" * (limit - 3) + ".nc"])


def test_tilde_is_the_home_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    p = to_netcdf(_ds(), "~/a.nc")
    assert p == tmp_path / "a.nc" and open_dataset("~/a.nc").identical(_ds())
    write_text("hello", "~/sub/t.txt")
    assert (tmp_path / "sub" / "t.txt").read_text() == "hello"
    assert not Path("~").exists()


# --------------------------------------------------------------------------
# signals: a child process writes, the test sends a signal mid-write
# --------------------------------------------------------------------------

CHILD = textwrap.dedent("""
    import signal, sys, numpy as np, xarray as xr
    signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal, even if started with SIGINT ignored
    sys.path.insert(0, sys.argv[1])
    import fricxr.io as fio
    ds = xr.Dataset({f"v{i}": ("x", np.random.default_rng(i).random(20000)) for i in range(300)})
    fio.to_netcdf(ds, sys.argv[2] + "/warm.nc")
    print("writing", flush=True)
    for k in range(1000):
        fio.to_netcdf(ds, sys.argv[2] + "/out.nc", overwrite=True)
""")


def run_interrupted(folder: Path, signum: int, delay: float, timeout: float = 60.0):
    """Start a child that writes in a loop, send ``signum`` after ``delay`` s; (return code, files left)."""
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(REPO), str(folder)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "writing", child.stderr.read()
        import time

        time.sleep(delay)
        child.send_signal(signum)
        code = child.wait(timeout)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()
        code = "hang"
    return code, sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_mid_write_removes_the_temporary_file(tmp_path, signum):
    code, left = run_interrupted(tmp_path, signum, delay=0.7)
    assert code == -signum  # ended by the signal, as without fricxr; not a hang
    assert [n for n in left if n.endswith(".part")] == []
    assert set(left) <= {"warm.nc", "out.nc"}
    if "out.nc" in left:  # a completed earlier write, intact
        assert len(open_dataset(tmp_path / "out.nc").data_vars) == 300


def test_writes_are_shielded_only_while_they_run():
    """The handlers are fricxr's during a write and the caller's again afterwards."""
    seen = []

    def mine(signum, frame):
        seen.append(signum)

    old = signal.signal(signal.SIGTERM, mine)
    try:
        import tempfile

        with tempfile.TemporaryDirectory() as folder:
            to_netcdf(_ds(), Path(folder) / "a.nc")
        assert signal.getsignal(signal.SIGTERM) is mine
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        os.kill(os.getpid(), signal.SIGTERM)
        assert seen == [signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, old)


def test_a_custom_handler_called_during_a_write_sees_its_signal(tmp_path):
    """A caller's own SIGTERM handler is called (not replaced) when the signal comes during a write."""
    seen = []
    old = signal.signal(signal.SIGTERM, lambda s, f: seen.append(s))
    try:
        write_text("x", tmp_path / "t.txt")

        def writer(tmp):
            os.kill(os.getpid(), signal.SIGTERM)
            Path(tmp).write_text("y")

        from fricxr.io._files import atomic_write

        atomic_write(tmp_path / "u.txt", writer)
    finally:
        signal.signal(signal.SIGTERM, old)
    assert seen == [signal.SIGTERM] and (tmp_path / "u.txt").read_text() == "y"


def test_an_interrupt_while_the_library_lock_is_held_waits_for_its_release(tmp_path):
    """SIGINT arriving while the netCDF library lock is held takes effect when it is released: the
    lock is free afterwards (a later write does not wait forever) and no temporary file is left."""
    from fricxr.io import _interrupts
    from fricxr.io.netcdf import _library_lock
    from fricxr.io._files import atomic_write

    lock = _library_lock()
    order = []

    def writer(tmp):
        with lock:
            os.kill(os.getpid(), signal.SIGINT)
            order.append("still in the lock")
        order.append("not reached")

    with pytest.raises(KeyboardInterrupt):
        atomic_write(tmp_path / "a.nc", writer)
    assert order == ["still in the lock"] and os.listdir(tmp_path) == []
    assert lock.acquire(blocking=False)
    lock.release()
    assert _interrupts.GUARD.depth == 0
    to_netcdf(_ds(), tmp_path / "b.nc")
    assert np.array_equal(open_dataset(tmp_path / "b.nc").mu.values, [1.0, 2.0])
