"""Run ``trial(config, seed)`` over seeds: seeded, parallel, resumable, never mixing sweeps."""

from __future__ import annotations

import concurrent.futures as cf
import functools
import math
import os
import signal
import threading
import traceback
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from repro.progress import progress as tqdm
from repro.runner import workers as W
from repro.runner.keys import _count, config_hash, trial_name, trial_seeds
from repro.runner.store import (
    RESERVED,
    ResultsFileError,
    ResultsStore,
    SweepKey,
    check_out,
    locked,
    storable,
)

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
        n_ok = n_trials - len(failures)
        kept = (f"the {n_ok} finished trials are kept in {out}; rerun to retry the failed ones"
                if out is not None else f"{n_ok} trials finished")
        shown = "; ".join(str(f) for f in failures[:10])
        more = f"; and {len(failures) - 10} more" if len(failures) > 10 else ""
        super().__init__(f"{len(failures)} of {n_trials} trials of {', '.join(names)} failed "
                         f"({kept}): {shown}{more}")


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) in the process that runs the sweep: the finished trials are kept.

    ``str()`` is the one line to show, e.g. ``interrupted: 12 rows kept in out.csv; rerun the
    same command to resume``. Attributes: ``rows`` (rows of this sweep kept), ``out``.
    """

    def __init__(self, rows: int, n_done: int, n_trials: int, out: str | Path | None):
        self.rows, self.n_done, self.n_trials, self.out = rows, n_done, n_trials, out
        if out is not None:
            text = (f"interrupted: {rows} rows kept in {out}; rerun the same command to "
                    "resume")
        else:
            text = (f"interrupted after {n_done} of {n_trials} trials: nothing is kept without "
                    "an out file (give one to make a sweep resumable)")
        super().__init__(text)

    def __str__(self) -> str:
        return self.args[0]


class _Sigint:
    """Whether SIGINT reached this process during the current sweep (see :func:`_sigint`)."""

    hit = False


@contextmanager
def _sigint() -> Iterator[None]:
    """Tell a KeyboardInterrupt from Ctrl-C apart from one a trial raises itself.

    While a sweep runs in the main thread, SIGINT sets :attr:`_Sigint.hit` before it raises
    (or before the handler that was installed runs), so :func:`_call` re-raises the
    interrupt of the parent and records a trial's own ``raise KeyboardInterrupt`` as a
    failure."""
    _Sigint.hit = False
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.getsignal(signal.SIGINT)
    if not callable(old):  # ignored, or not installed from Python: leave it as it is
        yield
        return

    def handler(signum, frame):
        _Sigint.hit = True
        if old is signal.default_int_handler:
            raise KeyboardInterrupt
        old(signum, frame)

    signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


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
            except (TypeError, ValueError) as exc:
                raise TrialResultError(f"trial {index} (seed {seed}): {exc}") from None
        out.append(r)
    return out


def _call(trial: Callable, config: Any, index: int, seed: int, store: bool, name: str,
          chash: str) -> tuple[list[dict] | None, TrialFailure | None]:
    """Run one trial: ``(rows, None)``, or ``(None, failure)`` if the trial raised.

    ``SystemExit`` and a ``KeyboardInterrupt`` that the trial raised itself are failures of
    the trial like any exception; Ctrl-C in the process running the sweep is re-raised."""
    try:
        result = trial(config, seed)
    except KeyboardInterrupt as exc:
        if _Sigint.hit:
            raise
        return None, _failure(name, chash, index, seed, exc)
    except (Exception, SystemExit) as exc:
        return None, _failure(name, chash, index, seed, exc)
    return _rows(result, index, seed, store), None


def _failure(name: str, chash: str, index: int, seed: int, exc: BaseException) -> TrialFailure:
    msg = str(exc)
    if isinstance(exc, SystemExit):
        msg = f"the trial called sys.exit({exc.code!r})"
    elif isinstance(exc, KeyboardInterrupt):
        msg = msg or "the trial raised KeyboardInterrupt"
    return TrialFailure(name, chash, index, seed, type(exc).__qualname__, msg,
                        traceback.format_exc())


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
    return check_out(path)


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
        at once if a trial returns something that is not rows of storable values (including
        a string too long for a results file cell, :data:`repro.runner.store.MAX_CELL`).
    SweepInterrupted
        (a ``KeyboardInterrupt``) on Ctrl-C in this process: the finished trials are kept in
        ``out``; its message says how many rows and how to resume. A ``KeyboardInterrupt`` or
        ``SystemExit`` raised *by a trial* is a failure of that trial (in the SweepError).
    repro.runner.store.ResultsFileError
        before any trial runs if ``out`` cannot be a results file (a directory, FIFO, device,
        a parent that is a file, a name too long, a read-only place for its lock), or when a
        write fails (a full disk): one line naming the file; the temporary file is removed.

    With Dask, at most as many trials are in flight as the cluster has threads, and a
    finished trial's result is released at once (a later worker death cannot make Dask run it
    again). A trial that keeps killing its worker fails with ``KilledWorker`` after the
    scheduler's ``allowed-failures``; a trial that was only running beside it when a worker
    died (so the scheduler counted the death against it too) is run again alone before it is
    reported, so no innocent trial is blamed.
    """
    path = _check_args(trial, workers, out, lock_timeout)
    seeds = trial_seeds(n_seeds, root_seed)
    key = SweepKey(trial_name(trial), config_hash(config), int(root_seed))
    address = W.resolve(scheduler, workers)
    guard = locked(path, lock_timeout, announce=progress) if path is not None else nullcontext()
    done: dict[int, tuple[int, list[dict]]] = {}
    try:
        with guard, _sigint():
            failures, resumed = _sweep(trial, config, key, seeds, path, workers, address,
                                       progress, desc, done)
    except SweepInterrupted:
        raise
    except KeyboardInterrupt:
        raise SweepInterrupted(_kept_rows(path, key, done), len(done), len(seeds), out
                               ) from None
    df = _frame(done)
    df.attrs["resumed_rows"] = resumed  # rows that were in ``out`` before this run
    if failures:
        failures.sort(key=lambda f: f.trial)
        raise SweepError(failures, len(seeds), df, out)
    return df


