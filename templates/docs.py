"""The documentation site: sources rendered from templates/docs/ and the derivation, then Sphinx.

``build(out)`` writes ``out/src`` (conf.py, pages, one physics page per configuration rendered
from :func:`flexsym.derive.document.physics`, the tutorial scripts) and runs ``sphinx-build -W``
(warnings are errors) into ``out/html``. Sphinx was chosen over MkDocs for three things this
project needs in one tool: autodoc of numpydoc docstrings (napoleon), the argparse directive
(``sphinx-argparse``: the CLI reference is the parser itself) and an executed example gallery
(``sphinx-gallery``: tutorials that cannot rot), plus MathJax for the derived equations.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import jinja2

from ..derive.config import CONFIG_DIR, load_config
from ..derive.document import physics
from ..runtime.errors import BuildError

DOCS = Path(__file__).resolve().parent / "docs"
ROOT = Path(__file__).resolve().parents[1]


def _env():
    from . import FILTERS
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(DOCS)),
                             undefined=jinja2.StrictUndefined, trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True)
    env.filters.update(FILTERS)
    return env


def _tidy(tex: str) -> str:
    """θ(t) → θ, w(x, t) → w, w(L, t) → w(L): the time argument is implied on the page."""
    tex = tex.replace(r"{\left(t \right)}", "").replace(r"{\left(x,t \right)}", "")
    return re.sub(r"\{\\left\(([^,{}]+),t \\right\)\}", r"(\1)", tex)


def _tidy_all(obj):
    if isinstance(obj, str):
        return _tidy(obj)
    if isinstance(obj, list):
        return [_tidy_all(v) for v in obj]
    if isinstance(obj, dict):
        return {k: _tidy_all(v) for k, v in obj.items()}
    return obj


def render(src: Path, progress=print) -> list:
    """Write the Sphinx sources into ``src``; returns the configuration names documented."""
    from importlib.metadata import version
    env = _env()
    names = sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))
    pages = []
    for n in names:
        progress(f"docs: deriving {n}")
        pages.append(_tidy_all(physics(load_config(n))))
    ctx = {"version": version("flexsym"), "configs": pages,
           "derive_readme": _markdown_to_rst((ROOT / "derive" / "README.md").read_text())}
    src.mkdir(parents=True, exist_ok=True)
    (src / "physics").mkdir(exist_ok=True)
    for name in ("conf.py", "index.rst", "getting_started.rst", "cli.rst", "api.rst",
                 "extending.rst"):
        (src / name).write_text(env.get_template(f"{name}.j2").render(**ctx))
    (src / "physics" / "index.rst").write_text(
        env.get_template("physics_index.rst.j2").render(**ctx))
    for p in pages:
        (src / "physics" / f"{p['name']}.rst").write_text(
            env.get_template("physics.rst.j2").render(p=p))
    (src / "examples").mkdir(exist_ok=True)
    shutil.copy(DOCS / "examples" / "README.txt", src / "examples" / "README.txt")
    for n, page in zip(names, pages):
        (src / "examples" / f"tutorial_{n}.py").write_text(
            env.get_template("tutorial.py.j2").render(**_tutorial_context(n,
                                                                          page["description"])))
    return names


def _tutorial_context(name, description):
    """What a configuration's tutorial shows, from its committed metadata."""
    import json
    meta = json.loads((ROOT / "generated" / name / "metadata.json").read_text())
    order = ("exact", "fem", "system_modes", "assumed_modes")
    methods = [m for m in order if m in meta["methods"]]
    pick = lambda items, kinds: next((i["name"] for i in items if i["kind"] in kinds),  # noqa
                                     items[0]["name"])
    output = pick(meta["outputs"], ("tip_position", "tip_deflection"))
    inputs = [i for i in meta["inputs"] if i["kind"] != "prescribed_acceleration"] \
        or meta["inputs"]
    maneuvers = list(meta.get("maneuvers", {}))
    return {"name": name, "description": description,
            "default_set": meta["default_set"], "methods": methods, "output": output,
            "input": inputs[0]["name"], "maneuver": maneuvers[0] if maneuvers else None,
            "motion": list(meta["methods"]) == ["galerkin"]}


def _markdown_to_rst(md: str) -> str:
    """The module-map README as reStructuredText: headings, tables and code spans."""
    out = []
    lines = md.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        m = re.match(r"^(#+) (.*)", line)
        if m:
            level = len(m.group(1))
            if level == 1:
                i += 1
                continue
            title = m.group(2).replace("`", "``")
            out += [title, ("-" if level == 2 else "~") * len(title), ""]
        elif line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                cells = [c.strip() for c in lines[i].strip("|").split("|")]
                if not all(set(c) <= set("-: ") for c in cells):
                    rows.append(cells)
                i += 1
            out += [".. list-table::", "   :header-rows: 1", ""]
            for r in rows:
                out.append("   * - " + _inline(r[0]))
                out += [f"     - {_inline(c)}" for c in r[1:]]
            out.append("")
            continue
        elif line.startswith("    "):
            out += ["::", ""]
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                out.append(lines[i])
                i += 1
            out.append("")
            continue
        else:
            out.append(_inline(line))
        i += 1
    return "\n".join(out)


def _inline(text: str) -> str:
    text = re.sub(r"(?<!`)`([^`]+)`(?!`)", r"``\1``", text)
    return re.sub(r"\*\*([^*]+)\*\*", r"**\1**", text)


def build(out, progress=print) -> Path:
    """Render and build the site with warnings as errors; returns the HTML folder."""
    out = Path(out)
    src, html = out / "src", out / "html"
    if src.exists():
        shutil.rmtree(src)
    render(src, progress)
    progress("docs: sphinx-build -W (examples executed)")
    r = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                        "html", str(src), str(html)], capture_output=True, text=True)
    if r.returncode != 0:
        lines = [ln for ln in (r.stderr + r.stdout).splitlines() if ln.strip()]
        raise BuildError("docs: sphinx-build failed: " + (lines[0] if lines else "no output")
                         + (f" (+{len(lines) - 1} more lines)" if len(lines) > 1 else ""))
    return html
