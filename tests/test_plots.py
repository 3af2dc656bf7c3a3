"""One plotting module (runtime/plots.py): every figure goes through it, and its checks refuse
what a reviewer would reject (no unit on an axis, no title, a legend over the data)."""
import ast
from pathlib import Path

import numpy as np
import pytest

from flexsym.runtime import plots

ROOT = Path(__file__).resolve().parent.parent


def test_no_figure_is_made_outside_plots():
    """matplotlib is imported, and figures are saved, only in runtime/plots.py."""
    bad = []
    for path in (ROOT / "runtime").rglob("*.py"):
        if path.name == "plots.py":
            continue
        text = path.read_text()
        for node in ast.walk(ast.parse(text)):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            if any(n.split(".")[0] == "matplotlib" for n in names):
                bad.append(f"{path.relative_to(ROOT)}: imports matplotlib")
        for call in ("plt.subplots", ".savefig(", "save_figure_atomic("):
            if call in text and path.name != "files.py":
                bad.append(f"{path.relative_to(ROOT)}: {call}")
    assert not bad, bad


def _good():
    fig, ax = plots.figure()
    ax.plot([0, 1, 2], [0, 1, 4], label="a")
    ax.set(xlabel="t [s]", ylabel="tip [in]", title="ok")
    plots.legend(ax)
    return fig, ax


def test_a_good_figure_passes_and_is_written(tmp_path):
    fig, _ = _good()
    assert plots.problems(fig) == []
    plots.save(fig, tmp_path / "ok.png")
    assert (tmp_path / "ok.png").stat().st_size > 1000


@pytest.mark.parametrize("spoil, expect", [
    (lambda ax: ax.set_ylabel("tip"), "y label without a unit"),
    (lambda ax: ax.set_xlabel(""), "x label without a unit"),
    (lambda ax: ax.set_title(""), "no title"),
    (lambda ax: ax.legend(loc="center"), "legend covers"),
])
def test_save_refuses_what_a_reviewer_rejects(tmp_path, spoil, expect):
    fig, ax = _good()
    ax.plot(np.linspace(0, 2, 200), np.full(200, 2.0), label="b")   # through the centre
    spoil(ax)
    with pytest.raises(ValueError, match=expect):
        plots.save(fig, tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()


def test_undamped_phase_turns_at_poles_and_zeros():
    """H real (undamped): −180° for a double integrator, −180° more at each pole, +180° at each
    zero, as the lightly damped response turns."""
    w = np.logspace(0, 2, 400)
    s = 1j * w

    def H(zeta):
        return (s ** 2 + 2 * zeta * 5 * s + 25) / (s ** 2 * (s ** 2 + 2 * zeta * 30 * s + 900))
    undamped = plots.phase_deg(H(0.0).real + 0j)
    assert undamped[0] == -180 and undamped[(w > 10) & (w < 20)][0] == 0
    assert undamped[-1] == -180
    damped = plots.phase_deg(H(1e-3))
    far = (np.abs(w - 5) > 1) & (np.abs(w - 30) > 3)
    assert np.allclose(damped[far], undamped[far], atol=3)


def test_pole_maps_zoom_on_the_lightly_damped_poles(tmp_path):
    z = np.array([0.999 + 0.01j, 0.999 - 0.01j, 0.2 + 0.5j, 0.2 - 0.5j])
    plots.z_poles(tmp_path / "z.png", {"loop": z}, ts=1e-3)
    assert (tmp_path / "z.png").stat().st_size > 1000
    fig, (ax, zoom) = plots.figure(1, 2)
    s = np.array([-0.002 * 10 + 10j, -0.002 * 50 + 50j, -40 + 5j])
    ax.plot(s.real, s.imag, "x")
    plots.s_zoom(zoom, s)
    lo, hi = zoom.get_xlim()
    assert lo <= -0.1 and hi < 1 and lo > -1          # the real parts of ζ = 0.002 visible
    assert zoom.get_ylim()[1] >= 50
    plots.pyplot().close(fig)
