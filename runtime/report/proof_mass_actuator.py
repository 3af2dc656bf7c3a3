"""Report sections of the flexible-satellite family: a cantilevered beam with a tip mass and a
proof-mass actuator on a rigid hub (seed 002).

Every number is computed here from the flexsym API (exact method, system modes, FEM, the rate
regulator of :mod:`flexsym.runtime.control`); the only external numbers are the legible
entries of the paper's Table 1, read from the configuration's reference data
(``reference = ...``, shipped as generated/<name>/reference.toml).
"""
from __future__ import annotations

import math
import tomllib

import numpy as np

from .context import BaseContext  # noqa: E402
from .tables import _g, _table  # noqa: E402

CONTROLLER = "pma_velocity"
ZETA = 0.002                 # structural damping of every mode (the paper)
GAIN_TABLE_MODES = range(2, 8)   # system modes: the PMA's own mode + 1..6 beam modes
DAMPING_TARGET_DECAY = 0.03      # 1/s: what ζ = 0.05 on the 0.7 rad/s suspension mode gives


class Context(BaseContext):
    """The satellite report's context: the exact model, the actuator-free variant on demand, the
    reference data."""
    PREAMBLE = ("Source: seed 002, active vibration control of a flexible satellite by a "
                "proof-mass actuator. Symbols: θ the hub (satellite) angle [rad], the maneuver "
                "θ̈(t) [rad/s²]; w(x, t) the beam deflection in the hub frame [m], w(L) the "
                "paper's y(L); v the proof-mass stroke [m]; u the PMA motor force [N]; M the tip "
                "mass, μ = M/ρAL; λ the wavenumber, ω = λ² √(EI/ρAL⁴) [rad/s]; ζ damping ratios.")
    def __init__(self, config_name, out_dir, progress):
        super().__init__(config_name, out_dir, progress)
        self.p = self.exact.params()
        self._clamped = None

    def clamped(self):
        """The beam with its tip mass alone (actuator removed), hub prescribed."""
        if self._clamped is None:
            self._clamped = self.model("exact", assumptions={"pma": False},
                                       progress=self.progress)
        return self._clamped

    def beam_mass(self):
        """ρAL of the default set [kg]."""
        v = dict(zip(self.exact.parameter_names, self.p))
        return v["rho"] * v["A"] * v["L"]

    def reference(self):
        """The configuration's reference data (Table 1 entries), or None."""
        path = self.exact.folder / "reference.toml"
        return tomllib.loads(path.read_text()) if path.exists() else None


# -- 1. frequency equation, Table 1 ------------------------------------------------------------
def section_table1(c: Context):
    """Section 1: the derived frequency equation's roots against the legible Table 1 entries."""
    m = c.clamped()
    ref = c.reference()
    mb = c.beam_mass()
    masses = ref["tip_masses"] if ref else [0.0, 10.0, 162.0]
    s = ("## 1. Frequency equation and Table 1 (actuator removed)\n\n"
         "Derived boundary conditions give, for the clamped beam with a tip mass M "
         "(μ = M/ρAL, ω = λ² √(EI/ρAL⁴)):\n\n"
         "    1 + cos λ cosh λ + μ λ (cos λ sinh λ − sin λ cosh λ) = 0\n\n"
         f"Beam of the `{m.default_set}` set: ρAL = {_g(mb)} kg. Tip masses: those inferred "
         "from the paper's columns (reference data note). ω in rad/s.\n\n")
    rows, worst = [], 0.0
    for j, M in enumerate(masses):
        lam = m.eigenvalues(3, {"M_tip": M})
        w = m.natural_frequencies(3, {"M_tip": M})
        pub = [ref["mode2"][j], ref["mode3"][j]] if ref else [None, None]
        err = [(w[k + 1] - pub[k]) / pub[k] if pub[k] else None for k in range(2)]
        worst = max([worst] + [abs(e) for e in err if e is not None])
        rows.append([_g(M, 4), _g(M / mb, 4), lam[0], w[0], w[1], pub[0], err[0], w[2], pub[1],
                     err[1]])
    s += _table(["M [kg]", "μ", "λ₁", "ω₁", "ω₂", "ω₂ (paper)", "rel. err", "ω₃",
                 "ω₃ (paper)", "rel. err"], rows)
    if ref:
        s += (f"\nLargest relative difference from the legible entries: {_g(worst, 3)} "
              f"(source: {ref.get('source', 'reference.toml')}; mode 1 is not legible).\n")
    return s


