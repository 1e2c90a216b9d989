"""Run ``trial(config, seed)`` functions over seeds: seeded, parallel, resumable, keyed.

Seeds come from ``numpy.random.SeedSequence(root_seed).spawn(n)``; trial i receives the integer
``seed_i = children[i].generate_state(1)[0]`` and should build its generator as
``np.random.default_rng(seed)``. The trial index and the seed are stored beside each result
row, so any row can be re-run alone.

With ``out=`` the results go to a typed, checksummed CSV (:mod:`repro.runner.store`) whose
rows are keyed by (trial function, config hash, root seed, trial, seed): a rerun keeps the rows
of other sweeps in the file and runs only the trials of its own key that are missing; the file
is rewritten atomically after every finished trial under an exclusive lock, so an interrupted
sweep loses no finished trial, repeats none, and two sweeps on one file never mix: the second
waits for the first (up to ``lock_timeout``, default 10 minutes, then one line of error) and
then runs only what is still missing.

A trial that raises is recorded and the others go on; the sweep then raises one
:class:`SweepError` listing the failed trials. Trials run in this process, in local worker
processes that die with it, or on Dask (:mod:`repro.runner.workers`, ``REPRO_SCHEDULER``).
"""

from repro.runner.keys import canonical, config_hash, trial_name
from repro.runner.store import (
    ResultsFileError,
    ResultsLockedError,
    ResultsStore,
    SweepKey,
    read_results,
    write_csv_atomic,
)
from repro.runner.sweep import (
    LOCK_TIMEOUT,
    SweepError,
    SweepInterrupted,
    TrialFailure,
    TrialResultError,
    run_grid,
    run_trials,
    scaled,
    trial_seeds,
)
from repro.runner.workers import SchedulerError, close_dask

__all__ = [
    "LOCK_TIMEOUT", "ResultsFileError", "ResultsLockedError", "ResultsStore", "SchedulerError",
    "SweepError", "SweepInterrupted", "SweepKey", "TrialFailure", "TrialResultError",
    "canonical", "close_dask", "config_hash", "read_results", "run_grid", "run_trials",
    "scaled", "trial_name", "trial_seeds", "write_csv_atomic",
]
