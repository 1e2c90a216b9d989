"""Compiled exact H(u) (Porta et al. 2003, Fig. 1; repro.active.kernel): equal to the literal
algorithm and to the numpy evaluation on every path, identical particles grouped without
changing H, the same result with and without threads, and inner loops without gathers."""

import re

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from numba import njit

import repro.active.kernel as K
from repro.active.entropy import (
    EntropyModel,
    entropy_exact,
    entropy_fig1_literal,
    entropy_vectorised,
    select_action,
    shift_poses,
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel


def _model(rng, nx, ny, no, j, grid=True, sig_theta=None):
    """Training poses on an (nx x ny positions) x (no pans) grid, or scattered (not a grid)."""
    pos = np.array([(0.6 * a, 0.7 * b) for b in range(ny) for a in range(nx)])
    ori = np.deg2rad(np.linspace(-150, 150, no)) if no > 1 else np.zeros(1)
    poses = np.column_stack([np.repeat(pos, no, 0), np.tile(ori, len(pos))])
    if not grid:
        poses = poses + rng.normal(scale=0.05, size=poses.shape)
    sig = rng.uniform(0.1, 0.4) if sig_theta is None else sig_theta
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses,
                                          min(j, len(poses)), pose_sigma=[0.35, 0.4, sig],
                                          periodic=[False, False, True])
    step = ori[1] - ori[0] if no > 1 else 1.0
    return EntropyModel.build(sen, [0.6, 0.7, step]), ori


def _case(seed, n_part, translate, copies=False):
    rng = np.random.default_rng(seed)
    nx, ny, no, j = (int(v) for v in rng.integers([1, 1, 2, 1], [5, 3, 9, 14]))
    model, ori = _model(rng, nx, ny, no, j)
    x = np.column_stack([rng.uniform(-0.5, 0.6 * nx, n_part), rng.uniform(-0.5, 0.7 * ny, n_part),
                         rng.uniform(-np.pi, np.pi, n_part)])
    if copies:  # resampled beliefs: a few distinct states, many copies (and equal weights)
        x = x[rng.integers(0, max(1, n_part // 4), n_part)]
    w = rng.random(n_part)
    w[rng.random(n_part) < 0.1] = 0.0  # zero weights are dropped
    w[0] += 1e-3
    shifts = np.zeros((no, 3))
    shifts[:, 2] = ori - ori[int(rng.integers(no))]
    if translate:  # actions that also move the camera (several position shifts)
        shifts[:, :2] = rng.normal(scale=0.4, size=(no, 2)).round(1)
    return model, x, w, shifts


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 40), translate=st.booleans(),
       copies=st.booleans())
@example(seed=5, n_part=40, translate=False, copies=True)
def test_kernel_equals_literal_fig1_both_paths(seed, n_part, translate, copies):
    """Random grids (J up to 13: one to four passes over G), particle counts, copies,
    translations; the grid and the tabulated path against the literal Fig. 1."""
    model, x, w, shifts = _case(seed, n_part, translate, copies)
    assert model.is_grid
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    for general in (False, True):
        h = entropy_exact(model, x, w, shifts, force_general=general)
        np.testing.assert_allclose(h, h_lit, rtol=1e-9, atol=1e-9)
        assert select_action(h) == select_action(h_lit)


@settings(max_examples=6, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(257, 1100), translate=st.booleans())
def test_kernel_equals_numpy_across_blocks_and_tasks(seed, n_part, translate):
    """Beyond one block (256 states) and one task (512): the kernel against the numpy
    evaluation (itself equal to the literal Fig. 1 in tests/active/test_entropy.py), with
    and without threads (the same numbers: partial sums are added in task order)."""
    model, x, w, shifts = _case(seed, n_part, translate)
    h_np = entropy_vectorised(model, x, w, shifts)
    h = entropy_exact(model, x, w, shifts)
    np.testing.assert_allclose(h, h_np, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(entropy_exact(model, x, w, shifts, threads=False), h)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 60))
