"""Friction laws: Coulomb, static-kinetic (§4.5) and Persson's cold-hot law (eqs. 4.21/4.25)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def cold_hot(r: ArrayLike, mu_cold: float, mu_hot: float, r0: float) -> FloatArray:
    """Effective friction coefficient after sliding a distance r [m] (eq. 4.25).

    ``mu_eff = mu_cold exp(-r/r0) + mu_hot (1 - exp(-r/r0))``.
    """
    e = np.exp(-np.asarray(r, dtype=float) / r0)
    return mu_hot + (mu_cold - mu_hot) * e


def cold_hot_slope(r: ArrayLike, mu_cold: float, mu_hot: float, r0: float) -> FloatArray:
    """d mu_eff / d r [1/m] of the cold-hot law."""
    return -(mu_cold - mu_hot) / r0 * np.exp(-np.asarray(r, dtype=float) / r0)


class FrictionLaw:
    """The friction law of a tire: the adhesion limit and the sliding coefficient.

    Parameters
    ----------
    kind
        ``coulomb`` (mu), ``static_kinetic`` (mu_static holds adhesion, mu_kinetic slides) or
        ``cold_hot`` (mu_cold holds adhesion, mu_eff(r) slides, eq. 4.25).
    """

    def __init__(self, kind: str, mu: float = 0.0, mu_static: float = 0.0,
                 mu_kinetic: float = 0.0, mu_cold: float = 0.0, mu_hot: float = 0.0,
                 r0: float = 0.01) -> None:
        self.kind = kind
        self.r0 = r0
        self.mu_cold, self.mu_hot = mu_cold, mu_hot
        if kind == "coulomb":
            self.limit, self.slide = mu, mu
        elif kind == "static_kinetic":
            self.limit, self.slide = mu_static, mu_kinetic
        elif kind == "cold_hot":
            self.limit, self.slide = mu_cold, mu_hot
        else:
            raise ValueError(f"unknown friction law {kind!r}")
        #: True when the sliding coefficient depends on the slip distance.
        self.distance_dependent = kind == "cold_hot"

    def sliding(self, r: FloatArray | None = None) -> FloatArray | float:
        """Sliding friction coefficient [-] (at slip distance r [m] for cold_hot)."""
        if self.distance_dependent:
            assert r is not None
            return cold_hot(r, self.mu_cold, self.mu_hot, self.r0)
        return self.slide

    def sliding_slope(self, r: FloatArray) -> FloatArray:
        """d mu_slide / d r [1/m]."""
        return cold_hot_slope(r, self.mu_cold, self.mu_hot, self.r0)

    def sliding_with_slope(self, r: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(sliding(r), sliding_slope(r))`` of the cold-hot law with one exponential."""
        e = np.exp(-r / self.r0)
        gap = self.mu_cold - self.mu_hot
        return self.mu_hot + gap * e, (-gap / self.r0) * e
