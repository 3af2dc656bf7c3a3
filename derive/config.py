"""Configuration files (TOML) as data: components, assumptions, inputs, outputs, parameter sets.

A configuration reads like the physical description of the machine::

    name = "hub_beam"
    [components.hub]   type = "hub",  radius = "R", inertia = "J"
    [components.beam]  type = "euler_bernoulli_beam", modulus = "E", density = "rho", ...
    [components.tip_mass] type = "tip_mass", mass = "M_tip", rotary_inertia = "J_tip",
                          when = "tip_mass"
    [assumptions]  hub_radius = true, tip_mass = false
    [parameter_sets.appendix_a]  E = {value = 3.0e7, unit = "lbf/in^2"}, ...

Every key is checked; errors raise :class:`ConfigError` with a one-line message (the CLI turns it
into exit status 2).
"""
from __future__ import annotations

import builtins
import hashlib
import json
import keyword
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..runtime.errors import IDENTIFIER_PATTERN, ConfigError
from .components import COMPONENT_TYPES, ParameterSpec
from .units import canonical_units

IDENTIFIER = re.compile(IDENTIFIER_PATTERN)
# Names a configuration may not use: they would clash in the generated Python (keywords, soft
# keywords, builtins, the module's own globals), C/C++ (keywords, <complex.h>'s I, main) or
# name CasADi itself. Internal locals of the generated functions are a separate namespace.
RESERVED = (
    set(keyword.kwlist) | set(keyword.softkwlist) | set(dir(builtins)) | {
        "auto", "break", "case", "char", "const", "continue", "default", "do", "double",
        "else", "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long",
        "register", "restrict", "return", "short", "signed", "sizeof", "static", "struct",
        "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "main", "NULL",
        "errno", "complex", "imaginary", "bool", "true", "false",
        # C++
        "alignas", "alignof", "and", "and_eq", "asm", "bitand", "bitor", "catch", "char8_t",
        "char16_t", "char32_t", "class", "compl", "concept", "consteval", "constexpr",
        "constinit", "const_cast", "co_await", "co_return", "co_yield", "decltype", "delete",
        "dynamic_cast", "explicit", "export", "friend", "mutable", "namespace", "new",
        "noexcept", "not", "not_eq", "nullptr", "operator", "or", "or_eq", "private",
        "protected", "public", "reinterpret_cast", "requires", "static_assert", "static_cast",
        "template", "this", "thread_local", "throw", "try", "typeid", "typename", "using",
        "virtual", "wchar_t", "xor", "xor_eq",
        # the generated module and CasADi
        "ca", "casadi", "np", "numpy", "CONFIG", "INPUT_HASH", "PARAMETERS", "OUTPUTS", "DIMS",
        "fem", "ode", "ritz_matrices", "state_space", "compiled_functions", "casadi_real",
        "casadi_int", "p", "lam", "xi", "x", "t", "s", "I", "E_", "pi",
    })
MAX_IDENTIFIER = 32
MAX_CONFIG_BYTES = 1 << 20
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"

TOP_KEYS = {"name", "description", "components", "assumptions", "inputs", "outputs",
            "parameter_sets", "default_set", "methods", "dimensionless"}
ASSUMPTIONS = {
    "hub_radius": (True, "beam root offset by the hub radius R (false: R = 0, clamped on the axis)"),
    "tip_mass": (False, "a rigid tip body of mass M_tip and rotary inertia J_tip at x = L"),
    "rigid_beam": (False, "the beam does not bend: it adds its rigid inertia to the hub"),
    "rigid_shaft": (False, "the shaft does not twist: rotor, shaft and hub turn together"),
    "lumped_beam": (False, "the beam is a chain of rigid links joined by torsion springs (the "
                           "rigid_link components; Sheth & Craig's lumped model)"),
    "lumped_shaft": (False, "the shaft is a torsion spring G I_s/L_s with its inertia at the "
                            "rotor end (the discrete model of Table 1)"),
}
INPUT_KINDS = {"torque"}
OUTPUT_KINDS = {"hub_angle", "tip_position", "rotor_angle"}
METHOD_KEYS = {
    "exact": {"lambda_max"},
    "assumed_modes": {"modes", "max_modes"},
    "system_modes": {"modes"},
    "fem": {"elements"},
}


