"""Configuration files (TOML) as data: components, assumptions, inputs, outputs, parameter sets.

A configuration reads like the physical description of the machine::

    name = "disk_arm"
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
import keyword
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..runtime.errors import IDENTIFIER_PATTERN, ConfigError
from .components import COMPONENT_TYPES, ParameterSpec, all_assumptions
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
        "casadi_int", "p", "lam", "xi", "x", "t", "s", "E_", "pi",
    })
MAX_IDENTIFIER = 32
MAX_CONFIG_BYTES = 1 << 20
CONFIG_DIR = Path(__file__).resolve().parent / "configs"

TOP_KEYS = {"name", "description", "components", "assumptions", "inputs", "outputs",
            "parameter_sets", "default_set", "methods", "dimensionless", "report", "reference",
            "maneuvers", "modal_damping"}
ASSUMPTIONS = all_assumptions()
METHOD_KEYS = {
    "exact": {"lambda_max"},
    "assumed_modes": {"modes", "max_modes"},
    "system_modes": {"modes"},
    "fem": {"elements"},
    "galerkin": {"modes", "load_ratio"},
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
METHOD_CAPS = {"modes": 30, "max_modes": 30, "elements": 60, "lambda_max": 1.0e4,
               "load_ratio": 20.0}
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
    """A parameter value against its ParameterSpec (finite, sign/constraint), else a one-line
    ConfigError."""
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
    """One ``[components.<name>]`` table: its type, parameter roles -> parameter names, ``when``
    flag and options."""
    name: str
    type: str
    params: dict  # role -> parameter name
    when: str | None = None
    options: dict = field(default_factory=dict)   # section, root/tip connections, ...


@dataclass
class Configuration:
    """A validated configuration: components, assumptions, inputs, outputs, parameter sets
    (canonical units), methods, maneuvers, reference data."""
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
    report: str | None = None   # the report family (runtime/report/), by source paper
    reference: str = ""         # published reference data (TOML text), shipped in generated/
    maneuvers: dict = field(default_factory=dict)  # name -> [(t0, t1, value)] of an input
    modal_damping: dict = field(default_factory=dict)  # set -> ζ of every flexible mode

    def holds(self, when) -> bool:
        """A ``when`` condition: None (always), ``"flag"`` or ``"not flag"``."""
        if when is None:
            return True
        negate, flag = when.startswith("not "), when.removeprefix("not ")
        return self.assumptions.get(flag, False) != negate

    @property
    def active_components(self) -> list[ComponentDecl]:
        """The components whose ``when`` holds under the assumptions."""
        return [c for c in self.components.values() if self.holds(c.when)]

    def _active(self, table: dict) -> dict:
        """Entries whose ``when`` holds; an entry given as alternatives (a TOML array of
        tables, each with its own ``when``) resolves to the one that holds."""
        out = {}
        for k, v in table.items():
            alts = [a for a in (v if isinstance(v, list) else [v]) if self.holds(a.get("when"))]
            if len(alts) > 1:
                raise ConfigError(f"{k}: {len(alts)} alternatives hold at once "
                                  f"(their 'when' conditions must exclude each other)")
            if alts:
                out[k] = alts[0]
        return out

    @property
    def active_inputs(self) -> dict:
        """Inputs whose ``when`` assumption holds (or that have none)."""
        return self._active(self.inputs)

    @property
    def active_outputs(self) -> dict:
        """The outputs whose ``when`` holds under the assumptions."""
        return self._active(self.outputs)

    @property
    def parameters(self) -> list[str]:
        """Parameter names in the order of the generated parameter vector ``p``."""
        names = []
        for comp in self.active_components:
            ctype = COMPONENT_TYPES[comp.type]
            for role in ctype.parameter_roles(self.assumptions, comp.options):
                if role not in comp.params:
                    raise ConfigError(f"component {comp.name}: its assumptions need the "
                                      f"parameter role {role!r} ([components.{comp.name}] "
                                      f"{role} = \"<parameter name>\")")
                if comp.params[role] not in names:    # one parameter may serve two parts
                    names.append(comp.params[role])
        return names

    def enabling_assumptions(self) -> dict[str, list[str]]:
        """The assumption changes that would use each parameter the active assumptions do not.

        Returns
        -------
        dict
            ``{parameter: ["flag=true", ...]}``, sorted, for every declared parameter outside
            :attr:`parameters`: the single assumption changes (``flag=true|false``) under
            which it enters the parameter vector; an empty list when no single change does.
        """
        from dataclasses import replace
        active = set(self.parameters)
        found = {n: [] for n in sorted(self.param_specs) if n not in active}
        for flag, value in sorted(self.assumptions.items()):
            other = replace(self, assumptions={**self.assumptions, flag: not value})
            try:
                names = set(other.parameters)
            except ConfigError:           # a combination the components do not support
                continue
            for n in sorted(names & set(found)):
                found[n].append(f"{flag}={'false' if value else 'true'}")
        return found

    def method_option(self, method: str, key: str, default):
        """A method's option (e.g. fem elements) from ``[methods]``, else its default."""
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
            "report": self.report,
            "maneuvers": self.maneuvers,
            **({"modal_damping": dict(sorted(self.modal_damping.items()))}
               if self.modal_damping else {}),
            "reference": hashlib.sha256(self.reference.encode()).hexdigest()
            if self.reference else None,
            # the metadata carries the sets: a changed value must change the hash (else an
            # on-demand variant cached under the old hash would keep the old values); free
            # text (description, notes) reaches nothing generated
            "default_set": self.default_set,
            "parameter_sets": {s: {k: list(v) for k, v in sorted(t.items())}
                               for s, t in sorted(self.parameter_sets.items())},
        }

    # -- parameters ---------------------------------------------------------------------------
    def parameter_contract(self):
        """The runtime's parameter rules (:class:`flexsym.runtime.parameters.Parameters`) on
        this configuration, so that a set resolves the same before and after generation."""
        import numpy as np
        from ..runtime.parameters import Parameters
        names = self.parameters
        groups = self.group_names()
        meta = {"config": self.name, "default_set": self.default_set,
                "parameters": [{"name": n, "kind": self.param_specs[n].kind,
                                "constraint": self.param_specs[n].constraint} for n in names],
                "all_parameters": sorted(self.param_specs),
                "parameter_assumptions": self.enabling_assumptions(),
                "groups": [{"name": g.name, "constraint": g.constraint}
                           for g in (self.scaling.groups if self.scaling else ())],
                "parameter_sets": {k: {"values": {n: v for n, (v, _u) in t.items()},
                                       "units": {n: u for n, (_v, u) in t.items()}}
                                   for k, t in self.parameter_sets.items()}}
        if not self.scaling:
            return Parameters(meta)
        return Parameters(
            meta,
            lambda g: np.array([self.scaling.to_physical(dict(zip(groups, g)))[n]
                                for n in names]),
            lambda p: np.array([self.scaling.to_groups(dict(zip(names, p)))[n]
                                for n in groups]))

    def resolve_parameters(self, set_name: str | None = None, overrides: dict | None = None,
                           ) -> dict[str, float]:
        """Values of the active parameters from a named set plus ``overrides`` (strings or
        numbers), by the same rules as the runtime."""
        return self.parameter_contract().resolve(set_name, overrides)

    def group_names(self) -> list[str]:
        """Names of the dimensionless groups, when the configuration declares them."""
        return [g.name for g in self.scaling.groups] if self.scaling else []

    def groups(self, set_name: str | None = None, overrides: dict | None = None) -> dict:
        """The dimensionless groups of a set (given in them, or computed from physical values)."""
        return self.parameter_contract().group_values(set_name, overrides)

    def units(self, set_name: str | None = None) -> dict[str, str]:
        """{parameter: canonical unit} of a set."""
        set_name = set_name or self.default_set
        return {k: u for k, (_v, u) in self.parameter_sets[set_name].items()}


