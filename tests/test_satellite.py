"""satellite_pma (seed 002): the flexible satellite with a prescribed attitude maneuver.

With the hub prescribed and the PMA removed the beam is clamped at the hub and carries the tip
mass M; its eigenvalues are the roots of the frequency equation (seed 002 eq. 4)

    1 + cos λ cosh λ + (M/ρAL) λ (cos λ sinh λ − sin λ cosh λ) = 0,

solved here independently (brentq on the form divided by cosh λ), and the zeros of
tip_force → tip are those of the numerator of eq. (15), sin λ cosh λ − sinh λ cos λ = 0 (the
clamped–pinned beam): they do not depend on M.
"""
import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import brentq

import flexsym

BEAM_MASS = 2700.0 * 5.985185185185185e-3 * 10.0     # ρAL of the `paper` set, 161.6 kg


def frequency_equation_roots(mu, k):
    """First k roots of (1 + cos λ cosh λ + μλ(cos λ sinh λ − sin λ cosh λ)) / cosh λ."""
    def f(lam):
        return (1.0 / np.cosh(lam) + np.cos(lam)
                + mu * lam * (np.cos(lam) * np.tanh(lam) - np.sin(lam)))
    grid = np.arange(0.05, 4.0 * k + 4.0, 0.01)
    vals = f(grid)
    idx = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0][:k]
    return np.array([brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in idx])


def clamped_pinned_roots(k):
    """Roots of sin λ cosh λ − sinh λ cos λ = 0, i.e. tan λ = tanh λ (λ > 0)."""
    def f(lam):
        return np.sin(lam) - np.tanh(lam) * np.cos(lam)
    return np.array([brentq(f, (n + 0.25) * np.pi - 0.5, (n + 0.25) * np.pi + 0.5, xtol=1e-15,
                            rtol=1e-15) for n in range(1, k + 1)])


@pytest.fixture(scope="module")
def clamped():
    return flexsym.load("satellite_pma", "exact", assumptions={"pma": False})


