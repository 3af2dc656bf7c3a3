"""Property-based: at random valid parameter points of both configurations, the exact roots
agree with FEM (Ritz upper bounds within 1e-3) and the root count checks out.

Ranges are physical for hub_beam (around Appendix A) and "sane" for the driveline groups: the
shaft-to-beam phase ratio β = R_b/(3 R_c) stays ≤ ~30 so that a 40-element FEM resolves the
shaft. (Outside, e.g. R_b = 4.5e6 with R_c = 27, the driveline FEM stops converging — λ1 moves
*up* by 23 % from 40 to 200 elements). verify_root_count's default element count (4λ, ≥ 24)
reports false mismatches on the driveline even at R_b = R_c = 100 (linear shaft elements
converge as h²); here the count uses the 40-element model.
"""
import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, Phase, given, settings, strategies as st  # noqa: E402

import flexsym  # noqa: E402

SETTINGS = settings(max_examples=15, deadline=None, derandomize=True,
                    phases=(Phase.explicit, Phase.reuse, Phase.generate),   # no slow shrinking
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])
_MODELS = {}


def _models(config, n):
    if config not in _MODELS:
        _MODELS[config] = (flexsym.load(config, "exact"), flexsym.load(config, "fem", n))
    return _MODELS[config]


def _log(lo, hi):
    return st.floats(np.log10(lo), np.log10(hi)).map(lambda e: float(10.0 ** e))


def _check(config, n, overrides, k=3):
    """Exact vs FEM roots, and the root count the way Model.verify_root_count counts it: exactly
    one FEM eigenvalue per exact root below λ_k(1 + 1e-3), none left over (with the cached FEM
    model — verify_root_count would build a new one per example)."""
    exact, fem = _models(config, n)
    p = exact.params(overrides)
    lam = exact.eigenvalues(k, p)
    assert np.all(np.diff(lam) > 0) and lam[0] > 0
    lf = fem.eigenvalues(k + 2, p)
    rel = lf[:k] / lam - 1
    assert np.all(rel > -1e-6) and np.all(rel < 1e-3), (overrides, lam, rel)
    assert np.count_nonzero(lf < lam[-1] * (1 + 1e-3)) == k, (overrides, lam, lf)


@SETTINGS
@given(d=st.floats(0.1, 0.5), L=st.floats(10.0, 60.0), R=st.floats(0.0, 20.0),
       J=_log(0.01, 10.0), E=_log(1e6, 1e8), rho=_log(1e-4, 1e-3))
def test_hub_beam_exact_vs_fem(d, L, R, J, E, rho):
    _check("hub_beam", 36, {"d": d, "L": L, "R": R, "J": J, "E": E, "rho": rho})


@settings(SETTINGS, max_examples=10)
@given(R_a=_log(0.2, 5.0), R_b=_log(1.0, 1e4), R_c=_log(100.0, 1e4), R_d=_log(100.0, 1e4),
       R_e=st.floats(0.0, 0.3), R_f=st.floats(0.0, 1.0), r_bar=st.floats(0.0, 0.2))
def test_driveline_groups_exact_vs_fem(R_a, R_b, R_c, R_d, R_e, R_f, r_bar):
    _check("rotor_shaft_hub_beam", 40, {"R_a": R_a, "R_b": R_b, "R_c": R_c, "R_d": R_d,
                                        "R_e": R_e, "R_f": R_f, "r_bar": r_bar})


def test_verify_root_count_at_the_published_points():
    for config in ("hub_beam", "rotor_shaft_hub_beam"):
        exact = _models(config, 36 if config == "hub_beam" else 40)[0]
        lam = exact.eigenvalues(3)
        assert exact.verify_root_count(lam, elements=60) == []
