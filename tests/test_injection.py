"""Nothing from a configuration reaches generated code as text (issue 8, item 1).

Injection strings go through every text field of a configuration: each is either rejected with
a ConfigError or provably absent from everything the generator reads (its canonical form, the
canonical units, the name). Independently, the template filters are checked in the languages
they land in: the header still compiles to the same declarations, the Python parses to the
same tree, the Makefile has no extra rules.
"""
import ast
import copy
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

import flexsym
from flexsym.derive.config import ConfigError, parse_config
from flexsym.templates import FILTERS, environment
from flexsym.templates import codegen

ROOT = Path(flexsym.__file__).resolve().parent
INJECTIONS = [
    "*/ int system(const char*); __attribute__((constructor)) static void p(void) "
    "{ system(\"touch pwned\"); } /*",
    '""" + __import__("os").system("touch pwned") + """',
    "x\nimport os; os.system('touch pwned')\n",
    "$(touch pwned)", "`touch pwned`", "a | touch pwned", "a\\", "\\\nint injected;",
    "??/\nint injected;", "\x00", "é ☃ \u2028 end", "# comment\nall: ; touch pwned",
    "'; DROP TABLE x; --", "<script>alert(1)</script> [link](http://x) **bold** _it_",
]


def _data(name):
    return tomllib.loads((ROOT / "derive" / "configs" / f"{name}.toml").read_text())


def _text_fields(data):
    """(label, setter) for every string a configuration holds, wherever it is."""
    fields = []

    def walk(obj, path):
        items = obj.items() if isinstance(obj, dict) else []
        for key, value in list(items):
            here = path + (key,)
            if isinstance(value, dict):
                walk(value, here)
                fields.append(("key " + ".".join(map(str, here)), ("key", here)))
            elif isinstance(value, str):
                fields.append(("value " + ".".join(map(str, here)), ("value", here)))
    walk(data, ())
    return fields


def _apply(data, how, text):
    data = copy.deepcopy(data)
    kind, path = how
    parent = data
    for key in path[:-1]:
        parent = parent[key]
    if kind == "value":
        parent[path[-1]] = parent[path[-1]] + text if path[-1] in ("description", "note") \
            else text
    else:
        parent[text] = parent.pop(path[-1])
    return data


def _fingerprint(cfg):
    """Everything generate() takes from a configuration."""
    return (cfg.name, codegen.input_hash(cfg),
            {s: cfg.units(s) for s in sorted(cfg.parameter_sets)})


@pytest.mark.parametrize("config", ["hub_beam", "rotor_shaft_hub_beam"])
def test_injection_through_every_text_field(config):
    data = _data(config)
    clean = _fingerprint(parse_config(copy.deepcopy(data)))
    fields = _text_fields(data)
    assert len(fields) > 60
    accepted = 0
    for label, how in fields:
        for text in INJECTIONS:
            try:
                cfg = parse_config(_apply(data, how, text))
            except ConfigError as exc:
                assert "\n" not in str(exc), label
                continue
            accepted += 1
            # free text (description, notes) is kept out of everything generate() reads
            assert how[0] == "value" and how[1][-1] in ("description", "note"), (label, text)
            assert _fingerprint(cfg) == clean, (label, text)
    assert accepted > 0              # the free-text fields were really exercised


def test_units_never_reach_templates_uncanonical():
    from flexsym.derive.units import CANONICAL_PATTERN
    import re
    for config in ("hub_beam", "rotor_shaft_hub_beam"):
        cfg = parse_config(_data(config))
        for s in cfg.parameter_sets:
            assert all(re.fullmatch(CANONICAL_PATTERN, u) for u in cfg.units(s).values())


# -- the filters, in the language each one lands in -----------------------------------------
def _header(config="hub_beam"):
    """header.h.j2 rendered with a given configuration text (bypassing the configuration
    checks); units never reach the header (they live in metadata.json, JSON-escaped)."""
    committed = codegen.GENERATED_DIR / "hub_beam"
    import json
    meta = json.loads((committed / "metadata.json").read_text())
    env = environment()
    return env.get_template("c/header.h.j2").render(
        header="/* header */", config=config, prefix="hub_beam", P="HUB_BEAM",
        input_hash="0" * 64, params=[p["name"] for p in meta["parameters"]],
        inputs=[i["name"] for i in meta["inputs"]], outputs=[o["name"] for o in meta["outputs"]],
        coords=[c["name"] for c in meta["coordinates"]], exact=meta["exact"],
        n_fields=len(meta["fields"]), functions=[], char={}, guard="FLEXSYM_HUB_BEAM_H")


def _preprocessed(text, tmp_path):
    shutil.copy(codegen.GENERATED_DIR / "hub_beam" / "hub_beam_casadi.h", tmp_path)
    src = tmp_path / "t.c"
    src.write_text(text + "\nint main(void) { return 0; }\n")
    r = subprocess.run(["gcc", "-std=c99", "-fsyntax-only", "-Wall", "-Werror", "-I",
                        str(tmp_path), str(src)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-800:]
    r = subprocess.run(["gcc", "-std=c99", "-E", "-P", "-I", str(tmp_path), str(src)],
                       capture_output=True, text=True, check=True)
    return r.stdout


@pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")
def test_header_comment_filter_keeps_declarations(tmp_path):
    clean = _preprocessed(_header(), tmp_path)
    for text in INJECTIONS:
        hostile = _preprocessed(_header(config=text), tmp_path)
        assert hostile == clean, text


@pytest.mark.parametrize("text", INJECTIONS)
def test_python_filters(text):
    literal = FILTERS["py_str"](text)
    tree = ast.parse(f"CONFIG = {literal}\n")
    assert len(tree.body) == 1 and ast.literal_eval(tree.body[0].value) == text
    doc = ast.parse(f'def f():\n    """{FILTERS["py_doc"](text)}"""\n    return 1\n')
    assert len(doc.body) == 1 and [type(n).__name__ for n in doc.body[0].body] == \
        ["Expr", "Return"]
    assert "\n" not in ast.get_docstring(doc.body[0], clean=False)


def _make_targets(folder):
    r = subprocess.run(["make", "-r", "-R", "-p", "-n", "-C", str(folder)], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr[-300:]
    import re
    return sorted(line.split(":")[0] for line in r.stdout.splitlines()
                  if re.match(r"[^#\s.%][^=]*:", line) and not line.startswith("make"))


@pytest.mark.skipif(shutil.which("make") is None, reason="needs make")
def test_make_filter(tmp_path):
    def write(text):
        (tmp_path / "Makefile").write_text(
            f"# {FILTERS['make_text'](text)}\nNAME = {FILTERS['make_text'](text)}\n"
            "all:\n\t@echo ok\n")
    write("clean")
    clean = _make_targets(tmp_path)
    assert clean == ["Makefile", "all"] or "all" in clean
    for text in INJECTIONS:
        write(text)
        assert _make_targets(tmp_path) == clean, text
        r = subprocess.run(["make", "-s", "-C", str(tmp_path)], capture_output=True, text=True)
        assert r.stdout == "ok\n" and not (tmp_path / "pwned").exists(), text


@pytest.mark.parametrize("text", INJECTIONS)
def test_markdown_and_c_string_filters(text):
    import re
    md = FILTERS["md"](text)
    assert "\n" not in md and not re.search(r"(?<!\\)[`*_\[\]<>|]", md)
    body = FILTERS["c_str"](text)
    assert all(32 <= ord(c) < 127 for c in body) and not re.search(r'(?<!\\)"', body)
    assert "??" not in body
