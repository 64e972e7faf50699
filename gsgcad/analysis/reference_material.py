"""Yeoh hyperelasticity for the reference FE model, in the form felupe's solid bodies call.

Only the isochoric part W(Ī1) = C10 (Ī1 - 3) + C20 (Ī1 - 3)² + C30 (Ī1 - 3)³ (MPa) lives here:
`felupe.SolidBodyNearlyIncompressible` adds the volumetric part on its own cell-wise pressure and
volume-ratio fields, so the silicone's near-incompressibility does not lock the elements.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from felupe import NeoHooke
from felupe.math import det, dya

from gsgcad.materials import Material, bulk_modulus, small_strain, yeoh_constants


@dataclass(frozen=True)
class Hyperelastic:
    """Yeoh constants C10, C20, C30 (MPa) and the bulk modulus (MPa) of the volumetric part."""

    C10: float
    C20: float
    C30: float
    bulk: float

    @property
    def shear_modulus(self) -> float:
        return 2 * self.C10

    @property
    def youngs_modulus(self) -> float:
        """Small-strain E = 2μ(1 + ν) with μ = 2 C10 and ν from K and μ, MPa."""
        return small_strain(self.shear_modulus, self.bulk)[0]


def hyperelastic(material: Material) -> Hyperelastic:
    """The material's Yeoh fit, or for a silicone without one the neo-Hookean law of its small-strain
    modulus (C10 = μ/2, μ = E / (2(1 + ν))); the bulk modulus from its ν: K = 2μ(1 + ν) / (3(1 − 2ν))."""
    return Hyperelastic(*yeoh_constants(material), bulk_modulus(material))


class YeohIsochoric:
    """felupe material: gradient and hessian of the isochoric Yeoh energy with respect to F.

    With I(F) = Ī1 − 3, W = f(I) gives P = f'·dI/dF and A = f'·d²I/dFdF + f''·dI/dF ⊗ dI/dF; the
    derivatives of I are felupe's isochoric neo-Hookean ones at μ = 2 (whose energy is exactly I)."""

    def __init__(self, law: Hyperelastic):
        self.law = law
        self._invariant = NeoHooke(mu=2.0)
        self.x = [np.eye(3), np.zeros(0)]
        self.kwargs: dict = {}

    def _slopes(self, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        I = det(F) ** (-2 / 3) * np.einsum("ij...,ij...->...", F, F) - 3
        c = self.law
        return c.C10 + 2 * c.C20 * I + 3 * c.C30 * I**2, 2 * c.C20 + 6 * c.C30 * I

    def gradient(self, x, **kwargs):
        dI, statevars = self._invariant.gradient(x, **kwargs)
        first, _ = self._slopes(x[0])
        return [first * dI, statevars]

    def hessian(self, x, **kwargs):
        (d2I,) = self._invariant.hessian(x, **kwargs)
        dI = self._invariant.gradient(x, **kwargs)[0]
        first, second = self._slopes(x[0])
        return [first * d2I + second * dya(dI, dI)]