# -- 2. pole-zero maps (Figs. 2-3) -------------------------------------------------------------
def section_pole_zero(c: Context):
    """Section 2: pole-zero maps for two tip masses; the zeros do not depend on M."""
    from .. import pole_zero
    m = c.clamped()
    maps, zs = {}, []
    for M in (10.0, 162.0):
        poles, zeros = pole_zero.pole_zero(m, "tip_deflection", "tip_force", 4, {"M_tip": M})
        maps[f"M = {M:g} kg"] = (poles, zeros)
        zs.append(np.sort(zeros[zeros.imag > 0].imag))
    pole_zero.plot(c.out / "pole_zero.png", maps,
                   "tip force → tip deflection (actuator removed)")
    n = min(len(z) for z in zs)
    diff = float(np.max(np.abs(zs[0][:n] - zs[1][:n]) / zs[1][:n]))
    rows = [[str(k + 1), zs[0][k], zs[1][k]] for k in range(n)]
    s = ("## 2. Pole-zero maps of tip force → tip deflection (Figs. 2–3)\n\n"
         "![pole-zero maps](pole_zero.png)\n\n"
         "The zeros are those of the beam pinned at the tip (the tip mass cannot move), so they "
         "do not depend on M:\n\n")
    s += _table(["zero", "ω [rad/s], M = 10 kg", "ω [rad/s], M = 162 kg"], rows)
    s += f"\nLargest relative difference between the two masses: {_g(diff, 3)}.\n"
    return s


# -- 3. the PMA loop: gain formula, tuned gains, damping achieved --------------------------------
def _fundamental(P):
    """ω of the beam fundamental: the mode the tip-rate gain targets."""
    from ..control.plant import dominant_mode
    return dominant_mode(P, "tip_deflection")[0]


def _achieved(P, real):
    """(ζ of the closed-loop pole nearest the beam fundamental, min ζ of all, min|1+L|)."""
    from ..control import assess, closed_loop
    cl = closed_loop(P, real)
    s = cl.s_poles[np.isfinite(cl.s_poles) & (cl.s_poles.imag > 1e-9)]
    w1 = _fundamental(P)
    j = int(np.argmin(np.abs(np.abs(s) - w1)))
    zeta = -s.real / np.abs(s)
    return float(zeta[j]), float(zeta.min()), assess(P, real, _requirements())


def _requirements():
    from ..control import Requirements
    return Requirements()


