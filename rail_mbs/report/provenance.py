"""Where a run came from: the command, host and start time, package versions and the git
commit of the code."""

from __future__ import annotations

import os
import platform
import socket
import subprocess
import time
from importlib import metadata
from pathlib import Path

__all__ = ["package_versions", "git_state", "run_provenance"]


def package_versions() -> dict:
    """Python's and the installed packages' versions (None: not installed)."""
    out = {"python": platform.python_version()}
    for name in ("rail-mbs", "numpy", "scipy", "matplotlib", "exudyn", "distributed"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def git_state() -> dict:
    """The git commit of the package's checkout and whether tracked files are modified."""
    root = Path(__file__).resolve().parent.parent
    try:
        commit = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"],
                                capture_output=True, text=True, timeout=10)
        if commit.returncode != 0:
            return {"commit": None}
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                                "--untracked-files=no"], capture_output=True, text=True,
                               timeout=10)
        return {"commit": commit.stdout.strip(), "modified_files": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None}


def run_provenance(command: str = "", workers=None, dask_address=None) -> dict:
    """The run's provenance: the command, when and where it started, the package versions, the
    git state and the executor."""
    return {"command": command or "rail_mbs.report.build.reproduce()",
            "started": time.strftime("%Y-%m-%d %H:%M:%S %z"),
            "host": socket.gethostname(),
            "platform": f"{platform.system()} {platform.release()} {platform.machine()}, "
                        f"{os.cpu_count()} CPUs",
            "versions": package_versions(), "git": git_state(),
            "executor": {"workers": workers, "dask": dask_address}}
