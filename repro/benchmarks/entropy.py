"""Benchmark P-C2: entropy evaluation of all 22 pan actions (Porta et al. 2003, sec. V).

Paper: "the entropy evaluation for all actions takes less than 0.2 seconds in a Pentium IV at
1.8GHz" with 150 particles, N = 352 training images, J = 10.  Measured here in one run, each
row against a baseline of the same problem size timed in alternating rounds
(:func:`repro.bench.measure`):

* the exact H(u) (phi at the shifted particles) compiled, on one thread (CPU time) against
  the literal Fig. 1 loops and against the numpy version
  (:func:`repro.active.entropy_vectorised`), 150 particles; as the experiments call it
  (:func:`repro.active.entropy_fast`: the rows of its one block of states cut over the cores)
  on two threads against one (wall time); against numpy with 5000 particles on one thread,
  and on two threads against one;
* the O(U I^2) variant (particles snapped to their closest training point) against the
  literal loops (150) and the exact kernel (5000);
* the arithmetic limit of the exact H(u) (:mod:`repro.active.limit`: operation counts x this
  machine's seconds per operation, measured in the same run), divided into the kernel's time;
* the growth of the cost of Fig. 1 in I and J (:func:`growth`): the paper's O(U I^2 J) for the
  literal algorithm and O(U I^2), free of J, with x_i(u) snapped to its closest training point.

Inputs: the paper's training geometry (2 x 8 grid, 0.75 m, 22 orientations over [-154, 154]
deg), random 5-D features (timing does not depend on the image content), particles uniform
over the configuration space (the worst case: almost every particle proposes its own view,
every particle a distinct state).
"""

from __future__ import annotations

import time

import numpy as np
from threadpoolctl import threadpool_limits

from repro.active.entropy import (
    EntropyModel,
    entropy_exact,
    entropy_fast,
    entropy_fig1_literal,
    entropy_snapped_fast,
    entropy_snapped_literal,
    entropy_vectorised,
    select_action,
)
from repro.active.limit import arithmetic_limit, operation_counts, throughput
from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.bench import BenchRow, measure, timed_row

N_PAN = 22
# targets for the exact H(u) of all 22 pans (issue 15/26): seconds per evaluation by particles
TARGETS = {150: 1e-3, 5000: 50e-3}


def paper_problem(n_particles: int = 150, seed: int = 0):
    """(model, particles, weights, shifts) with the paper's sizes."""
    rng = np.random.default_rng(seed)
    xs = 1.125 + 0.75 * np.arange(8)
    ys = np.array([1.6, 2.35])
    pans = np.deg2rad(np.linspace(-154, 154, N_PAN))
    pos = np.array([(x, y) for y in ys for x in xs])
    poses = np.column_stack([np.repeat(pos, N_PAN, 0), np.tile(pans, len(pos))])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 5)), poses, 10,
                                          pose_sigma=[0.375, 0.375, np.deg2rad(7.33)],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.75, 0.75, pans[1] - pans[0]])
    parts = np.column_stack([rng.uniform(0.75, 6.75, n_particles),
                             rng.uniform(1.225, 2.725, n_particles),
                             rng.uniform(-np.pi, np.pi, n_particles)])
    w = rng.random(n_particles)
    shifts = np.zeros((N_PAN, 3))
    shifts[:, 2] = pans - pans[N_PAN // 2]
    return model, parts, w / w.sum(), shifts


def growth_problem(n_particles: int, n_neighbours: int, n_actions: int = 2, seed: int = 0):
    """(model, particles, weights, shifts) on which Fig. 1 does exactly U I^2 J steps.

    The paper's 2 x 8 positions, 0.75 m apart, with 24 orientations over the full circle (15 deg
    apart), random 5-D features, J neighbours.  The particles sit near distinct training points
    (at most a third of a spacing away) and the actions pan by whole grid steps, so every
    shifted particle proposes its own view: |Y_u| = I, the worst case the paper's bound
    counts.
    """
    rng = np.random.default_rng(seed)
    n_ori = 24
    xs, ys = 0.75 * np.arange(8), 0.75 * np.arange(2)
    ori = np.linspace(-np.pi, np.pi, n_ori, endpoint=False)
    pos = np.array([(x, y) for y in ys for x in xs])
    poses = np.column_stack([np.repeat(pos, n_ori, 0), np.tile(ori, len(pos))])
    if not 1 <= n_particles <= len(poses):
        raise ValueError(f"n_particles must be in [1, {len(poses)}], got {n_particles}")
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 5)), poses,
                                          n_neighbours, pose_sigma=[0.375, 0.375, 0.13],
                                          periodic=[False, False, True])
    step = ori[1] - ori[0]
    model = EntropyModel.build(sen, [0.75, 0.75, step])
    cells = rng.choice(len(poses), size=n_particles, replace=False)
    jitter = rng.uniform(-1 / 3, 1 / 3, size=(n_particles, 3)) * [0.75, 0.75, step]
    parts = poses[cells] + jitter
    w = rng.random(n_particles)
    shifts = np.zeros((n_actions, 3))
    shifts[:, 2] = step * 3 * np.arange(n_actions)
    return model, parts, w / w.sum(), shifts