def check_identifier(name: str, what: str) -> str:
    """``name`` if it is a safe identifier (whole-string match: no trailing newline), else
    ConfigError."""
    if not isinstance(name, str) or not IDENTIFIER.fullmatch(name) or name in RESERVED:
        shown = repr(name)[:40] if isinstance(name, str) else type(name).__name__
        raise ConfigError(f"bad identifier for {what}: {shown} (ASCII letter first, then "
                          f"letters, digits, _; at most {MAX_IDENTIFIER} characters; not a "
                          f"reserved word)")
    return name


# Upper bounds of [methods] values: the derivation and generation time grow steeply with them
# (max_modes = 400 does not finish), so the caps are what generates in about a minute.
METHOD_CAPS = {"modes": 30, "max_modes": 30, "elements": 60, "lambda_max": 1.0e4}
DEFAULT_MAX_MODES = 12       # derive/model.py's default for [methods.assumed_modes]
INTEGER_METHOD_KEYS = {"modes", "max_modes", "elements"}


def check_method_value(method: str, key: str, value) -> None:
    """A ``[methods.<method>]`` value: integer counts in 1..cap, a finite positive lambda_max."""
    where = f"[methods.{method}] {key}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{where} must be a number, got {value!r}")
    cap = METHOD_CAPS[key]
    if key in INTEGER_METHOD_KEYS:
        if not isinstance(value, int):
            raise ConfigError(f"{where} must be an integer, got {value!r}")
        if not 1 <= value <= cap:
            raise ConfigError(f"{where} must be in 1..{cap}, got {value}")
    elif not (math.isfinite(value) and 0 < value <= cap):
        raise ConfigError(f"{where} must be finite, > 0 and <= {cap:g}, got {value!r}")


def check_value(name: str, value, spec: ParameterSpec) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"parameter {name}: value must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError(f"parameter {name}: value must be finite, got {value!r}")
    if spec.constraint == "positive" and v <= 0.0:
        raise ConfigError(f"parameter {name} ({spec.kind}) must be > 0, got {v:g}")
    if spec.constraint == "nonnegative" and v < 0.0:
        raise ConfigError(f"parameter {name} ({spec.kind}) must be >= 0, got {v:g}")
    return v


@dataclass(frozen=True)
class ComponentDecl:
    name: str
    type: str
    params: dict  # role -> parameter name
    when: str | None = None
    options: dict = field(default_factory=dict)   # section, root/tip connections, ...


