"""Rotor – torsion shaft – hub – beam – payload (Kural & Ozkaya, seed 001)."""
import math

import numpy as np
import pytest
import sympy as sp
from scipy.optimize import brentq

import flexsym
from flexsym.derive.components import build_system, t
from flexsym.derive.config import load_config
from flexsym.runtime.errors import ConfigError
from flexsym.derive.exact import characteristic_function, derive_exact, lam
from flexsym.derive.variational import apply_natural_conditions, boundary_function, hamilton

CFG = "rotor_shaft_hub_beam"


@pytest.fixture(scope="module")
def exact():
    return flexsym.load(CFG)


def test_two_fields_equations_and_boundary_conditions():
    system = build_system(load_config(CFG))
    eom = hamilton(system)
    S = system.symbols
    phi = system.field_named("phi").func
    from flexsym.derive.components import x
    # wave equation  ρ_s I_s φ̈ = G I_s φ''
    assert sp.simplify(eom.field_equations["phi"] - (S["G"] * S["I_s"] * sp.diff(phi, x, 2)
                                                     - S["rho_s"] * S["I_s"] * sp.diff(phi, t, 2))) == 0
    by = {(bc.field, bc.end, bc.variation): bc for bc in eom.boundary_conditions}
    psi = system.coordinate_of["rotor"]
    theta = system.coordinate_of["hub"]
    phi_x = boundary_function(1, "phi")
    # (B.2): G I_s φ'(0) = −T_d + J_R φ̈(0)
    root = by[("phi", 0, "phi")]
    assert sp.simplify(root.expr - (S["G"] * S["I_s"] * phi_x(0, t) - S["J_R"] * sp.diff(psi, t, 2)
                                    + system.inputs["T_d"].symbol)) == 0
    # (B.29): G I_s φ'(L_s) = −J_H θ̈ + EI w''(0) − r EI w'''(0), once the tip conditions are used
    tip = apply_natural_conditions(by[("phi", S["L_s"], "phi")].expr, eom, S["L_B"], "w")
    EI = S["E"] * S["I_B"]
    expected = (-S["G"] * S["I_s"] * phi_x(S["L_s"], t) - S["J_H"] * sp.diff(theta, t, 2)
                + EI * boundary_function(2)(0, t) - S["r"] * EI * boundary_function(3)(0, t))
    assert sp.simplify(sp.expand(tip - expected)) == 0
    # the beam's payload conditions (B.25–B.26 in the inertial variable)
    assert by[("w", 0, "w")].kind == "geometric"
    assert S["M_P"] in by[("w", S["L_B"], "w")].expr.free_symbols
    assert S["J_P"] in by[("w", S["L_B"], "w_x")].expr.free_symbols


def test_table2_eigenvalues(exact):
    lam_ = exact.eigenvalues(6)
    assert np.round(lam_, 4) == pytest.approx([0.0278, 0.4148, 0.5866, 0.7185, 0.8296, 0.9276],
                                              abs=1e-12)
    g = exact.groups("table2")
    sqrt_beta = math.sqrt(g["R_b"] / (3 * g["R_c"]))
    assert round(sqrt_beta, 4) == 18.2574
    eta = sqrt_beta * lam_ ** 2
    assert np.round(eta, 4) == pytest.approx([0.0141, 3.1417, 6.2832, 9.4248, 12.5664, 15.7080],
                                             abs=1.1e-4)


def _eq14(eta, mu1, mu2):
    return (mu1 * mu2 * eta ** 2 - 1) * np.sin(eta) - (mu1 + mu2) * eta * np.cos(eta)