def _exponent(sizes, seconds) -> float:
    """Slope of log(seconds) against log(size): least squares over the sizes."""
    return float(np.polyfit(np.log(sizes), np.log(seconds), 1)[0])


def growth(sizes_i=(32, 64, 128), sizes_j=(8, 16, 32, 64), j_fixed: int = 8,
           i_fixed: int = 32, rounds: int = 9) -> dict:
    """Growth exponents of the cost of Fig. 1 in I (particles) and J (neighbours), one run.

    Times the literal algorithm with the J terms evaluated one by one
    (``entropy_fig1_literal(..., scalar=True)``, so that time is proportional to the number of
    steps) and the snapped literal variant (eq. 5 looked up), on :func:`growth_problem` with
    I in ``sizes_i`` (J = ``j_fixed``) and J in ``sizes_j`` (I = ``i_fixed``).  The clock is
    the thread's CPU time, so other processes on a shared machine do not count.  Each round
    times every size once; an exponent is the log-log least-squares slope through one round's
    times, and the median over the rounds is reported.  A round lasts under a second, so a
    slow phase of the machine that outlasts it scales all of its sizes alike and leaves its
    slope alone; the slope through each size's fastest round mixes rounds taken at different
    speeds (on this project's shared 2-core host it ranged 1.59-2.13 in I where the median
    of round slopes ranged 1.86-1.89).

    Returns
    -------
    dict with ``exponent_{I,J}_{literal,snapped}``, the sizes, and the fastest seconds per
    size (``seconds_{I,J}_{literal,snapped}``: lists, machine-dependent).
    """
    if int(rounds) < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds!r}")
    fns = {"literal": lambda *a: entropy_fig1_literal(*a, scalar=True),
           "snapped": entropy_snapped_literal}
    cases = [("I", n, j_fixed) for n in sizes_i] + [("J", j, i_fixed) for j in sizes_j]
    problems = {(i, j): growth_problem(i, j) for _, i, j in
                [(a, b, c) if a == "I" else (a, c, b) for a, b, c in cases]}
    times = {(name, i, j): [] for (i, j) in problems for name in fns}
    for _ in range(int(rounds)):
        for (i, j), prob in problems.items():
            for name, fn in fns.items():
                t0 = time.thread_time()
                fn(*prob)
                times[name, i, j].append(time.thread_time() - t0)
    out = {"sizes_I": list(sizes_i), "sizes_J": list(sizes_j), "J_fixed": j_fixed,
           "I_fixed": i_fixed}
    for name in fns:
        r_i = np.array([times[name, i, j_fixed] for i in sizes_i])  # (sizes, rounds)
        r_j = np.array([times[name, i_fixed, j] for j in sizes_j])
        out[f"seconds_I_{name}"] = r_i.min(axis=1).tolist()
        out[f"seconds_J_{name}"] = r_j.min(axis=1).tolist()
        out[f"exponent_I_{name}"] = _median_slope(sizes_i, r_i)
        out[f"exponent_J_{name}"] = _median_slope(sizes_j, r_j)
    return out