class _Probe:
    """What a scaling needs to see of a configuration while it is being parsed."""

    def __init__(self, components):
        self.components = components


def _expect_table(value, where: str) -> dict:
    if not isinstance(value, dict):
        raise ConfigError(f"{where} must be a table")
    return value


def _no_unknown(table: dict, allowed: set, where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ConfigError(f"unknown key {unknown[0]!r} in {where} "
                          f"(allowed: {', '.join(sorted(allowed))})")


def _reference(rel, source: str) -> str:
    """Published reference data next to the configuration (``reference = "reference/x.toml"``):
    a TOML file inside the configuration's folder, checked to parse; its text is shipped."""
    if rel is None:
        return ""
    if not isinstance(rel, str) or not re.fullmatch(r"[a-z0-9_]+(/[a-z0-9_]+)*\.toml", rel):
        raise ConfigError("reference must be a relative path like reference/name.toml")
    base = Path(source).resolve().parent if source else CONFIG_DIR
    path = base / rel
    try:
        text = path.read_text(encoding="utf-8")
        tomllib.loads(text)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"reference {rel}: unreadable ({type(exc).__name__})") from None
    return text


def _check_when(when, assumptions: dict, where: str):
    """``when = "flag"`` or ``"not flag"``: a flag of this configuration's assumptions."""
    if when is None:
        return None
    if not isinstance(when, str) or when.removeprefix("not ") not in assumptions:
        raise ConfigError(f"{where}: 'when' must name an assumption of this configuration "
                          f"({', '.join(assumptions)}), optionally as 'not <flag>'")
    return when


