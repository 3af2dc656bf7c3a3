"""Number formatting and Markdown tables shared by the report sections."""
from __future__ import annotations


import numpy as np


def _g(x, sig=6):
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "—"
    if isinstance(x, (complex, np.complexfloating)):
        sign = "+" if x.imag >= 0 else "−"
        return f"{x.real:.{sig}g} {sign} {abs(x.imag):.{sig}g}i"
    x = float(x)
    return f"{0.0 if x == 0 else x:.{sig}g}"    # no "-0"


def _table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(c if isinstance(c, str) else _g(c) for c in r) + " |")
    return "\n".join(out) + "\n"


def _rate(ns, errs, last=3):
    ok = [(n, e) for n, e in zip(ns, errs) if e is not None and np.isfinite(e) and e > 1e-12]
    ok = ok[-last:]
    if len(ok) < 2:
        return None
    x, y = np.log([o[0] for o in ok]), np.log([o[1] for o in ok])
    return float(np.polyfit(x, y, 1)[0])
