"""``flexsym docs``: build the documentation site (Sphinx, warnings as errors).

    flexsym docs [--out build/docs]

The sources are rendered from ``templates/docs/`` and the derivation of every configuration
(``flexsym.templates.docs``, the one door from here into derive/ and templates/, as
``generate``); the tutorials in ``templates/docs/examples/`` run while the site builds.
"""
from __future__ import annotations


def register(sub, common):
    d = sub.add_parser("docs", help="build the documentation site into --out/html (Sphinx)",
                       epilog="examples:\n  flexsym docs\n  flexsym docs --out /tmp/site",
                       formatter_class=__import__("argparse").RawDescriptionHelpFormatter)
    d.add_argument("--out", default="build/docs", metavar="DIR",
                   help="folder for src/ (rendered sources) and html/ (default build/docs)")


def cmd_docs(args):
    from ..templates.docs import build
    from .cli import _progress
    html = build(args.out, progress=_progress)
    print(f"documentation written to {html}/index.html")
    return 0


COMMANDS = {"docs": cmd_docs}
