"""Where sweep cases run: in this process, on a local process pool or on a Dask cluster.

:func:`open_executor` returns an :class:`ExecutorInfo` holding one
:class:`concurrent.futures.Executor`; pool workers use one BLAS thread each, leave Ctrl-C to the
parent and end when the parent ends (even by ``kill -9``).
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import os
import socket
import sys
import time
from dataclasses import dataclass

from ..errors import InputError, RunError
from .engines import one_line

__all__ = [
    "SerialExecutor",
    "ExecutorInfo",
    "available_cpus",
    "open_executor",
    "stop_executor",
]

# ------------------------------------------------------------------------------ executors
class SerialExecutor(cf.Executor):
    """Runs each submitted call at once, in this process (one worker, no pickling)."""

    def __init__(self):
        self._shutdown = False

    def submit(self, fn, /, *args, **kwargs):
        if self._shutdown:
            raise RuntimeError("cannot schedule new futures after shutdown")
        future = cf.Future()
        future.set_running_or_notify_cancel()
        try:
            future.set_result(fn(*args, **kwargs))
        except Exception as exc:  # noqa: BLE001 - KeyboardInterrupt propagates
            future.set_exception(exc)
        return future

    def shutdown(self, wait=True, *, cancel_futures=False):
        self._shutdown = True


def _worker_init(parent_pid: int | None = None) -> None:
    """Pool workers: one BLAS thread each (as Dask's nanny does), Ctrl-C left to the parent,
    which stops the pool itself, and no life after the parent's: a worker whose parent ends
    (even by ``kill -9``) ends too, so neither it nor the resource tracker it keeps open lingers.
    On Linux the kernel kills it (``PR_SET_PDEATHSIG``; the pool starts its workers from the
    thread that submits); everywhere a watcher thread checks the parent pid every second."""
    import signal
    import threading

    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent_pid is None:
        return
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # 1: PR_SET_PDEATHSIG
    if os.getppid() != parent_pid:  # the parent ended before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                     name="rail-mbs-parent-watch").start()


def _watch_parent(parent_pid: int) -> None:
    while True:
        time.sleep(1.0)
        if os.getppid() != parent_pid:  # re-parented: the sweep process is gone
            os._exit(1)


def available_cpus() -> int:
    """CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


@dataclass
class ExecutorInfo:
    executor: cf.Executor
    description: str
    slots: int              # how many cases run at once
    kind: str               # "serial", "pool", "dask"
    factory: object = None  # makes a fresh executor (local pools), see renew()

    def renew(self) -> None:
        """Replace a broken local pool by a fresh one (a worker process died)."""
        if self.factory is None:
            raise RunError(f"{self.description}: the executor broke and cannot be renewed")
        with contextlib.suppress(Exception):
            self.executor.shutdown(wait=False, cancel_futures=True)
        self.executor = self.factory()


@contextlib.contextmanager
def open_executor(workers: int | None = None, dask_address: str | None = None):
    """Yield an :class:`ExecutorInfo`: a Dask client's executor when ``dask_address`` is given
    (``tcp://host:8786``, or a ``distributed`` cluster object), one in-process worker for
    ``workers == 1``, else a spawned :class:`~concurrent.futures.ProcessPoolExecutor` with
    ``workers`` processes (default ``os.cpu_count()``)."""
    if dask_address is not None:
        try:
            from distributed import Client
        except ImportError:
            raise InputError("--dask needs the 'distributed' package: "
                             "pip install \"rail-mbs[cluster]\"") from None
        if isinstance(dask_address, str):
            _probe_dask(dask_address)
        try:
            client = Client(dask_address, timeout=f"{_DASK_TIMEOUT_S}s")
        except ValueError as exc:  # a malformed address: no scheme, port or host
            raise InputError(f"--dask {dask_address}: not a scheduler address "
                             f"({one_line(exc)}); give e.g. tcp://HOST:8786") from None
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, a garbled handshake
            raise RunError(f"cannot connect to the Dask scheduler at {dask_address}: "
                           f"{one_line(exc)}") from None
        try:
            threads = sum(client.nthreads().values()) or 1
            address = getattr(client.scheduler, "address", str(dask_address))
            yield ExecutorInfo(client.get_executor(pure=False),
                               f"Dask scheduler {address} ({threads} worker threads)",
                               threads, "dask")
        finally:
            client.close()
        return
    cpus = available_cpus()
    asked = int(workers or cpus)
    if asked < 1:
        raise InputError(f"--workers {asked}: must be at least 1")
    # More processes than CPUs only share them, each with its own copy of the model
    workers = min(asked, cpus)
    capped = f" (asked for {asked}; this machine has {cpus} CPUs)" if asked > workers else ""
    if workers == 1:
        yield ExecutorInfo(SerialExecutor(), f"1 worker (in-process){capped}", 1, "serial")
        return
    import multiprocessing

    def factory():
        return cf.ProcessPoolExecutor(max_workers=workers, initializer=_worker_init,
                                      initargs=(os.getpid(),),
                                      mp_context=multiprocessing.get_context("spawn"))

    info = ExecutorInfo(factory(), f"local process pool, {workers} workers{capped}", workers,
                        "pool", factory)
    try:
        yield info
    finally:
        info.executor.shutdown(wait=True, cancel_futures=True)


#: Seconds to wait for a Dask scheduler's first answer (and Client's connect timeout).
_DASK_TIMEOUT_S = 20


def _probe_dask(address: str) -> None:
    """Before Client: is a Dask endpoint listening at a ``tcp://`` address? A Dask listener
    speaks first (its handshake: an 8-byte little-endian frame length and a small msgpack
    message); a server that says nothing, or an 8-byte header that is not a small length
    (``HTTP/1.1``: 3 EiB), is not one. Without this Client can wait forever or try to allocate
    the garbage length. Other schemes (tls://, inproc://) go straight to Client."""
    text = address.strip()
    if "://" in text:
        scheme, _, rest = text.partition("://")
        if scheme != "tcp":
            return
    else:
        rest = text
    host, sep, port = rest.rstrip("/").rpartition(":")
    if not sep or not port.isdigit():
        return  # malformed: Client says so (an InputError above)
    host = host.strip("[]") or "127.0.0.1"
    deadline = time.monotonic() + _DASK_TIMEOUT_S  # connecting and the first bytes together
    try:
        with socket.create_connection((host, int(port)), timeout=_DASK_TIMEOUT_S) as conn:
            header = b""
            while len(header) < 8:
                conn.settimeout(max(deadline - time.monotonic(), 0.01))
                chunk = conn.recv(8 - len(header))
                if not chunk:
                    break
                header += chunk
    except socket.timeout:
        raise RunError(f"--dask {address}: no Dask scheduler there (the server sent nothing "
                       f"in {_DASK_TIMEOUT_S} s)") from None
    except OSError as exc:
        raise RunError(f"cannot connect to the Dask scheduler at {address}: "
                       f"{exc.strerror or exc}") from None
    if len(header) < 8 or not 0 < int.from_bytes(header, "little") < 1 << 20:
        raise RunError(f"--dask {address}: no Dask scheduler there (the server's first bytes "
                       f"{header[:8]!r} are not a Dask handshake)")


def stop_executor(info: ExecutorInfo) -> None:
    """After Ctrl-C: drop queued cases and stop running ones now."""
    executor = info.executor
    if info.kind == "pool":
        processes = list(getattr(executor, "_processes", {}).values())
        executor.shutdown(wait=False, cancel_futures=True)
        terminate = getattr(executor, "terminate_workers", None)  # Python >= 3.14
        if terminate is not None:
            terminate()
        else:
            for proc in processes:
                with contextlib.suppress(Exception):
                    proc.terminate()
    elif info.kind == "dask":
        executor.shutdown(wait=False)
