"""Every output of every configuration, from every input, by every method that applies.

The exact transfer function C M(λ)⁻¹ B is the reference; FEM, system modes and assumed modes
must reproduce it at frequencies between the resonances. Tolerances come from the measured
convergence: FEM (40 elements, error ∝ h⁴) ≲ 1e-6; modal truncations converge more slowly for
inputs whose static response needs the high modes (a force at the tip), hence their looser
bounds. A method that does not apply is declared so by the derivation (metadata ``methods``).
"""
import numpy as np
import pytest

import flexsym

# (configuration, assumptions, parameter set, frequencies [rad/s]) — frequencies away from
# poles and zeros, where a relative error is meaningful
CASES = [
    ("hub_beam", None, "appendix_a", [7.0, 90.0, 400.0]),
    ("hub_beam", {"pma": True}, "appendix_a", [7.0, 90.0, 400.0]),
    ("hub_beam", {"tip_mass": True}, "apparatus", [5.0, 60.0, 250.0]),
    ("rotor_shaft_hub_beam", None, "lab", [30.0, 100.0, 300.0]),
    ("rotor_shaft_hub_beam", {"rigid_beam": True}, "lab", [30.0, 100.0, 300.0]),
    # the flexible satellite: prescribed attitude (input θ̈) or free hub, PMA on or off
    ("satellite_pma", None, "paper", [1.0, 30.0, 8.0]),
    ("satellite_pma", {"pma": False}, "paper", [1.0, 30.0, 8.0]),
    ("satellite_pma", {"prescribed_hub": False}, "paper", [1.0, 30.0, 8.0]),
    ("satellite_pma", {"prescribed_hub": False, "pma": False}, "heavy_tip", [0.5, 30.0, 8.0]),
]
METHODS = {"fem": (40, 2e-6), "system_modes": (14, 5e-4), "assumed_modes": (12, 2e-3)}


@pytest.fixture(scope="module", params=CASES, ids=lambda c: c[0] + "".join(
    f"+{k}" for k in (c[1] or {})))
def case(request):
    name, assume, set_name, omega = request.param
    exact = flexsym.load(name, "exact", assumptions=assume)
    return exact, exact.params(set_name=set_name), np.array(omega)


def test_every_output_every_input_every_method(case):
    exact, p, omega = case
    checked = []
    for method, (n, tol) in METHODS.items():
        if method not in exact.meta["methods"]:
            assert method in exact.meta["unavailable"]          # declared, with a reason
            continue
        model = exact.sibling(method, n)
        for inp in exact.inputs:
            refs = {out: exact.frequency_response(omega, out, p, input=inp)
                    for out in exact.outputs}
            for out, ref in refs.items():
                got = model.frequency_response(omega, out, p, input=inp)
                scale = np.max(np.abs(ref))
                largest = max(np.max(np.abs(r)) for r in refs.values())
                if scale <= 1e-12 * largest:   # structurally zero (a prescribed hub's angle
                    scale = largest            # under a force): zero to rounding everywhere
                assert scale > 0, (out, inp)
                err = np.max(np.abs(got - ref)) / scale
                assert err < tol, f"{exact.name} {method} {out}/{inp}: {err:.2e}"
                checked.append((method, inp, out))
    assert {m for m, _, _ in checked} >= {"fem", "system_modes"}
    assert len(checked) >= 2 * len(exact.inputs) * len(exact.outputs)


def test_fem_converges_at_the_element_order_for_every_output(case):
    """The FEM error of each output falls by ~2⁴ per halving of the element size with Hermite
    beam elements, by ~2² where linear (wave) elements of a shaft are all there is."""
    exact, p, omega = case
    w = omega[1:2]
    expected = 3.3 if any(f["order"] == 4 for f in exact.meta["fields"]) else 1.7
    for inp in exact.inputs:
        for out in exact.outputs:
            ref = exact.frequency_response(w, out, p, input=inp)[0]
            largest = max(abs(exact.frequency_response(w, o, p, input=inp)[0])
                          for o in exact.outputs)
            if abs(ref) <= 1e-12 * largest:   # structurally zero: nothing converges
                continue
            errs = [abs(exact.sibling("fem", n).frequency_response(w, out, p, input=inp)[0] - ref)
                    for n in (4, 8)]
            if errs[0] <= 1e-12 * abs(ref):   # exact at any mesh: a prescribed coordinate
                continue
            rate = np.log2(errs[0] / errs[1])
            assert rate > expected, f"{exact.name} {out}/{inp}: rate {rate:.2f}"
