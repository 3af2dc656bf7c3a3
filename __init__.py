"""flexsym — symbolic-to-numeric code generation for flexible beams on moving rigid bodies.

``derive`` (SymPy: Hamilton's principle, exact/assumed-mode/FEM models), ``templates`` (Jinja2
→ CasADi Python modules and C), ``generated`` (committed artifacts + manifest), ``runtime``
(compiled functions: eigenvalues, zeros, modes, frequency response, simulation, CLI).
"""
__version__ = "0.1.0"


def load(config, method="exact", n=None, backend="compiled", assumptions=None, progress=None):
    """Load a configuration's generated functions; see :class:`flexsym.runtime.model.Model`."""
    from .runtime.model import load as _load
    return _load(config, method, n, backend, assumptions, progress)
