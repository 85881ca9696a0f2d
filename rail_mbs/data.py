"""Where the shipped data files (``models/``, ``irregularity/``) are found.

In a source checkout (or an editable install) they sit beside the package; in a wheel they are
installed as ``rail_mbs/models`` and ``rail_mbs/irregularity``. Both layouts are searched.
"""

from __future__ import annotations

import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["data_dir", "load_toml", "tomllib"]

_PACKAGE_DIR = Path(__file__).resolve().parent


def data_dir(kind: str) -> Path:
    """Directory holding shipped data of ``kind`` (``"models"`` or ``"irregularity"``)."""
    for candidate in (_PACKAGE_DIR / kind, _PACKAGE_DIR.parent / kind):
        if candidate.is_dir() and any(candidate.glob("*.toml")):
            return candidate
    raise FileNotFoundError(f"rail_mbs data directory '{kind}' not found beside {_PACKAGE_DIR}")


def load_toml(path: Path, error_class=ValueError) -> dict:
    """Parse a TOML file; a syntax error, a file that is not UTF-8 or cannot be read becomes
    ``error_class`` naming the file."""
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise error_class(f"{path}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:   # random bytes, UTF-16, Latin-1 ...
        raise error_class(f"{path}: not UTF-8 text (byte {exc.start} is "
                          f"0x{exc.object[exc.start]:02x}); TOML files must be UTF-8") from None
    except OSError as exc:
        raise error_class(f"{path}: cannot read: {exc.strerror}") from None
