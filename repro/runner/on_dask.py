"""Trials on a Dask cluster: throttled, kept with the scheduler, never blamed for a neighbour.

* At most as many trials are in flight as the cluster has threads, so a trial waits at the
  scheduler, not on a worker where another trial could kill it.
* A trial leaves its result with the scheduler (a ``distributed.Variable``, flagged by an
  ``Event``), not in a worker's memory: a worker that dies after the trial finished cannot
  lose the result, and a run Dask starts again after such a death finds it and returns at
  once, so a finished trial is never run again. The future is released as soon as it is read.
* A trial the scheduler gives up on (``KilledWorker`` after ``allowed-failures`` deaths) is
  reported as failed only if it was alone on the worker at every death it is blamed for (the
  scheduler's event log says which tasks each dead worker was processing); otherwise it is run
  once more alone, with nothing else in flight, before it is reported.
* A local cluster whose nannies gave up (a trial killing each new worker as it starts) is
  brought back to its size (:func:`repro.runner.workers.heal`); a cluster with no worker for
  :data:`repro.runner.workers.NO_WORKERS_TIMEOUT` seconds is one ``SchedulerError`` line.
"""

from __future__ import annotations

import asyncio
import time
import uuid
from typing import Any

from repro.runner import workers as W
from repro.runner.sweep import TrialResultError, _call_payload, _infra_failure


def _call_dask(payload: bytes, index: int, seed: int, store: bool, name: str, chash: str,
               var: str) -> None:
    """Run one trial on a Dask worker and leave its ``(rows, failure)`` with the scheduler
    (a ``distributed.Variable``), not in the worker's memory: a worker that dies after the
    trial finished cannot lose the result, and a run Dask starts again after such a death
    finds the result there and does not repeat the trial."""
    import cloudpickle
    import distributed

    done = distributed.Event(var)
    if done.is_set():
        return None  # finished before a worker death: its result is kept
    out = _call_payload(payload, index, seed, store, name, chash)
    distributed.Variable(var).set(cloudpickle.dumps(out))
    done.set()
    return None


def run_dask(client, trial, config, todo, seeds, args, finish) -> None:
    import cloudpickle
    import distributed

    payload = cloudpickle.dumps((trial, config))
    tag = uuid.uuid4().hex[:12]
    prefix = args[1].rsplit(".", 1)[-1]
    queue = list(todo)  # trials not yet submitted, in order
    alone: list[int] = []  # trials to run again alone (blamed for a death that was shared)
    tries: dict[int, int] = {}
    live: dict[Any, int] = {}  # future -> trial index
    pending = distributed.as_completed(loop=client.loop)  # holds no future once it is yielded

    def var(i: int) -> str:
        return f"repro-{tag}-{i}"

    def submit(i: int) -> None:
        tries[i] = tries.get(i, 0) + 1
        fut = client.submit(_call_dask, payload, i, seeds[i], *args, var(i), pure=False,
                            retries=0, key=f"{prefix}-{tag}-{i}-{tries[i]}")
        live[fut] = i
        pending.add(fut)

    def collect(i: int):
        v = distributed.Variable(var(i), client=client)
        try:
            return cloudpickle.loads(v.get(timeout=60))  # set before the task returned
        finally:
            forget(i)

    def forget(i: int) -> None:
        distributed.Variable(var(i), client=client).delete()
        distributed.Event(var(i), client=client).clear()

    ok = False
    try:
        while queue or alone or live:
            if queue:
                room = max(1, _threads(client)) - len(live)
                while queue and room > 0:
                    submit(queue.pop(0))
                    room -= 1
            elif alone and not live:  # nothing else in flight: a death now is its own
                submit(alone.pop(0))
            if not live:
                continue
            fut = _next_done(pending, client)
            i = live.pop(fut)
            try:
                if fut.status != "finished":
                    fut.result()  # raises the task's error
                rows, failure = collect(i)  # never gathered from a worker that may be gone
            except TrialResultError:
                raise
            except distributed.KilledWorker as exc:
                if tries[i] == 1 and not _sole_culprit(client, fut.key):
                    alone.append(i)  # perhaps it only ran beside the trial that killed it
                    fut.release()
                    continue
                rows, failure = None, _infra_failure(args, i, seeds[i], exc)
            except (Exception, asyncio.CancelledError) as exc:  # lost scheduler, ...
                rows, failure = None, _infra_failure(args, i, seeds[i], exc)
            fut.release()  # the scheduler forgets it: never recomputed after a death
            finish(i, rows, failure)
        ok = True
    finally:
        if not ok:
            client.cancel(list(live), force=True)
            for i in live.values():
                try:
                    forget(i)
                except Exception:  # noqa: BLE001 - best effort on the way out
                    pass


def _next_done(pending, client):
    """The next finished future; meanwhile, every 2 s, bring a local cluster back to its size
    (:func:`repro.runner.workers.heal`) and give up when the cluster has had no worker for
    :data:`repro.runner.workers.NO_WORKERS_TIMEOUT` seconds."""
    last, alone_since = time.monotonic(), None
    while not pending.has_ready():
        time.sleep(0.05)
        now = time.monotonic()
        if now - last < 2.0:
            continue
        last = now
        W.heal(client)
        if _threads(client) > 0:
            alone_since = None
            continue
        alone_since = alone_since or now
        if now - alone_since > W.NO_WORKERS_TIMEOUT:
            raise W.SchedulerError(f"scheduler {client.scheduler.address}: no worker for "
                                   f"{W.NO_WORKERS_TIMEOUT:g} s (they died or left); the "
                                   "trials that finished are kept")
    return next(pending)


def _threads(client) -> int:
    try:
        return sum(client.nthreads().values())
    except Exception:  # noqa: BLE001 - a scheduler that does not answer: one at a time
        return 1


def _sole_culprit(client, key: str) -> bool:
    """True when every worker death the scheduler counted against task ``key`` had ``key``
    as the only task on that worker (so it killed it); False when a death was shared or the
    scheduler's event log cannot tell."""
    try:
        events = client.get_events("all")
    except Exception:  # noqa: BLE001
        return False
    deaths = [set(msg.get("processing-tasks") or ()) for _, msg in events
              if isinstance(msg, dict) and msg.get("action") == "remove-worker"
              and not msg.get("expected") and key in set(msg.get("processing-tasks") or ())]
    return bool(deaths) and all(d == {key} for d in deaths)