def run(*argv):
    r = subprocess.run([sys.executable, "-m", "flexsym.runtime.cli", *argv], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def test_contract_names():
    m = flexsym.load("satellite_pma")
    assert m.assumptions["pma"] and m.assumptions["prescribed_hub"]
    assert m.inputs == ["maneuver", "tip_force"]
    assert m.outputs == ["tip", "theta", "pma_stroke", "tip_deflection"]
    assert m.input_kind("maneuver") == "prescribed_acceleration"
    assert {"E", "I", "rho", "A", "L", "M_tip", "m_pma", "k_pma", "J", "R"} <= set(
        m.parameter_names)
    free = flexsym.load("satellite_pma", assumptions={"prescribed_hub": False, "pma": False})
    assert free.inputs == ["torque", "tip_force"]
    assert free.outputs == ["tip", "theta", "tip_deflection"]


def test_paper_set_has_the_inferred_beam():
    p = flexsym.load("satellite_pma").resolve_parameters("paper")
    assert p["rho"] * p["A"] * p["L"] == pytest.approx(161.6, rel=1e-12)
    assert np.sqrt(p["E"] * p["I"] / (p["rho"] * p["A"] * p["L"] ** 4)) == pytest.approx(
        0.7637, rel=1e-12)


def test_eigenvalues_are_the_roots_of_the_frequency_equation(clamped):
    rng = np.random.default_rng(2)
    for mu in np.concatenate([[0.0, 10.0 / BEAM_MASS, 162.0 / BEAM_MASS],
                              10 ** rng.uniform(-2, 1, 3)]):
        got = clamped.eigenvalues(5, {"M_tip": mu * BEAM_MASS})
        assert got == pytest.approx(frequency_equation_roots(mu, 5), rel=1e-9), mu


def test_cli_eig_contract_with_a_random_mass_ratio():
    M = float(np.random.default_rng(7).uniform(1.0, 300.0))
    out = run("eig", "satellite_pma", "--assume", "pma=false", "-k", "5", "--json",
              "--param", f"M_tip={M!r}")
    assert out["lambda"] == pytest.approx(frequency_equation_roots(M / BEAM_MASS, 5), rel=1e-9)


def test_tip_force_zeros_do_not_depend_on_the_tip_mass(clamped):
    ref = clamped_pinned_roots(4)
    for M in (10.0,):     # 162 kg: test_pole_zero_maps_of_figures_2_and_3 (slow)
        z = clamped.zeros("tip", 4, {"M_tip": M}, input="tip_force")
        assert np.all(z.imag == 0)
        assert z.real == pytest.approx(ref, rel=1e-9), M
    M = float(np.random.default_rng(11).uniform(0.0, 2000.0))
    out = run("zeros", "satellite_pma", "--assume", "pma=false", "--input", "tip_force",
              "--output", "tip", "--param", f"M_tip={M!r}", "-k", "4", "--json")
    assert [re for re, _ in out["zeros"]] == pytest.approx(ref, rel=1e-9)


def test_maneuver_is_the_base_acceleration(clamped):
    """With θ̈ = a prescribed the hub angle is a/s² exactly, and at low frequency the beam
    rides the rotation (tip → (R + L)·θ) — the quasi-static limit of base excitation."""
    w = np.array([1e-3, 0.5, 7.0])
    th = clamped.frequency_response(w, "theta", input="maneuver")
    assert th == pytest.approx(-1.0 / w ** 2, rel=1e-12)
    tip = clamped.frequency_response(w[:1], "tip", input="maneuver")
    assert tip == pytest.approx(-10.0 / w[:1] ** 2, rel=1e-4)
    assert np.all(clamped.frequency_response(w, "theta", input="tip_force") == 0)


# Seed 002, Table 1: ω [rad/s] of modes 2 and 3 (the legible rows; mode 1's row is lost in the
# OCR) for five tip masses. The masses are not legible either: inverting the frequency
# equation for μ = M/ρAL from each column's mode-2 and mode-3 entries separately gives
# μ = 0, 0.0619, 0.2475, 0.4949, 1.0021 (the two modes agree to 1e-4), i.e. M = 0, 10, 40, 80,
# 162 kg on the 161.6 kg beam — the paper's 10 and 162 kg and two round values between.
TABLE1_MASSES = [0.0, 10.0, 40.0, 80.0, 162.0]
TABLE1 = {2: [16.8277, 15.3369, 13.6454, 12.9167, 12.4090],
          3: [47.1183, 43.4931, 40.5068, 39.4959, 38.8678]}


def test_table1_tip_masses_inferred_from_two_modes():
    c = 0.7637
    for j, M in enumerate(TABLE1_MASSES[1:], start=1):
        mus = [brentq(lambda mu: c * frequency_equation_roots(mu, 3)[mode - 1] ** 2
                      - TABLE1[mode][j], 1e-6, 20.0) for mode in (2, 3)]
        assert mus[0] == pytest.approx(mus[1], rel=2e-4)
        assert np.mean(mus) * 161.6 == pytest.approx(M, abs=0.4)


def test_table1_reproduced(clamped):
    """The `paper` set (ρAL = 161.6 kg, √(EI/ρAL⁴) = 0.7637 rad/s) reproduces the ten legible
    entries to 2.8e-5 relative; the least-squares pair (161.65 kg, 0.763702 rad/s) to within one
    unit of the last printed digit. Not every entry to its printed digit: the M = 0 column
    depends on √(EI/ρAL⁴) alone, its mode-2 entry needs that scale in [0.763692, 0.763697], its
    mode-3 entry in [0.763700, 0.763702] — the print is self-consistent to ~1e-5 only."""
    E, rho, L = 7.0e10, 2700.0, 10.0
    mb, c = 161.65, 0.763702
    fitted = {"A": mb / (rho * L), "I": c ** 2 * (mb / L) * L ** 4 / E}
    for j, M in enumerate(TABLE1_MASSES):
        w = clamped.natural_frequencies(3, {"M_tip": M})
        wf = clamped.natural_frequencies(3, {"M_tip": M, **fitted})
        for mode, row in TABLE1.items():
            assert w[mode - 1] == pytest.approx(row[j], rel=3e-5), (M, mode)
            assert abs(wf[mode - 1] - row[j]) < 1e-4, (M, mode)


@pytest.mark.slow
def test_pole_zero_maps_of_figures_2_and_3(clamped, tmp_path):
    """Figs. 2–3: tip_force → tip for M = 10 and 162 kg; poles iω(λ) of the frequency
    equation, zeros the clamped–pinned ones for both masses; the PNG is written."""
    from flexsym.runtime import pole_zero
    c = np.sqrt(clamped.function("frequency")(1.0, clamped.params()).full().item())
    maps = {}
    for M in (10.0, 162.0):
        poles, zeros = pole_zero.pole_zero(clamped, "tip", "tip_force", 3, {"M_tip": M})
        up = poles[poles.imag > 0]
        assert up.imag == pytest.approx(c * frequency_equation_roots(M / BEAM_MASS, 3) ** 2,
                                        rel=1e-9)
        assert zeros[zeros.imag > 0].imag == pytest.approx(c * clamped_pinned_roots(3) ** 2,
                                                           rel=1e-9)
        maps[f"M = {M:g} kg"] = (poles, zeros)
    path = tmp_path / "pz.png"
    pole_zero.plot(path, maps)
    assert path.stat().st_size > 10_000


@pytest.fixture(scope="module")
def pma_loop():
    """The PMA velocity loop u = −K ẇ(L) (K for ζ = 0.05 on the beam fundamental, on top of
    ζ_s = 0.002) plus the actuator's stroke-rate loop −c v̇ (c = 1 N·s/m)."""
    from flexsym.runtime import feedback
    on = flexsym.load("satellite_pma")
    K, w = feedback.modal_gain(on, "tip_force", "tip_deflection", 0.05, 0.002, mode=2)
    gains = {on.output_index("tip_deflection"): K, on.output_index("pma_stroke"): 1.0}
    return on, K, w, gains


def test_one_mode_gain_gives_the_design_damping(pma_loop):
    """Eq. (21) derived: one system mode, u = −K ẏ(L) → ζ_s + K b c/(2ω) = ζ_d exactly; on the
    40-element FEM (every mode, the PMA's too) the fundamental keeps ζ ≈ 0.05 and all is
    stable; without the stroke loop the suspension mode goes unstable."""
    from flexsym.runtime import feedback
    on, K, w, gains = pma_loop
    j = on.input_index("tip_force")
    A, B, C, _ = on.sibling("system_modes", 2).state_space(zeta=0.002)
    only_tip = {on.output_index("tip_deflection"): K}
    wc, zc = feedback.damping_ratios(feedback.closed_loop(A, B, C, j, only_tip))
    assert wc[1] == pytest.approx(w, rel=2e-3) and zc[1] == pytest.approx(0.05, rel=0.02)
    A, B, C, _ = on.sibling("fem", 40).state_space(zeta=0.002)
    wc, zc = feedback.damping_ratios(feedback.closed_loop(A, B, C, j, gains))
    assert np.all(zc > 0) and zc[np.argmin(abs(wc - w))] == pytest.approx(0.05, abs=0.005)
    _, zc = feedback.damping_ratios(feedback.closed_loop(A, B, C, j, only_tip))
    assert zc[0] < 0 < np.min(zc[1:])
    locus = feedback.root_locus(A, B, C, j, gains, [0.0, 1.0])
    assert np.max(locus[1].real) < np.max(locus[0].real) < 0   # every mode more damped


def test_table2_maneuvers_rest_to_rest_and_residuals(pma_loop):
    """Table 2's maneuvers end at rest turned by a·τ·(τ + coast) (θ read from the model: the
    prescribed coordinate is exact in every method); residual tip deflection: maneuver 1 (4 s
    pulses, 1.53 fundamental periods) leaves the most, and the PMA loop reduces it."""
    from flexsym.runtime import feedback, maneuver
    on, K, w, gains = pma_loop
    A, B, C, _ = on.sibling("system_modes", 5).state_space(zeta=0.002)
    Acl = feedback.closed_loop(A, B, C, on.input_index("tip_force"), gains)
    res = {}
    for name, angle in (("1", 0.0167 * 16), ("2", 0.0167 * 5.3 ** 2), ("3", 0.0167 * 2.5 * 7.5)):
        u, t_end = maneuver.profile(on, name)
        t, y = maneuver.respond(A, B, C, u, t_end, 0.01)
        assert y[-1, on.output_index("theta")] == pytest.approx(angle, rel=1e-9)
        res[name] = [maneuver.residual(on, name, a, B, C, "tip_deflection")[0]
                     for a in (A, Acl)]
    assert max(res, key=lambda k: res[k][0]) == "1"
    assert res["1"][1] < 0.8 * res["1"][0]


def pma_frequency_equation_roots(M, m, k, c, k_roots):
    """Roots of the clamped beam with a tip mass M and a proof mass m on a spring k at the tip:
    the tip carries the dynamic mass M + m k/(k − m ω²), ω = c λ², so (multiplied by k − mω²
    to clear the pole, divided by cosh λ)
    (k − mω²)(1/cosh λ + cos λ) + (M(k − mω²) + m k)/ρAL · λ (cos λ tanh λ − sin λ) = 0."""
    def f(lam):
        d = k - m * (c * lam ** 2) ** 2
        return (d * (1.0 / np.cosh(lam) + np.cos(lam))
                + (M * d + m * k) / BEAM_MASS * lam * (np.cos(lam) * np.tanh(lam) - np.sin(lam)))
    grid = np.arange(0.02, 4.0 * k_roots + 4.0, 0.002)
    vals = f(grid)
    idx = np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0][:k_roots]
    return np.array([brentq(f, grid[i], grid[i + 1], xtol=1e-15, rtol=1e-15) for i in idx])


