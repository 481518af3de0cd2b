"""Output that is never lost (ship_env.files and the command line's use of it).

An output set is replaced as a whole (atomic_directory: unit tests, a crash between
the swap's two renames and its recovery); a real SIGINT/SIGTERM sent to a running
``ship-env benchmark`` at stated moments (early, while it runs, while it writes) exits
130/143 with one line and leaves the previous set byte for byte; files honour the
umask; unwritable locations are refused before any work, as root (read-only bind
mount in a private mount namespace, /proc) and as a non-root user.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from agents.cli import main
from agents.cli.benchmark import OWNED as BENCHMARK_FILES
from ship_env import files
from ship_env.files import atomic_directory, check_output_file, current_umask, write_atomic


def _tree(path: Path) -> dict[str, bytes]:
    """name -> bytes of the files directly in ``path`` ({} if it does not exist)."""
    return {p.name: p.read_bytes() for p in sorted(path.iterdir())} if path.exists() else {}


def _beside(path: Path) -> list[str]:
    """What atomic_directory may leave beside ``path``: .NAME.new-*, .NAME.old-*, NAME.unswapped-*."""
    return sorted(p.name for p in path.parent.iterdir()
                  if p.name.startswith(f".{path.name}.") or p.name.startswith(f"{path.name}.unswapped-"))


def _previous_set(out: Path) -> dict[str, bytes]:
    """A complete earlier benchmark set in ``out`` (made-up contents) and someone's notes."""
    out.mkdir(parents=True)
    contents = {name: f"previous {name}\n".encode() for name in BENCHMARK_FILES} | {"notes.txt": b"mine\n"}
    for name, data in contents.items():
        (out / name).write_bytes(data)
    return contents


# --------------------------------------------------------------------------- atomic_directory

