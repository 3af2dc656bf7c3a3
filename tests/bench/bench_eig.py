"""Benchmark: first k exact roots λ of D(λ) = det M(λ) at many parameter points.

    python bench/bench_eig.py [--quick] [--points N] [--baseline-points n]

Compiled path: ``Model.eigenvalues_batch`` — the generated C root finder (bracketing on D,
trough probe for close pairs, safeguarded Newton with the AD derivative, all in C; the same
grid). Second compiled variant (``find_roots_batch``): the generated characteristic function (compiled C,
casadi.external) is mapped over the λ grid × ALL parameter points at once (in chunks), the
row-equilibrated D and D' come from batched numpy determinants, sign changes of D give the
brackets, and every bracket of every point is polished simultaneously by a vectorized
safeguarded Newton/bisection (same rules and tolerance as flexsym.runtime.roots.find_roots).
Troughs of |D| without a sign change where D' changes sign (possible close root pair) and
points with fewer than k roots in the first window fall back to the scalar ``find_roots``.
No row equilibration is needed here: positive row factors change neither the signs nor D/D'.

Baseline: ``sympy.lambdify((lam, *params), M)`` (numpy), numpy det on the same λ grid
(step 0.05 from 0.05, same window) for each point, ``scipy.optimize.brentq`` (xtol 1e-14) on
every bracket. Two flavours are timed: grid evaluated by one vectorized lambdify call per
point ("vec") and by a scalar loop over the grid ("loop"). The baseline is timed on a subset
of points and its per-point time extrapolated; roots are compared on that subset.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import flexsym
from flexsym.runtime.model import ROOT_LAM_MIN, ROOT_STEP, ROOT_TOL
from flexsym.runtime.roots import adaptive_grid, find_roots

LAM_MIN, STEP, TOL = ROOT_LAM_MIN, ROOT_STEP, ROOT_TOL


def window(k, lam_min=LAM_MIN, step=STEP):
    """The grid the C root finder marches (geometric near 0, then ``step``), up to λ = 20."""
    return adaptive_grid(lam_min, lam_min + max(20.0, 4.0 * k), step)


class BatchChar:
    """(lam[n], P[n, np]) -> M[n,5,5], dM[n,5,5] from the mapped compiled Function.

    Evaluated through ``Function.buffer()`` on numpy memory (no DM conversions); sizes are
    padded to a power of two (or the chunk size) so only a handful of maps is built.
    """

    def __init__(self, fn, chunk=1 << 17):
        self.fn, self.chunk, self.maps = fn, chunk, {}
        self.n_out = fn.n_out()
        self.nnz = [fn.sparsity_out(i).nnz() for i in range(self.n_out)]
        self.r3, self.c3 = (np.array(v) for v in fn.sparsity_out(3).get_triplet())
        assert self.nnz[0] == 25, "M is expected dense"

    def _map(self, n):
        if n not in self.maps:
            F = self.fn.map(n)
            buf, ev = F.buffer()
            outs = [np.empty(n * z) for z in self.nnz]
            for i, o in enumerate(outs):
                buf.set_res(i, memoryview(o))
            self.maps[n] = (F, buf, ev, outs)
        return self.maps[n]

    def __call__(self, lam, P, derivative=True):
        n_tot = lam.size
        M = np.empty((n_tot, 5, 5))
        dM = np.zeros((n_tot, 5, 5)) if derivative else None
        for s in range(0, n_tot, self.chunk):
            l, p = lam[s:s + self.chunk], P[s:s + self.chunk]
            n = l.size
            size = self.chunk if n == self.chunk else 1 << max(0, int(np.ceil(np.log2(n))))
            l = np.ascontiguousarray(np.concatenate([l, np.full(size - n, l[-1])]), float)
            p = np.ascontiguousarray(np.concatenate([p, np.repeat(p[-1:], size - n, axis=0)]),
                                     float)
            F, buf, ev, outs = self._map(size)
            buf.set_arg(0, memoryview(l))
            buf.set_arg(1, memoryview(p.ravel()))
            ev()
            M[s:s + n] = outs[0].reshape(size, 5, 5)[:n].transpose(0, 2, 1)  # column-major
            if derivative:
                dM[s:s + n, self.r3, self.c3] = outs[3].reshape(size, self.nnz[3])[:n]
        return M, dM


def det_and_dD(M, dM):
    """D = det M and D' = Σᵢ det(M, row i <- dMᵢ) in one stacked det call (no row scaling:
    positive row factors change neither signs nor the Newton step D/D')."""
    n = M.shape[-1]
    A = np.repeat(M[:, None], n + 1, axis=1)
    for i in range(n):
        A[:, i + 1, i, :] = dM[:, i, :]
    d = np.linalg.det(A)
    return d[:, 0], d[:, 1:].sum(axis=1)


