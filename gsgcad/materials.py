"""Material library (DESIGN.md §7). Moduli in MPa, density in g/cm³.

Values are defaults with their source; replace with measured values for your batch.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Material:
    name: str
    E: float          # Young's modulus, MPa (small-strain)
    nu: float         # Poisson's ratio
    density: float    # g/cm³
    mix: tuple[float, float] | None  # parts A:B by weight, None for printed plastics
    elastomer: bool
    source: str


MATERIALS: dict[str, Material] = {
    m.name: m
    for m in (
        Material("dragon_skin_30", 0.92, 0.49, 1.08, (1.0, 1.0), True,
                 "Yeoh fit C10 0.1536, C20 0.0016 MPa (SOROTOKI data); density: maker's data as quoted"),
        Material("smooth_sil_960", 2.3, 0.48, 1.25, (100.0, 10.0), True,
                 "measured value quoted in a public research code; not the maker's sheet"),
        Material("pla", 3500.0, 0.36, 1.24, None, False, "typical FDM"),
    )
}


def material(name: str) -> Material:
    return MATERIALS[name]


# Yeoh fits of the silicones that have one (DESIGN.md §7), C10, C20, C30 in MPa.
YEOH_FITS: dict[str, tuple[float, float, float]] = {"dragon_skin_30": (0.1536, 0.0016, 0.0)}


def yeoh_constants(m: Material) -> tuple[float, float, float]:
    """The silicone's Yeoh fit, or the neo-Hookean law of its small-strain modulus
    (C10 = mu/2, mu = E / (2(1 + nu))), MPa."""
    return YEOH_FITS.get(m.name, (m.E / (4 * (1 + m.nu)), 0.0, 0.0))


def small_strain(mu: float, K: float) -> tuple[float, float]:
    """Young's modulus (MPa) and Poisson's ratio of a solid with shear modulus mu and bulk modulus K
    (MPa): E = 9 K mu / (3 K + mu), nu = (3 K - 2 mu) / (2 (3 K + mu))."""
    return 9.0 * K * mu / (3.0 * K + mu), (3.0 * K - 2.0 * mu) / (2.0 * (3.0 * K + mu))


def bulk_modulus(m: Material) -> float:
    """Bulk modulus of the silicone's Yeoh law (MPa): K = 2 mu (1 + nu) / (3 (1 - 2 nu)) with its
    shear modulus mu = 2 C10 and its Poisson's ratio, so the law's small-strain nu is the table's."""
    mu = 2 * yeoh_constants(m)[0]
    return 2 * mu * (1 + m.nu) / (3 * (1 - 2 * m.nu))