def _median_slope(sizes, seconds) -> float:
    """Median over the rounds (columns of ``seconds``) of each round's :func:`_exponent`."""
    return float(np.median([_exponent(sizes, seconds[:, r]) for r in range(seconds.shape[1])]))


def growth_rows(g: dict) -> list[BenchRow]:
    """The last two sizes of each sweep of :func:`growth` as rows: the ratio is the time at
    the larger size over the time at the smaller one (CPU seconds)."""
    i0, i1 = g["sizes_I"][-2:]
    j0, j1 = g["sizes_J"][-2:]
    return [
        BenchRow(f"Fig. 1 literal (scalar), I = {i0}, J = {g['J_fixed']}",
                 g["seconds_I_literal"][-2], f"I = {i1}", g["seconds_I_literal"][-1],
                 note=f"ratio {(i1 / i0) ** 2:.0f} expected (I^2); exponent in I "
                      f"{g['exponent_I_literal']:.2f}"),
        BenchRow(f"Fig. 1 literal (scalar), J = {j0}, I = {g['I_fixed']}",
                 g["seconds_J_literal"][-2], f"J = {j1}", g["seconds_J_literal"][-1],
                 note=f"ratio {j1 / j0:.0f} expected (J); exponent in J "
                      f"{g['exponent_J_literal']:.2f}"),
        BenchRow(f"snapped literal, J = {j0}, I = {g['I_fixed']}", g["seconds_J_snapped"][-2],
                 f"J = {j1}", g["seconds_J_snapped"][-1],
                 note=f"ratio 1 expected (free of J); exponent in J "
                      f"{g['exponent_J_snapped']:.2f}"),
    ]


def _same(h, h_ref) -> bool:
    return bool(np.allclose(h, h_ref, rtol=1e-9, atol=1e-9)
                and select_action(h) == select_action(h_ref))


def rows(quick: bool = False):
    """The rows of the module docstring, each as soon as it is measured (BLAS on one thread:
    the numpy and snapped versions use it on small matrices, where a second BLAS thread only
    waits for a core on a shared machine; the kernel's own threads are timed separately)."""
    with threadpool_limits(1, user_api="blas"):
        yield from _rows(quick)


