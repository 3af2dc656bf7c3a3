"""IPOPT progress lines (an nlpsol iteration callback)."""
from __future__ import annotations

import casadi as ca


class IterationPrinter(ca.Callback):
    """IPOPT iteration callback printing progress."""

    def __init__(self, nx, ng, progress):
        ca.Callback.__init__(self)
        self.nx, self.ng, self.k, self.progress = nx, ng, 0, progress
        self.construct("iter", {})

    def get_n_in(self): return ca.nlpsol_n_out()
    def get_n_out(self): return 1
    def get_name_in(self, i): return ca.nlpsol_out(i)
    def get_name_out(self, i): return "ret"

    def get_sparsity_in(self, i):
        n = ca.nlpsol_out(i)
        if n == "f":
            return ca.Sparsity.dense(1)
        if n in ("x", "lam_x"):
            return ca.Sparsity.dense(self.nx)
        if n in ("g", "lam_g"):
            return ca.Sparsity.dense(self.ng)
        return ca.Sparsity(0, 0)

    def eval(self, arg):
        self.k += 1
        self.progress(f"ipopt iteration {self.k}: scaled objective {float(arg[1]):.6g}")
        return [0]
