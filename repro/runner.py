"""Run ``trial(config, seed)`` functions over seeds: seeded, parallel, atomic, resumable.

Seeds come from ``numpy.random.SeedSequence(root_seed).spawn(n)``; trial i receives the integer
``seed_i = children[i].generate_state(1)[0]`` and should build its generator as
``np.random.default_rng(seed)``. Both the trial index and the seed are stored beside each
result row, so any row can be re-run alone.

With ``out=`` the results go to a CSV file written atomically (temporary file + rename) after
every finished trial; a rerun reads it and skips the trials already there, so an interrupted
sweep loses no finished trial and repeats none.
"""

from __future__ import annotations

import concurrent.futures as cf
import os
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from tqdm.auto import tqdm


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


def trial_seeds(n_seeds: int, root_seed: int = 0) -> list[int]:
    """Independent integer seeds for ``n_seeds`` trials from one root seed."""
    if n_seeds < 0:
        raise ValueError(f"n_seeds must be >= 0, got {n_seeds}")
    children = np.random.SeedSequence(root_seed).spawn(n_seeds)
    return [int(c.generate_state(1)[0]) for c in children]


def _rows(result: Any, index: int, seed: int) -> list[dict]:
    rows = result if isinstance(result, list) else [result]
    out = []
    for r in rows:
        if not isinstance(r, dict):
            raise TypeError(f"trial must return a dict or a list of dicts, got {type(r).__name__}")
        out.append({"trial": index, "seed": seed, **r})
    return out


def write_csv_atomic(df: pd.DataFrame, path: str | Path) -> None:
    """Write ``df`` to ``path`` through a temporary file and a rename (never half-written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    df.to_csv(tmp, index=False)
    os.replace(tmp, path)


def _call(trial: Callable, config: Any, index: int, seed: int) -> list[dict]:
    return _rows(trial(config, seed), index, seed)


def _executor(workers: int | None, scheduler: str | None, n: int):
    if scheduler:
        try:
            from distributed import Client
        except ImportError:
            raise RuntimeError("a Dask scheduler address was given but 'distributed' is not "
                               "installed (pip install 'repro[sweep]')") from None
        return Client(scheduler).get_executor()
    workers = min(n, os.cpu_count() or 1) if workers is None else workers
    return cf.ProcessPoolExecutor(max_workers=workers)


def run_trials(trial: Callable[[Any, int], dict | list[dict]], config: Any, n_seeds: int, *,
               root_seed: int = 0, workers: int | None = None, scheduler: str | None = None,
               out: str | Path | None = None, progress: bool = True,
               desc: str | None = None) -> pd.DataFrame:
    """Run ``trial(config, seed)`` for ``n_seeds`` seeds and return a tidy DataFrame.

    Parameters
    ----------
    trial : a module-level function (so that it pickles) returning a dict or list of dicts.
    config : passed unchanged to every trial.
    n_seeds : number of trials.
    root_seed : root of the SeedSequence.
    workers : None -> local processes (at most one per core); 1 -> serial in this process.
    scheduler : address of a Dask distributed scheduler to use instead of local processes.
    out : CSV path; finished trials are appended atomically and skipped on a rerun.
    progress : show a tqdm progress bar.
    """
    seeds = trial_seeds(n_seeds, root_seed)
    done: list[dict] = []
    finished: set[int] = set()
    if out is not None and Path(out).exists():
        prev = pd.read_csv(out)
        if len(prev) and {"trial", "seed"} <= set(prev.columns):
            valid = prev[[int(s) == seeds[int(t)] if int(t) < n_seeds else False
                          for t, s in zip(prev["trial"], prev["seed"], strict=True)]]
            done = valid.to_dict("records")
            finished = set(int(t) for t in valid["trial"])
    todo = [i for i in range(n_seeds) if i not in finished]
    bar = tqdm(total=n_seeds, initial=len(finished), desc=desc or getattr(trial, "__name__", ""),
               disable=not progress, leave=False)

    def finish(rows: list[dict]) -> None:
        done.extend(rows)
        bar.update(1)
        if out is not None:
            write_csv_atomic(pd.DataFrame(done), out)

    try:
        if workers == 1 or len(todo) <= 1 and scheduler is None:
            for i in todo:
                finish(_call(trial, config, i, seeds[i]))
        else:
            ex = _executor(workers, scheduler, len(todo))
            try:
                futures = {ex.submit(_call, trial, config, i, seeds[i]): i for i in todo}
                results = {}
                for fut in cf.as_completed(futures):
                    results[futures[fut]] = fut.result()
                    finish(results[futures[fut]])
            finally:
                try:
                    ex.shutdown(wait=True, cancel_futures=True)
                except TypeError:  # Dask's executor takes no cancel_futures
                    ex.shutdown(wait=True)
    finally:
        bar.close()
    df = pd.DataFrame(done)
    if len(df):
        df = df.sort_values(["trial"], kind="stable").reset_index(drop=True)
    return df


def run_grid(trial: Callable, configs: Iterable[Any], n_seeds: int, **kwargs) -> pd.DataFrame:
    """:func:`run_trials` for each config in turn (each with the same seeds), concatenated."""
    frames = [run_trials(trial, c, n_seeds, **kwargs) for c in configs]
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()
