"""Held-input (ZOH) response of linear models: exact, so it agrees with python-control's
matrix-exponential response to rounding (with cvodes to its tolerance: bench_linear_sim);
many runs at once equal the runs one by one."""
import numpy as np
import pytest

import flexsym
from flexsym.runtime.errors import ConfigError
from flexsym.runtime.linear_response import held_response, held_runs


@pytest.fixture(scope="module")
def model():
    return flexsym.load("hub_beam", "assumed_modes", 3)


def test_step_response_is_the_matrix_exponential_response_of_python_control(model):
    import control
    t = np.linspace(0.0, 0.5, 101)
    p = model.params()
    _, y, _ = held_response(model, 1.0, t, p, zeta=0.01)
    scale = np.max(np.abs(y))
    A, B, C, D = model.state_space(p, 0.01)
    r = control.forced_response(control.ss(A, B, C, D), T=t, U=np.ones((B.shape[1], len(t))))
    assert np.max(np.abs(r.outputs.T - y)) < 1e-12 * scale


def test_many_runs_at_once_are_the_runs_one_by_one(model):
    A, B, C, D = model.state_space(model.params(), 0.01)
    rng = np.random.default_rng(3)
    U = rng.normal(size=(5, 40, B.shape[1]))
    X0 = rng.normal(size=(5, len(A)))
    Y, X = held_runs(A, B, C, D, 1e-3, U, X0)
    for i in range(5):
        Yi, Xi = held_runs(A, B, C, D, 1e-3, U[i:i + 1], X0[i:i + 1])
        assert np.allclose(Yi[0], Y[i], rtol=1e-12, atol=1e-14 * np.max(np.abs(Y)))
    # linear: the response to the sum of two runs is the sum of the responses
    Ys, _ = held_runs(A, B, C, D, 1e-3, U[:1] + U[1:2], X0[:1] + X0[1:2])
    assert np.allclose(Ys[0], Y[0] + Y[1], rtol=1e-10, atol=1e-12 * np.max(np.abs(Y)))


def test_a_non_uniform_grid_is_refused(model):
    with pytest.raises(ConfigError, match="uniform"):
        held_response(model, 1.0, np.array([0.0, 0.1, 0.3]), model.params())
