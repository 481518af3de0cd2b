"""Output that is never lost: atomic file writes and atomic replacement of a set of files.

Every file the project writes (vessel databases, benchmark tables and plots, training's
config.json and model.zip, the command line's outputs) goes through
:func:`write_atomic`: the bytes go to a temporary file in the target's directory, which
is then renamed over the target (``os.replace``, atomic on one file system), so a
reader sees the old file or the new one, never half of one.

A *set* of files (a benchmark's table, summaries and plots; a training run) is
written with :class:`atomic_directory`: everything goes into a fresh directory beside
the target, which is swapped in when the set is complete, so an interrupt at any
moment leaves the previous complete set or the new complete set, never new CSV
beside old plots. :func:`check_output_file` checks a single output file's location
before the work that produces it.

Files are created with mode ``0o666 & ~umask`` and directories with ``0o777 & ~umask``
(:func:`current_umask`), as ``open`` and ``mkdir`` would.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import stat
import tempfile
import threading
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from fnmatch import fnmatchcase
from pathlib import Path

__all__ = ["atomic_directory", "check_output_file", "current_umask", "write_atomic"]

_UMASK_LOCK = threading.Lock()


def current_umask() -> int:
    """The process's umask, read without changing it where the system allows.

    On Linux it is read from ``/proc/self/status``. Elsewhere it is read with
    ``os.umask``, which has to set a value to return the old one: it sets 0o077 (a
    stricter mask, never a laxer one, for any thread creating a file meanwhile) and
    restores the old one at once, under a lock. Read on every call: the umask may change.
    """
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    with _UMASK_LOCK:
        mask = os.umask(0o077)
        os.umask(mask)
    return mask


def write_atomic(path: Path | str, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename.

    Parameters
    ----------
    path
        The file to write; its directory is created if missing. The file gets mode
        ``0o666 & ~umask`` (the temporary file would be private otherwise).
    data
        The contents: bytes are written as they are, text in the locale's encoding.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as handle:
            handle.write(data)
        os.chmod(tmp, 0o666 & ~current_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


# --------------------------------------------------------------------------- checking locations

def _unusable(name: str, path: Path, reason: str) -> ValueError:
    return ValueError(f"{name} {path}: {reason}")


def _reason(error: OSError) -> str:
    """An OSError as a short phrase: 'Read-only file system', 'Permission denied', ..."""
    return error.strerror or type(error).__name__


def _writable_directory(name: str, path: Path, directory: Path) -> None:
    """Create ``directory`` (and its parents) if missing and prove that files can be created in it.

    The proof is a real temporary file, created and removed: permission bits say
    nothing for root, and read-only mounts or /proc refuse only when one tries.
    """
    for ancestor in (directory, *directory.parents):
        if ancestor.exists() or ancestor.is_symlink():
            if not ancestor.is_dir():
                raise _unusable(name, path, f"{ancestor} is a file, not a directory")
            break
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=directory, prefix=".ship-env-probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as error:
        raise _unusable(name, path, f"cannot write in {directory} ({_reason(error)})") from None


def check_output_file(path: Path | str, name: str = "path") -> Path:
    """Check, before any work, that :func:`write_atomic` can write the file ``path``.

    Its directory is created if missing and a temporary file is created there and
    removed; ``path`` itself must not exist or be a regular file (a symbolic link to
    one is followed).

    Parameters
    ----------
    path
        The output file.
    name
        The parameter the path came from, for the message (e.g. ``"--out"``).

    Returns
    -------
    Path
        ``path``, as a Path.

    Raises
    ------
    ValueError
        ``"{name} {path}: {reason}"`` when the file cannot be written there.
    """
    path = Path(path)
    if path.exists() and not path.is_file():
        kind = "a directory" if path.is_dir() else "not a regular file"
        raise _unusable(name, path, f"is {kind}; {name} takes a file to create or replace")
    _writable_directory(name, path, path.resolve().parent)
    if path.exists() and not os.access(path, os.W_OK):
        raise _unusable(name, path, "the file is read-only")
    return path


# --------------------------------------------------------------------------- signals

@contextmanager
def _signals_deferred(signums: Iterable[int] = (signal.SIGINT, getattr(signal, "SIGTERM", signal.SIGINT))
                      ) -> Iterator[None]:
    """Hold SIGINT and SIGTERM back for the duration; deliver them afterwards.

    While held, a signal only sets a flag; on exit the handlers in place before are
    restored and called for each signal that came (or, for one left at the system's
    default action, the signal is raised again). Only the main thread can change
    handlers; elsewhere Python delivers signals to the main thread anyway, so this is a
    no-op there.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []
    previous: dict[int, object] = {}
    for signum in dict.fromkeys(signums):
        handler = signal.getsignal(signum)
        if handler is None or handler is signal.SIG_IGN:  # not set from Python, or ignored: leave it
            continue
        previous[signum] = signal.signal(signum, lambda received, frame: pending.append(received))
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)  # type: ignore[arg-type]
        for signum in dict.fromkeys(pending):
            handler = previous[signum]
            if callable(handler):
                handler(signum, None)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(signum)


