"""Object correspondence between successive scans (Kluge 2002, sections 3 and 7, reconstructed).

The paper represents "the motion of object shapes in successive scan images as flows in
bipartite graphs" and obtains "plausible assignments of objects from successive scans" by
"optimization (maximum flow, minimum cost, maximum weighted matching)" (section 7), with a
"restriction to a local search for correspondents" (section 3.2, cited in section 6) and metric
edge costs (end of section 3).

Reconstructed network, for old objects ``U`` (scan t-1) and new objects ``V`` (scan t)::

    s --(cap 1, cost 0)--> u  for u in U
    u --(cap 1, cost c(u, v) = ||g_u - g_v||_2)--> v   only if c(u, v) <= r_gate   (local search)
    v --(cap 1, cost 0)--> t  for v in V

where ``g`` is the centre of gravity.  A maximum ``s-t`` flow of minimum cost in this network
is integral (unit capacities) and is exactly a maximum-cardinality matching of minimum total
cost among the gated edges, i.e. a maximum weighted matching.  We solve it as a rectangular
assignment problem (``scipy.optimize.linear_sum_assignment``) in which forbidden pairs cost
``BIG > min(|U|, |V|) * r_gate``: every optimum then first maximises the number of real pairs
(the maximum flow) and then minimises their cost (the minimum cost).

``flow_assign_networkx`` builds the literal network and calls ``networkx.max_flow_min_cost``;
it is the slow, obviously-correct reference.  ``greedy_assign`` is the predecessor system's
greedy nearest-neighbour search among centres of gravity (Prassler et al. 1998, ref. [10]).
"""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from repro.checks import as_array, as_choice, as_real, show

__all__ = [
    "gate_radius",
    "cost_matrix",
    "flow_assign",
    "flow_assign_networkx",
    "greedy_assign",
    "brute_force_assign",
    "assignment_cost",
]

#: integer cost scale used for the networkx reference (micrometres)
NX_COST_SCALE = 1_000_000


def gate_radius(dt: float, v_max: float = 2.0, margin: float = 0.3) -> float:
    """Local-search radius ``r_gate = v_max * dt + margin`` (m).

    An object moving at most ``v_max`` (m/s) moves at most ``v_max * dt`` between scans; the
    margin absorbs the jitter of the centre of gravity when the visible part of an object
    changes. All three must be finite.
    """
    dt = as_real("gate_radius: dt", dt, lo=0, lo_open=True)
    v_max = as_real("gate_radius: v_max", v_max, lo=0)
    margin = as_real("gate_radius: margin", margin, lo=0)
    return float(v_max * dt + margin)


def _gate(gate) -> float:
    """The local-search radius: a finite number >= 0 (m)."""
    return as_real("gate", gate, lo=0)


def _check_cost(cost, old, new) -> np.ndarray:
    """(n, m) edge costs: >= 0, no NaN (inf: never within the gate), matching old and new."""
    c = as_array("cost", cost, shape=(None, None), finite=False)
    if np.any(np.isnan(c)) or np.any(c < 0):
        raise ValueError("cost must be >= 0 without NaN (inf marks a pair that never matches)")
    if old is not None and new is not None:
        n, m = len(_as_points(old)), len(_as_points(new))
        if c.shape != (n, m):
            raise ValueError(f"cost has shape {c.shape}, expected ({n}, {m}) for {n} old and "
                             f"{m} new objects")
    return c