def test_atomic_directory_writes_a_new_set(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "out"  # parents are created
    with atomic_directory(out) as tmp:
        assert tmp.parent == out.parent and tmp.name.startswith(".out.new-") and not out.exists()
        write_atomic(tmp / "x.txt", "x")
    assert _tree(out) == {"x.txt": b"x"} and _beside(out) == []


def test_atomic_directory_replaces_the_set_as_a_whole_and_keeps_other_files(tmp_path: Path) -> None:
    out = tmp_path / "out"
    _previous_set(out)
    inode = (out / "notes.txt").stat().st_ino
    with atomic_directory(out, owned=BENCHMARK_FILES) as tmp:
        write_atomic(tmp / "results.csv", "new\n")
    # The old plots and summaries belong to the old set: gone; the notes are kept (the same file).
    assert _tree(out) == {"notes.txt": b"mine\n", "results.csv": b"new\n"}
    assert (out / "notes.txt").stat().st_ino == inode and _beside(out) == []


@pytest.mark.parametrize("error", [RuntimeError("boom"), KeyboardInterrupt()])
def test_atomic_directory_leaves_the_previous_set_on_error(tmp_path: Path, error: BaseException) -> None:
    out = tmp_path / "out"
    before = _previous_set(out)
    with pytest.raises(type(error)):
        with atomic_directory(out, owned=BENCHMARK_FILES) as tmp:
            write_atomic(tmp / "results.csv", "half of a new set")
            raise error
    assert _tree(out) == before and _beside(out) == []


def test_atomic_directory_follows_a_symlink(tmp_path: Path) -> None:
    real = tmp_path / "real"
    _previous_set(real)
    link = tmp_path / "link"
    link.symlink_to(real)
    with atomic_directory(link, owned=BENCHMARK_FILES) as tmp:
        write_atomic(tmp / "summary.md", "new")
    assert link.is_symlink() and _tree(real) == {"notes.txt": b"mine\n", "summary.md": b"new"}


@pytest.mark.parametrize("case, fragment", [
    ("file", "is an existing file"),
    ("under-file", "is a file, not a directory"),
    ("proc", "cannot write in /proc"),
    ("cwd", "is the current directory or contains it"),
    ("foreign-dir", "holds 'data'"),
    ("mount", "is a mount point"),
])
def test_atomic_directory_refuses_unusable_locations(tmp_path: Path, monkeypatch, case: str, fragment: str) -> None:
    (tmp_path / "file").write_text("x")
    (tmp_path / "out" / "data").mkdir(parents=True)
    path = {"file": tmp_path / "file", "under-file": tmp_path / "file" / "out", "proc": Path("/proc/ship-env-out"),
            "cwd": tmp_path, "foreign-dir": tmp_path / "out", "mount": Path("/proc")}[case]
    monkeypatch.chdir(tmp_path / "out" / "data" if case == "cwd" else tmp_path)
    with pytest.raises(ValueError, match=fragment) as error:
        with atomic_directory(path, owned=("x.txt",), name="--out"):
            pytest.fail("entered")
    assert str(error.value).startswith(f"--out {path}: ")


def _dead_pid() -> int:
    """The id of a process that has exited."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_recovery_after_a_crash_between_the_two_renames(tmp_path: Path) -> None:
    """The state a kill between 'old -> aside' and 'new -> target' leaves: no target, the
    aside and the new set with one token. The next run promotes the finished new set."""
    out = tmp_path / "out"
    token = f"{_dead_pid()}-abc123"
    aside, new = tmp_path / f".out.old-{token}", tmp_path / f".out.new-{token}"
    aside.mkdir()
    (aside / "results.csv").write_text("old")
    new.mkdir()
    (new / "results.csv").write_text("new")
    with atomic_directory(out, owned=BENCHMARK_FILES) as tmp:
        assert _tree(out) == {"results.csv": b"new"}  # recovered on entering, before any work
        write_atomic(tmp / "results.csv", "newer")
    assert _tree(out) == {"results.csv": b"newer"} and _beside(out) == []


def test_recovery_restores_an_aside_and_tidies_leftovers(tmp_path: Path) -> None:
    out = tmp_path / "out"
    dead = _dead_pid()
    (tmp_path / f".out.old-{dead}-aaa").mkdir()  # the only copy: restored
    (tmp_path / f".out.old-{dead}-aaa" / "results.csv").write_text("old")
    (tmp_path / f".out.new-{dead}-bbb").mkdir()  # abandoned by a dead process: removed
    alive = tmp_path / f".out.new-{os.getppid()}-ccc"  # a live process's: kept
    alive.mkdir()
    with atomic_directory(out) as tmp:
        assert _tree(out) == {"results.csv": b"old"}
        assert _beside(out) == sorted([alive.name, tmp.name])
    (tmp_path / f".out.old-{dead}-ddd").mkdir()  # beside an existing target: a leftover, removed
    with atomic_directory(out):
        pass
    assert _beside(out) == [alive.name]


def test_a_failed_swap_keeps_both_sets(tmp_path: Path, monkeypatch) -> None:
    """If 'new -> target' fails after 'old -> aside', the old set goes back and the new one is kept."""
    out = tmp_path / "out"
    before = _previous_set(out)
    real_rename, calls = os.rename, []

    def rename(src, dst):
        calls.append((Path(src).name, Path(dst).name))
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return real_rename(src, dst)

    with pytest.raises(OSError, match="could not replace .* the new outputs are in .*out.unswapped-"):
        with atomic_directory(out, owned=BENCHMARK_FILES) as tmp:
            write_atomic(tmp / "results.csv", "new")
            monkeypatch.setattr(files.os, "rename", rename)
    monkeypatch.undo()
    assert _tree(out) == before
    [kept] = [p for p in tmp_path.iterdir() if p.name.startswith("out.unswapped-")]
    assert (kept / "results.csv").read_text() == "new"


def test_check_output_file(tmp_path: Path) -> None:
    assert check_output_file(tmp_path / "new" / "m.npz", "--out") == tmp_path / "new" / "m.npz"
    (tmp_path / "file").write_text("x")
    for path, fragment in [(tmp_path, "is a directory"), (tmp_path / "file" / "m.npz", "is a file, not a directory"),
                           (Path("/proc/m.npz"), "cannot write in /proc")]:
        with pytest.raises(ValueError, match=fragment):
            check_output_file(path, "--out")


# --------------------------------------------------------------------------- umask

@pytest.mark.parametrize("umask, file_mode, dir_mode", [(0o022, 0o644, 0o755), (0o077, 0o600, 0o700)],
                         ids=["umask022", "umask077"])
def test_files_honour_the_umask(tmp_path: Path, child_env, umask: int, file_mode: int, dir_mode: int) -> None:
    """In a child with that umask: predictability --out (a set), export-model (a file), write_atomic."""
    script = (
        "import os, sys\n"
        "from agents.cli import main\n"
        "from ship_env.files import current_umask, write_atomic\n"
        f"assert current_umask() == {umask:#o}, oct(current_umask())\n"
        "out = sys.argv[1]\n"
        "write_atomic(out + '/plain.txt', 'x')\n"
        "assert main(['predictability', '--records', '1', '--duration', '10', '--horizon', '1', '--json',"
        " '--out', out + '/set']) == 0\n"
        "assert main(['export-model', '--json', '--out', out + '/m.npz']) == 0\n"
    )
    proc = subprocess.run([sys.executable, "-c", script, str(tmp_path)], env=child_env, capture_output=True,
                          text=True, preexec_fn=lambda: os.umask(umask), timeout=120)
    assert proc.returncode == 0, proc.stderr
    modes = {p.relative_to(tmp_path).as_posix(): stat.S_IMODE(p.stat().st_mode) for p in tmp_path.rglob("*")}
    assert modes == {"plain.txt": file_mode, "m.npz": file_mode, "set": dir_mode,
                     "set/predictability.json": file_mode, "set/predictability.md": file_mode,
                     "set/predictability.png": file_mode}


def test_current_umask_leaves_the_umask_alone() -> None:
    old = os.umask(0o027)
    try:
        assert current_umask() == 0o027 and current_umask() == 0o027
    finally:
        os.umask(old)


# --------------------------------------------------------------------------- interrupts (real signals)

#: A benchmark of about 2 s here: the temp dir appears after the imports (~1 s), results.csv
#: after the episodes (~1 s more), then three plots (~0.4 s).
BENCH = ["benchmark", "--sea-states", "4,5", "--episodes", "30", "--agents", "immediate,predictive", "--slots", "30"]


def _start(out: Path, env: dict[str, str]) -> subprocess.Popen:
    # SIGINT at its default in the child even if this process ignores it (a background job).
    return subprocess.Popen([sys.executable, "-m", "agents.cli", *BENCH, "--out", str(out)], env=env,
                            cwd=out.parent, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _temp_dir(out: Path) -> Path | None:
    found = [p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.new-")]
    return found[0] if found else None


def _wait(condition, proc: subprocess.Popen, timeout: float = 60.0):
    """Poll ``condition()`` every millisecond until it is truthy; fail if the child ends first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        assert proc.poll() is None, f"the benchmark ended before the moment came: {proc.communicate()}"
        time.sleep(0.001)
    proc.kill()
    pytest.fail("timed out waiting for the moment")


def _listing(tmp: Path) -> set[str]:
    try:
        return set(os.listdir(tmp))
    except FileNotFoundError:
        return set()


@pytest.mark.parametrize("moment, previous, signum", [
    ("early", True, signal.SIGINT),
    ("running", True, signal.SIGINT),
    ("writing", True, signal.SIGINT),
    ("writing", False, signal.SIGINT),
    ("writing", True, signal.SIGTERM),
], ids=["early-SIGINT", "running-SIGINT", "writing-SIGINT", "writing-SIGINT-first-run", "writing-SIGTERM"])
def test_a_signal_leaves_the_previous_set(tmp_path: Path, child_env, moment: str, previous: bool,
                                          signum: int) -> None:
    out = tmp_path / "out"
    before = _previous_set(out) if previous else {}
    proc = _start(out, {**child_env, "OPENBLAS_NUM_THREADS": "1"})
    # The moment, with evidence that the child is at it when the signal goes.
    if moment == "early":  # importing and parsing: no temp dir yet
        time.sleep(0.2)
        assert proc.poll() is None and _temp_dir(out) is None
    elif moment == "running":  # the temp dir is there, the episodes are not done
        tmp = _wait(lambda: _temp_dir(out), proc)
        time.sleep(0.1)
        assert proc.poll() is None and _listing(tmp) == set()
    else:  # results.csv written into the temp dir, the last plot not yet
        tmp = _wait(lambda: _temp_dir(out), proc)
        _wait(lambda: "results.csv" in _listing(tmp), proc)
        assert "example_timeline.png" not in _listing(tmp)
    proc.send_signal(signum)
    stdout, stderr = proc.communicate(timeout=60)
    word = "interrupted" if signum == signal.SIGINT else "terminated"
    assert (proc.returncode, stderr, stdout) == (128 + signum, f"ship-env: {word}\n", "")
    assert _tree(out) == before  # byte for byte; nothing at all when there was no previous set
    assert _beside(out) == []


def test_an_uninterrupted_run_replaces_the_set(tmp_path: Path, capsys) -> None:
    """The control for the test above: a full run swaps in the whole new set (here without
    plots, so the previous set's plots must go), keeping the notes."""
    out = tmp_path / "out"
    before = _previous_set(out)
    assert main(["benchmark", "--sea-states", "5", "--episodes", "3", "--agents", "immediate", "--no-plots",
                 "--out", str(out)]) == 0
    after = _tree(out)
    assert set(after) == {"results.csv", "summary.md", "summary.json", "notes.txt"}
    assert after["notes.txt"] == before["notes.txt"] and after["results.csv"] != before["results.csv"]
    assert f"wrote {out / 'results.csv'}" in capsys.readouterr().out and _beside(out) == []


# --------------------------------------------------------------------------- unwritable as root and as a user

_CHECKS = (
    "import json, sys\n"
    "from agents.cli import main\n"
    "d = sys.argv[1]\n"
    "codes = [main(['benchmark', '--out', d + '/new']), main(['benchmark', '--out', d]),\n"
    "         main(['export-model', '--out', d + '/m.npz']), main(['train', '--algo', 'ppo', '--out', d + '/run'])]\n"
    "print(json.dumps(codes))\n"
)


def _assert_refused(proc: subprocess.CompletedProcess, directory: Path, reasons: tuple[str, ...]) -> None:
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == [2, 2, 2, 2]
    lines = proc.stderr.splitlines()
    assert len(lines) == 4 and "Traceback" not in proc.stderr
    for line, option in zip(lines, ["--out", "--out", "--out", "--out"]):
        assert line.startswith(f"ship-env: error: {option} {directory}") and any(r in line for r in reasons), line
    assert sorted(os.listdir(directory)) == ["keep.txt"]


def test_read_only_mount_is_refused_before_work(tmp_path: Path, child_env) -> None:
    """As root, permission bits do not stop writes: a read-only bind mount does. It is made
    in a private mount namespace (unshare), so it vanishes with the child."""
    if shutil.which("unshare") is None or os.geteuid() != 0:
        pytest.skip("needs unshare and root for a private read-only bind mount")
    directory = tmp_path / "ro"
    directory.mkdir()
    (directory / "keep.txt").write_text("x")
    probe = subprocess.run(["unshare", "--mount", "--propagation", "private", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(f"unshare --mount is not allowed here: {probe.stderr.decode().strip()}")
    shell = ('mount --bind "$1" "$1" && mount -o remount,bind,ro "$1" && exec "$2" -c "$3" "$1"')
    proc = subprocess.run(["unshare", "--mount", "--propagation", "private", "sh", "-c", shell, "sh",
                           str(directory), sys.executable, _CHECKS], env=child_env, capture_output=True, text=True,
                          timeout=120)
    _assert_refused(proc, directory, ("Read-only file system", "mount point", "cannot be written"))


def test_unwritable_directory_is_refused_for_a_user(tmp_path: Path, child_env) -> None:
    """A directory without write permission, for a user without root's override: as a
    non-root tester directly; as root through setpriv as uid 65534 keeping only the right
    to read and search (CAP_DAC_READ_SEARCH: the interpreter may be under /root)."""
    directory = tmp_path / "locked"
    directory.mkdir()
    (directory / "keep.txt").write_text("x")
    directory.chmod(0o555)
    try:
        if os.geteuid() != 0:
            command = [sys.executable, "-c", _CHECKS, str(directory)]
        elif shutil.which("setpriv"):
            command = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups",
                       "--inh-caps=+dac_read_search", "--ambient-caps=+dac_read_search",
                       sys.executable, "-c", _CHECKS, str(directory)]
        else:
            pytest.skip("running as root without setpriv: permission bits cannot be tested")
        proc = subprocess.run(command, env={**child_env, "HOME": str(tmp_path)}, capture_output=True, text=True,
                              timeout=120)
        if "Operation not permitted" in proc.stderr and "setpriv" in proc.stderr:
            pytest.skip(f"setpriv cannot drop to a user here: {proc.stderr.strip()}")
        _assert_refused(proc, directory, ("Permission denied", "cannot be written"))
    finally:
        directory.chmod(0o755)