def test_rigid_beam_limit_is_eq14():
    """Rigid beam: the toolchain's 2×2 determinant is eq. (14) in closed form."""
    cfg = load_config(CFG, {"rigid_beam": True})
    system = build_system(cfg)
    model = derive_exact(hamilton(system))
    assert model.matrix.shape == (2, 2)
    D = characteristic_function(model)
    g = {"R_a": 0.7, "R_b": 1.0, "R_c": 3.0, "R_d": 2.0, "R_e": 0.1, "R_f": 0.2, "r_bar": 0.05}
    P = cfg.scaling.to_physical(g)
    Dn = sp.lambdify(lam, D.subs({system.symbols[k]: v for k, v in P.items()}), "numpy")
    mu1 = g["R_c"] / g["R_a"]
    rb = g["r_bar"]
    mu2 = (1 / g["R_d"] + 1 + 3 * rb + 3 * rb ** 2 + 3 * g["R_e"] + 3 * (1 + 2 * rb + rb ** 2) * g["R_f"]) * g["R_c"]
    eta = np.linspace(0.3, 20, 60)
    ratio = Dn(eta) / (eta ** 2 * _eq14(eta, mu1, mu2))
    assert np.allclose(ratio, ratio[0], rtol=1e-9)
    # and the full 6×6 approaches it for a stiff beam (R_b → ∞: the Table 2 regime)
    m = flexsym.load(CFG)
    gt = dict(load_config(CFG).groups("table2"))
    mu1, mu2 = gt["R_c"] / gt["R_a"], (1 / gt["R_d"] + 1) * gt["R_c"]
    roots14 = [brentq(_eq14, a, b, args=(mu1, mu2)) for a, b in ((1e-3, 0.5), (2.0, 3.5), (5.5, 6.5))]
    sb = math.sqrt(gt["R_b"] / (3 * gt["R_c"]))
    assert sb * m.eigenvalues(3) ** 2 == pytest.approx(roots14, rel=2e-4)


def test_rigid_shaft_limit_is_the_hub_beam():
    """Rigid shaft (R_b → 0): rotor + shaft + hub are one inertia; the toolchain's D equals the
    hub–beam configuration's with J = J_R + J_s + J_H and the payload as tip mass, and the 6×6
    tends to it as R_b → 0; for an infinite hub inertia it is the clamped beam with tip mass."""
    g = {"R_a": 2.0, "R_b": 1e-7, "R_c": 5.0, "R_d": 4.0, "R_e": 0.0, "R_f": 0.3, "r_bar": 0.1}
    six = flexsym.load(CFG).eigenvalues(4, {k: v for k, v in g.items()})
    hb = flexsym.load("hub_beam", assumptions={"tip_mass": True})
    # hub_beam parameters (round section) matched to the normalized driveline: EI = 1, ρA = 3
    d = 1.0
    E = 64 / math.pi
    rho = 3 / (math.pi / 4)
    J = 1 / g["R_a"] + 1 / g["R_c"] + 1 / g["R_d"]
    lam_hb = hb.eigenvalues(4, {"E": E, "rho": rho, "d": d, "L": 1.0, "R": g["r_bar"], "J": J,
                                "M_tip": 3 * g["R_f"], "J_tip": 3 * g["R_e"]})
    assert six == pytest.approx(lam_hb, rel=1e-5)
    cfg = load_config(CFG, {"rigid_shaft": True})
    assert [str(q) for q in build_system(cfg).coords] == ["theta(t)"]
    # J → ∞: 1 + cos λ cosh λ + (M/ρAL) λ (cos λ sinh λ − sin λ cosh λ) = 0
    ratio = 3 * g["R_f"] / 3
    f = lambda l: (1 + np.cos(l) * np.cosh(l) + ratio * l * (np.cos(l) * np.sinh(l) - np.sin(l) * np.cosh(l))) / np.cosh(l)
    clamped = [brentq(f, a, a + 2.9) for a in (0.5, 3.5)]
    big = hb.eigenvalues(2, {"E": E, "rho": rho, "d": d, "L": 1.0, "R": g["r_bar"], "J": 1e12,
                             "M_tip": 3 * g["R_f"], "J_tip": 0.0})
    assert big == pytest.approx(clamped, rel=1e-8)


