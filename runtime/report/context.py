"""What every report family's context holds: the configuration, the output folder, progress
and the exact model of the configuration."""
from __future__ import annotations

from pathlib import Path

import flexsym


class BaseContext:
    """What every report family's sections share: the configuration, the output folder, progress
    and its exact model."""
    def __init__(self, config_name, out_dir, progress):
        self.config = config_name
        self.out = Path(out_dir)
        self.progress = progress
        self._exact = None

    @property
    def exact(self):
        """The exact model (loaded when a section first asks: not every configuration has one)."""
        if self._exact is None:
            self._exact = flexsym.load(self.config, method="exact")
        return self._exact

    def model(self, method, n=None, **kwargs):
        """The same configuration by another method (``assumptions=...`` for a variant)."""
        return flexsym.load(self.config, method=method, n=n, **kwargs)