def test_kernel_equals_literal_without_grid(seed, n_part):
    rng = np.random.default_rng(seed)
    model, _ = _model(rng, 3, 2, 4, 3, grid=False)
    assert not model.is_grid
    x = np.column_stack([rng.uniform(-0.5, 1.8, n_part), rng.uniform(-0.5, 1.4, n_part),
                         rng.uniform(-np.pi, np.pi, n_part)])
    w = rng.random(n_part) + 1e-3
    shifts = rng.normal(scale=0.3, size=(5, 3))
    h_lit = entropy_fig1_literal(model, x, w, shifts)
    h = entropy_exact(model, x, w, shifts)
    np.testing.assert_allclose(h, h_lit, rtol=1e-9, atol=1e-9)
    assert select_action(h) == select_action(h_lit)


def test_identical_particles_share_logs_without_changing_fig1():
    """k copies of a state: the same H as the literal loop over all copies (grouping only
    shares the logarithms); the grouped states and their sums W, T."""
    rng = np.random.default_rng(2)
    model, ori = _model(rng, 3, 2, 6, 5)
    base = np.column_stack([rng.uniform(0, 1.2, 5), rng.uniform(0, 0.7, 5),
                            rng.uniform(-np.pi, np.pi, 5)])
    reps = np.array([30, 1, 7, 12, 1])
    x = np.repeat(base, reps, axis=0)[rng.permutation(reps.sum())]
    w = rng.random(len(x)) + 0.01
    shifts = np.zeros((6, 3))
    shifts[:, 2] = ori - ori[2]
    np.testing.assert_allclose(entropy_exact(model, x, w, shifts),
                               entropy_fig1_literal(model, x, w, shifts), rtol=1e-10, atol=1e-12)
    xs, ww, tt = K.group_identical(x, w)
    assert len(xs) == 5 and ww.sum() == pytest.approx(1.0)
    pi = w / w.sum()
    for q in range(5):
        same = np.all(x == xs[q], axis=1)
        assert ww[q] == pytest.approx(pi[same].sum(), rel=1e-12)
        assert tt[q] == pytest.approx(np.sum(pi[same] * np.log(pi[same])), rel=1e-12)
    # states that differ in one coordinate only stay apart; -0.0 and 0.0 are one state
    y = np.array([[0.0, 1.0, 2.0], [0.0, 1.0, 2.5], [-0.0, 1.0, 2.0], [0.0, 1.5, 2.0]])
    xs, ww, _ = K.group_identical(y, np.ones(4))
    assert len(xs) == 3 and sorted(ww.tolist()) == pytest.approx([0.25, 0.25, 0.5])


def test_kernel_keeps_terms_of_far_particles_and_underflow():
    # particles far from every training pose: G underflows to 0 for some (0 log 0 = 0) and is
    # tiny but positive for others; both must match the literal evaluation
    rng = np.random.default_rng(3)
    model, ori = _model(rng, 2, 1, 3, 2)
    x = np.array([[0.0, 0.0, 0.1], [40.0, 0.0, 0.0], [3.0, 0.5, 2.0], [9.0, 1.0, -1.0]])
    w = np.array([0.5, 0.2, 0.2, 0.1])
    shifts = np.zeros((3, 3))
    shifts[:, 2] = ori
    for general in (False, True):
        h = entropy_exact(model, x, w, shifts, force_general=general)
        assert np.all(np.isfinite(h))
        np.testing.assert_allclose(h, entropy_fig1_literal(model, x, w, shifts), rtol=1e-9,
                                   atol=1e-9)


@pytest.mark.parametrize("case", ["uniform", "grid", "general"])
def test_compiled_snap_equals_the_model_snap(case):
    """Fig. 1, line 4 inside the kernel: the same closest training point as EntropyModel.snap
    on the shifted particles, for pans that wrap and for position shifts."""
    rng = np.random.default_rng(8)
    model, ori = _model(rng, 4, 2, 7, 3)
    if case == "grid":
        model._uniform = None
    elif case == "general":
        model.grid_positions = model.grid_orientations = model._uniform = None
    x = np.column_stack([rng.uniform(-1, 3, 500), rng.uniform(-1, 2, 500),
                         rng.uniform(-np.pi, np.pi, 500)])
    x[:3, 2] = [np.pi - 1e-12, -np.pi, 0.5 * (ori[0] + ori[1])]
    shifts = np.zeros((7, 3))
    shifts[:, 2] = ori - ori[5]
    shifts[2:4, :2] = [[0.6, 0.0], [-0.3, 0.7]]
    got = K._snap(model, x, shifts)
    np.testing.assert_array_equal(got, model.snap(shift_poses(x, shifts, model.sensor.periodic)))


