"""System modes, state space, simulation."""
import numpy as np
import pytest

import flexsym


def test_system_modes_normalized_and_rigid_first():
    sm = flexsym.load("hub_beam", "system_modes", 4)
    modes = sm.mode_shapes(4)
    assert modes[0].lam == 0.0 and len(modes) == 5
    p = sm.params()
    P = dict(zip(sm.parameter_names, p))
    rhoA = P["rho"] * np.pi * P["d"] ** 2 / 4
    xi = np.linspace(0, 1, 2001)
    for md in modes:
        phi = sm.shape(md, xi)
        mass = P["J"] * md.dphi0 ** 2 + rhoA * P["L"] * np.trapezoid(phi ** 2, xi)
        assert mass == pytest.approx(1.0, rel=1e-5)
        assert md.phi0 == pytest.approx(P["R"] * md.dphi0, rel=1e-9)   # y(0) = Rθ
    # orthogonality of two flexible modes in the kinetic-energy inner product
    a, b = modes[1], modes[2]
    inner = P["J"] * a.dphi0 * b.dphi0 + rhoA * P["L"] * np.trapezoid(sm.shape(a, xi) * sm.shape(b, xi), xi)
    assert abs(inner) < 1e-5


def test_step_response_non_minimum_phase():
    t = np.linspace(0, 0.05, 501)
    ref = flexsym.load("hub_beam", "system_modes", 30).simulate(1.0, t)[1]
    am = flexsym.load("hub_beam", "assumed_modes", 4).simulate(1.0, t)[1]
    tip, theta = ref[:, 1], ref[:, 0]
    assert np.all(theta[1:] > 0)                             # the disk turns positive at once
    first = np.argmax(np.abs(tip) > 0.05 * np.abs(tip).max())   # above truncation ringing
    assert tip[first] < 0                                    # the tip starts the other way
    assert tip.min() < -0.1 * tip.max()                      # and clearly so
    assert np.all(np.max(np.abs(am - ref), axis=0) < 0.05 * np.max(np.abs(ref), axis=0))


def test_lti_and_frequency_response_consistent():
    import control
    fem = flexsym.load("hub_beam", "fem", 6)
    sys = fem.lti()
    assert sys.ninputs == 1 and sys.noutputs == 2
    w = np.array([30.0, 300.0])
    H = fem.frequency_response(w, "tip")
    Hc = np.array([control.evalfr(sys[1, 0], 1j * wi) for wi in w])
    assert np.allclose(H, Hc, rtol=1e-8)
