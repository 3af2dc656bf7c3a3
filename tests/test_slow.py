"""Slow cases (make test-slow)."""
import numpy as np
import pytest

import flexsym


@pytest.mark.slow
def test_forty_roots_counted_against_fine_fem():
    m = flexsym.load("hub_beam")
    roots = m.exact_roots(40, m.params())
    assert m.verify_root_count(roots, elements=240) == []


@pytest.mark.slow
def test_tip_zero_asymptotics():
    z = flexsym.load("hub_beam").zeros("tip", 12)
    assert len(z) == 12 and np.allclose(z.imag, z.real, rtol=1e-12)
    assert np.all(np.diff(z.real) > 2.5) and abs(np.diff(z.real)[-1] - np.pi) < 0.01