def test_pma_eigenvalues_against_the_dynamic_tip_mass():
    m = flexsym.load("satellite_pma")
    c = 0.7637
    rng = np.random.default_rng(5)
    for _ in range(3):
        M, mp, kp = rng.uniform(0, 200), rng.uniform(0.5, 20), rng.uniform(0.2, 200)
        got = m.eigenvalues(5, {"M_tip": M, "m_pma": mp, "k_pma": kp})
        assert got == pytest.approx(pma_frequency_equation_roots(M, mp, kp, c, 5), rel=1e-9)


def test_modal_coefficients_in_the_papers_normalisation():
    """q̈ₙ + ωₙ²qₙ = −aₙθ̈ + bₙf with Yₙ(L) = 1 (eq. 13 derived): aₙ = Fₙ/Gₙ, bₙ = 1/Gₙ with
    Fₙ = ρA∫xYₙdx + M L, Gₙ = ρA∫Yₙ²dx + M (R = 0), the shape of eq. (5):
    Y ∝ sin λξ − sinh λξ + ψ(cosh λξ − cos λξ), ψ = (sin λ + sinh λ)/(cos λ + cosh λ)."""
    from flexsym.runtime import modes
    m = flexsym.load("satellite_pma", "system_modes", assumptions={"pma": False})
    M, rhoA, L = 10.0, BEAM_MASS / 10.0, 10.0
    xi, wts = np.polynomial.legendre.leggauss(80)
    xi, wts = 0.5 * (xi + 1), 0.5 * wts
    form = modes.modal_form(m, 3, m.params(), "tip_deflection")
    for lam, row in zip(frequency_equation_roots(M / BEAM_MASS, 3), form):
        psi = (np.sin(lam) + np.sinh(lam)) / (np.cos(lam) + np.cosh(lam))

        def Y(z):
            return (np.sin(lam * z) - np.sinh(lam * z)
                    + psi * (np.cosh(lam * z) - np.cos(lam * z)))
        y = Y(xi) / Y(1.0)
        G = rhoA * L * wts @ y ** 2 + M
        F = rhoA * L * wts @ (L * xi * y) + M * L
        assert row["forcing"]["maneuver"] == pytest.approx(-F / G, rel=1e-8)
        assert row["forcing"]["tip_force"] == pytest.approx(1.0 / G, rel=1e-8)
        assert row["modal_mass"] == pytest.approx(G, rel=1e-8)


def test_cli_maneuver_with_the_pma_loop(pma_loop):
    from flexsym.runtime import maneuver
    on, K, w, gains = pma_loop
    out = run("maneuver", "satellite_pma", "1", "--modes", "5", "--zeta", "0.002",
              "--feedback", "tip_force", "--design", "tip_deflection:0.05:2",
              "--rate", "pma_stroke=1", "--residual", "tip_deflection", "--json")
    assert out["gains"]["tip_deflection"] == pytest.approx(K, rel=1e-9)
    A, B, C, _ = on.sibling("system_modes", 5).state_space(zeta=0.002)
    assert out["residual"] < 0.8 * maneuver.residual(on, "1", A, B, C, "tip_deflection")[0]