def _maneuvers(table, inputs) -> dict:
    """Named input profiles: ``[maneuvers.<name>] input = "...", segments = [[t0, t1, u], ...]``
    (u held on t0 ≤ t < t1, zero elsewhere; segments in time order, not overlapping)."""
    out = {}
    for mname, entry in _expect_table(table, "[maneuvers]").items():
        if not re.fullmatch(r"[A-Za-z0-9_]{1,32}", str(mname)):
            raise ConfigError(f"bad maneuver name {mname!r}")
        entry = _expect_table(entry, f"[maneuvers.{mname}]")
        _no_unknown(entry, {"input", "segments", "note"}, f"[maneuvers.{mname}]")
        if entry.get("input") not in inputs:
            raise ConfigError(f"maneuver {mname}: input must name an input of the configuration")
        segs, last = [], -math.inf
        for seg in entry.get("segments", []):
            if not (isinstance(seg, list) and len(seg) == 3 and all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    for v in seg)):
                raise ConfigError(f"maneuver {mname}: a segment is [t_start, t_end, value]")
            t0, t1, u = (float(v) for v in seg)
            if not last <= t0 < t1:
                raise ConfigError(f"maneuver {mname}: segments must be ordered, non-empty and "
                                  "not overlap")
            segs.append([t0, t1, u])
            last = t1
        if not segs:
            raise ConfigError(f"maneuver {mname}: no segments")
        out[str(mname)] = {"input": entry["input"], "segments": segs}
    return out


def _modal_damping(table, psets) -> dict:
    """``[modal_damping] <set> = ζ``: the damping ratio of every flexible mode measured for a
    parameter set (0 <= ζ < 1), the runtime's default modal damping with that set."""
    out = {}
    for sname, zeta in _expect_table(table, "[modal_damping]").items():
        if sname not in psets:
            raise ConfigError(f"[modal_damping]: {sname!r} is not a parameter set")
        if isinstance(zeta, bool) or not isinstance(zeta, (int, float)) or \
                not (math.isfinite(zeta) and 0 <= zeta < 1):
            raise ConfigError(f"[modal_damping] {sname}: a damping ratio in [0, 1)")
        out[str(sname)] = float(zeta)
    return out


def _connections(ctype) -> dict:
    """connection -> allowed target types (a tuple of names means: a hub or a rotor)."""
    conns = ctype.connections
    if isinstance(conns, dict):
        return conns
    return {c: ("hub", "rotor") for c in conns}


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
    """Read, validate and return a configuration by name or path (assumption overrides applied)."""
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
    if cfg.name != path.stem:
        raise ConfigError(f"{path.name}: name = {cfg.name!r} must equal the file stem "
                          f"{path.stem!r} (a copy must be renamed, or it would overwrite "
                          f"generated/{cfg.name}/)")
    if assumptions:
        for key, val in assumptions.items():
            if key not in cfg.assumptions:
                raise ConfigError(f"unknown assumption {key!r} for {cfg.name} "
                                  f"(known: {', '.join(cfg.assumptions)})")
            cfg.assumptions[key] = bool(val)
    return cfg