def section_gains(c: Context):
    """Section 3: gain formula, damping-target and residual tunes, damping achieved on N system
    modes; root locus."""
    from .. import control as C
    from ..control.tuning import Slew, tune
    from ..maneuver import profile
    ctrl = C.load_controller(CONTROLLER)
    name = ctrl.reference["maneuver"]
    _u, t_end = profile(c.exact, name)
    ref = Slew(0.0, t_end, ctrl.reference["horizon"], "maneuver", name)
    damping_target = C.Requirements(min_decay=DAMPING_TARGET_DECAY)
    rows = []
    for n in GAIN_TABLE_MODES:
        m = c.model("system_modes", n)
        P = C.make_plant(m, zeta=ZETA, input=ctrl.input, regulator=True)
        d = C.design(ctrl, P)
        formula = dict(d.gains)
        z1, _zmin, _chk = _achieved(P, d.realize())
        c.progress(f"report: tuning {CONTROLLER} on {n} system modes (damping target)")
        dt = tune(C.design(ctrl, P), [P], "effort", ref, damping_target)
        d1, _dmin, _dchk = _achieved(P, dt.realization)
        c.progress(f"report: tuning {CONTROLLER} on {n} system modes (residual)")
        res = tune(C.design(ctrl, P), [P], "residual", ref)
        t1, tmin, tchk = _achieved(P, res.realization)
        ok = "yes" if res.success and dt.success else f"no ({res.status}, {dt.status})"
        rows.append([str(n), str(n - 1), formula["k1"], formula["k2"], z1, dt.gains["k1"],
                     dt.gains["k2"], d1, res.gains["k1"], res.gains["k2"], t1, tmin,
                     tchk["min_return_difference"], ok])
    s = ("## 3. PMA velocity feedback: one-mode gain formula, tuned gains, damping achieved\n\n"
         "Law u = −k₁ ẇ(L) − k₂ v̇ (tip-deflection rate and the actuator's own stroke rate, "
         f"sampled at {ctrl.sample_time:g} s with filtered derivatives; controller "
         f"`{CONTROLLER}`). **Formula** (eq. 21 derived): k = 2ω(ζ_d − ζ_s)/(b c) on the mode "
         f"each output damps best, ζ_d = {ctrl.options.get('zeta_design', 0.05):g}, "
         f"ζ_s = {ZETA:g}. **Tuned, damping target**: IPOPT minimises the command energy "
         f"Σ u² T of maneuver {name} subject to ζ ≥ 0.05 for every pole below 2 ω of the "
         f"targeted modes, min \\|1 + L\\| ≥ 0.5 and decay ≥ {DAMPING_TARGET_DECAY:g} 1/s "
         "(the suspension mode at 0.7 rad/s with ζ = 0.05 decays at 0.035 1/s): it finds the "
         "formula's k₁. **Tuned, residual**: IPOPT minimises the residual vibration energy "
         f"Σ w(L)² T after maneuver {name} under the default requirements (decay ≥ 0.1 1/s). "
         "N system modes = the actuator's mode + N − 1 beam modes; ζ₁: the closed-loop pole "
         "nearest the beam fundamental; ζ_min: every pole (the modes far above the loop's band "
         "keep about their structural damping).\n\n")
    s += _table(["N", "beam modes", "k₁ formula [N·s/m]", "k₂ formula [N·s/m]", "ζ₁",
                 "k₁ (ζ target)", "k₂ (ζ target)", "ζ₁", "k₁ (residual)", "k₂ (residual)",
                 "ζ₁", "ζ_min", "min \\|1+L\\|", "tunes meet all requirements"], rows)
    from .. import feedback
    m = c.model("fem", 40)
    A, B, Cm, _ = m.state_space(zeta=ZETA)
    j = m.input_index(ctrl.input)
    gains = {m.output_index(o): formula[f"k{i + 1}"] for i, o in enumerate(ctrl.outputs)}
    scales = np.linspace(0.0, 20.0, 201)
    loci = feedback.root_locus(A, B, Cm, j, gains, scales)
    feedback.plot_root_locus(c.out / "root_locus.png", loci, scales,
                             "PMA rate loop, FEM 40 (gains × formula)", limit=20.0)
    s += ("\n![root locus](root_locus.png)\n\nRoot locus of the analog law on the 40-element "
          "FEM as both gains grow from 0 to 20 × the formula's (modes below 20 rad/s: the "
          "suspension, the beam fundamental and the second beam mode).\n")
    return s