def test_kernel_tables_follow_a_replaced_sensor_model():
    """The neighbour tables are cached on the model for its sensor; a model given another
    sensor (other neighbours, same training poses) must not reuse them."""
    rng = np.random.default_rng(4)
    model, ori = _model(rng, 3, 2, 5, 2, sig_theta=0.3)
    sen = model.sensor
    sen5 = NearestNeighbourSensorModel.fit(sen.features[::-1].copy(), sen.poses, 5,
                                           pose_sigma=sen.pose_sigma, periodic=sen.periodic)
    x = np.column_stack([rng.uniform(0, 1.2, 8), rng.uniform(0, 0.7, 8),
                         rng.uniform(-np.pi, np.pi, 8)])
    w = rng.random(8) + 0.1
    shifts = np.zeros((5, 3))
    shifts[:, 2] = ori - ori[1]
    np.testing.assert_allclose(entropy_exact(model, x, w, shifts),
                               entropy_fig1_literal(model, x, w, shifts), rtol=1e-9)
    model.sensor = sen5
    other = EntropyModel.build(sen5, model.snap_scale)
    np.testing.assert_allclose(entropy_exact(model, x, w, shifts),
                               entropy_fig1_literal(other, x, w, shifts), rtol=1e-9)


def test_kernel_shift_tables_are_cached_per_shift_set_and_bounded():
    rng = np.random.default_rng(9)
    model, ori = _model(rng, 2, 2, 4, 3, sig_theta=0.3)
    a = np.zeros((4, 3))
    a[:, 2] = ori - ori[0]
    assert K.shift_keys(model, a.copy()) is K.shift_keys(model, a)
    for k in range(70):
        s = a.copy()
        s[0, 2] += 1e-3 * (k + 1)
        K.shift_keys(model, s)
        assert 1 <= len(model._kernel_plans) <= 64


