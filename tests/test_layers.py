"""The layers stay apart: the runtime consumes generated/ only, and no module imports in a cycle."""
import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

IMPORT_ALL = """
import importlib, pkgutil, sys
import flexsym.runtime as r
for m in pkgutil.walk_packages(r.__path__, "flexsym.runtime."):
    importlib.import_module(m.name)
bad = [k for k in ("sympy", "jinja2", "flexsym.derive", "flexsym.templates") if k in sys.modules]
print(" ".join(bad))
"""


def test_runtime_modules_load_neither_sympy_nor_derive():
    out = subprocess.run([sys.executable, "-c", IMPORT_ALL], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "", f"importing flexsym.runtime loads: {out}"


def test_eigenvalues_of_the_committed_configuration_need_no_derivation():
    code = ("import sys, flexsym; m = flexsym.load('hub_beam'); m.eigenvalues(2); "
            "print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "False"


def _imports(path: Path, package: str):
    """Modules of flexsym imported at the top level of a file (relative imports resolved)."""
    tree = ast.parse(path.read_text())
    out = set()
    for node in tree.body:
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
                out.add(mod)
                out.update(f"{mod}.{a.name}" for a in node.names)
            elif node.module and node.module.startswith("flexsym"):
                out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("flexsym"))
    return out


def test_no_import_cycles_between_modules():
    modules = {}
    for folder in ("derive", "runtime", "templates"):
        for path in (ROOT / folder).rglob("*.py"):
            rel = path.relative_to(ROOT).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            name = "flexsym." + ".".join(parts)
            package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
            modules[name] = _imports(path, package)
    graph = {m: {d for d in deps if d in modules and d != m} for m, deps in modules.items()}
    state = {}

    def visit(m, stack):
        state[m] = 1
        for d in graph[m]:
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack + [m, d]))
            if d not in state:
                visit(d, stack + [m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


def test_no_configuration_name_in_engine_or_runtime():
    names = [p.stem for p in (ROOT / "derive" / "configs").glob("*.toml")]
    for folder in ("derive", "runtime", "templates"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix not in (".py", ".j2"):
                continue
            text = path.read_text()
            for n in names:
                assert f"{n}" not in text.replace(f"{n}_", ""), f"{n} in {path}"


def test_runtime_files_stay_small():
    for path in (ROOT / "runtime").rglob("*.py"):
        assert len(path.read_text().splitlines()) <= 420, path