def find_roots_batch(char, P, k, model=None, lam_min=LAM_MIN, step=STEP, tol=TOL,
                     points_per_chunk=500, max_iter=200):
    """First k roots for every row of P (n_points × n_params); returns (roots[n_points, k],
    number of points that needed the scalar fallback).

    ``char(lam[n], P[n, :]) -> (M, dM)`` batched. Grid: sign changes of D give brackets. A
    close root pair hides where |D| has a trough without a sign change: at discrete local
    minima of |D| the derivative is evaluated and the find_roots criterion (D' changes sign,
    |D| decreasing at the left end) applied; such points, and points with fewer than k sign
    changes in the window, use the scalar ``find_roots`` of ``model``.
    """
    grid = window(k, lam_min, step)
    G, npts = grid.size, P.shape[0]
    brackets = []
    need_fallback = np.zeros(npts, bool)
    for s in range(0, npts, points_per_chunk):
        Pc = P[s:s + points_per_chunk]
        nc = Pc.shape[0]
        M, _ = char(np.tile(grid, nc), np.repeat(Pc, G, axis=0), derivative=False)
        D = np.linalg.det(M).reshape(nc, G)
        sc = D[:, :-1] * D[:, 1:] < 0
        ez = D[:, :-1] == 0.0
        count = np.cumsum(sc | ez, axis=1)
        need_fallback[s:s + nc] |= count[:, -1] < k
        # troughs of |D| without sign change on either side, before the k-th root
        aD = np.abs(D)
        trough = np.zeros((nc, G), bool)
        trough[:, 1:-1] = ((aD[:, 1:-1] <= aD[:, :-2]) & (aD[:, 1:-1] <= aD[:, 2:])
                           & ~sc[:, :-1] & ~sc[:, 1:] & ~ez[:, :-1] & ~ez[:, 1:]
                           & (count[:, :-1] < k))
        ti, tg = np.nonzero(trough)
        if ti.size:
            idx = np.stack([tg - 1, tg, tg + 1], 1)
            Mt, dMt = char(grid[idx].ravel(), np.repeat(Pc[ti], 3, axis=0))
            Dt, dDt = det_and_dD(Mt, dMt)
            Dt, dDt = Dt.reshape(-1, 3), dDt.reshape(-1, 3)
            pair = np.zeros(ti.size, bool)
            for j in (0, 1):
                pair |= (dDt[:, j] * dDt[:, j + 1] < 0) & (Dt[:, j] * dDt[:, j] < 0)
            need_fallback[s + ti[pair]] = True
        pi, gi = np.nonzero((sc | ez) & (count <= k))
        brackets.append(np.column_stack([pi + s, grid[gi], np.where(ez[pi, gi], grid[gi],
                                                                      grid[gi + 1]), D[pi, gi]]))
    br = np.concatenate(brackets)
    owner = br[:, 0].astype(int)
    a, b, Da = br[:, 1].copy(), br[:, 2].copy(), br[:, 3].copy()
    x = 0.5 * (a + b)
    done = a == b
    x[done] = a[done]
    for _ in range(max_iter):
        act = np.nonzero(~done)[0]
        if act.size == 0:
            break
        M, dM = char(x[act], P[owner[act]])
        D, dD = det_and_dD(M, dM)
        xa, aa, ba, Daa = x[act], a[act], b[act], Da[act]
        zero = D == 0.0
        left = D * Daa < 0
        ba = np.where(left, xa, ba)
        aa = np.where(left, aa, xa)
        Daa = np.where(left, Daa, D)
        with np.errstate(divide="ignore", invalid="ignore"):
            xn = xa - np.where(dD != 0, D / dD, np.inf)
        xn = np.where((aa < xn) & (xn < ba), xn, 0.5 * (aa + ba))
        tl = tol * np.maximum(1.0, np.abs(xa))
        conv = (np.abs(xn - xa) <= tl) | ((ba - aa) <= tl)
        xn = np.where(zero, xa, xn)
        x[act], a[act], b[act], Da[act] = xn, aa, ba, Daa
        done[act] = zero | conv
    roots = np.full((npts, k), np.nan)
    order = np.lexsort((x, owner))
    owner_s, x_s = owner[order], x[order]
    starts = np.searchsorted(owner_s, np.arange(npts))
    ends = np.searchsorted(owner_s, np.arange(npts), side="right")
    for i in range(npts):
        r = x_s[starts[i]:ends[i]][:k]
        roots[i, :len(r)] = r
    fb = np.nonzero(need_fallback)[0]
    if fb.size:
        if model is None:
            raise RuntimeError(f"{fb.size} points need the scalar fallback but no model given")
        for i in fb:
            roots[i] = find_roots(lambda g: model.D(g, P[i]), k, lam_min=lam_min, step=step,
                                  tol=tol)
    return roots, int(fb.size)


