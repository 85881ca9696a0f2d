"""Progress of long work (an Exudyn run, a sweep, the report) on stderr, drawn by tqdm.

* On a terminal: a live tqdm bar; a bar opened while another is open is drawn below it (a
  sweep's cases under the sweep).
* In a Jupyter notebook: the notebook widget of :mod:`tqdm.auto`.
* Anywhere else (a CI log, a file, a pipe): a live bar would be a stream of carriage returns,
  so one plain line is written every ``log_interval_s`` seconds (5 s by default), indented
  under the bar it is nested in, and a closing line; work shorter than that writes nothing.
* ``quiet=True`` writes nothing at all.

``with Progress(total, "label") as bar: bar.update(done)`` with ``done`` in units of
``total`` (seconds of simulated time, cases, ...).
"""

from __future__ import annotations

import sys
import time

from tqdm import tqdm as _tqdm_terminal
from tqdm.auto import tqdm as _tqdm_auto

__all__ = ["Progress", "LOG_INTERVAL_S", "nested_progress_wanted"]

#: Seconds between two plain progress lines when stderr is not a terminal.
LOG_INTERVAL_S = 5.0

_open = []   # the Progress objects shown now, outermost first (for nesting)


def nested_progress_wanted() -> bool:
    """True while the innermost shown :class:`Progress` was opened with ``nested=True``: work
    run inside it (a sweep's case in this process) shows its own progress below it."""
    return bool(_open) and _open[-1].nested


def _in_notebook() -> bool:
    """True inside a Jupyter kernel (where tqdm.auto draws a widget)."""
    shell = sys.modules.get("IPython")
    if shell is None:
        return False
    try:
        ip = shell.get_ipython()
    except AttributeError:  # pragma: no cover - an unusual IPython
        return False
    return ip is not None and "IPKernelApp" in getattr(ip, "config", {})


class Progress:
    """Progress of one piece of work; see the module docstring for where it is drawn.

    Parameters
    ----------
    total : float
        Amount of work (e.g. simulated seconds, number of cases); 0 or None count as 1.
    label : str
        What is being done, shown before the bar.
    quiet : bool
        Show nothing.
    stream : file-like, optional
        Where to write (default ``sys.stderr``).
    min_interval_s : float
        Minimum time between two redraws of a live bar, s.
    log_interval_s : float, optional
        Time between two plain lines when ``stream`` is not a terminal, s (default
        :data:`LOG_INTERVAL_S`).
    clock : callable, optional
        Wall clock in s (default :func:`time.monotonic`); a test passes its own.
    nested : bool
        Work started inside this one shows its progress below it (see
        :func:`nested_progress_wanted`).
    """

    def __init__(self, total: float, label: str = "", quiet: bool = False, stream=None,
                 min_interval_s: float = 0.2, log_interval_s: float | None = None,
                 clock=None, nested: bool = False):
        self.total = float(total) if total else 1.0
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = not quiet
        self.nested = bool(nested)
        self.log_interval_s = float(LOG_INTERVAL_S if log_interval_s is None else log_interval_s)
        self._clock = clock or time.monotonic
        self._start = self._clock()
        self._last_line = self._start
        self._lines = 0
        self._done = 0.0
        self._closed = False
        self._bar = None
        self._depth = len(_open)
        if not self.enabled:
            return
        interactive = getattr(self.stream, "isatty", lambda: False)()
        notebook = self.stream in (sys.stderr, sys.stdout) and _in_notebook()
        if interactive or notebook:
            bar_class = _tqdm_auto if notebook else _tqdm_terminal
            self._bar = bar_class(total=self.total, desc=label, file=self.stream,
                                  leave=self._depth == 0, mininterval=min_interval_s,
                                  position=None if notebook else self._depth,
                                  dynamic_ncols=True, bar_format=_BAR_FORMAT)
        _open.append(self)

    def update(self, done: float, force: bool = False) -> None:
        """Move to ``done`` (in units of ``total``); ``force`` writes a line now."""
        if not self.enabled or self._closed:
            return
        done = min(max(float(done), 0.0), self.total)
        if self._bar is not None:
            self._bar.update(done - self._bar.n)
            if force:
                self._bar.refresh()
            self._done = done
            return
        self._done = done
        now = self._clock()
        if force or now - self._last_line >= self.log_interval_s:
            self._write_line(now)

    def _write_line(self, now: float) -> None:
        self._last_line = now
        self._lines += 1
        elapsed = now - self._start
        fraction = self._done / self.total
        left = elapsed * (1 - fraction) / fraction if fraction > 0 else float("nan")
        self.stream.write(f"{'  ' * self._depth}{self.label}: {100 * fraction:5.1f} % "
                          f"({self._done:g}/{self.total:g}), {elapsed:.1f} s elapsed, "
                          f"~{left:.1f} s left\n")
        self.stream.flush()

    def close(self, complete: bool = True) -> None:
        """Stop drawing; ``complete`` first moves the bar to its total."""
        if not self.enabled or self._closed:
            return
        if complete and self._bar is not None:
            self.update(self.total)
        self._closed = True
        if self in _open:
            _open.remove(self)
        if self._bar is not None:
            self._bar.close()
        elif self._lines:  # a log that said it started also says it ended
            elapsed = self._clock() - self._start
            state = "done" if complete else "stopped"
            self.stream.write(f"{'  ' * self._depth}{self.label}: {state} after "
                              f"{elapsed:.1f} s\n")
            self.stream.flush()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        self.close(complete=exc_type is None)
        return False


_BAR_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}]"
