"""The errors flexsym raises on purpose, shared by derive/, templates/ and runtime/.

They import nothing, so the runtime can raise and catch them without loading the derivation.
The CLI turns each into one line on stderr and exit status 2.
"""


class ConfigError(ValueError):
    """A configuration, parameter or option problem, stated in one line."""


class SolverError(ConfigError):
    """A numerical solver (CVODES, IDAS, IPOPT, a root finder) failed at a parameter point."""


class BuildError(RuntimeError):
    """Generated C could not be compiled or a compiled library could not be trusted."""


IDENTIFIER_PATTERN = r"[A-Za-z][A-Za-z0-9_]{0,31}"


class UnusedParameterWarning(UserWarning):
    """A parameter value the active assumptions do not use (it has no effect); the CLI prints
    it as one line on stderr, ``--strict`` makes it a :class:`ConfigError`."""
