"""Atomic output: every result file is written to a temporary file, then renamed into place,
so an interrupted run never leaves a half-written result. A failed write raises ``OSError``
naming the result file (not the temporary one); :func:`check_writable` proves an output folder
can be written before a run starts."""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image  # installed with matplotlib, which writes its PNGs through it

from .errors import InputError

_UMASK = os.umask(0)
os.umask(_UMASK)

__all__ = ["atomic_path", "write_json", "write_csv", "write_text", "save_figure", "save_npz",
           "check_writable", "remove_files", "json_default"]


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
