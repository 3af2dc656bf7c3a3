"""The tuner's loop constraints as CasADi expressions of the controller matrices.

- :func:`return_difference` — log |1 + L(z_i)|² on a frequency grid, L = -K(z) P(z): P(z_i) of
  the fixed plant is precomputed numerically, K(z_i) = Cc (z_i I - Ac)⁻¹ By + Dy is symbolic
  in the gains (complex arithmetic as real/imaginary pairs: the 2n_c real system
  [[aI - Ac, -bI], [bI, aI - Ac]] [Xr; Xi] = [By; 0] for z = a + jb, solved by ``ca.solve``).
- :class:`Damping` — the m smallest "effective" damping ratios of the closed-loop poles,
  ζ_eff = ζ + max(0, |s|/ω_b - 1) with s = ln(z)/T, so a pole leaving the band [0, ω_b) is
  released continuously; the Jacobian is the analytic eigenvalue derivative
  dλ = wᴴ dA v / (wᴴ v) (Wilkinson, *The Algebraic Eigenvalue Problem*, §2.8).
- :func:`log_spectral_bound` — Gelfand's bound log ‖A^M‖_F / M ≥ log ρ(A), M = 2^20.
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

SQUARINGS = 20


def return_difference(Ac, By, Cc, Dy, P, omega, ts):
    """log |1 + L(e^{jω_i T})|² for every ω_i (a column, MX).

    Ac (nc×nc), By (nc×ny), Cc (1×nc), Dy (1×ny): controller matrices (MX, symbolic in the
    gains); P: (len(ω), ny) complex plant response; ω [rad/s]; T = ``ts`` [s]."""
    nc, ny = Ac.shape[0], P.shape[1]
    sym = ca.SX if nc <= 8 else ca.MX     # SX: the small solve is expanded and CSE'd
    a, b = sym.sym("a"), sym.sym("b")
    pr, pi = sym.sym("pr", ny), sym.sym("pi", ny)
    A, B, C, D = sym.sym("Ac", nc, nc), sym.sym("By", nc, ny), sym.sym("Cc", 1, nc), \
        sym.sym("Dy", 1, ny)
    if nc:
        I = sym.eye(nc)
        M = ca.vertcat(ca.horzcat(a * I - A, -b * I), ca.horzcat(b * I, a * I - A))
        X = ca.solve(M, ca.vertcat(B, sym.zeros(nc, ny)))
        kr, ki = ca.mtimes(C, X[:nc, :]) + D, ca.mtimes(C, X[nc:, :])
    else:
        kr, ki = D, sym.zeros(1, ny)
    re = 1 - (ca.mtimes(kr, pr) - ca.mtimes(ki, pi))
    im = -(ca.mtimes(kr, pi) + ca.mtimes(ki, pr))
    F = ca.Function("return_difference", [A, B, C, D, a, b, pr, pi],
                    [ca.log(re ** 2 + im ** 2)])
    z = np.exp(1j * np.asarray(omega) * ts)
    out = F.map(len(z))(Ac, By, Cc, Dy, ca.DM(z.real).T, ca.DM(z.imag).T,
                        ca.DM(P.real.T), ca.DM(P.imag.T))
    return out.T


def log_spectral_bound(A, squarings=SQUARINGS):
    """log ‖A^M‖_F / M, M = 2^squarings, by normalized repeated squaring (≥ log ρ(A))."""
    nrm = ca.sqrt(ca.sumsqr(A))
    B = A / nrm
    logn = ca.log(nrm)
    for _ in range(squarings):
        B = ca.mtimes(B, B)
        n = ca.sqrt(ca.sumsqr(B))
        B = B / n
        logn = 2 * logn + ca.log(n)
    return logn / 2 ** squarings


def effective_damping(lam, ts, band):
    """(ζ_eff, s) of z-plane poles ``lam`` (poles at z = 0 get +inf)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.log(lam.astype(complex)) / ts
    ok = np.isfinite(s) & (s.imag >= 0)
    zeta = np.full(len(lam), np.inf)
    a = np.abs(s[ok])
    zeta[ok] = -s[ok].real / a + np.maximum(0.0, a / band - 1.0)
    return zeta, s


class Damping(ca.Callback):
    """The ``m`` smallest ζ_eff of eig(A_cl(z)) (ascending), with the exact Jacobian.

    ``fA``: z -> vec(A_cl) (column-major), ``dA``: z -> d vec(A_cl)/dz; ``band`` [rad/s]."""

    def __init__(self, name, fA, dA, m, ts, band, nz, jac=False):
        ca.Callback.__init__(self)
        self.fA, self.dA, self.m, self.ts, self.band, self.nz = fA, dA, m, ts, band, nz
        self.n = int(round(math.sqrt(fA.size1_out(0))))
        self.jac = jac
        self.construct(name, {"enable_fd": False})

    def get_n_in(self): return 1 if not self.jac else 2
    def get_n_out(self): return 1

    def get_sparsity_in(self, i):
        return ca.Sparsity.dense(self.nz) if i == 0 else ca.Sparsity.dense(self.m)

    def get_sparsity_out(self, i):
        return ca.Sparsity.dense(self.m) if not self.jac else ca.Sparsity.dense(self.m, self.nz)

    def _picks(self, z):
        A = np.asarray(self.fA(z)).reshape(self.n, self.n, order="F")
        lam, V = np.linalg.eig(A)
        zeta, s = effective_damping(lam, self.ts, self.band)
        order = np.argsort(zeta)[:self.m]
        return lam, V, zeta, s, order

    def eval(self, arg):
        z = np.asarray(arg[0]).ravel()
        lam, V, zeta, s, order = self._picks(z)
        vals = np.minimum(zeta[order], 10.0)     # far outside the band: constant, satisfied
        if not self.jac:
            return [np.r_[vals, np.full(self.m - len(vals), 10.0)]]
        W = np.linalg.inv(V).conj().T        # left eigenvectors: Wᴴ A = Λ Wᴴ
        dA = np.asarray(self.dA(z))           # (n², nz), column-major vec
        out = np.zeros((self.m, self.nz))
        for r, j in enumerate(order):
            if zeta[j] >= 10.0:
                continue
            v, w = V[:, j], W[:, j]
            G = np.outer(w.conj(), v) / (w.conj() @ v)      # dλ/dA_ab = conj(w_a) v_b / wᴴv
            ds = (G.ravel(order="F") @ dA) / (lam[j] * self.ts)
            sj = s[j]
            a = abs(sj)
            da = (np.conj(sj) * ds).real / a
            # ζ = -Re s / |s|: dζ = -(dRe s |s| - Re s d|s|) / |s|²; ramp: d|s| / ω_b
            out[r] = -(ds.real * a - sj.real * da) / a ** 2 + (da / self.band if a > self.band
                                                              else 0.0)
        return [out]

    def has_jacobian(self): return not self.jac

    def get_jacobian(self, name, inames, onames, opts):
        self._jcb = Damping(name, self.fA, self.dA, self.m, self.ts, self.band, self.nz, True)
        x = ca.MX.sym("x", self.nz)
        out = ca.MX.sym("out", ca.Sparsity(self.m, 1))
        return ca.Function(name, [x, out], [self._jcb(x, ca.MX.zeros(self.m))], inames, onames)