def test_bad_input_is_rejected():
    rng = np.random.default_rng(1)
    model, _ = _model(rng, 2, 1, 3, 2)
    with pytest.raises(ValueError, match="shifts"):
        entropy_exact(model, np.zeros((2, 3)), np.ones(2), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="shifts contain NaN"):
        entropy_exact(model, np.zeros((2, 3)), np.ones(2), np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="weights"):
        entropy_exact(model, np.zeros((2, 3)), np.ones(3), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        entropy_exact(model, np.full((2, 3), np.nan), np.ones(2), np.zeros((3, 3)))
    assert K.kernel_path(model, np.zeros((3, 3))) == "grid"
    assert K.kernel_path(model, np.zeros((3, 2))) == "general"


def _assembly(fn, *args, **flags) -> str:
    """Assembly of ``fn`` compiled afresh (no on-disk cache: inspection is disabled for cached
    code) with ``flags`` for the types of ``args``."""
    fresh = njit(**flags)(fn)
    fresh(*args)
    return fresh.inspect_asm(fresh.signatures[0])


def _inner_loops(g, b, v, kr, ww, tt, c):
    """The inner loops of kernel._grid_task as it inlines them: the passes over G and the
    last pass fused with log G and the two sums."""
    K._assign4(g, b, v, kr, 0, c)
    K._acc4(g, b, v, kr, 4, c)
    a1, a0 = K._last(g, b, v, kr, 8, 4, ww, tt, 8, c)  # the other 1-3 term variants differ
    return a1 + a0  # only in the sum for G


def _vector_fmas(asm: str) -> int:
    return len(re.findall(r"vfn?m(?:add|sub)\d+pd\s[^\n]*%[yz]mm", asm))


def test_inner_loops_are_vectorised_without_gathers():
    """Contiguous access in every inner loop (unsigned 2-D indices, 1-D slices): no vector
    gather instruction, and packed multiply-adds on 512- or 256-bit registers, in the loops
    of the grid kernel (compiled with its flags), its factor tables and the tabulated path."""
    rng = np.random.default_rng(0)
    b, v = rng.random((12, 64)), rng.random((12, 64))
    kr = rng.integers(0, 12, 12)
    ww, tt = rng.random(80), rng.random(80)
    asm = _assembly(_inner_loops, np.empty(64), b, v, kr, ww, tt, 64,
                    fastmath={"reassoc", "contract"}, error_model="numpy")
    assert "gather" not in asm and _vector_fmas(asm) >= 15
    xt = rng.random((3, 80))
    asm = _assembly(K._tables.py_func, xt, 8, 64, np.zeros((2, 2)), rng.random((4, 2)),
                    np.ones(3), 1.0, rng.random(5), np.empty((2, 4, 64)), np.empty((5, 64)),
                    fastmath={"contract"}, error_model="numpy")
    assert "gather" not in asm and _vector_fmas(asm) >= 10
    t1 = np.zeros((1, 2, 4))
    asm = _assembly(K._general_task.py_func, 0, rng.random((2, 4, 80)), ww, tt,
                    np.array([[0, 1], [1, 2], [2, 3], [3, 0]]), rng.random((4, 2)),
                    np.array([0, 1, 2, 3, 4]), np.array([0, 1, 0, 1]), np.array([0, 4]),
                    np.arange(4), t1, t1.copy(), fastmath={"reassoc", "contract"},
                    error_model="numpy")
    assert "gather" not in asm and _vector_fmas(asm) >= 10


@njit
def _wrap_mod(a):
    """The form the kernel's _wrap replaced (Python's float %, as wrap_angle)."""
    r = (a + np.pi) % (2.0 * np.pi) - np.pi
    return r - 2.0 * np.pi if r >= np.pi else r


_TURN = 2.0 * np.pi


@settings(max_examples=400, deadline=None)
@given(a=st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.floats(-4 * _TURN, 4 * _TURN),
                   st.sampled_from([np.pi, -np.pi, _TURN - np.pi, -_TURN - np.pi,
                                    2 * _TURN - np.pi, np.nextafter(_TURN - np.pi, 0.0),
                                    np.nextafter(2 * _TURN - np.pi, np.inf), -np.pi - 1e-300,
                                    0.0, -0.0, 3 * np.pi, -3 * np.pi, 5e-324])))
def test_wrap_without_fmod_equals_the_modulo_bit_for_bit(a):
    """The branches of kernel._wrap (no fmod within a turn or two) give the bits of the %
    form everywhere: at the branch edges, their neighbours, zeros, huge values, NaN and inf."""
    got, want = K._wrap(a), _wrap_mod(a)
    assert np.array_equal(np.float64(got), np.float64(want), equal_nan=True)
    assert np.signbit(got) == np.signbit(want) or np.isnan(want)


@njit
def _wrap_mismatches(values):
    bad = 0
    for a in values:
        got, want = K._wrap(a), _wrap_mod(a)
        if not (got == want or (got != got and want != want)):
            bad += 1
    return bad


def test_wrap_without_fmod_equals_the_modulo_on_a_million_angles():
    """A million angles over five turns either side, and the 2000 doubles next to each branch
    edge (y = a + pi at 0, one and two turns, minus one turn): not one differs from the %."""
    rng = np.random.default_rng(0)
    dense = rng.uniform(-5 * _TURN, 5 * _TURN, 1_000_000)
    edges = [e - np.pi for e in (0.0, _TURN, 2 * _TURN, -_TURN)]
    near = [np.nextafter(e, d) for e in edges for d in (-np.inf, np.inf)]
    walk = [np.array([e]) for e in edges]
    for e in edges:
        lo = hi = e
        for _ in range(1000):
            lo, hi = np.nextafter(lo, -np.inf), np.nextafter(hi, np.inf)
            walk.append(np.array([lo, hi]))
    assert _wrap_mismatches(np.concatenate([dense, near, *walk])) == 0