# -- 4. maneuvers (Table 2, Figs. 5-13) ----------------------------------------------------------
def section_maneuvers(c: Context):
    """Section 4: the maneuvers flown open and closed loop, residuals and the one-mode factor."""
    from .. import maneuver_run
    m = c.model("system_modes", 4)
    rows = []
    s = ("## 4. Maneuvers (Table 2): residual vibration with the loop open and closed\n\n"
         f"System modes n = 4 (the actuator's mode + 3 beam modes, as the paper's n = 3), "
         f"ζ = {ZETA:g}, controller `{CONTROLLER}` with its formula gains; residual = max "
         "|w(L)| after the maneuver ends (30 s). A bang–bang pulse pair of length τ leaves the "
         "fundamental (ω₁) with an amplitude ∝ 4 sin²(ω₁τ/2), a pair separated by τ + coast ∝ "
         "4|sin(ω₁τ/2) sin(ω₁(τ + coast)/2)|: the column 'one-mode factor' is that number.\n\n")
    w1 = None
    for name, spec in m.meta.get("maneuvers", {}).items():
        r = maneuver_run.run(m, m.params(), name, CONTROLLER, ZETA, 30.0, progress=c.progress)
        if w1 is None:
            w1 = r.mode_frequencies[int(np.argmax(np.abs(r.contributions["open"]).max(0)))]
        seg = np.asarray(spec["segments"], float)
        tau = seg[0, 1] - seg[0, 0]
        sep = seg[-1, 0] - seg[0, 0]
        factor = 4 * abs(math.sin(w1 * tau / 2) * math.sin(w1 * sep / 2))
        maneuver_run.plot(c.out / f"maneuver_{name}.png", r, m,
                          f"maneuver {name}: system modes n = 4, ζ = {ZETA:g}")
        rows.append([name, _g(tau, 4), _g(tau * w1 / (2 * math.pi), 3), factor,
                     r.residual("open"), r.residual("closed")])
        s += f"![maneuver {name}](maneuver_{name}.png)\n\n"
    s += _table(["maneuver", "pulse τ [s]", "τ / T₁", "one-mode factor",
                 "residual, loop open [m]", "residual, loop closed [m]"], rows)
    order = sorted(rows, key=lambda r: r[4])
    s += (f"\nω₁ = {_g(w1, 5)} rad/s (T₁ = {_g(2 * math.pi / w1, 4)} s). Loop open, least "
          f"residual: maneuver {order[0][0]}, most: maneuver {order[-1][0]}. The paper reports "
          "maneuver 3 least and 1 most; the residual follows the one-mode factor, i.e. how "
          "close the pulse lengths are to whole periods of the fundamental, which depends on "
          "the beam data the paper does not give (ours: section 1).\n")
    return s


# -- 5. every method on the free hub -------------------------------------------------------------
def section_methods(c: Context):
    """Section 5: every method on the free hub, frequencies and a response value."""
    free = {"prescribed_hub": False}
    ex = c.model("exact", assumptions=free, progress=c.progress)
    methods = {"exact": ex,
               "FEM 40": c.model("fem", 40, assumptions=free, progress=c.progress),
               "system modes 12": c.model("system_modes", 12, assumptions=free,
                                          progress=c.progress),
               "assumed modes 12": c.model("assumed_modes", 12, assumptions=free,
                                           progress=c.progress)}
    k = 4
    w = {name: m.natural_frequencies(k) for name, m in methods.items()}
    w_probe = 0.5 * (w["exact"][0] + w["exact"][1])
    g = {name: complex(np.ravel(m.frequency_response([w_probe], "tip_deflection",
                                                     input="torque"))[0])
         for name, m in methods.items()}
    rows = []
    for name in methods:
        err = np.max(np.abs(w[name] - w["exact"]) / w["exact"])
        rows.append([name] + list(w[name]) + [err, g[name].real,
                                              abs(g[name] - g["exact"]) / abs(g["exact"])])
    s = ("## 5. Every method on the free hub (`prescribed_hub = false`, reaction-wheel "
         "torque)\n\n"
         f"Natural frequencies [rad/s] and the torque → tip-deflection response at "
         f"ω = {_g(w_probe, 5)} rad/s [m/(N·m)].\n\n")
    s += _table(["method"] + [f"ω{i + 1}" for i in range(k)] + ["max rel. err", "G(jω)",
                                                                 "rel. err"], rows)
    return s


SECTIONS = [("Table 1", section_table1), ("pole-zero maps", section_pole_zero),
            ("PMA gains", section_gains), ("maneuvers", section_maneuvers),
            ("methods", section_methods)]
