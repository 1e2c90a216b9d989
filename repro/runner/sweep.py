"""Run ``trial(config, seed)`` over seeds: seeded, parallel, resumable, never mixing sweeps."""

from __future__ import annotations

import asyncio
import concurrent.futures as cf
import functools
import math
import os
import traceback
import uuid
from collections.abc import Callable, Iterable
from contextlib import nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from repro.progress import progress as tqdm
from repro.runner import workers as W
from repro.runner.keys import _count, config_hash, trial_name, trial_seeds
from repro.runner.store import RESERVED, ResultsStore, SweepKey, locked, storable

#: default seconds a sweep waits for another sweep on the same ``out`` to finish.
LOCK_TIMEOUT = 600.0


def scaled(n: int) -> int:
    """Trial count ``n`` times the whole number in ``REPRO_SCALE`` (default 1)."""
    raw = os.environ.get("REPRO_SCALE", "1")
    try:
        k = int(raw)
    except ValueError:
        raise ValueError(f"REPRO_SCALE must be a whole number >= 1, got {raw!r}") from None
    if k < 1:
        raise ValueError(f"REPRO_SCALE must be a whole number >= 1, got {raw!r}")
    return n * k


class TrialResultError(TypeError):
    """A trial returned something that is not a dict or list of dicts of storable values."""


@dataclass(frozen=True)
class TrialFailure:
    """A trial that raised: where (function, config, trial index, seed) and what."""

    trial_fn: str
    config_hash: str
    trial: int
    seed: int
    error: str
    message: str
    traceback: str = ""

    def __str__(self) -> str:
        msg = self.message.splitlines()[0] if self.message else ""
        msg = msg if len(msg) <= 200 else msg[:197] + "..."
        return f"trial {self.trial} (seed {self.seed}): {self.error}: {msg}"


class SweepError(RuntimeError):
    """Some trials of a sweep raised; the others finished and are kept.

    Attributes
    ----------
    failures : list of :class:`TrialFailure` (with tracebacks).
    results : DataFrame of the rows of the trials that finished (also on disk with ``out``).
    """

    def __init__(self, failures: list[TrialFailure], n_trials: int, results: pd.DataFrame,
                 out: str | Path | None = None):
        self.failures, self.n_trials, self.results, self.out = failures, n_trials, results, out
        names = sorted({f.trial_fn for f in failures})
        kept = f"kept in {out}" if out is not None else "in .results"
        shown = "; ".join(str(f) for f in failures[:10])
        more = f"; and {len(failures) - 10} more" if len(failures) > 10 else ""
        super().__init__(f"{len(failures)} of {n_trials} trials of {', '.join(names)} failed "
                         f"(the finished trials' rows are {kept}): {shown}{more}")


def _rows(result: Any, index: int, seed: int, store: bool) -> list[dict]:
    rows = result if isinstance(result, list) else [result]
    out = []
    for r in rows:
        if not isinstance(r, dict):
            raise TrialResultError(f"trial {index} (seed {seed}) must return a dict or a list "
                                   f"of dicts, got {type(r).__name__}")
        for c in r:
            if not isinstance(c, str):
                raise TrialResultError(f"trial {index} (seed {seed}): column names must be "
                                       f"strings, got {c!r}")
            if c in RESERVED:
                raise TrialResultError(f"trial {index} (seed {seed}): column {c!r} is reserved "
                                       f"for the runner ({', '.join(sorted(RESERVED))})")
        if store:
            try:
                r = {c: storable(v, c) for c, v in r.items()}
            except TypeError as exc:
                raise TrialResultError(f"trial {index} (seed {seed}): {exc}") from None
        out.append(r)
    return out


def _call(trial: Callable, config: Any, index: int, seed: int, store: bool, name: str,
          chash: str) -> tuple[list[dict] | None, TrialFailure | None]:
    """Run one trial: ``(rows, None)``, or ``(None, failure)`` if the trial raised."""
    try:
        result = trial(config, seed)
    except Exception as exc:
        return None, TrialFailure(name, chash, index, seed, type(exc).__qualname__, str(exc),
                                  traceback.format_exc())
    return _rows(result, index, seed, store), None


@functools.lru_cache(maxsize=4)
def _unpickle(payload: bytes):
    import cloudpickle

    return cloudpickle.loads(payload)