def _rows(quick: bool):
    rounds = 3 if quick else 7
    model, x, w, s = paper_problem(150)
    small = (model, x, w, s)
    big = paper_problem(5000, seed=1)
    h_lit = entropy_fig1_literal(*small)
    lit = "literal Fig. 1, 150 particles"
    exact = "H(u) exact (compiled kernel), 22 actions"
    note = (f"same H and choice as literal: {_same(entropy_fast(*small), h_lit)}; numpy: "
            f"{_same(entropy_vectorised(*small), h_lit)}")
    # the literal loop takes seconds per call: once per round, in the first rounds only
    slow = {"baseline_rounds": 2 if quick else 3, "baseline_min_time": 0.0}
    one = f"{exact}, 150 particles, one thread"
    yield timed_row(one, lambda: entropy_exact(*small, threads=False), lit,
                    lambda: entropy_fig1_literal(*small), target_s=TARGETS[150], note=note,
                    rounds=rounds, **slow)
    yield timed_row(one, lambda: entropy_exact(*small, threads=False),
                    "H(u) exact, numpy (entropy_vectorised), 150 particles",
                    lambda: entropy_vectorised(*small), target_s=TARGETS[150], rounds=rounds)
    # the experiments' call: one block of states, its rows cut over the cores (kernel.SPLIT_WORK)
    yield timed_row(f"{exact}, 150 particles, two threads", lambda: entropy_fast(*small),
                    "the same kernel on one thread", lambda: entropy_exact(*small, threads=False),
                    target_s=TARGETS[150], threads=True, rounds=rounds,
                    note="wall time (min over rounds; the median is the wall column): "
                         "ratio = speed-up of the second core")
    yield timed_row("H(u) snapped O(U I^2), 22 actions, 150 particles",
                    lambda: entropy_snapped_fast(*small), lit,
                    lambda: entropy_fig1_literal(*small), target_s=TARGETS[150],
                    note=f"same H as the snapped literal: "
                         f"{_same(entropy_snapped_fast(*small), entropy_snapped_literal(*small))}",
                    rounds=rounds, **slow)
    h_np = entropy_vectorised(*big)
    diff = float(np.abs(entropy_exact(*big) - h_np).max())
    big_rounds = 2 if quick else 5
    one = timed_row(f"{exact}, 5000 particles, one thread",
                    lambda: entropy_exact(*big, threads=False),
                    "H(u) exact, numpy (entropy_vectorised), 5000 particles",
                    lambda: entropy_vectorised(*big), rounds=big_rounds, min_time=0.0,
                    note=f"max |H - numpy| = {diff:.1e}")
    yield one
    yield timed_row(f"{exact}, 5000 particles, two threads",
                    lambda: entropy_exact(*big), "the same kernel on one thread",
                    lambda: entropy_exact(*big, threads=False), target_s=TARGETS[5000],
                    threads=True, rounds=big_rounds, min_time=0.0,
                    note="wall time (min over rounds): ratio = speed-up of the second core")
    yield timed_row("H(u) snapped O(U I^2), 22 actions, 5000 particles",
                    lambda: entropy_snapped_fast(*big),
                    "H(u) exact (compiled kernel), 5000 particles, one thread",
                    lambda: entropy_exact(*big, threads=False), target_s=TARGETS[5000],
                    rounds=big_rounds)
    yield from limit_rows(small, big, one.seconds, rounds)
    if not quick:
        yield from growth_rows(growth())


def cost_rows(rounds: int = 3) -> list[BenchRow]:
    """The P-C2 cost rows of notebook 03, lighter than :func:`rows`: the literal Fig. 1 timed
    once (seconds per call) as the baseline of the compiled and the snapped evaluation at 150
    particles; at 5000 particles (one thread) the numpy exact evaluation and the kernel."""
    with threadpool_limits(1, user_api="blas"):
        small, big = paper_problem(150), paper_problem(5000, seed=1)
        t0 = time.thread_time()
        h_lit = entropy_fig1_literal(*small)  # seconds per call: timed once, and compared
        t_lit = time.thread_time() - t0
        lit = "literal Fig. 1, 150 particles"
        exact = "H(u) exact (compiled kernel), 22 actions"
        # one thread: the CPU time of the calling thread is then the whole evaluation
        k150 = measure(lambda: entropy_exact(*small, threads=False), rounds=rounds)[0].cpu
        s150 = measure(lambda: entropy_snapped_fast(*small), rounds=rounds)[0].cpu
        k5000, np5000 = measure(lambda: entropy_exact(*big, threads=False),
                                lambda: entropy_vectorised(*big), rounds=rounds, min_time=0.0)
        s5000 = measure(lambda: entropy_snapped_fast(*big), rounds=rounds)[0].cpu
        return [
            BenchRow(lit, t_lit, target_s=0.2,
                     note="paper: < 0.2 s on a Pentium IV 1.8 GHz (different machine and code)"),
            BenchRow(f"{exact}, 150 particles, one thread", k150, lit, t_lit,
                     target_s=TARGETS[150],
                     note=f"same H and choice as literal: {_same(entropy_fast(*small), h_lit)}"),
            BenchRow("H(u) snapped O(U I^2), 22 actions, 150 particles", s150, lit, t_lit,
                     target_s=TARGETS[150]),
            BenchRow("H(u) snapped O(U I^2), 22 actions, 5000 particles", s5000,
                     f"{exact}, 5000 particles, one thread", k5000.cpu, target_s=TARGETS[5000]),
            BenchRow(f"{exact}, 5000 particles, one thread", k5000.cpu,
                     "H(u) exact, numpy (entropy_vectorised), 5000 particles", np5000.cpu,
                     target_s=TARGETS[5000]),
        ]


