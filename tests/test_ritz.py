"""Assumed modes (Appendix B) and finite elements (Appendix C)."""
import tomllib
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

import flexsym
from flexsym.runtime.report.craig1990 import paper_convention

REF = Path(__file__).resolve().parent.parent / "derive" / "configs" / "reference" / "craig1990_appendix_c.toml"


@pytest.fixture(scope="module")
def am3():
    m = flexsym.load("hub_beam", "assumed_modes", 3)
    p = m.params()
    M, K, B, C = m.ritz(p)
    return m, p, M, K, B


def test_appendix_b_coefficients(am3):
    m, p, M, K, B = am3
    P = dict(zip(m.parameter_names, p))
    assert M[0, 0] - P["J"] == pytest.approx(0.853447, rel=2e-6)            # F1
    F23 = 2 * M[0, 1:]
    F3 = 2 * m.ritz(m.params({"R": 1e-12}))[0][0, 1:]
    F2 = F23 - F3
    # mode-3 digits agree to ~1e-4 only: the paper's quadrature was loose (see brief)
    assert F2 == pytest.approx([0.406276, 0.225161, 0.132019], rel=1e-4)
    assert F3 == pytest.approx([1.888962, 0.30142, 0.107644], rel=1e-4)
    assert np.diag(M)[1:] == pytest.approx([1.660399, 1.660409, 1.660408], rel=1e-4)
    assert np.diag(K)[1:] == pytest.approx([1.975365e3, 7.758082e4, 6.082459e5], rel=1e-4)


def _paper_order(A):
    """(θ, q1..q3, θ̇, q̇1..q̇3) → (θ, θ̇, q1, q̇1, ...)."""
    k = A.shape[0] // 2
    order = [i // 2 + (i % 2) * k for i in range(2 * k)]
    return A[np.ix_(order, order)] if A.shape[1] > 1 else A[order]


def test_appendix_b_state_space(am3):
    m, p, M, K, B = am3
    A, Bs, _, _ = m.state_space(p)
    A, Bs = _paper_order(A), _paper_order(Bs)
    # rows printed consistently in the paper: θ̈ and q̈1
    assert A[1, [2, 4, 6]] == pytest.approx([3.206102e3, 2.88881e4, 1.030814e5], rel=1e-4)
    assert A[3, [2, 4, 6]] == pytest.approx([-3.405655e3, -1.99666e4, -7.124681e4], rel=1e-4)
    assert Bs[[1, 3]].ravel() == pytest.approx([2.348253, -1.623043], rel=1e-4)
    # The printed q̈2, q̈3 rows are  q̈ᵢ = −(F5ᵢ/F4ᵢ) qᵢ − c (F2ᵢ+F3ᵢ)/(2F4ᵢ) θ̈  with c = ½
    # (half the rigid–flexible coupling of the q̈1 row, which has c = 1).
    Ah, Bh = paper_convention(M, K, B)
    assert Ah[2, 1:4] == pytest.approx([-254.195034, -4.901431e4, -8172.785], rel=1e-4)
    assert Ah[3, 1:4] == pytest.approx([-115.692072, -1.042426e3, -3.700429e5], rel=1e-4)
    assert Bh[2:] == pytest.approx([-0.186181, -0.0847], rel=2e-3)   # printed −0.054737: OCR
    # the consistent Ritz model bounds the exact roots from above; the printed one does not
    exact = flexsym.load("hub_beam").eigenvalues(3)
    assert np.all(m.eigenvalues(3) >= exact)
    w2 = np.sort(np.linalg.eigvals(-Ah).real)[1:]
    assert np.any(m.lam_from_omega(np.sqrt(w2), p) < exact)



def test_appendix_c_printed_matrices_eigenvalues():
    d = tomllib.loads(REF.read_text())

    def full(upper, s):
        A = np.zeros((len(upper), len(upper)))
        for i, r in enumerate(upper):
            A[i, i:] = r
        return (A + A.T - np.diag(np.diag(A))) * s
    w2 = sla.eigh(full(d["K_upper_scaled"], d["K_scale"]), full(d["M_upper_scaled"], d["M_scale"]),
                  eigvals_only=True)
    assert w2[1:] == pytest.approx([3.1938e3, 5.1292e4, 3.7616e5, 1.4584e6, 4.1546e6, 9.0099e6],
                                   rel=1e-3)
    # our 6-element Hermite FEM is close (≈1 %) but not those digits: a different formulation
    fem = flexsym.load("hub_beam", "fem", 6)
    ours = fem.omega(fem.eigenvalues(3), fem.params()) ** 2
    assert ours == pytest.approx(w2[1:4], rel=0.03)


def test_fem_convergence_rate():
    exact = flexsym.load("hub_beam").eigenvalues(3)
    errs = []
    for n in (4, 8, 16):
        errs.append(flexsym.load("hub_beam", "fem", n).eigenvalues(3) / exact - 1)
    errs = np.array(errs)
    assert np.all(errs > -1e-12)                 # Ritz: from above
    rate = np.log2(errs[1] / errs[2])
    assert np.all(rate[1:] > 3.5)                # λ error ~ h⁴ for Hermite cubics


def test_assumed_modes_converge_from_above():
    exact = flexsym.load("hub_beam").eigenvalues(2)
    prev = None
    for n in (2, 4, 8, 12):
        lam = flexsym.load("hub_beam", "assumed_modes", n).eigenvalues(2)
        assert np.all(lam >= exact - 1e-12)
        if prev is not None:
            assert np.all(lam <= prev + 1e-12)
        prev = lam
    assert prev == pytest.approx(exact, rel=2e-3)


def test_lumped_model_reproduces_two_cantilever_frequencies():
    """Sheth & Craig's 2-link lumped model (report p. 12), built by rigid_link components under
    the lumped_beam assumption: with the disk held fixed it keeps the first two cantilever
    frequencies (34.49 and 216.2 rad/s)."""
    lm = flexsym.load("hub_beam", "lumped", assumptions={"lumped_beam": True})
    P = lm.resolve_parameters()
    Mn, Kn, B, C = lm.ritz(lm.params(P))
    fixed = np.sqrt(sla.eigh(Kn[1:, 1:], Mn[1:, 1:], eigvals_only=True))
    assert round(fixed[0], 2) == 34.49 and round(fixed[1], 1) == 216.2   # printed digits
    free = np.sqrt(np.abs(sla.eigh(Kn, Mn, eigvals_only=True)))
    assert free[0] < 1e-3
    exact = flexsym.load("hub_beam")
    w_exact = exact.omega(exact.eigenvalues(2), exact.params())
    assert free[1:] == pytest.approx(w_exact, rel=0.05)      # an approximation of the free system
    # a rigid rotation of the whole chain moves the tip by R + a + L_1 + L_2
    assert float(C[lm.output_index("tip")].sum()) == pytest.approx(
        P["R"] + P["a"] + P["L_1"] + P["L_2"])
    assert list(np.asarray(B, float).ravel()) == [1.0, 0.0, 0.0]