def parse_config(data: dict, source: str = "") -> Configuration:
    """A :class:`Configuration` from TOML data; every key checked (one-line ConfigError)."""
    _no_unknown(data, TOP_KEYS, "configuration")
    for key in ("name", "components", "parameter_sets"):
        if key not in data:
            raise ConfigError(f"configuration is missing {key!r}")
    name = check_identifier(data["name"], "configuration name")
    components, specs = _parse_components(data["components"])
    assumptions = _parse_assumptions(data, components)
    inputs = _parse_inputs(data, components, assumptions)
    outputs = _parse_outputs(data, components, assumptions, inputs)
    methods = _parse_methods(data)
    scaling, psets, default = _parse_sets(data, components, specs)
    report = data.get("report")
    if report is not None and not (isinstance(report, str) and re.fullmatch(r"[a-z0-9_]{1,40}", report)):
        raise ConfigError("report must be a lower-case identifier")
    reference = _reference(data.get("reference"), source)
    maneuvers = _maneuvers(data.get("maneuvers", {}), inputs)
    damping = _modal_damping(data.get("modal_damping", {}), psets)
    cfg = Configuration(name=name, description=str(data.get("description", "")), report=report,
                        reference=reference,
                        components=components, assumptions=assumptions, inputs=inputs,
                        outputs=outputs, parameter_sets=psets, default_set=default,
                        methods=methods, source=source, param_specs=specs, scaling=scaling,
                        maneuvers=maneuvers, modal_damping=damping)
    for sname in psets:  # every set must be complete for the active components
        cfg.resolve_parameters(sname)
    return cfg


def _parse_components(table_all):
    """[components.<name>]: type, parameter roles, options, connections, ``when``."""
    components = {}
    specs: dict[str, ParameterSpec] = {}
    for cname, table in _expect_table(table_all, "[components]").items():
        check_identifier(cname, "component name")
        table = _expect_table(table, f"[components.{cname}]")
        ctype_name = table.get("type")
        if ctype_name not in COMPONENT_TYPES:
            raise ConfigError(f"component {cname}: unknown type {ctype_name!r} "
                              f"(known: {', '.join(sorted(COMPONENT_TYPES))})")
        ctype = COMPONENT_TYPES[ctype_name]
        _no_unknown(table, {"type", "when"} | set(ctype.roles) | set(ctype.options)
                    | set(_connections(ctype)), f"[components.{cname}]")
        options = {}
        for opt, (default, allowed) in ctype.options.items():
            val = table.get(opt, default)
            if val not in allowed:
                raise ConfigError(f"component {cname}: {opt} must be one of {', '.join(allowed)}")
            options[opt] = val
        for conn in _connections(ctype):
            if conn not in table:
                raise ConfigError(f"component {cname}: missing connection {conn!r}")
            options[conn] = check_identifier(table[conn], f"{cname}.{conn}")
        params = {}
        required = ctype.parameter_roles({}, options)
        for role in ctype.roles:   # roles only some assumptions use (Omega, ...) are optional
            spec = ctype.roles[role]
            if role not in table:
                if role in required:
                    raise ConfigError(f"component {cname}: missing parameter role {role!r}")
                continue
            pname = check_identifier(table[role], f"parameter of {cname}.{role}")
            if pname in specs and specs[pname] != spec:
                raise ConfigError(f"parameter {pname!r} used for two different kinds")
            specs[pname] = spec
            params[role] = pname
        when = _check_when(table.get("when"), ASSUMPTIONS, f"component {cname}")
        components[cname] = ComponentDecl(cname, ctype_name, params, when, options)

    return components, specs


