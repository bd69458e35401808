"""Small search boxes for checking refiners on known functions (ParamBounds is fixed to p's 24 components)."""

from dataclasses import dataclass

import numpy as np

D = 6
SHIFT = np.linspace(-0.5, 0.5, D)
X0 = np.zeros(D)


@dataclass(frozen=True)
class Box:
    """A d-dimensional stand-in for ParamBounds."""

    lower: np.ndarray
    upper: np.ndarray

    def clip(self, p):
        return np.clip(np.asarray(p, dtype=float), self.lower, self.upper)

    def contains(self, p):
        p = np.asarray(p, dtype=float)
        return np.all((p >= self.lower) & (p <= self.upper), axis=-1)