def limit_curve(sizes=(50, 150, 500, 1500, 5000), rounds: int = 3) -> dict:
    """The exact kernel against the arithmetic limit over particle counts, in one run (P-C2).

    For each particle count I (uniform particles, :func:`paper_problem` with seed 1): the
    operation counts of one evaluation of the 22 pans
    (:func:`repro.active.limit.operation_counts`, deterministic), their limit at this
    machine's seconds per operation (:func:`repro.active.limit.throughput`, measured first,
    same run), the kernel's CPU time on one thread (minimum over ``rounds``) and its wall time
    on two threads (minimum over ``rounds``).

    Returns
    -------
    dict with ``sizes``, ``per_op`` (seconds per log, exp, fma, fma_peak), ``ops`` (count
    dicts), ``limit_s`` (multiply-adds at the register rate), ``limit_loads_s`` (at the rate
    with their loads), ``kernel_s`` (one thread, CPU) and ``kernel_threads_s`` (two threads,
    wall) as lists.
    """
    per_op = throughput(rounds=max(3, rounds))
    out = {"sizes": list(sizes), "per_op": per_op, "ops": [], "limit_s": [],
           "limit_loads_s": [], "kernel_s": [], "kernel_threads_s": []}
    for n in sizes:
        prob = paper_problem(int(n), seed=1)
        ops = operation_counts(*prob)
        out["ops"].append(ops)
        out["limit_s"].append(arithmetic_limit(ops, per_op))
        out["limit_loads_s"].append(arithmetic_limit(ops, per_op, fma="fma"))
        one, two = measure(lambda p=prob: entropy_exact(*p, threads=False),
                           lambda p=prob: entropy_exact(*p), rounds=rounds)
        out["kernel_s"].append(one.cpu)
        out["kernel_threads_s"].append(two.wall_min)
    return out


def limit_rows(small, big, t_big_one: float, rounds: int = 7):
    """The arithmetic limit at 150 and 5000 particles against the kernel on one thread (the
    ratio: kernel / limit), throughput measured now (:func:`repro.active.limit.throughput`)."""
    per_op = throughput(rounds=max(3, rounds))
    for n, prob in ((150, small), (5000, big)):
        ops = operation_counts(*prob)
        limit = arithmetic_limit(ops, per_op)
        t_k = t_big_one if n == 5000 else measure(
            lambda p=prob: entropy_exact(*p, threads=False), rounds=rounds)[0].cpu
        yield BenchRow(f"H(u) arithmetic limit (one core), {n} particles", limit,
                       f"H(u) exact (compiled kernel), {n} particles, one thread", t_k,
                       note=(f"ratio = kernel / limit; {ops['logs']:.3g} logs x "
                             f"{per_op['log'] * 1e9:.2f} ns + {ops['fma']:.3g} mult-adds x "
                             f"{per_op['fma_peak'] * 1e9:.3f} ns (registers; "
                             f"{per_op['fma'] * 1e9:.3f} ns with their loads) + "
                             f"{ops['exps']:.3g} exps x {per_op['exp'] * 1e9:.2f} ns"))


def run(quick: bool = False, with_growth: bool = True) -> list[BenchRow]:
    """Every row of :func:`rows` (without the growth rows unless ``with_growth``)."""
    out = list(rows(quick=True) if quick else rows())
    if quick and with_growth:
        out += growth_rows(growth())
    if not with_growth:
        out = [r for r in out if not r.name.startswith(("Fig. 1 literal", "snapped literal"))]
    return out