@dataclass
class Configuration:
    name: str
    description: str
    components: dict            # all declared components (name -> ComponentDecl)
    assumptions: dict           # flag -> bool
    inputs: dict                # name -> {"kind", "component"}
    outputs: dict               # name -> {"kind"}
    parameter_sets: dict        # set -> {param: (value, unit)}
    default_set: str
    methods: dict
    source: str = ""
    param_specs: dict = field(default_factory=dict)  # parameter name -> ParameterSpec
    scaling: object = None      # dimensionless groups (derive.scaling), when declared

    @property
    def active_components(self) -> list[ComponentDecl]:
        return [c for c in self.components.values()
                if c.when is None or self.assumptions.get(c.when, False)]

    @property
    def parameters(self) -> list[str]:
        """Parameter names in the order of the generated parameter vector ``p``."""
        names = []
        for comp in self.active_components:
            ctype = COMPONENT_TYPES[comp.type]
            for role in ctype.parameter_roles(self.assumptions, comp.options):
                names.append(comp.params[role])
        return names

    def method_option(self, method: str, key: str, default):
        return self.methods.get(method, {}).get(key, default)

    def canonical(self) -> dict:
        """What the generated code depends on: hashed for the manifest (never derived fields)."""
        return {
            "name": self.name,
            "components": {k: {"type": c.type, "params": dict(sorted(c.params.items())),
                               "when": c.when, "options": dict(sorted(c.options.items()))}
                           for k, c in sorted(self.components.items())},
            "assumptions": dict(sorted(self.assumptions.items())),
            "inputs": dict(sorted(self.inputs.items())),
            "outputs": dict(sorted(self.outputs.items())),
            "methods": {k: dict(sorted(v.items())) for k, v in sorted(self.methods.items())},
        }

    def canonical_hash(self) -> str:
        blob = json.dumps(self.canonical(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()

    # -- parameters ---------------------------------------------------------------------------
    def resolve_parameters(self, set_name: str | None = None, overrides: dict | None = None,
                           ) -> dict[str, float]:
        """Values of the active parameters from a named set plus ``overrides`` (strings or numbers)."""
        set_name = set_name or self.default_set
        if set_name not in self.parameter_sets:
            raise ConfigError(f"unknown parameter set {set_name!r} for {self.name} "
                              f"(known: {', '.join(sorted(self.parameter_sets))})")
        values = {k: v for k, (v, _u) in self.parameter_sets[set_name].items()}
        overrides = dict(overrides or {})
        group_names = self.group_names()
        group_over = {k: overrides.pop(k) for k in list(overrides) if k in group_names}
        if group_over or (values and set(values) <= set(group_names)):
            groups = self.groups(set_name)
            for key, raw in group_over.items():
                groups[key] = parse_number(key, raw)
            for g in self.scaling.groups:
                check_value(g.name, groups[g.name], ParameterSpec("dimensionless", g.constraint))
            values = self.scaling.to_physical(groups)
            if overrides:
                raise ConfigError(f"cannot mix dimensionless groups with physical parameter "
                                  f"{next(iter(overrides))!r}; give one or the other")
        for key, raw in overrides.items():
            if key not in self.param_specs:
                known = list(self.param_specs) + group_names
                raise ConfigError(f"unknown parameter {key!r} for {self.name} "
                                  f"(known: {', '.join(known)})")
            values[key] = parse_number(key, raw)
        out = {}
        for name in self.parameters:
            if name not in values:
                raise ConfigError(f"missing parameter {name!r} in set {set_name!r}")
            out[name] = check_value(name, values[name], self.param_specs[name])
        return out

    def group_names(self) -> list[str]:
        return [g.name for g in self.scaling.groups] if self.scaling else []

    def groups(self, set_name: str | None = None, overrides: dict | None = None) -> dict:
        """The dimensionless groups of a set (given in them, or computed from physical values)."""
        if not self.scaling:
            raise ConfigError(f"{self.name} declares no dimensionless groups")
        set_name = set_name or self.default_set
        raw = {k: v for k, (v, _u) in self.parameter_sets[set_name].items()}
        if raw and set(raw) <= set(self.group_names()) and not overrides:
            return dict(raw)
        if overrides is None and not (set(raw) <= set(self.group_names())):
            return self.scaling.to_groups(raw)
        return self.scaling.to_groups(self.resolve_parameters(set_name, overrides))

    def units(self, set_name: str | None = None) -> dict[str, str]:
        set_name = set_name or self.default_set
        return {k: u for k, (_v, u) in self.parameter_sets[set_name].items()}


class _Probe:
    """What a scaling needs to see of a configuration while it is being parsed."""

    def __init__(self, components):
        self.components = components


def parse_number(name: str, raw) -> float:
    """A number from the command line; never eval'd."""
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        return float(raw)
    text = str(raw).strip()
    if len(text) > 64:
        raise ConfigError(f"parameter {name}: not a number: {text[:20]!r}...")
    if not re.fullmatch(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(nan|inf|infinity)", text,
                        re.IGNORECASE):
        raise ConfigError(f"parameter {name}: not a number: {text!r}")
    return float(text)


def _expect_table(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(f"{where} must be a table")
    return value


def _no_unknown(table: dict, allowed: set, where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r} in {where} "
                          f"(allowed: {', '.join(sorted(allowed))})")


def find_config(name_or_path: str) -> Path:
    """A built-in configuration name (``configs/<name>.toml``) or a path to a TOML file."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise ConfigError(f"configuration file not found: {name_or_path}")
        return path
    check_identifier(name_or_path, "configuration name")
    candidate = CONFIG_DIR / f"{name_or_path}.toml"
    if not candidate.is_file():
        known = ", ".join(sorted(p.stem for p in CONFIG_DIR.glob("*.toml")))
        raise ConfigError(f"unknown configuration {name_or_path!r} (built-in: {known})")
    return candidate


def load_config(name_or_path: str, assumptions: dict | None = None) -> Configuration:
    path = find_config(name_or_path)
    try:
        if path.stat().st_size > MAX_CONFIG_BYTES:
            raise ConfigError(f"{path.name}: larger than {MAX_CONFIG_BYTES} bytes")
        text = path.read_bytes().decode("utf-8")
        data = tomllib.loads(text)
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path.name}: not UTF-8 text (byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path.name}: TOML syntax error: {str(exc).splitlines()[0]}") from None
    except RecursionError:
        raise ConfigError(f"{path.name}: TOML nested too deeply") from None
    except OSError as exc:
        raise ConfigError(f"cannot read {path}: {exc.strerror}") from None
    cfg = parse_config(data, source=str(path))
    if assumptions:
        for key, val in assumptions.items():
            if key not in ASSUMPTIONS:
                raise ConfigError(f"unknown assumption {key!r} (known: {', '.join(ASSUMPTIONS)})")
            cfg.assumptions[key] = bool(val)
    return cfg


def parse_config(data: dict, source: str = "") -> Configuration:
    _no_unknown(data, TOP_KEYS, "configuration")
    for key in ("name", "components", "parameter_sets"):
        if key not in data:
            raise ConfigError(f"configuration is missing {key!r}")
    name = check_identifier(data["name"], "configuration name")

    components = {}
    specs: dict[str, ParameterSpec] = {}
    for cname, table in _expect_table(data["components"], "[components]").items():
        check_identifier(cname, "component name")
        table = _expect_table(table, f"[components.{cname}]")
        ctype_name = table.get("type")
        if ctype_name not in COMPONENT_TYPES:
            raise ConfigError(f"component {cname}: unknown type {ctype_name!r} "
                              f"(known: {', '.join(sorted(COMPONENT_TYPES))})")
        ctype = COMPONENT_TYPES[ctype_name]
        _no_unknown(table, {"type", "when"} | set(ctype.roles) | set(ctype.options)
                    | set(ctype.connections), f"[components.{cname}]")
        options = {}
        for opt, (default, allowed) in ctype.options.items():
            val = table.get(opt, default)
            if val not in allowed:
                raise ConfigError(f"component {cname}: {opt} must be one of {', '.join(allowed)}")
            options[opt] = val
        for conn in ctype.connections:
            if conn not in table:
                raise ConfigError(f"component {cname}: missing connection {conn!r}")
            options[conn] = check_identifier(table[conn], f"{cname}.{conn}")
        params = {}
        for role in ctype.parameter_roles({}, options):
            spec = ctype.roles[role]
            if role not in table:
                raise ConfigError(f"component {cname}: missing parameter role {role!r}")
            pname = check_identifier(table[role], f"parameter of {cname}.{role}")
            if pname in specs and specs[pname] != spec:
                raise ConfigError(f"parameter {pname!r} used for two different kinds")
            specs[pname] = spec
            params[role] = pname
        when = table.get("when")
        if when is not None and when not in ASSUMPTIONS:
            raise ConfigError(f"component {cname}: 'when' names unknown assumption {when!r}")
        components[cname] = ComponentDecl(cname, ctype_name, params, when, options)

    assumptions = {k: d for k, (d, _doc) in ASSUMPTIONS.items()}
    for key, val in _expect_table(data.get("assumptions", {}), "[assumptions]").items():
        if key not in ASSUMPTIONS:
            raise ConfigError(f"unknown assumption {key!r} (known: {', '.join(ASSUMPTIONS)})")
        if not isinstance(val, bool):
            raise ConfigError(f"assumption {key!r} must be true or false")
        assumptions[key] = val

    types = [c.type for c in components.values()]
    for required in ("hub", "euler_bernoulli_beam"):
        if types.count(required) != 1:
            raise ConfigError(f"configuration needs exactly one component of type {required!r}")
    if types.count("rotor") > 1 or types.count("torsion_shaft") > 1:
        raise ConfigError("this version supports at most one rotor and one torsion shaft")
    for c in components.values():
        for conn in COMPONENT_TYPES[c.type].connections:
            target = components.get(c.options[conn])
            if target is None or target.type not in ("hub", "rotor"):
                raise ConfigError(f"component {c.name}: {conn} must name a hub or rotor component")

    inputs = {}
    for iname, table in _expect_table(data.get("inputs", {}), "[inputs]").items():
        check_identifier(iname, "input name")
        table = _expect_table(table, f"[inputs.{iname}]")
        _no_unknown(table, {"kind", "component"}, f"[inputs.{iname}]")
        if table.get("kind") not in INPUT_KINDS:
            raise ConfigError(f"input {iname}: unknown kind {table.get('kind')!r}")
        if table.get("component") not in components:
            raise ConfigError(f"input {iname}: unknown component {table.get('component')!r}")
        inputs[iname] = dict(table)
    if len(inputs) != 1:
        raise ConfigError("this version supports exactly one input (a torque on the hub)")

    outputs = {}
    for oname, table in _expect_table(data.get("outputs", {}), "[outputs]").items():
        check_identifier(oname, "output name")
        table = _expect_table(table, f"[outputs.{oname}]")
        _no_unknown(table, {"kind"}, f"[outputs.{oname}]")
        if table.get("kind") not in OUTPUT_KINDS:
            raise ConfigError(f"output {oname}: unknown kind {table.get('kind')!r}")
        outputs[oname] = dict(table)
    if not outputs:
        raise ConfigError("configuration needs at least one output")

    methods = {}
    for mname, table in _expect_table(data.get("methods", {}), "[methods]").items():
        if mname not in METHOD_KEYS:
            raise ConfigError(f"unknown method {mname!r} (known: {', '.join(METHOD_KEYS)})")
        table = _expect_table(table, f"[methods.{mname}]")
        _no_unknown(table, METHOD_KEYS[mname], f"[methods.{mname}]")
        for k, v in table.items():
            check_method_value(mname, k, v)
        methods[mname] = dict(table)
    am = methods.get("assumed_modes", {})
    if am.get("modes", 0) > am.get("max_modes", DEFAULT_MAX_MODES):
        raise ConfigError(f"[methods.assumed_modes] modes = {am['modes']} exceeds max_modes = "
                          f"{am.get('max_modes', DEFAULT_MAX_MODES)}")

    scaling = None
    if "dimensionless" in data:
        from .scaling import SCALINGS
        kind = data["dimensionless"]
        if kind not in SCALINGS:
            raise ConfigError(f"unknown dimensionless groups {kind!r} (known: {', '.join(SCALINGS)})")
        try:
            scaling = SCALINGS[kind](_Probe(components))
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    group_specs = {g.name: ParameterSpec("dimensionless", g.constraint)
                   for g in (scaling.groups if scaling else ())}
    psets = {}
    for sname, table in _expect_table(data["parameter_sets"], "[parameter_sets]").items():
        check_identifier(sname, "parameter set name")
        table = _expect_table(table, f"[parameter_sets.{sname}]")
        values = {}
        kinds = {pname in group_specs for pname in table}
        if len(kinds) > 1:
            raise ConfigError(f"set {sname!r} mixes dimensionless groups and physical parameters")
        given = {}
        for pname, entry in table.items():
            if pname not in specs and pname not in group_specs:
                raise ConfigError(f"unknown parameter {pname!r} in set {sname!r} "
                                  f"(known: {', '.join(list(specs) + list(group_specs))})")
            if isinstance(entry, dict):
                _no_unknown(entry, {"value", "unit", "note"}, f"{sname}.{pname}")
                if "value" not in entry:
                    raise ConfigError(f"parameter {pname} in set {sname!r} has no value")
                if not isinstance(entry.get("note", ""), str):
                    raise ConfigError(f"parameter {pname} in set {sname!r}: note must be text")
                value, given[pname] = entry["value"], entry.get("unit", "")
            else:
                value, given[pname] = entry, ""
            values[pname] = check_value(pname, value, specs.get(pname) or group_specs[pname])
        # only the canonical unit (whitelisted characters) is kept; notes are never stored
        units = canonical_units(sname, given, {n: (specs.get(n) or group_specs[n]).kind
                                               for n in given})
        psets[sname] = {n: (v, units[n]) for n, v in values.items()}
    default = data.get("default_set", next(iter(psets), None))
    if default not in psets:
        raise ConfigError(f"default_set {default!r} is not a parameter set")

    cfg = Configuration(name=name, description=str(data.get("description", "")),
                        components=components, assumptions=assumptions, inputs=inputs,
                        outputs=outputs, parameter_sets=psets, default_set=default,
                        methods=methods, source=source, param_specs=specs, scaling=scaling)
    for sname in psets:  # every set must be complete for the active components
        cfg.resolve_parameters(sname)
    return cfg