# --------------------------------------------------------------------------- a set of files

def _pid_alive(pid: int) -> bool:
    """True unless process ``pid`` certainly no longer exists (always True on Windows)."""
    if os.name == "nt":  # os.kill there would terminate the process
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # e.g. EPERM: it exists, as another user's
        return True
    return True


@contextmanager
def _locked(directory: Path) -> Iterator[None]:
    """An exclusive advisory lock on ``directory`` (flock on its descriptor), where supported."""
    try:
        import fcntl
    except ImportError:  # Windows
        yield
        return
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        yield
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
        except OSError:  # a file system without flock: go on unlocked
            pass
        yield
    finally:
        os.close(fd)  # releases the lock


def _fsync_directory(directory: Path) -> None:
    """Flush a directory's entries (the renames) to disk, where the system allows it."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    """Delete a file, link or directory tree, as far as possible (errors ignored)."""
    if path.is_symlink() or not path.is_dir():
        try:
            path.unlink(missing_ok=True)
        except OSError:
            pass
    else:
        shutil.rmtree(path, ignore_errors=True)


def _carry(source: Path, destination: Path) -> None:
    """Put ``source`` (not an output of the set) into the new directory: a hard link,
    else a copy; a directory tree likewise (copying preserves symbolic links)."""
    def link_or_copy(src: str, dst: str) -> None:
        try:
            os.link(src, dst, follow_symlinks=False)
        except OSError:
            shutil.copy2(src, dst, follow_symlinks=False)

    if source.is_dir() and not source.is_symlink():
        shutil.copytree(source, destination, symlinks=True, copy_function=link_or_copy)
    else:
        link_or_copy(str(source), str(destination))


class atomic_directory:
    """Replace the directory ``path`` as a whole by the set of files written in the context.

    Entering checks the location (before the work: a regular file, a directory that
    cannot be written, or a parent that cannot be created or written raise ValueError
    naming ``name``), tidies what an earlier crash may have left (below), and creates a
    fresh temporary directory beside ``path`` (same parent, so the same file system),
    ``.NAME.new-PID-XXXX``, which it yields. Write the whole set there. When the block
    ends normally the set is swapped in with two renames, ``path`` ->
    ``.NAME.old-PID-XXXX`` (aside) and the new directory -> ``path``, and the aside is
    deleted; when it ends with an exception (an interrupt included) the temporary
    directory is deleted and ``path`` is left as it was. So a reader, or the next run,
    finds the previous complete set or the new complete set, never a mix. SIGINT and
    SIGTERM are held back during the swap and the clean-up (delivered right after).

    Entries of an existing ``path`` that are not the set's (names matching none of
    ``owned``) are kept: they are hard-linked (or copied) into the new directory
    before the swap. With ``owned=None`` every entry is the set's. Entering refuses a
    ``path`` holding a directory that is not the set's (a directory of its own is
    what the outputs need; this also keeps a home or a project folder from being
    swapped), the current directory or one containing it, and a mount point.

    Recovery, on entering (under a lock on the parent, as the swap is): the only moment
    a crash (a kill, a power cut) can leave ``path`` missing is between the two
    renames. Then the aside ``.NAME.old-PID-XXXX`` and the new
    ``.NAME.new-PID-XXXX`` with the same PID-XXXX are both complete sets, and the new
    one is renamed to ``path`` (the finished run's results win; had the new one gone,
    the aside would be renamed back). An aside beside an existing ``path`` is a
    leftover of a crash during its deletion and is deleted; a ``.NAME.new-...`` whose
    process PID no longer runs is an abandoned temporary directory and is deleted too.

    Parameters
    ----------
    path
        The output directory (a symbolic link to one is followed: the directory it
        points to is replaced). Its parents are created if missing.
    owned
        Glob patterns (``fnmatch``, case-sensitive) of the names the set consists of,
        e.g. ``("results.csv", "summary.*", "*.png")``; None: the whole directory.
    name
        The parameter the path came from, for the messages (e.g. ``"--out"``).

    Examples
    --------
    >>> with atomic_directory(out, owned=("table.csv", "plot.png")) as tmp:  # doctest: +SKIP
    ...     write_atomic(tmp / "table.csv", text)
    ...     save_figure(tmp / "plot.png")
    """

    def __init__(self, path: Path | str, owned: Iterable[str] | None = None, name: str = "path") -> None:
        self.given = Path(path)
        self.owned = None if owned is None else tuple(owned)
        self.name = name
        self.path: Path | None = None  # the resolved target, set on entering
        self.tmp: Path | None = None

    # ------------------------------------------------------------------ entering
    def _owns(self, entry: str) -> bool:
        return self.owned is None or any(fnmatchcase(entry, pattern) for pattern in self.owned)

    def _check(self) -> Path:
        """The resolved target after the checks (ValueError naming the parameter)."""
        given, name = self.given, self.name
        path = Path(os.path.realpath(given))
        if path.exists() and not path.is_dir():
            raise _unusable(name, given, f"is an existing file; {name} takes a directory (a new one, or one "
                                         "this command wrote before)")
        cwd = Path.cwd().resolve()
        if path == cwd or path in cwd.parents:
            raise _unusable(name, given, f"is the current directory or contains it; the outputs replace {name} "
                                         "as a whole: give a directory of their own")
        if path.is_dir():
            if os.path.ismount(path):
                raise _unusable(name, given, "is a mount point and cannot be replaced; give a directory inside it")
            if not os.access(path, os.W_OK | os.X_OK, effective_ids=os.access in os.supports_effective_ids):
                raise _unusable(name, given, "the directory cannot be written (read-only)")
            # Files of others are kept (linked into the new set); a directory, a socket... is not.
            foreign = sorted(e.name for e in os.scandir(path) if not self._owns(e.name)
                             and not e.is_symlink() and not e.is_file(follow_symlinks=False))
            if foreign:
                raise _unusable(name, given, f"holds {foreign[0]!r}, which this command does not write and "
                                             f"cannot keep; the outputs replace {name} as a whole: give a "
                                             "directory of their own")
        _writable_directory(name, given, path.parent)
        parent = path.parent.stat()
        euid = os.geteuid() if hasattr(os, "geteuid") else 0
        if (path.is_dir() and parent.st_mode & stat.S_ISVTX and euid not in (0, parent.st_uid)
                and path.stat().st_uid != euid):
            raise _unusable(name, given, f"belongs to another user in {path.parent}, where only its owner "
                                         "may rename it")
        return path

    def _recover(self, path: Path) -> None:
        """Finish or undo what a crashed swap left beside ``path`` (see the class docstring)."""
        pattern = re.compile(rf"\.{re.escape(path.name)}\.(new|old)-(\d+)-(\w+)")
        found: dict[str, dict[str, Path]] = {"new": {}, "old": {}}
        for entry in os.scandir(path.parent):
            match = pattern.fullmatch(entry.name)
            if match and entry.is_dir(follow_symlinks=False):
                found[match[1]][f"{match[2]}-{match[3]}"] = Path(entry.path)
        for token, aside in sorted(found["old"].items(), key=lambda item: item[1].stat().st_mtime, reverse=True):
            if not path.exists():
                new = found["new"].pop(token, None)
                os.rename(new if new is not None else aside, path)
                if new is None:
                    continue
            _remove(aside)
        for token, new in found["new"].items():
            pid = int(token.split("-")[0])
            if pid != os.getpid() and not _pid_alive(pid):
                _remove(new)
        _fsync_directory(path.parent)

    def __enter__(self) -> Path:
        self.path = path = self._check()
        try:
            with _signals_deferred(), _locked(path.parent):
                self._recover(path)
                self.tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.new-{os.getpid()}-"))
                os.chmod(self.tmp, 0o777 & ~current_umask())
        except BaseException:  # an interrupt held back above arrives here: leave nothing behind
            if self.tmp is not None:
                _remove(self.tmp)
            raise
        return self.tmp

    # ------------------------------------------------------------------ leaving
    def _swap(self, path: Path, tmp: Path) -> None:
        """Keep the others' entries, then old -> aside, new -> path, delete the aside."""
        with _locked(path.parent):
            if not path.is_dir():
                os.rename(tmp, path)
                _fsync_directory(path.parent)
                return
            for entry in os.scandir(path):
                if not self._owns(entry.name) and not (tmp / entry.name).exists():
                    _carry(Path(entry.path), tmp / entry.name)
            aside = path.parent / tmp.name.replace(".new-", ".old-", 1)
            os.rename(path, aside)
            try:
                os.rename(tmp, path)
            except BaseException:
                os.rename(aside, path)
                raise
            _fsync_directory(path.parent)
            _remove(aside)

    def __exit__(self, kind, error, traceback) -> None:
        path, tmp = self.path, self.tmp
        assert path is not None and tmp is not None
        with _signals_deferred():
            if kind is not None:
                _remove(tmp)
                return
            try:
                self._swap(path, tmp)
            except OSError as failure:
                # The previous set is in place; the new one is complete: keep it, visibly.
                kept = path.parent / f"{path.name}.unswapped-{tmp.name.rsplit('-', 2)[-1]}"
                try:
                    os.rename(tmp, kept)
                except OSError:
                    kept = tmp
                raise OSError(f"could not replace {path} ({_reason(failure)}); "
                              f"the new outputs are in {kept}") from failure
