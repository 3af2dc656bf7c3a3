"""Help that teaches: the text (with units) of options that the verb modules leave bare, and
two examples per verb as the epilog of its ``--help``. Applied to the finished parser by
:func:`teach`, so a verb module stays short and a new verb gets the same treatment (a test
fails when a verb or an option has no help).
"""
from __future__ import annotations

import argparse

# option dest -> help, for every verb that has it (units in brackets)
OPTION_HELP = {
    "method": "exact | assumed_modes | system_modes | fem | lumped (default exact; what the "
              "configuration has is in its metadata)",
    "backend": "how the generated functions run: c (compiled once per input hash, default) "
               "or casadi (the Python module, no compiler)",
    "k": "number of roots / modes / zeros asked for",
    "configs": "configurations to generate (default: every derive/configs/*.toml)",
    "check": "regenerate in memory and compare with generated/ (exit 1 and a diff on drift)",
    "wmin": "lowest frequency [rad/s]",
    "wmax": "highest frequency [rad/s]",
    "points": "number of samples (log-spaced frequencies, or time samples)",
    "zeta": "modal damping ratio of every flexible mode (dimensionless, 0 <= zeta < 1)",
    "torque": "step amplitude of the input [the input's unit: lbf*in, N*m, V]",
    "tfinal": "end time of the simulation [s]",
    "config": "configuration name (derive/configs/<name>.toml) or a path to a TOML file",
    "out": "output file or folder (PNG figures are written atomically)",
    "amplitude": "slew amplitude of the harness trajectory [rad]",
    "output": "output name (or a kind: tip, hub)",
    "rate": "fixed rate-feedback gain u = -K dy/dt on OUTPUT [input unit per output unit/s]",
    "design": "one-mode gain for design damping ZETA on flexible mode MODE of OUTPUT's rate",
    "dt": "sample interval of the exact zero-order-hold response [s]",
    "max_order": "highest reduced order compared",
    "plot_order": "order shown in the Bode overlay",
    "friction_eps": "velocity scale of the regularised Coulomb friction tanh(v/eps) [rad/s]",
    "convergence": "also run the friction regularisation convergence study (PNG)",
}

# {c}: a committed configuration; {m}, {mn}: one with maneuvers and its first maneuver; {g}:
# one whose beam can carry its weight (assumption gravity)
EXAMPLES = {
    "generate": ["flexsym generate", "flexsym generate --check"],
    "eig": ["flexsym eig {c} -k 4", "flexsym eig {c} --method fem --modes 40 -k 4 --json"],
    "zeros": ["flexsym zeros {c} --output tip -k 4", "flexsym zeros {c} --output hub --json"],
    "modes": ["flexsym modes {c} -k 3", "flexsym modes {c} --json"],
    "bode": ["flexsym bode {c} --zeta 0.01 --out bode.png",
             "flexsym bode {c} --method fem --modes 40 --wmin 10 --wmax 1e4 --json"],
    "simulate": ["flexsym simulate {c} --torque 1 --tfinal 0.05",
                 "flexsym simulate {m} --maneuver {mn} --zeta 0.002 --out run.png"],
    "sweep": ["flexsym sweep {c} --vary L=0.5:4:20", "flexsym sweep {c} --vary E=1e6:1e8:30:log "
              "--out sweep/"],
    "report": ["flexsym report {c} --out report/{c}",
               "flexsym report {m} --out report/{m} --html"],
    "closed-loop": ["flexsym closed-loop {c} --controller pd --out cl/",
                    "flexsym closed-loop {m} --controller pma_velocity --maneuver {mn}"],
    "tune": ["flexsym tune {c} --controller pd_tip_slew --objective ise_tip --save t.toml",
             "flexsym tune {m} --controller pma_velocity --objective residual"],
    "export-c": ["flexsym export-c {c} --controller t.toml --out ctrl/",
                 "flexsym export-c {c} --controller pd --precision single --out m4/"],
    "pzmap": ["flexsym pzmap {c} --output tip -k 4 --out pz.png",
              "flexsym pzmap {c} --output tip --zeta 0.01 --json"],
    "maneuver": ["flexsym maneuver {m} {mn} --modes 5 --zeta 0.002",
                 "flexsym maneuver {m} {mn} --out maneuver.png --json"],
    "docs": ["flexsym docs", "flexsym docs --out /tmp/site"],
    "static": ["flexsym static {g} --assume gravity=true --json",
               "flexsym static {g} --assume gravity=true --method assumed_modes --modes 12"],
    "reduced": ["flexsym reduced {c} --output tip --max-order 6 --out reduced/",
                "flexsym reduced {c} --output hub --band-modes 2 --json"],
    "openloop": ["flexsym openloop {c} --set apparatus --assume motors=true --assume "
                 "friction=true --input sine:0.5V@8.5Hz --out runs/",
                 "flexsym openloop {c} --set apparatus --assume motors=true --assume "
                 "friction=true --input triangle:0.125V@0.5Hz --convergence --out runs/"],
}


def _names():
    """{c}, {m}, {mn}, {g} of :data:`EXAMPLES` from the committed generated/ (metadata only)."""
    import json
    from pathlib import Path
    root = Path(__file__).resolve().parents[1] / "generated"
    names = sorted(p.parent.name for p in root.glob("*/metadata.json"))
    c = names[0] if names else "CONFIG"
    m, mn, g = c, "NAME", None
    for n in names:
        meta = json.loads((root / n / "metadata.json").read_text())
        man = meta.get("maneuvers") or {}
        if man and mn == "NAME":
            m, mn = n, next(iter(man))
        if g is None and "gravity" in meta.get("assumptions", {}):
            g = n
    return {"c": c, "m": m, "mn": mn, "g": g or c}


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def teach(parser):
    """Fill bare option help from :data:`OPTION_HELP` and set each verb's examples epilog."""
    names = _names()
    for verb, sp in _subparsers(parser).items():
        for action in sp._actions:
            if not action.help and action.dest in OPTION_HELP:
                action.help = OPTION_HELP[action.dest]
        examples = EXAMPLES.get(verb)
        if examples and not sp.epilog:
            sp.epilog = "examples:\n" + "\n".join(f"  {e.format(**names)}" for e in examples)
            sp.formatter_class = argparse.RawDescriptionHelpFormatter
    return parser
