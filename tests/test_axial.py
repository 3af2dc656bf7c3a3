"""Second-order beam theory (issue 10): centrifugal stiffening, flapwise bending, end load.

The oracle (tests/axial_oracle.py) shoots on the ODE with scipy — no SymPy, no Ritz basis —
and is itself checked against the published rotating-cantilever table (Wright et al. 1982,
Yoo & Shin 1998; BRIEF § E)."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import flexsym
from flexsym.derive.components import build_system, t, x
from flexsym.derive.config import load_config
from flexsym.derive.discretize import finite_elements, h, point_model, x_e
from flexsym.derive.variational import hamilton

sys.path.insert(0, str(Path(__file__).parent))
from axial_oracle import frequencies, root_near  # noqa: E402

FLEXSYM = str(Path(sys.executable).parent / "flexsym")

# ω̄₁ = ω₁√(ρAL⁴/EI) of the flapwise rotating cantilever at δ = 0 (published, 4–5 digits)
PUBLISHED_FLAPWISE = {1: 3.6816, 2: 4.1373, 3: 4.7973, 5: 6.4495, 10: 11.2023}
PUBLISHED_GAMMA_12 = (13.1702, 37.6031, 79.6145)


def scale(model, p):
    """√(EI/ρAL⁴) of the spinup_beam parameter vector (general section)."""
    P = dict(zip(model.parameter_names, p))
    return np.sqrt(P["E"] * P["I"] / (P["rho"] * P["A"] * P["L"] ** 4))


def dimensionless(model, k, gamma, delta):
    p = model.params()
    s = scale(model, p)
    L = dict(zip(model.parameter_names, p))["L"]
    return model.natural_frequencies(k, {"Omega": gamma * s, "R": delta * L}) / s


def test_oracle_reproduces_published_rotating_cantilever():
    """The oracle's roots next to the printed values are those values (the first root: the
    grid search from 0 finds no lower one)."""
    for gamma, value in PUBLISHED_FLAPWISE.items():
        assert root_near(value, rel=0.01, gamma=gamma) == pytest.approx(value, abs=1.5e-4)
    for value in PUBLISHED_GAMMA_12:
        assert root_near(value, rel=0.01, gamma=12.0) == pytest.approx(value, abs=1.5e-4)
    assert frequencies(1, gamma=12.0)[0] == pytest.approx(PUBLISHED_GAMMA_12[0], abs=1.5e-4)


def field_equation(flapwise):
    cfg = load_config("spinup_beam", {"flapwise": flapwise})
    system = build_system(cfg)
    return system, hamilton(system).field_equations["w"]


@pytest.mark.parametrize("flapwise", [False, True])
def test_centrifugal_field_equation_is_derived(flapwise):
    """EI w'''' − (N w')' − s ρAΩ² w + ρA(ẅ + s(R + x)θ̈) = 0 with N = ρAΩ²∫ₓᴸ(R + ξ)dξ;
    the softening s = 1 only in the plane of rotation, and flapwise the hub does not drive w."""
    system, eq = field_equation(flapwise)
    S = system.symbols
    rhoA, EI, Om, R, L = S["rho"] * S["A"], S["E"] * S["I"], S["Omega"], S["R"], S["L"]
    w = sp.Function("w", real=True)(x, t)
    theta = sp.Function("theta", real=True)(t)
    N = rhoA * Om ** 2 * ((R + L) ** 2 - (R + x) ** 2) / 2
    s = 0 if flapwise else 1
    expected = -(EI * sp.diff(w, x, 4) - sp.diff(N * sp.diff(w, x), x) - s * rhoA * Om ** 2 * w
                 + rhoA * (sp.diff(w, t, 2) + s * (R + x) * sp.diff(theta, t, 2)))
    assert sp.expand(eq - expected) == 0


@pytest.fixture(scope="module")
def inplane():
    return {"fem": flexsym.load("spinup_beam", "fem", 60),
            "am": flexsym.load("spinup_beam", "assumed_modes", 12)}


@pytest.mark.parametrize("gamma,delta", [(1.0, 0.0), (5.0, 0.5), (12.0, 1.0)])
def test_rotating_cantilever_in_plane_against_oracle(inplane, gamma, delta):
    """In-plane (chordwise) frequencies of the rotating clamped beam: FEM (60 Hermite
    elements) to 1e-6 and 12 cantilever assumed modes to 2e-4 of the shooting solution; and
    the in-plane/flapwise relation ω_in² = ω_flap² − Ω² (the softening is the whole difference)."""
    fem = dimensionless(inplane["fem"], 3, gamma, delta)
    am = dimensionless(inplane["am"], 3, gamma, delta)
    ref = np.array([root_near(f, gamma=gamma, delta=delta, inplane=True) for f in fem])
    assert np.max(np.abs(fem / ref - 1)) < 1e-6
    assert np.max(np.abs(am / ref - 1)) < 2e-4
    flap = root_near(np.sqrt(fem[0] ** 2 + gamma ** 2), gamma=gamma, delta=delta)
    assert flap ** 2 - gamma ** 2 == pytest.approx(fem[0] ** 2, rel=1e-6)


def test_stiffening_raises_frequencies_monotonically(inplane):
    lam = [dimensionless(inplane["fem"], 2, g, 0.0)[1] for g in (0.0, 4.0, 8.0)]
    assert lam[0] < lam[1] < lam[2]


def test_zero_rate_equals_unstiffened_model():
    """At Ω = 0 the stiffened energies are today's: FEM element and point matrices agree to
    1e-12 at the appendix_a set (free hub, in-plane)."""
    vals = {"R": 5.625, "J": 0.416, "E": 3.0e7, "rho": 0.000725, "d": 0.25, "L": 36.0,
            "Omega": 0.0}
    out = []
    for stiff in (False, True):
        system = build_system(load_config("hub_beam", {"centrifugal_stiffening": stiff}))
        Me, Ke = finite_elements(system)["w"]
        pm = point_model(system)
        reps = {system.symbols[n]: v for n, v in vals.items() if n in system.symbols}
        reps.update({x_e: 12.0, h: 6.0})
        out.append([np.array(sp.N(A.xreplace(reps)), dtype=float)
                    for A in (Me, Ke, pm.mass, pm.stiffness)])
    for a, b in zip(*out):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(a).max())


def test_exact_method_is_declared_unavailable():
    model = flexsym.load("spinup_beam", "fem", 6)
    assert "exact" not in model.meta["methods"]
    assert "varying along x" in model.meta["unavailable"]["exact"]
    run = subprocess.run([FLEXSYM, "eig", "spinup_beam", "--method", "exact", "-k", "3"],
                         capture_output=True, text=True)
    assert run.returncode == 2
    assert len(run.stderr.strip().splitlines()) == 1 and "does not apply" in run.stderr


def test_rate_parameter_only_with_stiffening():
    model = flexsym.load("hub_beam", "assumed_modes", 4)
    assert "Omega" not in model.parameter_names
    from flexsym.runtime.errors import ConfigError, UnusedParameterWarning
    with pytest.warns(UnusedParameterWarning, match="centrifugal_stiffening=true"):
        assert list(model.params({"Omega": 1.0})) == list(model.params())
    with pytest.raises(ConfigError, match="Omega"):
        model.resolve_parameters(overrides={"Omega": 1.0}, strict=True)


@pytest.mark.slow
@pytest.mark.parametrize("method,n,tol", [("fem", 60, 1e-6), ("assumed_modes", 12, 2e-4)])
def test_flapwise_against_published_and_oracle(method, n, tol):
    model = flexsym.load("spinup_beam", method, n, assumptions={"flapwise": True})
    for gamma, value in PUBLISHED_FLAPWISE.items():
        got = dimensionless(model, 1, gamma, 0.0)[0]
        assert got == pytest.approx(value, abs=2e-4)
        assert got == pytest.approx(root_near(got, gamma=gamma), rel=tol)
    got = dimensionless(model, 3, 12.0, 1.0)
    ref = [root_near(g, gamma=12.0, delta=1.0) for g in got]
    assert np.allclose(got, ref, rtol=tol)


@pytest.mark.slow
def test_free_hub_and_tip_mass_with_stiffening():
    """A free hub: Ritz methods agree (FEM 60 vs 12 assumed modes); a tip mass adds its
    centrifugal force M Ω²(R + L) to N (prescribed hub, against the oracle with μ = M/ρAL)."""
    free = [flexsym.load("spinup_beam", m, n, assumptions={"prescribed_hub": False})
            for m, n in (("fem", 60), ("assumed_modes", 12))]
    a, b = (dimensionless(m, 3, 5.0, 0.2) for m in free)
    assert np.allclose(a, b, rtol=2e-4)
    tip = flexsym.load("spinup_beam", "fem", 60, assumptions={"tip_mass": True})
    p = tip.params()
    P = dict(zip(tip.parameter_names, p))
    mu = 0.5
    s = scale(tip, p)
    got = tip.natural_frequencies(2, {"Omega": 4 * s, "M_tip": mu * P["rho"] * P["A"] * P["L"]})
    ref = [root_near(g / s, gamma=4.0, inplane=True, mu=mu) for g in got]
    assert np.allclose(got / s, ref, rtol=1e-6)


# -- constant end load: exact solution, buckling -------------------------------------------
def clamped_hinged_critical_load():
    """n_cr of the clamped–hinged column: first positive root of tan x = x, squared."""
    from scipy.optimize import brentq
    return brentq(lambda z: np.sin(z) - z * np.cos(z), 4.0, 4.6, xtol=1e-15) ** 2


@pytest.fixture(scope="module")
def columns():
    """The dimensionless sets (EI = ρA = L = 1): N is n = NL²/EI and ω = λ²."""
    return {"free": flexsym.load("loaded_beam", "exact"),
            "hinged": flexsym.load("loaded_column", "exact")}


@pytest.mark.parametrize("tip", ["free", "hinged"])
@pytest.mark.parametrize("n", [-6.0, 1.0, 2.2])
def test_end_load_exact_against_oracle(columns, tip, n):
    """Exact roots (wavenumbers δ, ε of seed 003) against the shooting solution, tension
    (n < 0) and compression; FEM 60 to 1e-6 of them (and 12 assumed modes for the free tip)."""
    model = columns[tip]
    lam = model.eigenvalues(3, {"N": n})
    ref = [np.sqrt(root_near(l * l, n_c=n, tip=tip)) for l in lam]
    assert np.allclose(lam, ref, rtol=1e-9)
    fem = model.sibling("fem", 60).eigenvalues(3, {"N": n})
    assert np.allclose(fem, lam, rtol=1e-6)
    if tip == "free":
        am = model.sibling("assumed_modes", 12).eigenvalues(3, {"N": n})
        assert np.allclose(am, lam, rtol=2e-4)


@pytest.mark.parametrize("tip", ["free", "hinged"])
def test_buckling_first_frequency_vanishes_at_critical_load(columns, tip):
    """λ₁ → 0 as n → n_cr (π²/4 free, 20.19 hinged): λ₁⁴ falls linearly to 0 there (λ₁⁴ at
    0.1 % and 0.2 % below n_cr in ratio 1 : 2), and beyond n_cr the Ritz model has ω² < 0."""
    n_cr = np.pi ** 2 / 4 if tip == "free" else clamped_hinged_critical_load()
    model = columns[tip]
    l1, l2 = (model.eigenvalues(1, {"N": n_cr * (1 - f)})[0] for f in (1e-3, 2e-3))
    assert l1 < 0.6 * model.eigenvalues(1, {"N": n_cr * 0.99})[0]     # (1e-3/1e-2)^¼ = 0.56
    assert l1 < 0.2 * model.eigenvalues(1, {"N": 0.0})[0]
    assert l2 ** 4 / l1 ** 4 == pytest.approx(2.0, rel=0.01)
    fem = model.sibling("fem", 30)
    M, K = fem.ritz(fem.params({"N": n_cr * 1.001}))[:2]
    import scipy.linalg as sla
    w2 = sla.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)    # the clamped beam's DOFs
    assert w2[0] < 0 < w2[1]
    M, K = fem.ritz(fem.params({"N": n_cr * 0.999}))[:2]
    assert sla.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)[0] > 0


def test_frequency_falls_linearly_with_small_load(columns):
    """Near n = 0, dλ₁⁴/dn = −∫φ'²/∫φ² of the unloaded cantilever mode (Rayleigh quotient
    ω² = (∫EIφ''² − N∫φ'²)/∫ρAφ²), φ the closed-form clamped–free mode."""
    from flexsym.derive.admissible import cantilever_mode, cantilever_roots, gauss_legendre
    xi, wts = gauss_legendre(200)
    r = cantilever_roots(1)[0]
    slope = -(wts @ cantilever_mode(r, xi, 1) ** 2) / (wts @ cantilever_mode(r, xi, 0) ** 2)
    model = columns["free"]
    dn = 1e-3
    l4 = [model.eigenvalues(1, {"N": n})[0] ** 4 for n in (-dn, dn)]
    assert (l4[1] - l4[0]) / (2 * dn) == pytest.approx(slope, rel=1e-5)


def test_loaded_mode_satisfies_clamped_slope_with_corrected_34(columns):
    """Seed 003 (3.4) corrected: φ = cosh εξ − cos δξ − ξ_c (sinh εξ − (ε/δ) sin δξ), ξ_c from
    φ''(1) = 0; the exact mode of the loaded cantilever has that shape and φ'(0) = 0, while
    the printed form (without ε/δ) has φ'(0) = ξ_c(δ − ε) ≠ 0."""
    model = columns["free"]
    n = 2.0
    p = model.params({"N": n})
    lam = model.exact_roots(1, p)[0]
    mu = np.sqrt(n * n / 4 + lam ** 4)
    d, e = np.sqrt(n / 2 + mu), np.sqrt(mu - n / 2)
    xic = (e ** 2 * np.cosh(e) + d ** 2 * np.cos(d)) / (e ** 2 * np.sinh(e) + e * d * np.sin(d))
    xs = np.linspace(0, 1, 21)
    phi = np.cosh(e * xs) - np.cos(d * xs) - xic * (np.sinh(e * xs) - e / d * np.sin(d * xs))
    z = model.null_vector(lam, p)
    w = model.field_shape(lam, z, xs, p, "w")
    w = w * phi[-1] / w[-1]
    assert np.allclose(w, phi, atol=1e-9 * np.abs(phi).max())
    slope = model.field_shape(lam, z, [0.0], p, "w", derivative=1)[0]
    assert abs(slope) < 1e-12 * np.abs(model.field_shape(lam, z, xs, p, "w", 1)).max()
    assert abs(xic * (d - e)) > 0.1            # φ'(0) of the printed (3.4)


def test_zeros_unavailable_with_end_load():
    run = subprocess.run([FLEXSYM, "zeros", "loaded_beam", "--output", "tip_deflection"],
                         capture_output=True, text=True)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1
    assert "--method fem" in run.stderr


def test_ritz_zeros_with_end_load(columns):
    """The end-loaded beam's zeros by the Ritz pencil: at n = 0 FEM 60 equals the exact zeros
    (complex Newton on the un-loaded model) to 5e-6; loaded (n = 1.5, −5) FEM 60 and 12 assumed
    modes agree to 2e-5 and FEM 30 → 60 changes them by < 3e-5; compression lowers z₁,
    tension raises it. Measured: FEM 60 vs exact 1e-6 (z₄), FEM vs AM 1e-5."""
    exact = flexsym.load("loaded_beam", "exact", assumptions={"end_load": False})
    z0 = exact.zeros("tip_deflection", 4)
    fem = columns["free"].sibling("fem", 60)
    assert np.allclose(fem.zeros("tip_deflection", 4, {"N": 0.0}), z0, rtol=5e-6)
    am = columns["free"].sibling("assumed_modes", 12)
    coarse = columns["free"].sibling("fem", 30)
    first = {}
    for n in (1.5, -5.0):
        zf = fem.zeros("tip_deflection", 4, {"N": n})
        assert np.allclose(am.zeros("tip_deflection", 4, {"N": n}), zf, rtol=2e-5)
        assert np.allclose(coarse.zeros("tip_deflection", 4, {"N": n}), zf, rtol=3e-5)
        first[n] = zf[0].real
    assert first[1.5] < z0[0].real < first[-5.0]
    run = subprocess.run([FLEXSYM, "zeros", "loaded_beam", "--output", "tip_deflection",
                          "--method", "fem", "--param", "N=1.5", "--json"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    import json
    got = np.array(json.loads(run.stdout)["zeros"])[:, 0]
    assert np.allclose(got, fem.zeros("tip_deflection", 4, {"N": 1.5}).real, rtol=1e-12)


# -- spin-up: stiffened vs first-order kinematics ------------------------------------------
def test_first_order_kinematics_keeps_softening_drops_axial_force():
    cfg = load_config("spinup_beam", {"first_order_kinematics": True})
    system = build_system(cfg)
    eq = hamilton(system).field_equations["w"]
    S = system.symbols
    rhoA, EI, Om, R = S["rho"] * S["A"], S["E"] * S["I"], S["Omega"], S["R"]
    w = sp.Function("w", real=True)(x, t)
    theta = sp.Function("theta", real=True)(t)
    expected = -(EI * sp.diff(w, x, 4) - rhoA * Om ** 2 * w
                 + rhoA * (sp.diff(w, t, 2) + (R + x) * sp.diff(theta, t, 2)))
    assert sp.expand(eq - expected) == 0


@pytest.mark.slow
def test_spinup_stiffened_bounded_first_order_diverges():
    """Kane, Ryan & Banerjee's spin-up (Ω_s = 6 rad/s, T = 15 s, 10 m beam): the stiffened
    tip deflection stays below its spin-up peak (< 1 m); the first-order model, whose
    stiffness K − θ̇²M turns negative once θ̇ > ω₁ ≈ 3.8 rad/s, grows beyond 100 m."""
    from flexsym.runtime.varying import simulate_varying, spinup_profile
    rate, accel = spinup_profile(6.0, 15.0)
    t = np.linspace(0.0, 16.0, 321)
    peaks = []
    for first in (False, True):
        m = flexsym.load("spinup_beam", "assumed_modes", 3,
                         assumptions={"first_order_kinematics": True} if first else None)
        _, y = simulate_varying(m, t, lambda s: {"Omega": rate(s)}, lambda s: [accel(s)])
        tip = y[:, m.outputs.index("tip_deflection")]
        peaks.append((np.abs(tip).max(), np.abs(tip[-20:]).max()))
    assert peaks[0][0] < 1.0 and peaks[0][1] < 0.1
    assert peaks[1][1] > 100.0


# -- configuration contract ----------------------------------------------------------------
def test_rate_unit_is_shared_by_both_unit_systems():
    from flexsym.derive.units import canonical_units
    kinds = {"E": "modulus", "Omega": "angular velocity"}
    for modulus in ("lbf/in^2", "Pa"):
        assert canonical_units("s", {"E": modulus, "Omega": "rad/s"}, kinds)["Omega"] == "rad/s"


def test_stiffening_without_rate_role_is_a_one_line_config_error():
    import tomllib
    from flexsym.derive.config import parse_config
    from flexsym.runtime.errors import ConfigError
    text = (Path(__file__).parents[1] / "derive/configs/spinup_beam.toml").read_text()
    text = text.replace('rate = "Omega"\n', "")
    text = "\n".join(line for line in text.splitlines() if not line.startswith("Omega "))
    with pytest.raises(ConfigError, match="parameter role 'rate'"):
        parse_config(tomllib.loads(text))


@pytest.mark.slow
def test_axial_report_family(tmp_path):
    from flexsym.runtime.report import write_report
    path = write_report("spinup_beam", tmp_path, progress=lambda *a: None)
    text = path.read_text()
    for title in ("Rotating cantilever", "Convergence", "end load", "Spin-up"):
        assert title in text
    assert "FAILED" not in text
    for png in ("rotating_frequencies.png", "end_load.png", "spinup.png"):
        assert (tmp_path / png).stat().st_size > 10_000


@pytest.mark.slow
def test_cli_contract_hub_beam_rotating_clamped_beam():
    """The issue's command: in-plane frequencies (rad/s) of hub_beam's beam clamped to a hub
    turning at Ω = 20 rad/s (R = 5.625 in), against the oracle; flapwise by --assume."""
    import json
    E, rho, d, L, R = 3.0e7, 0.000725, 0.25, 36.0, 5.625
    s = np.sqrt(E * np.pi * d ** 4 / 64 / (rho * np.pi * d ** 2 / 4 * L ** 4))
    for flap in ("false", "true"):
        run = subprocess.run([FLEXSYM, "eig", "hub_beam", "--assume",
                              "centrifugal_stiffening=true", "--assume", "prescribed_hub=true",
                              "--assume", f"flapwise={flap}", "--param", "Omega=20",
                              "--method", "assumed_modes", "-k", "3", "--json"],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        omega = np.array(json.loads(run.stdout)["omega"])
        ref = [root_near(w / s, gamma=20 / s, delta=R / L, inplane=flap == "false") * s
               for w in omega]
        assert np.allclose(omega, ref, rtol=2e-4)


@pytest.mark.slow
def test_standing_column_buckles_under_its_own_weight():
    """Greenhill: a cantilever standing on its clamped root (g < 0, root to tip) buckles at
    ρA|g|L³/EI = 7.837 (root of J₋₁/₃(2/3 √(q L³/EI)) = 0); FEM 60, the clamped beam's DOFs."""
    import scipy.linalg as sla
    from scipy.optimize import brentq
    from scipy.special import jv
    q_cr = (1.5 * brentq(lambda z: jv(-1 / 3, z), 1.0, 2.5)) ** 2
    model = flexsym.load("loaded_beam", "fem", 60, assumptions={"gravity": True,
                                                                  "end_load": False})
    first = []
    for q in (0.999 * q_cr, 1.001 * q_cr):
        M, K = model.ritz(model.params({"g": -q}))[:2]
        first.append(sla.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)[0])
    assert first[0] > 0 > first[1]
    assert q_cr == pytest.approx(7.837, abs=1e-3)


def test_end_load_on_a_free_body_declines_the_exact_method():
    """With a free hub the loaded boundary determinant is noise near the rigid mode (spurious
    roots at λ ≈ 1e-4): exact is declared unavailable there, kept with the hub prescribed."""
    from flexsym.derive.model import _loaded_free_body
    for prescribed, expected in ((False, True), (True, False)):
        system = build_system(load_config("loaded_beam", {"prescribed_hub": prescribed}))
        assert _loaded_free_body(system, hamilton(system)) is expected


def test_varying_parameter_enters_as_a_quadratic_and_cvodes_matches_held_rate():
    """At a constant rate the time-varying integration is the fixed-parameter model's own
    response (cvodes both); the matrices are recovered exactly as A₀ + Ω A₁ + Ω² A₂."""
    from flexsym.runtime.varying import _polynomial, simulate_varying
    m = flexsym.load("spinup_beam", "assumed_modes", 3)
    (Mc, Kc, Bc), C = _polynomial(m, {}, "Omega")
    K5 = m.ritz(m.params({"Omega": 5.0}))[1]
    assert np.abs(Kc[0] + 5 * Kc[1] + 25 * Kc[2] - K5).max() <= 1e-10 * np.abs(K5).max()
    t = np.linspace(0.0, 2.0, 81)
    _, y = simulate_varying(m, t, lambda s: {"Omega": 3.0}, lambda s: [0.01])
    _, y_ref, _ = m.simulate(0.01, t, {"Omega": 3.0})
    assert np.abs(y - y_ref).max() < 1e-6 * np.abs(y_ref).max()
