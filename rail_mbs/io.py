"""Atomic output: every result file is written to a temporary file, then renamed into place,
so an interrupted run never leaves a half-written result. A failed write raises ``OSError``
naming the result file (not the temporary one); :func:`check_writable` proves an output folder
can be written before a run starts.

The folder rule (:class:`ResultFolder`), for every command that writes a folder: one writer at a
time holds the folder's lock (:func:`folder_lock`, the same lock a sweep holds); the command
writes every file of its result into a staging folder beside the target, and only when all of
them are written are they swapped in: the target's files the command owns that this result
does not write (an earlier run's) are removed, its marker file (the one that says a result is
there, e.g. ``summary.json``) first, and the new files renamed in, the marker last. The folder's
other files (not the tool's) stay. A failure while writing (disk full) leaves the previous state
untouched; Ctrl-C while the result is written finishes the writing (:func:`interrupts_deferred`).
"""

from __future__ import annotations

import contextlib
import fnmatch
import io
import json
import os
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from PIL import Image  # installed with matplotlib, which writes its PNGs through it

from .errors import InputError, RunError, RunInterrupted

_UMASK = os.umask(0)
os.umask(_UMASK)

__all__ = ["atomic_path", "write_json", "write_csv", "write_text", "save_figure", "save_npz",
           "check_writable", "remove_files", "json_default", "LOCK_NAME", "folder_lock",
           "interrupts_deferred", "ResultFolder"]


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path in the target's directory; rename it to ``path`` on success."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix or path.suffix or ".tmp",
                                   dir=path.parent)
    except OSError as exc:
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; results are ordinary files
        os.replace(tmp, path)
    except OSError as exc:   # e.g. disk full: name the result, not the temporary file
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def write_text(path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically; returns the path."""
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json(path, obj) -> Path:
    """Write ``obj`` as indented JSON atomically (numpy scalars and arrays allowed)."""
    return write_text(path, json.dumps(obj, indent=2, default=json_default) + "\n")


def json_default(obj):
    """``json.dumps(default=...)``: numpy scalars and arrays as plain numbers and lists."""
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def write_csv(path, header, columns, fmt: str = "%.10g") -> Path:
    """Write equal-length ``columns`` under a comma-separated ``header`` (list of names)."""
    data = np.column_stack([np.asarray(c, dtype=float) for c in columns])
    with atomic_path(path) as tmp:
        np.savetxt(tmp, data, delimiter=",", header=",".join(header), comments="", fmt=fmt)
    return Path(path)


def save_figure(fig, path, dpi: int = 120, palette: bool = False) -> Path:
    """Save a matplotlib figure atomically (PNG) and close it.

    ``palette=True`` stores it with a 256-colour palette: line plots look the same and take
    about a third of the bytes (for pages that embed many figures).
    """
    import matplotlib.pyplot as plt

    with atomic_path(path, suffix=".png") as tmp:
        if palette:
            buffer = io.BytesIO()
            fig.savefig(buffer, dpi=dpi, bbox_inches="tight", format="png")
            buffer.seek(0)
            with Image.open(buffer) as image:
                image.convert("RGB").quantize(256).save(tmp, format="png", optimize=True)
        else:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format="png")
    plt.close(fig)
    return Path(path)


def save_npz(path, compressed: bool = False, **arrays) -> Path:
    """Save named arrays to an ``.npz`` file atomically (zip-deflated if ``compressed``)."""
    with atomic_path(path, suffix=".npz") as tmp:
        (np.savez_compressed if compressed else np.savez)(tmp, **arrays)
    return Path(path)


def check_writable(directory, option: str = "--out") -> Path:
    """Prove a file can be written in ``directory`` (write and remove a probe file there).

    Folders created for the probe are removed again.

    Called before a run starts, so an unwritable output folder is found before any work and
    no computed result is lost.

    Raises
    ------
    InputError
        Naming ``option``, the folder and the reason (empty name, permission, not a folder).
    """
    text = str(directory)
    if not text.strip():
        raise InputError(f"{option} is empty: give an output directory")
    path = Path(text).expanduser()
    created = []   # folders made for the probe are removed again: a run that then fails on
    missing = path  # bad input leaves nothing behind
    while not missing.exists() and missing != missing.parent:
        created.append(missing)
        missing = missing.parent
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-check.", dir=path)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise InputError(f"{option} {text}: cannot write there: {exc.strerror or exc}") from None
    finally:
        for folder in created:
            with contextlib.suppress(OSError):
                folder.rmdir()
    return path


def remove_files(directory, names) -> list[str]:
    """Remove the files ``names`` from ``directory`` where they exist; returns those removed."""
    removed = []
    for name in names:
        try:
            (Path(directory) / name).unlink()
        except FileNotFoundError:
            continue
        removed.append(name)
    return removed



#: The lock file every folder writer holds while it writes (a sweep, simulate, psd, ...).
LOCK_NAME = ".sweep.lock"


@contextlib.contextmanager
def folder_lock(out_dir, kind: str = "sweep"):
    """Hold an exclusive OS lock on ``out_dir/`` :data:`LOCK_NAME` while a command writes there.

    The kernel drops it when the process ends, however it ends, so a crashed run leaves no
    stale lock; the file says who holds it (kind, pid, host, start, command) and is removed
    when the writer finishes (a second writer then locks the file at the path). Without
    ``fcntl`` (Windows), no lock. ``out_dir`` None: no folder, no lock.

    Raises
    ------
    RunError
        Another process holds the folder, naming what it is.
    """
    if out_dir is None:
        yield
        return
    try:
        import fcntl
    except ImportError:  # pragma: no cover
        yield
        return
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / LOCK_NAME
    while True:
        handle = open(path, "a+", encoding="utf-8")
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            try:
                holder = json.loads(handle.read() or "{}")
            except ValueError:
                holder = {}
            handle.close()
            who = (f"pid {holder.get('pid', '?')} on {holder.get('host', '?')}, started "
                   f"{holder.get('started', '?')}: {holder.get('command', '?')}")
            raise RunError(f"{out_dir} is in use by another {holder.get('kind', 'sweep')} "
                           f"({who}); wait for it to finish or give another output "
                           "folder") from None
        try:   # the writer before removed the file on release: lock the one at the path
            if os.fstat(handle.fileno()).st_ino == os.stat(path).st_ino:
                break
        except FileNotFoundError:
            pass
        handle.close()
    try:
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"kind": kind, "pid": os.getpid(),
                                 "host": socket.gethostname(),
                                 "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
                                 "command": " ".join(sys.argv)}) + "\n")
        handle.flush()
        yield
    finally:
        with contextlib.suppress(OSError):   # removed while held: the folder keeps no trace
            path.unlink()
        handle.close()  # releases the lock


class interrupts_deferred:
    """While results are written (main thread only): Ctrl-C (and SIGTERM, which the CLI turns
    into it) is noted, not raised, so the writing finishes; on leaving, a noted interrupt is
    raised as ``KeyboardInterrupt`` with ``message``. Truthy once one was noted."""

    def __init__(self, message: str = "interrupted while writing; the result was written whole"):
        self.message = message
        self.received = False
        self._previous = None

    def _note(self, signum, frame):
        self.received = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread() \
                and callable(signal.getsignal(signal.SIGINT)):
            self._previous = signal.signal(signal.SIGINT, self._note)
        return self

    def __bool__(self):
        return self.received

    def __exit__(self, kind, exc, tb):
        previous, self._previous = self._previous, None
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        if self.received and kind is None:
            if getattr(previous, "__func__", None) is interrupts_deferred._note:
                previous(signal.SIGINT, None)   # an outer writing block raises it at its end
            else:
                raise RunInterrupted(message=self.message)
        return False


class ResultFolder:
    """A command's output folder, written whole (the folder rule of this module).

    Use as a context manager: it locks ``target`` and makes the staging folder
    :attr:`staging` beside it; the command writes its result there and calls :meth:`commit`,
    which swaps it in. Leaving without :meth:`commit` (bad input, a failed write) removes the
    staging folder and leaves ``target`` as it was.

    Parameters
    ----------
    target : path
        The output folder (``--out``).
    owned : sequence of str
        Names or glob patterns of the files the command writes there: those of an earlier
        result that this one does not write are removed on :meth:`commit`; other files stay.
    marker : str, optional
        The file that says a result is there (removed first, renamed in last).
    kind : str
        What holds the lock, for the message of a second writer ("simulate", "psd", ...).
    """

    def __init__(self, target, owned=(), marker: str | None = None, kind: str = "run"):
        self.target = Path(target).expanduser()
        self.owned = tuple(owned)
        self.marker = marker
        self.kind = kind
        self.staging = None
        self._lock = None
        self.written = ()

    def __enter__(self):
        self._created = not self.target.exists()   # removed again if nothing is written
        self._lock = folder_lock(self.target, self.kind)
        self._lock.__enter__()
        try:
            where = self.target.resolve()
            self.staging = Path(tempfile.mkdtemp(prefix=f".{where.name}.staging-",
                                                 dir=where.parent))
        except OSError as exc:
            self._lock.__exit__(None, None, None)
            raise OSError(exc.errno, exc.strerror or str(exc), str(self.target)) from exc
        return self

    def __exit__(self, kind, exc, tb):
        try:
            if self.staging is not None:
                shutil.rmtree(self.staging, ignore_errors=True)
        finally:
            self._lock.__exit__(kind, exc, tb)
        if self._created and not self.written:   # a run refused or failed before writing
            with contextlib.suppress(OSError):
                self.target.rmdir()
        if isinstance(exc, OSError) and exc.filename and self.staging is not None \
                and Path(exc.filename).parent == self.staging:
            # name the result file, not its staging copy; the target is as it was
            name = str(self.target / Path(exc.filename).name)
            raise OSError(exc.errno, exc.strerror or str(exc), name) from exc
        return False

    def path(self, name: str) -> Path:
        """Where to write the result file ``name`` (in the staging folder)."""
        return self.staging / name

    def owns(self, name: str) -> bool:
        """True when ``name`` is one of the command's files (:attr:`owned`)."""
        return any(fnmatch.fnmatchcase(name, pattern) for pattern in self.owned)

    def commit(self) -> list[str]:
        """Swap the staged result in (Ctrl-C deferred while it runs); returns its files."""
        new = sorted((p.name for p in self.staging.iterdir()),
                     key=lambda name: name == self.marker)     # the marker last
        with interrupts_deferred():
            stale = [p.name for p in self.target.iterdir() if p.is_file()
                     and self.owns(p.name) and p.name not in new]
            if self.marker is not None:
                remove_files(self.target, [self.marker])
            remove_files(self.target, stale)
            for name in new:
                src, dst = self.staging / name, self.target / name
                if src.is_dir():     # a folder of the result (e.g. figures) is replaced whole
                    if dst.is_dir():
                        shutil.rmtree(dst)
                    elif dst.exists():
                        dst.unlink()
                os.replace(src, dst)
        self.written = tuple(new)
        return list(new)

