"""Where trials run: this process, a pool of local processes, or a Dask cluster.

Local worker processes die with the process that started them: each sets
``prctl(PR_SET_PDEATHSIG, SIGKILL)`` on Linux (so the kernel kills it the moment its parent
dies, even by SIGKILL), and elsewhere a daemon thread polls ``os.getppid()``. Dask worker
processes of a ``LocalCluster`` end with their parent through Dask's own nanny pipe.

A Dask scheduler is named by ``scheduler=`` or, when that is None, by the environment variable
``REPRO_SCHEDULER``: an address (``tcp://host:8786``) or ``local`` for a ``LocalCluster`` on
this machine (2 worker processes, 1 thread each). Clients and the local cluster are made once
per process and reused by later sweeps.
"""

from __future__ import annotations

import atexit
import concurrent.futures as cf
import ctypes
import logging
import os
import signal
import sys
import threading
import time
from typing import Any

#: seconds to wait for a Dask scheduler to answer (``$REPRO_SCHEDULER_TIMEOUT`` overrides).
CONNECT_TIMEOUT = 5.0
#: times Dask may lose a worker while it runs one trial before it gives the trial up
#: (``distributed.scheduler.allowed-failures``; set on the ``local`` cluster, a remote
#: scheduler uses its own setting, whose default is also 3).
ALLOWED_FAILURES = 3
#: worker processes and threads of ``REPRO_SCHEDULER=local``.
LOCAL_WORKERS, LOCAL_THREADS = 2, 1
#: seconds a sweep waits while its cluster has no worker at all before it gives up
NO_WORKERS_TIMEOUT = 300.0
ENV = "REPRO_SCHEDULER"

_PR_SET_PDEATHSIG = 1
_CLIENTS: dict[str, Any] = {}
_CLUSTERS: dict[str, Any] = {}


class SchedulerError(RuntimeError):
    """A Dask scheduler that cannot be used (one line)."""


# ------------------------------------------------------------------------------ local pool
def _die_with_parent(parent_pid: int) -> None:
    """Worker initializer: end this process when ``parent_pid`` is no longer its parent, and
    leave Ctrl-C to the parent (which stops the sweep and kills the pool), so that a terminal's
    SIGINT to the whole process group is not mistaken for a trial's own KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    armed = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent_pid:  # the parent died before the death signal was armed
        os._exit(1)
    if not armed:
        def watch() -> None:
            while os.getppid() == parent_pid:
                time.sleep(0.5)
            os._exit(1)

        threading.Thread(target=watch, name="repro-parent-watch", daemon=True).start()


def local_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A process pool whose workers die with this process."""
    return cf.ProcessPoolExecutor(max_workers=workers, initializer=_die_with_parent,
                                  initargs=(os.getpid(),))