# -- baseline ---------------------------------------------------------------------------------
def make_baseline(k):
    import sympy as sp
    from scipy.optimize import brentq

    from flexsym.derive.config import load_config
    from flexsym.derive.exact import lam
    from flexsym.derive.model import derive_configuration

    der = derive_configuration(load_config("hub_beam"))
    Msym = der.exact.matrix
    syms = list(der.param_symbols)
    f_mat = sp.lambdify((lam, *syms), Msym, "numpy")          # scalar λ -> 5x5 array
    f_ent = sp.lambdify((lam, *syms), list(Msym), "numpy")    # entries (vectorizable in λ)
    grid = window(k)

    def D_scalar(x, p):
        return np.linalg.det(np.asarray(f_mat(x, *p), float))

    def D_grid_vec(p):
        ent = np.broadcast_arrays(*f_ent(grid, *p), grid)[:-1]
        return np.linalg.det(np.stack(ent, -1).reshape(grid.size, 5, 5).astype(float))

    def D_grid_loop(p):
        return np.array([D_scalar(x, p) for x in grid])

    def roots_marching(p):
        """Scalar march along the grid, stopping at the k-th bracket (as the C path does)."""
        out, Da = [], D_scalar(grid[0], p)
        for a, b in zip(grid[:-1], grid[1:]):
            Db = D_scalar(b, p)
            if Da * Db < 0:
                out.append(brentq(D_scalar, a, b, args=(p,), xtol=1e-14,
                                  rtol=4 * np.finfo(float).eps, maxiter=200))
                if len(out) == k:
                    break
            Da = Db
        return np.array(out + [np.nan] * (k - len(out)))

    def roots(p, vectorized):
        if not vectorized:
            return roots_marching(p)
        D = D_grid_vec(p)
        out = []
        for i in np.nonzero(D[:-1] * D[1:] < 0)[0]:
            out.append(brentq(D_scalar, grid[i], grid[i + 1], args=(p,), xtol=1e-14,
                              rtol=4 * np.finfo(float).eps, maxiter=200))
            if len(out) == k:
                break
        return np.array(out + [np.nan] * (k - len(out)))

    return roots, der.parameters


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="300 points, baseline on 100")
    ap.add_argument("--points", type=int, default=None)
    ap.add_argument("--baseline-points", type=int, default=None)
    ap.add_argument("--k", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    N = args.points or (300 if args.quick else 10000)
    nb = min(N, args.baseline_points or (100 if args.quick else 200))
    k = args.k

    m = flexsym.load("hub_beam", method="exact")
    names = list(m.parameter_names)
    p0 = m.params()
    rng = np.random.default_rng(args.seed)
    P = np.tile(p0, (N, 1))
    P[:, names.index("R")] = rng.uniform(1.0, 10.0, N)
    P[:, names.index("J")] = rng.uniform(0.1, 2.0, N)

    # compiled path: the generated C root finder (bracketing + trough probe + Newton, all in C)
    m.eigenvalues_batch(P[:10], k)                      # warm-up: compile/load the library
    t0 = time.perf_counter()
    R_c = m.eigenvalues_batch(P, k)
    t_c = time.perf_counter() - t0

    # a second compiled variant: generated M(λ) mapped over grid × points, numpy dets
    char = BatchChar(m.function("characteristic"))
    nmap = min(N, 2000)
    find_roots_batch(char, P[:min(nmap, 500)], k, model=m)
    t0 = time.perf_counter()
    R_m, n_fb = find_roots_batch(char, P[:nmap], k, model=m)
    t_m = time.perf_counter() - t0

    base, order = make_baseline(k)
    assert list(order) == names, (order, names)
    t0 = time.perf_counter()
    R_v = np.array([base(P[i], True) for i in range(nb)])
    t_v = time.perf_counter() - t0
    nl = max(1, nb // 4)
    t0 = time.perf_counter()
    R_l = np.array([base(P[i], False) for i in range(nl)])
    t_l = time.perf_counter() - t0

    # the numpy reference root finder (runtime/roots.py, the C one's test oracle) on the pure
    # CasADi module, on a few points
    ms = flexsym.load("hub_beam", method="exact", backend="casadi")
    ns = min(nb, 50)
    t0 = time.perf_counter()
    R_s = np.array([find_roots(lambda g, p=P[i]: ms.D(g, p), k, lam_min=LAM_MIN, step=STEP,
                               tol=TOL, rate=lambda g, p=P[i]: ms.phase_rate(g, p))
                    for i in range(ns)])
    t_s = time.perf_counter() - t0

    rel = lambda A, B: np.nanmax(np.abs(A - B) / np.maximum(1.0, np.abs(B)))
    err_v, err_l, err_s = rel(R_c[:nb], R_v), rel(R_c[:nl], R_l), rel(R_c[:ns], R_s)
    err_m = rel(R_c[:nmap], R_m)

    pc = t_c / N
    rows = [
        (f"compiled C root finder, eigenvalues_batch ({N} pts)", N, t_c, pc),
        (f"compiled M(λ) mapped + numpy batch ({nmap} pts)", nmap, t_m, t_m / nmap),
        (f"numpy find_roots on the casadi module ({ns} pts)", ns, t_s, t_s / ns),
        (f"baseline lambdify vec-grid+brentq ({nb} pts)", nb, t_v, t_v / nb),
        (f"baseline lambdify loop-grid+brentq ({nl} pts)", nl, t_l, t_l / nl),
    ]
    print(f"first {k} roots, R~U[1,10], J~U[0.1,2], grid {window(k)[0]:g}:{STEP:g}:{window(k)[-1]:g}"
          f" ({window(k).size} pts), {n_fb} scalar fallbacks")
    print(f"{'path':<50}{'points':>7}{'total [s]':>11}{'per point [ms]':>16}")
    for name, n, t, per in rows:
        print(f"{name:<50}{n:>7}{t:>11.3f}{per * 1e3:>16.4f}")
    print("baseline per-point times measured on the subset and extrapolated to "
          f"{N} points: vec {t_v / nb * N:.1f} s, loop {t_l / nl * N:.1f} s")
    print(f"max rel. root difference compiled vs baseline-vec ({nb} pts): {err_v:.2e}, "
          f"vs baseline-loop ({nl}): {err_l:.2e}, vs mapped ({nmap}): {err_m:.2e}, "
          f"vs numpy find_roots ({ns}): {err_s:.2e}  "
          f"-> {'OK' if max(err_v, err_l, err_s, err_m) < 1e-10 else 'MISMATCH'} (tol 1e-10)")
    print(f"ratio per point (plain baseline = scalar lambdify + brentq, marching): "
          f"{t_l / nl / pc:.1f}x   (goal >= 100x)")
    print(f"ratio per point vs the vectorized-grid baseline: {t_v / nb / pc:.1f}x; "
          f"vs numpy find_roots on the casadi module: {t_s / ns / pc:.1f}x")


if __name__ == "__main__":
    main()