def _rows_of(model, x, w, shifts):
    """(row_ptr, ys_ptr, ys, n) of the grid path, as entropy_exact forms them."""
    from repro.active.model import clean_weights
    xx, ww = clean_weights(x, w)
    xs, ww, _ = K._group(np.ascontiguousarray(xx), ww)
    k = K._snap(model, xs, shifts)
    pos_shift, g_of_u = K.shift_keys(model, shifts)[:2]
    n = model.sensor.n_train
    _, row_ptr, _ = K._rows(k, ww, g_of_u, len(pos_shift), n)
    ys_ptr, ys = K._ys(row_ptr, len(pos_shift), n)
    return row_ptr, ys_ptr, ys, n


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 80), translate=st.booleans(),
       n_state=st.integers(1, 3), parts=st.integers(1, 5))
def test_task_plan_covers_every_row_once_in_balanced_pieces(seed, n_part, translate, n_state,
                                                            parts):
    """Each block of states gets the training images ys cut into at most ``parts`` contiguous,
    non-empty, in-order pieces that cover ys exactly once; the pieces hold about the same
    number of rows (u, y): none more than 1/parts of them plus one image's rows."""
    model, x, w, shifts = _case(seed, n_part, translate)
    row_ptr, ys_ptr, ys, n = _rows_of(model, x, w, shifts)
    plan = K._plan(n_state, parts, row_ptr, ys_ptr, ys, n)
    group = np.repeat(np.arange(len(ys_ptr) - 1), np.diff(ys_ptr))
    rows = row_ptr[group * n + ys + 1] - row_ptr[group * n + ys]
    assert plan.dtype == np.int64 and plan.shape[1] == 3
    for ts in range(n_state):
        mine = plan[plan[:, 0] == ts]
        assert 1 <= len(mine) <= max(1, min(parts, len(ys)))
        assert mine[0, 1] == 0 and mine[-1, 2] == len(ys)
        assert np.all(mine[1:, 1] == mine[:-1, 2]) and np.all(mine[:, 2] > mine[:, 1])
        sizes = [rows[i0:i1].sum() for _, i0, i1 in mine]
        assert max(sizes) <= rows.sum() / len(mine) + rows.max()
    assert list(plan[:, 0]) == sorted(plan[:, 0])


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**31), n_part=st.integers(1, 300), translate=st.booleans(),
       cores=st.integers(2, 4))
def test_rows_cut_over_the_cores_give_the_same_bits(seed, n_part, translate, cores):
    """With one block of states the rows are cut over the cores (here forced: SPLIT_WORK 0, a
    machine of 2-4 cores); H is the same bits as on one thread and equal to numpy."""
    model, x, w, shifts = _case(seed, n_part, translate)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(K, "SPLIT_WORK", 0)
        mp.setattr(K, "_cores", lambda: cores)
        h = entropy_exact(model, x, w, shifts)
    np.testing.assert_array_equal(h, entropy_exact(model, x, w, shifts, threads=False))
    np.testing.assert_allclose(h, entropy_vectorised(model, x, w, shifts), rtol=1e-9,
                               atol=1e-9)


def test_the_paper_sized_problem_is_cut_over_two_cores(monkeypatch):
    """150 distinct particles, the paper's 352 training images: above SPLIT_WORK, so on two
    cores the rows are cut in two tasks (and the same bits come out as on one thread)."""
    from repro.benchmarks.entropy import paper_problem
    model, x, w, shifts = paper_problem(150)
    seen = []
    run = K._run_tasks
    monkeypatch.setattr(K, "_cores", lambda: 2)
    monkeypatch.setattr(K, "_run_tasks", lambda task, n, args, threads: (
        seen.append((n, threads)), run(task, n, args, threads)))
    h = entropy_exact(model, x, w, shifts)
    h1 = entropy_exact(model, x, w, shifts, threads=False)
    assert seen == [(2, True), (1, False)]
    np.testing.assert_array_equal(h, h1)