def _call_payload(payload: bytes, index: int, seed: int, store: bool, name: str, chash: str):
    trial, config = _unpickle(payload)
    return _call(trial, config, index, seed, store, name, chash)


def _frame(rows_by_trial: dict[int, tuple[int, list[dict]]]) -> pd.DataFrame:
    rows = [{"trial": i, "seed": s, **r} for i, (s, rs) in sorted(rows_by_trial.items())
            for r in rs]
    return pd.DataFrame(rows)


def _check_args(trial, workers, out, lock_timeout) -> Path | None:
    if not callable(trial):
        raise TypeError(f"trial must be a function trial(config, seed), got "
                        f"{type(trial).__name__}")
    if workers is not None:
        _count(workers, "workers", 1)
    if not isinstance(lock_timeout, int | float) or not math.isfinite(lock_timeout) \
            or lock_timeout < 0:
        raise ValueError(f"lock_timeout must be a finite number of seconds >= 0, got "
                         f"{lock_timeout!r}")
    if out is None:
        return None
    if not isinstance(out, str | os.PathLike):
        raise TypeError(f"out must be a path, got {type(out).__name__}")
    path = Path(out)
    if path.suffix != ".csv":
        raise ValueError(f"out must be a .csv file (a typed results CSV), got {str(out)!r}")
    return path


def run_trials(trial: Callable[[Any, int], dict | list[dict]], config: Any, n_seeds: int, *,
               root_seed: int = 0, workers: int | None = None, out: str | Path | None = None,
               progress: bool = True, scheduler: str | None = None, desc: str | None = None,
               lock_timeout: float = LOCK_TIMEOUT) -> pd.DataFrame:
    """Run ``trial(config, seed)`` for ``n_seeds`` seeds and return a tidy DataFrame.

    Trial ``i`` gets ``seed_i = SeedSequence(root_seed).spawn(n_seeds)[i].generate_state(1)[0]``
    and should draw everything from ``np.random.default_rng(seed)``; its rows get the columns
    ``trial`` (= i) and ``seed`` in front. Serial, local-process and Dask runs return the same
    frame, bit for bit.

    Parameters
    ----------
    trial : a module-level function (so that it pickles) returning a dict or list of dicts.
    config : passed unchanged to every trial; hashed (:func:`repro.runner.keys.config_hash`)
        into the key of the rows.
    n_seeds : number of trials.
    root_seed : root of the SeedSequence (>= 0).
    workers : None -> local processes (at most one per core); 1 -> serial in this process
        (unless ``scheduler`` is given); k -> k local processes.
    out : results file (``.csv``, the typed format of :mod:`repro.runner.store`). Each row is
        keyed by (trial function, config hash, root seed, trial, seed); rows of other keys in
        the file are kept, finished trials of this key are not run again, and every finished
        trial is written at once (atomically). Values must then be None, bool, int, float or
        str (numpy scalars are converted).
    progress : show a tqdm progress bar.
    scheduler : Dask scheduler address (``tcp://host:8786``), ``"local"`` (a LocalCluster of
        2 processes x 1 thread) or ``"processes"``; None reads ``$REPRO_SCHEDULER``.
    desc : progress bar label (default: the trial's name).
    lock_timeout : a sweep holds an exclusive lock on ``out`` from reading it to its last
        write; a second sweep on the same file waits for it (saying so on stderr when
        ``progress``), then reads what the first wrote and runs only what is still missing
        (nothing, for the same key). After ``lock_timeout`` seconds of waiting it raises
        :class:`repro.runner.store.ResultsLockedError` (one line, naming the holder's pid).

    Returns
    -------
    DataFrame of this sweep's rows only (columns ``trial``, ``seed``, then the trial's), sorted
    by trial.

    Raises
    ------
    SweepError
        after every other trial has run, if some trials raised; it lists them (trial index,
        seed, error type and message) and carries the finished rows in ``.results``.
    TrialResultError
        at once if a trial returns something that is not rows of storable values.
    """
    path = _check_args(trial, workers, out, lock_timeout)
    seeds = trial_seeds(n_seeds, root_seed)
    name = trial_name(trial)
    key = SweepKey(name, config_hash(config), int(root_seed))
    address = W.resolve(scheduler, workers)
    guard = locked(path, lock_timeout, announce=progress) if path is not None else nullcontext()
    with guard:
        store = ResultsStore.read(path) if path is not None and path.exists() else ResultsStore()
        done = {i: v for i, v in store.finished(key).items() if i < len(seeds)}
        todo = [i for i in range(len(seeds)) if i not in done]
        failures: list[TrialFailure] = []
        dask_client = W.client(address) if todo and address is not None else None
        bar = tqdm(total=len(seeds), initial=len(done), desc=desc or name.rsplit(".", 1)[-1],
                   disable=not progress, leave=False)

        def finish(index: int, rows: list[dict] | None, failure: TrialFailure | None) -> None:
            if failure is not None:
                failures.append(failure)
                bar.set_postfix(failed=len(failures))
            else:
                done[index] = (seeds[index], rows)
                if path is not None:
                    store.put(key, index, seeds[index], rows)
                    store.write(path)
            bar.update(1)

        args = (path is not None, name, key.config_hash)
        try:
            if not todo:
                pass
            elif dask_client is not None:
                _run_dask(dask_client, trial, config, todo, seeds, args, finish)
            elif workers == 1 or len(todo) == 1:
                for i in todo:
                    finish(i, *_call(trial, config, i, seeds[i], *args))
            else:
                n = min(len(todo), os.cpu_count() or 1) if workers is None else workers
                _run_pool(W.local_pool(min(n, len(todo))), trial, config, todo, seeds, args,
                          finish)
        finally:
            bar.close()
    df = _frame(done)
    if failures:
        failures.sort(key=lambda f: f.trial)
        raise SweepError(failures, len(seeds), df, out)
    return df


