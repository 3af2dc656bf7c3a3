"""`make mutate`: apply one-line plausible bugs one at a time and check the suite kills each.

Each mutation replaces one exact line fragment (it must occur once) in a source file, runs the
tests that should catch it with a private cache (mutations under derive/ or templates/ change
the input hash, so the model is regenerated there on demand), and restores the file. Not part
of `make test`: it takes a few minutes.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# (file, original fragment, mutated fragment, tests that must fail)
MUTATIONS = [
    ("runtime/roots.py", "roots.append(_refine(D_dD, m, b, Dm, tol))",
     "roots.append(_refine(D_dD, m, b, Da, tol))",
     "tests/test_mutation_gaps.py::test_close_pair_in_one_cell_gives_both_roots"),
    ("runtime/roots.py", "roots.append(_refine(D_dD, a, m, Da, tol))",
     "roots.append(_refine(D_dD, a, m, Dm, tol))",
     "tests/test_mutation_gaps.py::test_close_pair_in_one_cell_gives_both_roots"),
    ("runtime/model.py", "Dmp = np.linalg.solve(M, Mmodal.T @ np.diag(2 * zeta * w) @ Mmodal)",
     "Dmp = np.linalg.solve(M, Mmodal.T @ np.diag(zeta * w) @ Mmodal)",
     "tests/test_mutation_gaps.py::test_modal_damping_ratio_equals_zeta"),
    ("runtime/model.py", "[-np.diag(w ** 2), -np.diag(2 * zeta * w)]])",
     "[-np.diag(w ** 2), -np.diag(zeta * w)]])",
     "tests/test_mutation_gaps.py::test_modal_damping_ratio_equals_zeta"),
    ("templates/casadi_module.py.j2", "            row[frame] = tip_frame",
     "            row[frame] = L",
     "tests/test_mutation_gaps.py::test_fem_tip_output_row_includes_hub_radius"),
    ("derive/components.py",
     "omega_tip = sp.diff(beam.frame[0], t) + sp.diff(beam.func, x, t)",
     "omega_tip = sp.diff(beam.func, x, t)",
     "tests/test_mutation_gaps.py::test_tip_mass_rides_the_frame_pinned_closed_form"),
    ("derive/components.py",
     "+ sym[\"rotary_inertia\"] * omega_tip ** 2 / 2)",
     "+ 0 * sym[\"rotary_inertia\"] * omega_tip ** 2 / 2)",
     "tests/test_mutation_gaps.py::test_tip_mass_exact_against_clamped_closed_form"),
    ("derive/config.py", "if not isinstance(name, str) or not IDENTIFIER.fullmatch(name)",
     "if not isinstance(name, str) or not IDENTIFIER.match(name + '\\n')",
     "tests/test_hostile.py::test_identifiers_fullmatch_and_reserved"),
    ("derive/units.py", "        if abs(_factor(text, table[kind]) - 1.0) < 1e-9:",
     "        if True:",
     "tests/test_hostile.py::test_units_rejected"),
    ("runtime/loader.py", "            and digest.encode() in data)", "            )",
     "tests/test_hostile.py::test_damaged_library_rebuilt_before_loading"),
    ("runtime/options.py", "        if not low <= v <= cap:", "        if not v <= cap:",
     "tests/test_hostile.py::test_bad_input_one_line_exit_2"),
    ("templates/__init__.py", 'out = out.replace("*/", "* /").replace("/*", "/ *")',
     'out = out.replace("/*", "/ *")',
     "tests/test_injection.py::test_header_comment_filter_keeps_declarations"),
    ("derive/families.py", 'out[f"slope{p}"] = (a[1] * w * x ** p) @ b[1].T',
     'out[f"slope{p}"] = (a[1] * w * x ** min(p, 1)) @ b[1].T',
     "tests/test_families.py::test_tables_against_adaptive_quadrature"),
    ("derive/families.py", "np.arange(lo + 0.02, lo + 10.0, 0.02)",
     "np.arange(lo + 4.0, lo + 10.0, 4.0)",
     "tests/test_families.py::test_loaded_roots_count_and_order_against_fem"),
    ("derive/families.py", "d * e * e * np.sin(d), -e * d * d * np.exp(-e),",
     "d * e * e * np.sin(d), e * d * d * np.exp(-e),",
     "tests/test_families.py::test_stiffness_is_the_rayleigh_quotient"),
]


def run_one(path: Path, old: str, new: str, tests: str, cache: str) -> bool:
    """True when the mutation is killed (the named tests fail)."""
    text = path.read_text()
    if text.count(old) != 1:
        raise SystemExit(f"{path}: fragment not found exactly once: {old!r}")
    try:
        path.write_text(text.replace(old, new))
        r = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                            *tests.split()], cwd=ROOT, capture_output=True, text=True,
                           env={**os.environ, "FLEXSYM_CACHE": cache}, timeout=900)
        return r.returncode != 0
    finally:
        path.write_text(text)


def main() -> int:
    cache = tempfile.mkdtemp(prefix="flexsym-mutate-")
    killed = 0
    for rel, old, new, tests in MUTATIONS:
        ok = run_one(ROOT / rel, old, new, tests, cache)
        killed += ok
        print(f"{'killed  ' if ok else 'SURVIVED'} {rel}: {new.strip()[:70]}", flush=True)
    print(f"{killed}/{len(MUTATIONS)} mutations killed")
    return 0 if killed == len(MUTATIONS) else 1


if __name__ == "__main__":
    sys.exit(main())
