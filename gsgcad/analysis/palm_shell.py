"""Shell level: the palm as an axisymmetric shell of revolution on the same meridian as the solid:
the dome from the apex to the rim, a short solid link across the rim wall's bottom, and the rim
wall up to the cap, which clamps it. The joints and fingers hang free below the rim (they turn
with it and add no stiffness to the palm-centre path). Loads: 1 N at the apex pushing the dome
towards eversion (−z), load factors in N; or 1 kPa chamber pressure on every wetted segment,
load factors in kPa. Lengths mm, moduli MPa."""

from __future__ import annotations

import numpy as np

from gsgcad.analysis.palm_arch import KPA, TRAVEL
from gsgcad.geometry.profile import palm_meridian
from gsgcad.materials import bulk_modulus, material, yeoh_constants
from gsgcad.spec import GripperSpec


# Bending thickness of the rim block's two elements over the block's height t/cos(phi_rim). A
# calibration, not a derivation: the block is short and deep (its own bending is no shell's), and
# the dome's chamber-side skin meets the wall in a re-entrant corner whose compliance no shell has.
# The trough, the bistability, is steep in it (about 3 % of the opening force per 0.1); the
# opening force moves < 0.2 %. 0.70 was fitted against the reference at 4 quad9 elements through
# the wall and still gives the smallest worst trough error on the fitted geometries against the
# references at 8 with the nearly incompressible sheet (shell 64 el., F_min - F_min,ref over
# F_open: +1.6, +0.3, +1.5, -1.3 % on gsg_paper, near_border, thin_dome, thick_deep; held out
# berry_small +0.9, large_50 +1.5 %); 0.66-0.68 would bring the first three within 1 % but take
# thick_deep to -2.2 to -3.0 % and the thin dome's finger opening from 6.9 to 8.8-11 % off.
JUNCTION_BENDING = 0.7


def shell_case(spec: GripperSpec, dome_elements: int = 32, load: str = "point", harmonics: int | None = None) -> dict:
    """Shell case (gsgcad.mechanics.shell format) with `dome_elements` elements on the dome and the
    rim wall meshed at about the same element length."""
    m = palm_meridian(spec, 2)
    mat = material(spec.palm.material)
    w = m.rim_wall
    r_wall = (w.r_in + w.r_out) / 2
    t, t_wall = float(m.thickness[-1]), w.r_out - w.r_in
    # The solid palm is no shell where the dome meets the wall: its section there is a block as wide
    # as the rim wall and t/cos(phi_rim) tall, with the dome welded along its inner face. The link
    # across the wall's bottom and the wall's first element up to the block's top stand for it:
    # stretching as the block's own section (link: the block's height over half its width, wall
    # element: its width over half its height, so their hoop area is exactly the block's) and
    # bending stiffer than either (JUNCTION_BENDING). Before the rim, from where the dome's chamber-side skin
    # meets the wall's inner face, the dome is fused into the wall: its thickness ramps up to the
    # block's there.
    corner = max(t / np.cos(m.rim_angle), t_wall)
    phi_f, phi_r = m.fused_angle, m.rim_angle
    n_fused = min(max(1, round(dome_elements * (phi_r - phi_f) / phi_r)), dome_elements - 1)
    phi = np.concatenate([np.linspace(0.0, phi_f, dome_elements - n_fused + 1),
                          np.linspace(phi_f, phi_r, n_fused + 1)[1:]])
    r, z = m.dome_point(phi)
    r[-1], z[-1] = m.base_radius, 0.0  # exact rim, as the solid's
    mid = (phi[:-1] + phi[1:]) / 2
    dome_t = t + (corner - t) * np.clip((mid - phi_f) / (phi_r - phi_f), 0.0, 1.0)
    h = float(np.hypot(np.diff(r), np.diff(z)).mean())
    corner_top = corner / 2
    n_wall = max(2, int(np.ceil((w.z_top - corner_top) / h)))
    wall_z = np.concatenate([[0.0], np.linspace(corner_top, w.z_top, n_wall + 1)])
    meridian = np.vstack([np.column_stack([r, z]), np.column_stack([np.full(wall_z.size, r_wall), wall_z])])
    thickness = [float(v) for v in dome_t] + [corner, t_wall] + [t_wall] * n_wall
    bending = [float(v) for v in dome_t] + [JUNCTION_BENDING * corner] * 2 + [t_wall] * n_wall
    case = {
        "meridian": meridian.tolist(),
        "thickness": thickness,
        "bending_thickness": bending,
        "E": mat.E, "nu": mat.nu,
        # silicone membranes strain 10-25 % as the dome everts: the rubber's own law, as the
        # reference's, nearly incompressible at the material's nu (incompressible, the palm came
        # out 2 % stiffer than the reference in opening force and 3 % in opening pressure)
        **({"yeoh": [*yeoh_constants(mat), bulk_modulus(mat)]} if mat.elastomer else {}),
        "edges": {"start": "apex", "end": "clamped"},
        "loads": {},
        "control": {"dof": "apex_z", "max_abs": TRAVEL * spec.palm.dome_rise},
        "record": [{"node": dome_elements, "dof": "rot"}],  # the rim's rotation: the fingers' swing
    }
    if load == "point":
        case["loads"] = {"apex": -1.0}
    elif load == "pressure":
        # the meridian runs outwards from the apex then up the wall: its left is the chamber side,
        # and chamber pressure pushes away from the chamber, hence negative
        case["loads"] = {"pressure": -KPA}
    else:
        raise ValueError(f"unknown load {load!r}")
    if harmonics:
        case["harmonics"] = {"n_max": harmonics}
    return case