def _infra_failure(args, index: int, seed: int, exc: BaseException) -> TrialFailure:
    return TrialFailure(args[1], args[2], index, seed, type(exc).__qualname__, str(exc))


def _run_pool(pool, trial, config, todo, seeds, args, finish) -> None:
    ok = False
    try:
        futures = {pool.submit(_call, trial, config, i, seeds[i], *args): i for i in todo}
        for fut in cf.as_completed(futures):
            i = futures[fut]
            try:
                rows, failure = fut.result()
            except TrialResultError:
                raise
            except Exception as exc:  # a worker process died (BrokenProcessPool) or similar
                rows, failure = None, _infra_failure(args, i, seeds[i], exc)
            finish(i, rows, failure)
        ok = True
    finally:
        if ok:
            pool.shutdown(wait=True)
        else:
            W.kill_pool(pool)


def _run_dask(client, trial, config, todo, seeds, args, finish) -> None:
    import cloudpickle
    import distributed

    payload = cloudpickle.dumps((trial, config))
    tag = uuid.uuid4().hex[:12]
    futures = {client.submit(_call_payload, payload, i, seeds[i], *args, pure=False, retries=0,
                             key=f"{args[1].rsplit('.', 1)[-1]}-{tag}-{i}"): i for i in todo}
    ok = False
    try:
        for fut in distributed.as_completed(list(futures), loop=client.loop):
            i = futures[fut]
            try:
                rows, failure = fut.result()
            except TrialResultError:
                raise
            except (Exception, asyncio.CancelledError) as exc:  # KilledWorker, lost scheduler
                rows, failure = None, _infra_failure(args, i, seeds[i], exc)
            finish(i, rows, failure)
        ok = True
    finally:
        if not ok:
            client.cancel(list(futures), force=True)


def run_grid(trial: Callable, configs: Iterable[Any], n_seeds: int, **kwargs) -> pd.DataFrame:
    """:func:`run_trials` for each config in turn (each with the same seeds), concatenated.

    A config whose trials raise does not stop the others; one :class:`SweepError` at the end
    lists the failures of all of them.
    """
    frames, failures, n = [], [], 0
    for c in configs:
        try:
            frames.append(run_trials(trial, c, n_seeds, **kwargs))
        except SweepError as exc:
            frames.append(exc.results)
            failures.extend(exc.failures)
        n += n_seeds
    frames = [f for f in frames if len(f)]
    df = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
    if failures:
        raise SweepError(failures, n, df, kwargs.get("out"))
    return df
