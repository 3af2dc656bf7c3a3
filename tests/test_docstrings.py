"""Every public module, class, function and method of derive/, runtime/ and templates/ has a
docstring (methods a CasADi Callback overrides are documented by CasADi)."""
import ast
from pathlib import Path

import casadi

ROOT = Path(__file__).resolve().parents[1]
CALLBACK = set(dir(casadi.Callback))


def missing_docstrings(root=ROOT):
    out = []
    for folder in ("derive", "runtime", "templates"):
        for path in sorted((root / folder).rglob("*.py")):
            rel = path.relative_to(root)
            tree = ast.parse(path.read_text())
            if not ast.get_docstring(tree):
                out.append(f"{rel}: module")
            for node in tree.body:
                if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and \
                        not node.name.startswith("_") and not ast.get_docstring(node):
                    out.append(f"{rel}:{node.lineno} {node.name}")
                if isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
                    for sub in node.body:
                        if isinstance(sub, ast.FunctionDef) and not sub.name.startswith("_") \
                                and sub.name not in CALLBACK and not ast.get_docstring(sub):
                            out.append(f"{rel}:{sub.lineno} {node.name}.{sub.name}")
    return out


def test_every_public_name_has_a_docstring():
    missing = missing_docstrings()
    assert not missing, f"{len(missing)} public names without a docstring: " + \
        ", ".join(missing[:20])


def test_the_check_sees_a_missing_docstring(tmp_path):
    pkg = tmp_path / "runtime"
    pkg.mkdir()
    (pkg / "m.py").write_text('"""Module."""\n\ndef public():\n    return 1\n')
    assert missing_docstrings(tmp_path) == ["runtime/m.py:3 public"]