def _kept_rows(path: Path | None, key: SweepKey, done: dict) -> int:
    """Rows of ``key`` in ``path`` after an interrupt, read back from the file (the interrupt
    may have come between a write and its bookkeeping)."""
    if path is None:
        return sum(len(r) for _, r in done.values())
    try:
        return sum(len(r) for _, r in ResultsStore.read(path).finished(key).values())
    except (ResultsFileError, OSError):
        return sum(len(r) for _, r in done.values())


def _sweep(trial, config, key: SweepKey, seeds: list[int], path: Path | None, workers,
           address: str | None, progress: bool, desc: str | None,
           done: dict[int, tuple[int, list[dict]]]) -> tuple[list[TrialFailure], int]:
    """Run the trials of ``key`` missing from ``path`` (under its lock); fill ``done``.
    Returns the failures and the number of rows that were already in ``path``."""
    store = ResultsStore.read(path) if path is not None and path.exists() else ResultsStore()
    done.update({i: v for i, v in store.finished(key).items() if i < len(seeds)})
    resumed = sum(len(rows) for _, rows in done.values())
    todo = [i for i in range(len(seeds)) if i not in done]
    failures: list[TrialFailure] = []
    dask_client = W.client(address) if todo and address is not None else None
    bar = tqdm(total=len(seeds), initial=len(done), desc=desc or key.trial_fn.rsplit(".", 1)[-1],
               disable=not progress, leave=False)

    def finish(index: int, rows: list[dict] | None, failure: TrialFailure | None) -> None:
        if failure is not None:
            failures.append(failure)
            bar.set_postfix(failed=len(failures))
        else:
            if path is not None:
                store.put(key, index, seeds[index], rows)
                store.write(path)
            done[index] = (seeds[index], rows)
        bar.update(1)

    args = (path is not None, key.trial_fn, key.config_hash)
    try:
        if not todo:
            pass
        elif dask_client is not None:
            from repro.runner.on_dask import run_dask

            run_dask(dask_client, trial, config, todo, seeds, args, finish)
        elif workers == 1 or len(todo) == 1:
            for i in todo:
                finish(i, *_call(trial, config, i, seeds[i], *args))
        else:
            n = min(len(todo), os.cpu_count() or 1) if workers is None else workers
            _run_pool(W.local_pool(min(n, len(todo))), trial, config, todo, seeds, args,
                      finish)
    finally:
        bar.close()
    return failures, resumed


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
