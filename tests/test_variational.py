"""Hamilton's principle in code: the derived equations equal the report's (seed 000, p. 3-4)."""
import sympy as sp

from flexsym.derive.components import build_system, t, x
from flexsym.derive.config import load_config
from flexsym.derive.variational import boundary_function, hamilton, reduce_coordinate_equations


def _setup(**assume):
    system = build_system(load_config("hub_beam", assume))
    return system, hamilton(system)


def test_field_equation():
    system, eom = _setup()
    w, th = system.beam.func, system.coordinate_of["hub"]
    S = system.symbols
    rhoA = S["rho"] * sp.pi * S["d"] ** 2 / 4
    EI = S["E"] * sp.pi * S["d"] ** 4 / 64
    expected = EI * sp.diff(w, x, 4) + rhoA * ((S["R"] + x) * sp.diff(th, t, 2) + sp.diff(w, t, 2))
    assert sp.simplify(eom.field_equations["w"] + expected) == 0


def test_hub_equation_and_boundary_conditions():
    system, eom = _setup()
    th, S = system.coordinate_of["hub"], system.symbols
    EI = S["E"] * sp.pi * S["d"] ** 4 / 64
    wxx0 = boundary_function(2)(0, t)
    wxxx0 = boundary_function(3)(0, t)
    hub = reduce_coordinate_equations(eom)[th]
    # J θ̈ = u + EI w''(0) − R EI w'''(0)
    expected = -S["J"] * sp.diff(th, t, 2) + system.inputs["u"].symbol + EI * wxx0 - S["R"] * EI * wxxx0
    assert sp.simplify(hub - expected) == 0
    by = {(bc.end, bc.variation): bc for bc in eom.boundary_conditions}
    assert by[(0, "w")].kind == by[(0, "w_x")].kind == "geometric"
    L = S["L"]
    assert sp.simplify(by[(L, "w_x")].expr / EI + boundary_function(2)(L, t)) == 0  # w''(L) = 0
    assert sp.simplify(by[(L, "w")].expr / EI - boundary_function(3)(L, t)) == 0    # w'''(L) = 0


def test_tip_mass_natural_conditions():
    system, eom = _setup(tip_mass=True)
    th, S = system.coordinate_of["hub"], system.symbols
    L = S["L"]
    EI = S["E"] * sp.pi * S["d"] ** 4 / 64
    by = {(bc.end, bc.variation): bc.expr for bc in eom.boundary_conditions}
    y_L = (S["R"] + L) * th + boundary_function(0)(L, t)
    shear = EI * boundary_function(3)(L, t) - S["M_tip"] * sp.diff(y_L, t, 2)
    moment = -EI * boundary_function(2)(L, t) - S["J_tip"] * sp.diff(
        th + boundary_function(1)(L, t), t, 2)
    assert sp.simplify(by[(L, "w")] - shear) == 0
    assert sp.simplify(by[(L, "w_x")] - moment) == 0
    # the hub balance keeps its form: the tip body acts through the beam's root shear/moment
    hub = reduce_coordinate_equations(eom)[th]
    assert not hub.has(S["M_tip"])