def _as_points(a) -> np.ndarray:
    a = as_array("centres of gravity", a, finite=False)
    if a.size == 0:
        return np.zeros((0, 2))
    if a.ndim != 2 or a.shape[1] != 2:
        raise ValueError(f"expected an (n, 2) array of centres of gravity, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("centres of gravity contain NaN or inf")
    return a


def cost_matrix(old, new) -> np.ndarray:
    """Metric edge costs ``c(u, v) = ||g_u - g_v||_2`` between all old/new pairs, (n, m)."""
    return _cost(_as_points(old), _as_points(new))


def _cost(old: np.ndarray, new: np.ndarray) -> np.ndarray:
    return np.hypot(old[:, None, 0] - new[None, :, 0], old[:, None, 1] - new[None, :, 1])


def _empty_pairs() -> tuple[np.ndarray, np.ndarray]:
    return np.zeros(0, dtype=int), np.zeros(0, dtype=int)


#: above this many old x new pairs the sparse, component-wise solver is used
DENSE_LIMIT = 150 * 150
#: old objects per batched assignment in the component solver
_BATCH = 48


def flow_assign(old, new, gate: float, cost: np.ndarray | None = None, method: str = "auto"):
    """Minimum-cost maximum flow in the gated bipartite network (fast form).

    Parameters
    ----------
    old, new : (n, 2), (m, 2) arrays
        Centres of gravity of the objects of the previous and the current scan.
    gate : float
        Local-search radius; pairs further apart are not connected.
    cost : (n, m) array, optional
        Precomputed costs (default: :func:`cost_matrix`); forces the dense solver.
    method : {"auto", "dense", "components"}
        ``dense``: one rectangular assignment over all pairs.  ``components``: gated edges from
        a k-d tree, the network split into its connected components (the flow decomposes over
        them), and one small assignment per component; single-edge and star components are
        solved directly.  ``auto`` picks ``components`` above ``DENSE_LIMIT`` pairs.

    Returns
    -------
    rows, cols : int arrays
        Matched pairs ``(old[rows[k]], new[cols[k]])``, sorted by ``rows``.  Empty when either
        side is empty or no pair lies within the gate.
    """
    if method not in ("auto", "dense", "components"):
        raise ValueError(f"method must be 'auto', 'dense' or 'components', "
                         f"got {show(method)}")
    gate = _gate(gate)
    if cost is not None:
        cost = _check_cost(cost, old, new)
    else:
        old = _as_points(old)
        new = _as_points(new)
        big_problem = old.shape[0] * new.shape[0] > DENSE_LIMIT
        if method == "components" or (method == "auto" and big_problem):
            return _flow_components(old, new, float(gate))
        cost = _cost(old, new)
    n, m = cost.shape
    if n == 0 or m == 0:
        return _empty_pairs()
    allowed = cost <= gate
    row_any = allowed.any(axis=1)
    if not row_any.any():
        return _empty_pairs()
    col_any = allowed.any(axis=0)
    if row_any.all() and col_any.all():
        ri, ci, sub, sub_allowed = None, None, cost, allowed
    else:  # rows/cols touched by no allowed edge cannot be matched: drop them
        ri = np.flatnonzero(row_any)
        ci = np.flatnonzero(col_any)
        sub = cost[np.ix_(ri, ci)]
        sub_allowed = allowed[np.ix_(ri, ci)]
    big = (min(sub.shape) + 1) * (float(gate) + 1.0)
    r, k = linear_sum_assignment(np.where(sub_allowed, sub, big))
    ok = sub_allowed[r, k]
    r, k = r[ok], k[ok]
    if ri is None:
        return r, k
    return ri[r], ci[k]


def _flow_components(old: np.ndarray, new: np.ndarray, gate: float):
    """Component-wise solution of the same network (see :func:`flow_assign`)."""
    n, m = old.shape[0], new.shape[0]
    if n == 0 or m == 0:
        return _empty_pairs()
    sdm = cKDTree(old).sparse_distance_matrix(cKDTree(new), gate, output_type="ndarray")
    if sdm.shape[0] == 0:
        return _empty_pairs()
    i = sdm["i"].astype(np.int64)
    j = sdm["j"].astype(np.int64)
    d = sdm["v"].astype(float)
    g = coo_matrix((np.ones(i.size), (i, n + j)), shape=(n + m, n + m)).tocsr()
    _, lab = connected_components(g, directed=False)
    el = lab[i]
    order = np.lexsort((j, i, el))
    i, j, d, el = i[order], j[order], d[order], el[order]
    starts = np.flatnonzero(np.r_[True, el[1:] != el[:-1]])
    ends = np.r_[starts[1:], el.size]
    seg = np.repeat(np.arange(starts.size), ends - starts)
    el = seg  # components renumbered 0..C-1
    star = (np.minimum.reduceat(i, starts) == np.maximum.reduceat(i, starts)) | (
        np.minimum.reduceat(j, starts) == np.maximum.reduceat(j, starts)
    )
    # a star (one old or one new node): the maximum flow is one unit on its cheapest edge
    best = np.full(starts.size, -1)
    cheapest = np.lexsort((d, seg))  # by component, then by cost
    firsts = cheapest[np.r_[True, seg[cheapest][1:] != seg[cheapest][:-1]]]
    best[seg[firsts]] = firsts
    pick = best[star]
    rows, cols = [i[pick]], [j[pick]]
    # local node numbers inside each component (vectorised), then one assignment each
    key_o = el * (n + 1) + i
    key_n = el * (m + 1) + j
    uo, li = np.unique(key_o, return_inverse=True)
    un, lj = np.unique(key_n, return_inverse=True)
    node_old = np.column_stack([uo // (n + 1), uo % (n + 1)])
    node_new = np.column_stack([un // (m + 1), un % (m + 1)])
    o_start = np.searchsorted(node_old[:, 0], np.arange(starts.size))
    n_start = np.searchsorted(node_new[:, 0], np.arange(starts.size))
    li = li - o_start[el]
    lj = lj - n_start[el]
    o_cnt = np.diff(np.r_[o_start, node_old.shape[0]])
    n_cnt = np.diff(np.r_[n_start, node_new.shape[0]])
    # batch small components into one assignment each (exact: the block-diagonal problem
    # decomposes, every off-block pair costs BIG like a non-edge)
    ns = np.flatnonzero(~star)
    if ns.size:
        oc, nc = o_cnt[ns], n_cnt[ns]
        o_excl = np.cumsum(oc) - oc
        n_excl = np.cumsum(nc) - nc
        grp = o_excl // _BATCH
        first = np.r_[True, grp[1:] != grp[:-1]]
        gstart = np.flatnonzero(first)
        gid = np.cumsum(first) - 1
        o_off = np.zeros(starts.size, dtype=np.int64)
        n_off = np.zeros(starts.size, dtype=np.int64)
        comp_grp = np.full(starts.size, -1)
        o_off[ns] = o_excl - o_excl[gstart][gid]
        n_off[ns] = n_excl - n_excl[gstart][gid]
        comp_grp[ns] = gid
        e_sel = np.flatnonzero(~star[el])
        eg = comp_grp[el[e_sel]]
        er = o_off[el[e_sel]] + li[e_sel]
        ec = n_off[el[e_sel]] + lj[e_sel]
        ei, ej, ed = i[e_sel], j[e_sel], d[e_sel]
        bounds = np.r_[0, np.flatnonzero(eg[1:] != eg[:-1]) + 1, e_sel.size].tolist()
        for s0, s1 in zip(bounds[:-1], bounds[1:], strict=True):
            rr, cc = er[s0:s1], ec[s0:s1]
            shape = (int(rr.max()) + 1, int(cc.max()) + 1)
            big = (min(shape) + 1) * (gate + 1.0)
            cm = np.full(shape, big)
            cm[rr, cc] = ed[s0:s1]
            rmap = np.empty(shape[0], dtype=np.int64)
            cmap = np.empty(shape[1], dtype=np.int64)
            rmap[rr] = ei[s0:s1]
            cmap[cc] = ej[s0:s1]
            r, k = linear_sum_assignment(cm)
            ok = cm[r, k] < big
            rows.append(rmap[r[ok]])
            cols.append(cmap[k[ok]])
    r = np.concatenate(rows)
    k = np.concatenate(cols)
    o = np.argsort(r)
    return r[o], k[o]


def flow_network(old, new, gate: float) -> nx.DiGraph:
    """The literal network of the module docstring, with integer costs (micrometres)."""
    gate = _gate(gate)
    cost = cost_matrix(old, new)
    n, m = cost.shape
    g = nx.DiGraph()
    g.add_node("s")
    g.add_node("t")
    for i in range(n):
        g.add_edge("s", ("u", i), capacity=1, weight=0)
    for j in range(m):
        g.add_edge(("v", j), "t", capacity=1, weight=0)
    ii, jj = np.nonzero(cost <= gate)
    for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
        g.add_edge(("u", i), ("v", j), capacity=1, weight=int(round(cost[i, j] * NX_COST_SCALE)))
    return g


def flow_assign_networkx(old, new, gate: float):
    """Reference: ``networkx.max_flow_min_cost`` on :func:`flow_network`.  Same output as
    :func:`flow_assign` (up to ties, which have probability zero for continuous positions)."""
    g = flow_network(old, new, gate)
    flow = nx.max_flow_min_cost(g, "s", "t")
    pairs = []
    for node, out in flow.items():
        if isinstance(node, tuple) and node[0] == "u":
            for dst, f in out.items():
                if f > 0:
                    pairs.append((node[1], dst[1]))
    if not pairs:
        return _empty_pairs()
    pairs.sort()
    p = np.asarray(pairs, dtype=int)
    return p[:, 0], p[:, 1]


def greedy_assign(old, new, gate: float, order: str = "sequential", cost=None):
    """Greedy nearest-neighbour correspondence among centres of gravity (the baseline).

    ``order="sequential"``: old objects in scan order each take the nearest still-free new
    object within the gate (the classic greedy nearest-neighbour search).
    ``order="global"``: repeatedly take the globally closest free pair within the gate.
    """
    as_choice("order", order, ("sequential", "global"))
    gate = _gate(gate)
    if cost is None:
        cost = cost_matrix(old, new)
    else:
        cost = _check_cost(cost, old, new)
    n, m = cost.shape
    if n == 0 or m == 0:
        return _empty_pairs()
    rows, cols = [], []
    if order == "sequential":
        free = np.ones(m, dtype=bool)
        for i in range(n):
            c = np.where(free & (cost[i] <= gate), cost[i], np.inf)
            j = int(np.argmin(c))
            if np.isfinite(c[j]):
                rows.append(i)
                cols.append(j)
                free[j] = False
    elif order == "global":
        ii, jj = np.nonzero(cost <= gate)
        idx = np.argsort(cost[ii, jj], kind="stable")
        used_r = np.zeros(n, dtype=bool)
        used_c = np.zeros(m, dtype=bool)
        for k in idx.tolist():
            i, j = int(ii[k]), int(jj[k])
            if not used_r[i] and not used_c[j]:
                used_r[i] = used_c[j] = True
                rows.append(i)
                cols.append(j)
    else:
        raise ValueError(f"order must be 'sequential' or 'global', got {order!r}")
    if not rows:
        return _empty_pairs()
    o = np.argsort(rows)
    return np.asarray(rows, dtype=int)[o], np.asarray(cols, dtype=int)[o]


def assignment_cost(cost: np.ndarray, rows, cols) -> tuple[int, float]:
    """(number of pairs, total cost) of an assignment."""
    cost = _check_cost(cost, None, None)
    rows = as_array("rows", rows, shape=(None,), kind="int")
    cols = as_array("cols", cols, shape=(None,), kind="int")
    if rows.shape != cols.shape:
        raise ValueError(f"rows and cols must have the same length, got {rows.size} and "
                         f"{cols.size}")
    if rows.size and (rows.min() < 0 or rows.max() >= cost.shape[0] or cols.min() < 0
                      or cols.max() >= cost.shape[1]):
        raise ValueError(f"rows / cols must index the {cost.shape} cost matrix")
    return int(rows.size), float(cost[rows, cols].sum()) if rows.size else 0.0


def brute_force_assign(old, new, gate: float):
    """Exhaustive optimum for small cases: among all matchings using gated edges, the one with
    the most pairs and, among those, the least total cost.  Exponential; use n, m <= 6."""
    gate = _gate(gate)
    cost = cost_matrix(old, new)
    n, m = cost.shape
    if n > 7 or m > 7:
        raise ValueError("brute_force_assign is exponential; use at most 7 objects per side")
    best = (0, 0.0, ())
    cols = list(range(m))
    # every injective partial map old -> new: choose for each old object a new one or None
    for choice in itertools.product([None, *cols], repeat=n):
        used = [c for c in choice if c is not None]
        if len(used) != len(set(used)):
            continue
        pairs = tuple((i, c) for i, c in enumerate(choice) if c is not None)
        if any(cost[i, c] > gate for i, c in pairs):
            continue
        k = len(pairs)
        tot = float(sum(cost[i, c] for i, c in pairs))
        if k > best[0] or (k == best[0] and tot < best[1] - 1e-12):
            best = (k, tot, pairs)
    if not best[2]:
        return _empty_pairs()
    p = np.asarray(best[2], dtype=int)
    return p[:, 0], p[:, 1]


def weighted_flow(old, new, w_old, w_new, gate: float) -> np.ndarray:
    """Minimum-cost maximum flow with object sizes as capacities (networkx; small scenes).

    The variant the paper's section 6 hints at ("a significant flow into one node from two
    predecessors"): ``s -> u`` has capacity ``w_u`` (e.g. the number of scan points of object
    ``u``), ``v -> t`` capacity ``w_v``, gated edges ``u -> v`` are uncapacitated with cost
    ``||g_u - g_v||``.  Returns the (n, m) integer flow matrix.
    """
    gate = _gate(gate)
    old = _as_points(old)
    new = _as_points(new)
    w_old = _capacities("w_old", w_old)
    w_new = _capacities("w_new", w_new)
    if w_old.size != old.shape[0] or w_new.size != new.shape[0]:
        raise ValueError("one weight per object is needed")
    if np.any(w_old < 0) or np.any(w_new < 0):
        raise ValueError("capacities must be >= 0")
    n, m = old.shape[0], new.shape[0]
    out = np.zeros((n, m), dtype=int)
    if n == 0 or m == 0:
        return out
    cost = _cost(old, new)
    g = nx.DiGraph()
    for i in range(n):
        g.add_edge("s", ("u", i), capacity=int(w_old[i]), weight=0)
    for j in range(m):
        g.add_edge(("v", j), "t", capacity=int(w_new[j]), weight=0)
    ii, jj = np.nonzero(cost <= gate)
    for i, j in zip(ii.tolist(), jj.tolist(), strict=True):
        g.add_edge(("u", i), ("v", j), weight=int(round(cost[i, j] * NX_COST_SCALE)))
    flow = nx.max_flow_min_cost(g, "s", "t")
    for i in range(n):
        for dst, f in flow[("u", i)].items():
            out[i, dst[1]] = f
    return out


def _capacities(name: str, w) -> np.ndarray:
    """Integer capacities (e.g. numbers of scan points), one per object; [] for none."""
    if isinstance(w, (list, tuple)) and len(w) == 0:
        return np.zeros(0, dtype=int)
    return as_array(name, w, kind="int").ravel().astype(int)


def merge_hints(flow: np.ndarray, w_new, min_frac: float = 0.25) -> np.ndarray:
    """New objects that receive a significant flow (>= ``min_frac`` of their capacity) from at
    least two predecessors: candidates for a wrongly merged object (section 6).

    ``flow`` is the (n, m) non-negative flow of :func:`weighted_flow`, ``w_new`` the m
    capacities of the new objects, ``min_frac`` in (0, 1].
    """
    flow = as_array("flow", flow, shape=(None, None), nonneg=True)
    w_new = as_array("w_new", w_new, nonneg=True).ravel()
    min_frac = as_real("min_frac", min_frac, lo=0, hi=1, lo_open=True)
    if w_new.size != flow.shape[1]:
        raise ValueError(f"w_new has {w_new.size} capacities, the flow {flow.shape[1]} new "
                         "objects")
    if flow.size == 0:
        return np.zeros(0, dtype=int)
    sig = flow >= min_frac * np.maximum(w_new[None, :], 1.0)
    return np.flatnonzero(sig.sum(axis=0) >= 2)
