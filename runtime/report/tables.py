"""Number formatting and Markdown tables shared by the report sections."""
from __future__ import annotations


import re
from pathlib import Path

import numpy as np


def _g(x, sig=6):
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "—"
    if isinstance(x, (complex, np.complexfloating)):
        sign = "+" if x.imag >= 0 else "−"
        return f"{x.real:.{sig}g} {sign} {abs(x.imag):.{sig}g}i"
    x = float(x)
    return f"{0.0 if x == 0 else x:.{sig}g}"    # no "-0"


def _hz(model, lam, p):
    """Frequencies [Hz] of roots λ."""
    return model.omega(np.asarray(lam, float), p) / (2 * np.pi)


def _cell(text: str) -> str:
    """A table cell: a bare | (|λ|, max |Δ|) escaped, so GFM/CommonMark tables render."""
    return re.sub(r"(?<!\\)\|", r"\\|", text)


def _table(header, rows):
    out = ["| " + " | ".join(_cell(h) for h in header) + " |",
           "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(_cell(c) if isinstance(c, str) else _g(c) for c in r)
                   + " |")
    return "\n".join(out) + "\n"


def _rate(ns, errs, last=3):
    ok = [(n, e) for n, e in zip(ns, errs) if e is not None and np.isfinite(e) and e > 1e-12]
    ok = ok[-last:]
    if len(ok) < 2:
        return None
    x, y = np.log([o[0] for o in ok]), np.log([o[1] for o in ok])
    return float(np.polyfit(x, y, 1)[0])


def load_reference_matrices(folder):
    """Printed (M, K) from a configuration's reference data (upper triangles × scale), and a
    note for the report; (None, note) when the configuration ships none."""
    ref = Path(folder) / "reference.toml"
    if not ref.exists():
        return None, "the configuration has no reference data — column skipped."
    import tomllib
    data = tomllib.loads(ref.read_text())

    def full(rows, scale):
        n = len(rows[0]) if len(rows[0]) >= len(rows) else len(rows)
        n = max(n, len(rows))
        A = np.zeros((n, n))
        for i, r in enumerate(rows):
            r = list(r)
            vals = r[i:] if len(r) == n else r      # full row or upper-triangle part only
            A[i, i:i + len(vals)] = vals
        A = A + np.triu(A, 1).T
        return A * float(scale)

    M = full(data["M_upper_scaled"], data.get("M_scale", 1.0))
    K = full(data["K_upper_scaled"], data.get("K_scale", 1.0))
    return (M, K), (f"printed matrices from the configuration's reference data "
                    f"(`{data.get('source', 'reference.toml')}`, value × scale).")
