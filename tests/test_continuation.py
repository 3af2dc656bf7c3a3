"""Continuation of the exact roots along grid lines: the cold sweep's roots (1e-12) at every
point, a certificate per point, the cold walk where the certificate fails."""
import numpy as np
import pytest

import flexsym
from flexsym.runtime.continuation import COLD, CONTINUED, FEWER, continue_grid
from flexsym.runtime.sweep import grid_points

CFG = "rotor_shaft_hub_beam"
BASE = {"R_a": 1.0, "R_b": 1.0, "R_c": 1000.0, "R_d": 1000.0, "R_e": 0.0, "R_f": 0.0,
        "r_bar": 0.001}


@pytest.fixture(scope="module")
def model():
    return flexsym.load(CFG)


def test_continued_roots_are_the_cold_roots_through_veering(model):
    """R_b from a soft to a stiff shaft (λ₃/λ₄ and λ₄/λ₅ veer near R_b ≈ 10–50): every point
    continued and certified, roots equal to the cold bracketing walk's to 1e-12."""
    va, vb = np.logspace(-2, 2, 4), np.logspace(-2, 2, 60)
    P = grid_points(model, "R_a", va, "R_b", vb, BASE)
    cold = model.eigenvalues_batch(P, 5)
    roots, status = continue_grid(model, P, 5, len(vb))
    assert np.max(np.abs(roots - cold) / cold) <= 1e-12
    assert list(status[:: len(vb)]) == [COLD] * 4               # each line starts cold
    assert np.mean(status == CONTINUED) > 0.9


def test_a_certificate_that_fails_falls_back_to_the_cold_walk(model):
    """A 'line' that jumps between a soft and a stiff shaft: the neighbour's roots seed Newton
    far from the new roots; where the count or the brackets disagree the cold walk decides, and
    the roots are still the cold ones."""
    vb = np.array([0.01, 100.0] * 6 + [3.0, 3.01, 3.02])
    P = grid_points(model, "R_a", [1.0], "R_b", vb, BASE)
    cold = model.eigenvalues_batch(P, 5)
    roots, status = continue_grid(model, P, 5, len(vb))
    assert np.max(np.abs(roots - cold) / cold) <= 1e-12
    assert np.sum(status[1:12] == COLD) >= 5                    # the jumps are not trusted
    assert status[-1] == CONTINUED                              # the smooth tail is


def test_fewer_roots_than_asked_are_nan_with_status(model):
    P = grid_points(model, "R_a", [1.0], "R_b", [1.0, 1.1], BASE)
    roots, status = continue_grid(model, P, 5, 2, lam_max=6.0)
    assert list(status) == [FEWER, FEWER]
    assert np.all(np.isnan(roots[:, -1])) and np.all(np.isfinite(roots[:, 0]))


def test_tracked_sweep_with_continuation_matches_the_cold_sweep():
    from flexsym.runtime.sweep import grid
    axes = {"R_b": np.logspace(-1, 1, 8)}
    a, b = (grid(CFG, axes, BASE, k=2, scheduler="local", progress=False, continuation=c)
            for c in (False, True))
    assert np.allclose(a.sorted, b.sorted, rtol=1e-12, atol=0)
    assert np.allclose(a.tracked, b.tracked, rtol=1e-12, atol=0)
    assert list(a.status) == list(b.status) == ["converged"] * 8