@pytest.fixture(scope="module")
def rigid_beam_D():
    """The closed-form determinant of the rigid-beam variant, derived once, as f(η, *p)."""
    cfg = load_config(CFG, {"rigid_beam": True})
    system = build_system(cfg)
    D = characteristic_function(derive_exact(hamilton(system)))
    names = sorted(system.symbols)
    return cfg, names, sp.lambdify([lam] + [system.symbols[n] for n in names], D, "numpy")


@pytest.mark.parametrize("mu, exact1, lumped", [
    (0.1, 1.632, 1.049), (0.2, 1.689, 1.095), (0.4, 1.791, 1.183), (0.6, 1.8798, 1.265),
    (1, 2.029, 1.414), (2, 2.289, 1.732), (5, 2.654, 2.449), (10, 2.863, 3.317),
    (25, 3.021, 5.099)])
def test_table1_lumped_vs_distributed(mu, exact1, lumped, rigid_beam_D):
    """A free shaft end (J_R = 0) carrying a disk J_D (rigid beam, J_H = J_D): exact η₁ from the
    distributed shaft, η̃ from the lumped one (spring + shaft inertia at the free end)."""
    g = {"R_a": 1.0, "R_b": 1.0, "R_c": 1.0, "R_d": 1.0, "R_e": 0.0, "R_f": 0.0, "r_bar": 0.0}
    cfg, names, f = rigid_beam_D
    P = cfg.scaling.to_physical(g)
    # the disk J_D = J_s/μ (J_s = 1/R_c = 1) is the hub plus a very light rigid arm
    P["rho_B"] = 3e-9
    P["J_H"] = 1.0 / mu - P["rho_B"] * P["A_B"] / 3.0
    P["J_R"] = 0.0

    def D(e):
        return f(e, *[P[n] for n in names])
    grid = np.linspace(0.05, 3.3, 400)
    vals = D(grid)
    i = np.nonzero(np.sign(vals[:-1]) != np.sign(vals[1:]))[0][0]
    eta1 = brentq(D, grid[i], grid[i + 1])
    assert round(eta1, 3) == pytest.approx(round(exact1, 3), abs=1e-9)
    # lumped: Lagrange on the spring–inertia model built by the same components
    lm = flexsym.load(CFG, "lumped", assumptions={"rigid_beam": True, "lumped_shaft": True})
    M, K = lm.ritz(lm.params({k: v for k, v in P.items() if k in lm.parameter_names}))[:2]
    w2 = np.linalg.eigvals(np.linalg.solve(M, K))
    w = np.sqrt(np.max(w2.real))
    eta_l = w * P["L_s"] * math.sqrt(P["rho_s"] / P["G"])
    assert round(eta_l, 3) == pytest.approx(lumped, abs=1e-9)


def test_root_count_against_fem(exact):
    for set_name in ("figures", "lab"):
        p = exact.params(set_name=set_name)
        roots = exact.eigenvalues(6, p)
        assert exact.verify_root_count(roots, p, elements=40) == [], set_name


def test_dimensionless_cli_and_errors(capsys):
    from flexsym.runtime.cli import main
    assert main(["eig", CFG, "--param", "R_a=2", "--param", "R_b=0.5", "-k", "2", "--json"]) == 0
    assert main(["eig", CFG, "--param", "R_b=-1"]) == 2
    assert "must be > 0" in capsys.readouterr().err
    assert main(["eig", CFG, "--param", "R_a=1", "--param", "G=3"]) == 2
    with pytest.raises(ConfigError, match="mixes"):
        from flexsym.derive.config import parse_config
        import tomllib
        from pathlib import Path
        data = tomllib.loads(Path(load_config(CFG).source).read_text())
        data["parameter_sets"]["bad"] = {"R_a": 1.0, "G": 2.0}
        parse_config(data)


def test_physical_and_dimensionless_sets_agree(exact):
    g = exact.groups("lab")
    assert exact.eigenvalues(4, exact.params(set_name="lab")) == pytest.approx(
        exact.eigenvalues(4, exact.params(g)), rel=1e-10)