def kill_pool(pool: cf.ProcessPoolExecutor) -> None:
    """Stop a pool at once: cancel what is queued and kill its worker processes."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.kill()
    for p in procs:
        p.join(timeout=5)


# ------------------------------------------------------------------------------ Dask
def resolve(scheduler: str | None, workers: int | None) -> str | None:
    """The Dask scheduler to use, or None for this process / local processes.

    An explicit ``scheduler`` wins; otherwise ``workers=1`` means serial in this process; then
    ``$REPRO_SCHEDULER``. ``"processes"`` (or an empty value) means local processes.
    """
    if scheduler is not None:
        if not isinstance(scheduler, str):
            raise TypeError(f"scheduler must be an address string, 'local' or 'processes', "
                            f"got {type(scheduler).__name__}")
        name, source = scheduler.strip(), "scheduler"
    elif workers == 1:
        return None
    else:
        name, source = os.environ.get(ENV, "").strip(), ENV
    if name in ("", "processes"):
        return None
    if name != "local" and "://" not in name and ":" not in name:
        raise SchedulerError(f"{source}={name!r}: not a Dask scheduler address (tcp://host:port) "
                             f"nor 'local' or 'processes'")
    return name


def client(address: str):
    """A ``distributed.Client`` for ``address`` (``local``: a LocalCluster), made once."""
    c = _CLIENTS.get(address)
    if c is not None and c.status == "running":
        return c
    try:
        import dask
        import distributed
    except ImportError:
        raise SchedulerError(f"scheduler {address!r}: the 'distributed' package is not "
                             f"installed (it is in environment.lock: make venv)") from None
    timeout = _timeout()
    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        if address == "local":
            with dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}):
                cluster = distributed.LocalCluster(
                    n_workers=LOCAL_WORKERS, threads_per_worker=LOCAL_THREADS, processes=True,
                    dashboard_address=":0", silence_logs=logging.ERROR)
            _CLUSTERS[address] = cluster
            c = distributed.Client(cluster, set_as_default=False)
            _say(f"started a local Dask cluster ({LOCAL_WORKERS} worker processes x "
                 f"{LOCAL_THREADS} thread, allowed-failures {ALLOWED_FAILURES}); dashboard: "
                 f"{_dashboard(c)}")
        else:
            c = distributed.Client(address, timeout=timeout, set_as_default=False)
            n = len(c.scheduler_info().get("workers", {}))
            _say(f"connected to the Dask scheduler {address} ({n} workers); dashboard: "
                 f"{_dashboard(c)}")
    except Exception as exc:
        text = str(exc).splitlines()[0] if str(exc) else ""
        what = ("cannot start a local cluster" if address == "local"
                else f"cannot connect within {timeout:g} s")
        raise SchedulerError(f"scheduler {address!r}: {what} ({type(exc).__name__}: {text})"
                             ) from None
    finally:
        quiet.setLevel(level)
    _CLIENTS[address] = c
    return c


def heal(c) -> None:
    """Bring a local cluster this process made back to :data:`LOCAL_WORKERS` workers.

    A worker process killed while its nanny is still starting it (a trial that kills every
    new worker at once) makes the nanny give up, and the cluster shrinks until it has no
    worker; the sweep would then wait forever."""
    try:
        address = c.scheduler.address
    except Exception:  # noqa: BLE001
        return
    for cluster in _CLUSTERS.values():
        try:
            if cluster.scheduler_address == address and len(cluster.workers) < LOCAL_WORKERS:
                cluster.scale(LOCAL_WORKERS)
        except Exception:  # noqa: BLE001 - a cluster closing: nothing to heal
            pass


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _dashboard(c) -> str:
    """The dashboard's address (and whether its plots can show), or why there is none."""
    try:
        served = "dashboard" in (c.scheduler_info().get("services") or {})
        link = c.dashboard_link if served else None
    except Exception:  # noqa: BLE001 - an old scheduler, or no dashboard
        link = None
    if not link:
        return "none (the scheduler serves no dashboard)"
    try:
        import bokeh  # noqa: F401
    except ImportError:
        return f"{link} (its plots need the bokeh package, which environment.lock leaves out)"
    return link


def _timeout() -> float:
    raw = os.environ.get("REPRO_SCHEDULER_TIMEOUT", "").strip()
    if not raw:
        return CONNECT_TIMEOUT
    try:
        t = float(raw)
    except ValueError:
        t = float("nan")
    if not 0 < t < float("inf"):
        raise SchedulerError(f"REPRO_SCHEDULER_TIMEOUT must be a number of seconds > 0, "
                             f"got {raw!r}")
    return t


def close_dask() -> None:
    """Close every client and local cluster this process made."""
    for c in list(_CLIENTS.values()):
        try:
            c.close()
        except Exception:  # noqa: BLE001 - closing at exit must not raise
            pass
    for cl in list(_CLUSTERS.values()):
        try:
            cl.close()
        except Exception:  # noqa: BLE001
            pass
    _CLIENTS.clear()
    _CLUSTERS.clear()


atexit.register(close_dask)
