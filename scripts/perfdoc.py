"""Benchmark output into docs/performance.md: each script replaces its own marked section.

    from perfdoc import performance_section

    with performance_section(__file__, "Linear model: batched PEM against a Python loop"):
        main()

or ``record = performance_section(...)`` at the top of a script and ``record.finish()`` at its
end.

What the block prints goes to the terminal as before and, when the block ends without an error,
into docs/performance.md between the script's two markers (``<!-- begin benchmark_linear -->``
... ``<!-- end benchmark_linear -->``), under a line saying when, on what and under which load
it was measured: date (UTC), CPU cores and model, the 1-minute load average at the start and at
the end, Python, NumPy, SciPy and Exudyn versions, the rail_mbs version and commit. Numbers
measured on a shared machine are only comparable side by side, so the load is part of the
record. A section whose markers are missing is appended at the end of the file; the rest of the
file (prose, other scripts' sections) is left as it is.

Environment: ``RAIL_MBS_PERFORMANCE_MD`` names another file to write, ``-`` writes none.
"""

from __future__ import annotations

import contextlib
import datetime
import fcntl
import hashlib
import importlib.metadata
import io
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PERFORMANCE_MD = ROOT / "docs" / "performance.md"
HEADER = ("# Performance\n\n"
          "Each section below is written by the benchmark script it names "
          "(do not edit between the markers).\n")


def machine() -> str:
    """Cores and CPU model of this machine, e.g. ``2 cores (AMD EPYC 7B13)``."""
    model = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return f"{os.cpu_count()} cores ({model})"


def versions() -> str:
    """Python and the numeric packages the timings depend on (not imported: metadata only)."""
    parts = [f"Python {platform.python_version()}"]
    for name, label in (("numpy", "NumPy"), ("scipy", "SciPy"), ("exudyn", "Exudyn"),
                        ("rail-mbs", "rail_mbs")):
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            parts.append(f"{label} {importlib.metadata.version(name)}")
    return ", ".join(parts)


def commit(record: Path = PERFORMANCE_MD) -> str:
    """The checkout's commit, with ``+ local changes`` when the tree differs from it (the
    record itself aside: the benchmarks run one after the other write into it)."""
    def git(*args):
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True,
                              text=True).stdout.strip()
    try:
        head = git("rev-parse", "--short", "HEAD")
        path = Path(record).resolve()
        aside = [f":(top,exclude){path.relative_to(ROOT)}"] if path.is_relative_to(ROOT) else []
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", ":/", *aside)
    except OSError:
        return "unknown"
    return (head or "unknown") + (" + local changes" if dirty else "")


def replace_section(text: str, key: str, section: str) -> str:
    """``text`` with the part between ``key``'s markers replaced by ``section`` (or appended)."""
    begin, end = f"<!-- begin {key} -->", f"<!-- end {key} -->"
    block = f"{begin}\n{section.strip()}\n{end}"
    if begin in text and end in text.split(begin, 1)[1]:
        before, rest = text.split(begin, 1)
        return before + block + rest.split(end, 1)[1]
    return text.rstrip("\n") + "\n\n" + block + "\n"


class _Tee(io.TextIOBase):
    """Writes to the terminal and keeps a copy."""

    def __init__(self, stream):
        self.stream, self.copy = stream, io.StringIO()

    def write(self, s):
        self.copy.write(s)
        return self.stream.write(s)

    def flush(self):
        self.stream.flush()


def write_section(path: Path, key: str, section: str) -> None:
    """Replace ``key``'s section of ``path`` under a lock (benchmarks may finish together)."""
    lock = Path(tempfile.gettempdir()) / (
        "perfdoc-" + hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:12] + ".lock")
    with open(lock, "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        text = path.read_text(encoding="utf-8") if path.exists() else HEADER
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(replace_section(text, key, section), encoding="utf-8")
        tmp.replace(path)


class performance_section:
    """Print as usual; on success put what was printed into the script's section.

    ``script`` is the benchmark's ``__file__`` (its stem is the section key), ``title`` the
    section heading, ``notes`` what the numbers mean (targets), written after them. Use it as a
    ``with`` block, or call ``finish()`` at the end of a script that runs at module level.
    """

    def __init__(self, script: str, title: str, notes: str = ""):
        self.key, self.name, self.title, self.notes = (Path(script).stem, Path(script).name,
                                                       title, notes)
        self.start = datetime.datetime.now(datetime.timezone.utc)
        self.load_start = os.getloadavg()[0]
        self.stdout, self.tee = sys.stdout, _Tee(sys.stdout)
        sys.stdout = self.tee

    def __enter__(self):
        return self

    def __exit__(self, kind, value, traceback):
        if kind is None:
            self.finish()
        else:
            sys.stdout = self.stdout

    def finish(self) -> None:
        sys.stdout = self.stdout
        target = os.environ.get("RAIL_MBS_PERFORMANCE_MD", str(PERFORMANCE_MD))
        if target == "-":
            return
        command = " ".join(["python", f"scripts/{self.name}", *sys.argv[1:]])
        minutes = (datetime.datetime.now(datetime.timezone.utc) - self.start).total_seconds() / 60
        section = (f"## {self.title}\n\n"
                   f"`{command}` on {self.start:%Y-%m-%d %H:%M} UTC, {minutes:.1f} min; "
                   f"{machine()}, load average {self.load_start:.2f} at the start, "
                   f"{os.getloadavg()[0]:.2f} at the end; {versions()}; "
                   f"commit {commit(target)}.\n\n"
                   f"```text\n{self.tee.copy.getvalue().rstrip()}\n```\n")
        if self.notes:
            section += f"\n{self.notes.strip()}\n"
        write_section(Path(target), self.key, section)
        print(f"(written into {target}, section {self.key})", file=sys.stderr)


def best_of_interleaved(runs: dict, repeats: int) -> dict:
    """``{name: (result, cpu_s)}``: each callable of ``runs`` run ``repeats`` times, the
    variants interleaved (A, B, C, A, B, C, ...: a load that changes meanwhile hits them all),
    keeping for each its run of least CPU time (s)."""
    best = {}
    for _ in range(repeats):
        for name, run in runs.items():
            cpu = time.process_time()
            result = run()
            cpu = time.process_time() - cpu
            if name not in best or cpu < best[name][1]:
                best[name] = (result, cpu)
    return best