def _parse_assumptions(data, components):
    """The assumptions a configuration has (those of its component types), and the
    connections between components."""
    # the assumptions a configuration has are those of its component types
    own = {}
    for c in components.values():
        own.update(COMPONENT_TYPES[c.type].assumptions)
    assumptions = {k: d for k, (d, _doc) in sorted(own.items())}
    for key, val in _expect_table(data.get("assumptions", {}), "[assumptions]").items():
        if key not in own:
            raise ConfigError(f"unknown assumption {key!r} (known: {', '.join(sorted(own))})")
        if not isinstance(val, bool):
            raise ConfigError(f"assumption {key!r} must be true or false")
        assumptions[key] = val

    for c in components.values():
        for conn, allowed in _connections(COMPONENT_TYPES[c.type]).items():
            target = components.get(c.options[conn])
            if target is None or target.type not in allowed:
                raise ConfigError(f"component {c.name}: {conn} must name a component of type "
                                  f"{' or '.join(allowed)}")

    return assumptions


def _parse_inputs(data, components, assumptions):
    """[inputs.<name>]: a kind the component takes; alternatives by ``when``."""
    inputs = {}
    for iname, table in _expect_table(data.get("inputs", {}), "[inputs]").items():
        check_identifier(iname, "input name")
        alternatives = []
        for entry in (table if isinstance(table, list) else [table]):
            entry = _expect_table(entry, f"[inputs.{iname}]")
            _no_unknown(entry, {"kind", "component", "when"}, f"[inputs.{iname}]")
            comp = components.get(entry.get("component"))
            if comp is None:
                raise ConfigError(f"input {iname}: unknown component {entry.get('component')!r}")
            kinds = COMPONENT_TYPES[comp.type].input_kinds
            if entry.get("kind") not in kinds:
                raise ConfigError(f"input {iname}: component {comp.name} takes "
                                  f"{', '.join(kinds) or 'no input'}, not {entry.get('kind')!r}")
            _check_when(entry.get("when"), assumptions, f"input {iname}")
            alternatives.append(dict(entry))
        if len(alternatives) > 1 and any("when" not in a for a in alternatives):
            raise ConfigError(f"input {iname}: every alternative needs a 'when'")
        inputs[iname] = alternatives[0] if isinstance(table, dict) else alternatives
    if not inputs:
        raise ConfigError("configuration needs at least one input")

    return inputs


def _parse_outputs(data, components, assumptions, inputs):
    """[outputs.<name>]: a kind exactly one component offers."""
    outputs = {}
    for oname, table in _expect_table(data.get("outputs", {}), "[outputs]").items():
        check_identifier(oname, "output name")
        table = _expect_table(table, f"[outputs.{oname}]")
        _no_unknown(table, {"kind", "component", "when", "at"}, f"[outputs.{oname}]")
        kind = table.get("kind")
        offering = [c.name for c in components.values()
                    if kind in COMPONENT_TYPES[c.type].offers
                    and table.get("component", c.name) == c.name]
        if len(offering) != 1:
            known = sorted({k for c in components.values()
                            for k in COMPONENT_TYPES[c.type].offers})
            raise ConfigError(f"output {oname}: kind {kind!r} must be offered by exactly one "
                              f"component (name it with component = ...; kinds offered: "
                              f"{', '.join(known)})")
        outputs[oname] = {"kind": kind, "component": offering[0]}
        if "at" in table:          # a sensor at x = at·L (a fraction of the field's length)
            at = table["at"]
            if isinstance(at, bool) or not isinstance(at, (int, float)) or not 0 < at < 1:
                raise ConfigError(f"output {oname}: at must be a number in (0, 1) (x = at·L)")
            outputs[oname]["at"] = float(at)
        if "when" in table:
            outputs[oname]["when"] = _check_when(table["when"], assumptions, f"output {oname}")
    if not outputs:
        raise ConfigError("configuration needs at least one output")
    if set(inputs) & set(outputs):
        raise ConfigError(f"name {sorted(set(inputs) & set(outputs))[0]!r} is both an input "
                          "and an output")

    return outputs


def _parse_methods(data):
    """[methods.<method>]: sizes, range-checked."""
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

    return methods


def _parse_sets(data, components, specs):
    """[parameter_sets.<set>]: values checked by sign, units canonical (pint), or
    dimensionless groups where the configuration declares them."""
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

    return scaling, psets, default