def test_mode_shapes_of_both_fields(exact):
    sm = flexsym.load(CFG, "system_modes", 3)
    p = sm.params(set_name="figures")
    modes = sm.mode_shapes(3, p)
    xi = np.linspace(0, 1, 11)
    for md in modes[1:]:
        phi = sm.shape(md, xi, p, field="phi")
        y = sm.shape(md, xi, p)
        # continuity at the hub: the shaft's end angle is the beam's root slope (θ = y'(0))
        assert phi[-1] == pytest.approx(md.dphi0, rel=1e-8)
        assert y[0] == pytest.approx(md.phi0, rel=1e-8)        # y(0) = r θ


def test_sweep_tracks_modes_and_cli(tmp_path):
    from flexsym.runtime.cli import main
    from flexsym.runtime.sweep import mac_matrix, sweep
    base = {"R_a": 1.0, "R_b": 1.0, "R_c": 1000.0, "R_d": 1000.0, "R_e": 0.0, "R_f": 0.0,
            "r_bar": 0.001}
    res = sweep(load_config(CFG).source, "R_b", np.logspace(-2, 2, 16), base, k=4, jobs=2,
                progress=False)
    assert res.sorted.shape == (16, 4) and np.all(np.diff(res.sorted, axis=1) > 0)
    assert np.all(np.diff(res.sorted[:, 0]) < 0)        # a softer shaft lowers every frequency
    assert np.all(res.mac[1:, 0] > 0.9) and np.median(res.mac[1:]) > 0.9  # coarse grid: veering dips
    # the eigenvalues at each point are the single-point ones
    single = flexsym.load(CFG).eigenvalues(4, {**base, "R_b": res.values[7]})
    assert res.sorted[7] == pytest.approx(single, rel=1e-12)
    A = np.eye(3)
    assert mac_matrix(A, A) == pytest.approx(np.eye(3))
    assert main(["sweep", CFG, "--set", "figures", "--vary", "R_a=0.1:10:5:log", "-k", "3",
                 "--jobs", "1", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "sweep.csv").read_text().count("\n") == 6
    assert (tmp_path / "sweep.png").stat().st_size > 1000
    assert main(["sweep", CFG, "--vary", "R_a=1:2:x"]) == 2


def test_tip_zeros_against_fem_invariant_zeros(exact):
    """Zeros of y(L)/T_d: exact (rays + seeded complex Newton) vs the invariant zeros of the FEM
    state space, mapped to λ through s² = −ω²(λ)."""
    import scipy.linalg as sla
    p = exact.params(set_name="figures")
    z_exact = exact.zeros("tip", 4, p)
    fem = flexsym.load(CFG, "fem", 30)
    # second-order Rosenbrock pencil in μ = s²: det [[K + μM, −B], [C, 0]] = 0 (better
    # conditioned than the first-order one, whose M⁻¹K mixes a soft shaft and a stiff beam)
    M, K, B, C = fem.ritz(p)
    oi = fem.outputs.index("tip")
    n = M.shape[0]
    S = np.block([[K, -B], [C[oi:oi + 1], np.zeros((1, 1))]])
    E = np.zeros_like(S)
    E[:n, :n] = -M
    mu = sla.eigvals(S, E)
    zs = np.sqrt(mu[np.isfinite(mu)].astype(complex))
    w2 = float(exact.function("frequency")(1.0, p))
    lam = [r for s in zs for r in np.roots([1, 0, 0, 0, s * s / w2])
           if r.real > 0 and r.imag >= -1e-9]
    lam = np.array(sorted(lam, key=abs))
    for z in z_exact:
        assert np.min(np.abs(lam - z)) < 1e-4 * abs(z), z


def test_finite_for_large_lambda_and_eta(exact):
    """Table 2's √β = 18.3: at λ = 60 the shaft wavenumber η = √β λ² is 6.6·10⁴."""
    p = exact.params()
    lam_ = np.linspace(20, 60, 41)
    D, dD = exact.D(lam_, p)
    assert np.all(np.isfinite(D)) and np.all(np.isfinite(dD))
    assert np.max(np.abs(exact.characteristic(lam_, p)[0])) < 1e3
