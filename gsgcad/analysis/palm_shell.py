"""Shell level: the palm as an axisymmetric shell of revolution on the same meridian as the solid:
the dome from the apex to the rim, a short solid link across the rim wall's bottom, and the rim
wall up to the cap, which clamps it. The joints and fingers hang free below the rim (they turn
with it and add no stiffness to the palm-centre path). Loads: 1 N at the apex pushing the dome
towards eversion (−z), load factors in N; or 1 kPa chamber pressure on every wetted segment,
load factors in kPa, from the closed state past the opening pressure, or as a vacuum from the open
state to where it gives way. Lengths mm, moduli MPa."""

from __future__ import annotations

import numpy as np

from gsgcad.analysis.palm_arch import KPA, TRAVEL
from gsgcad.geometry.profile import palm_meridian
from gsgcad.materials import bulk_modulus, material, yeoh_constants
from gsgcad.mechanics.continuation import Equilibrium
from gsgcad.mechanics.shell import ShellTrace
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
# thick_deep to -2.2 to -3.0 % and the thin dome's finger opening (the block's turn) from 2.2 to
# 3.6-5.1 % wide.
# (Fitted and rescanned with the Kirchhoff rim wall; with its physical shear, see shell_case.)
JUNCTION_BENDING = 0.7

# Where the elements go. Both paths bend the dome hardest near the rim, where it meets the block:
# the unfused dome's element length runs from (1 + RIM_GRADING) times its mean at the apex to
# (1 - RIM_GRADING) at the fused point (a cosine map), and the fused stretch, where the thickness
# ramps up to the block's, gets FUSED_SHARE times its share of the elements by angle. At 16
# elements, against the same mesh rule at 96, the trough is -1.1, -0.4, -2.2, -0.6, -0.9, -1.1 % of
# F_open off (gsg_paper, near_border, thin_dome, thick_deep, berry_small, large_50; equal elements
# and the fused stretch's share by angle: -2.5, -0.9, -9.2, -3.5, -2.2, -2.1 %), the opening
# pressure +0.1, 0.0, -0.1, +0.1, +0.1, -0.2 % (+0.4, +0.1, +0.7, +0.3, +0.3, 0.0 %), the finger
# opening (the block's turn) +0.2 to +1.5 % (+0.8 to +4.7 %), the closing pressure -0.1 to -0.5 %
# of the opening pressure (graded only). Grading towards the apex instead, where the point load
# sits, made every one of them worse. (The equal elements' numbers but the finger opening's are the
# Kirchhoff wall's; the graded ones moved < 0.1 % with its shear.)
RIM_GRADING = 0.5
FUSED_SHARE = 2


def shell_case(spec: GripperSpec, dome_elements: int = 32, load: str = "point", harmonics: int | None = None) -> dict:
    """Shell case (gsgcad.mechanics.shell format) with `dome_elements` elements on the dome and the
    rim wall meshed at about the same element length. `load`: "point" (1 N at the apex), "pressure"
    (1 kPa in the chamber, to one step past the opening pressure) or "vacuum" (the same, traced
    from the open state with the pressure falling below zero, up to where the palm gives way)."""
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
    n_fused = min(max(1, round(FUSED_SHARE * dome_elements * (phi_r - phi_f) / phi_r)), dome_elements - 1)
    s = np.linspace(0.0, 1.0, dome_elements - n_fused + 1)
    phi = np.concatenate([phi_f * (s + RIM_GRADING / np.pi * np.sin(np.pi * s)),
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
        # the rim wall is a thick shell where the dome's thrust bends it (R/t ~ 25, its bending
        # boundary layer ~4 t long): Reissner-Mindlin shear adds ~2 % to its edge compliance. At
        # 64 elements against the references: opening pressure +1.2, -1.6, -0.5, +2.4, +1.4, +0.9 %
        # (Kirchhoff wall +1.7, -1.2, -0.3, +3.1, +1.9, +1.4 on gsg_paper, near_border, thin_dome,
        # thick_deep, berry_small, large_50), trough +0.5, -0.5, +1.3, -2.5, -0.3, +0.5 % of F_open
        # (+1.7, +0.3, +1.6, -1.2, +0.9, +1.5), finger opening (the block's turn) -2.8, -0.1, +2.2,
        # —, -2.5, -2.6 % (-4.0, -2.4, +1.2, —, -3.9, -3.8), opening force 0.04-0.16 % lower. The
        # dome keeps the Kirchhoff penalty (under physical shear the apex point load's deflection grows
        # without bound as the mesh refines), and so do the link and the block element: the block
        # is no shell (as wide as the wall, t/cos(phi_rim) tall), its stiffness is
        # JUNCTION_BENDING's, fitted with the director held normal; shear there too would take
        # thick_deep's opening pressure 3 % lower (to -0.6 %) by the block's calibration, not by
        # any wall's physics, and its trough to -2.6 %
        "transverse_shear": ["kirchhoff"] * (dome_elements + 2) + ["physical"] * n_wall,
        "E": mat.E, "nu": mat.nu,
        # silicone membranes strain 10-25 % as the dome everts: the rubber's own law, as the
        # reference's, nearly incompressible at the material's nu (incompressible, the palm came
        # out 2 % stiffer than the reference in opening force and 3 % in opening pressure)
        **({"yeoh": [*yeoh_constants(mat), bulk_modulus(mat)]} if mat.elastomer else {}),
        "edges": {"start": "apex", "end": "clamped"},
        "loads": {},
        "control": {"dof": "apex_z", "max_abs": TRAVEL * spec.palm.dome_rise},
        # the fingers' swing: the turn of the rim block, whose centroid is the link's outer node (the
        # wall's first): the joints hang from the block's bottom face, whose turn the reference
        # reads. The dome's end node turns with the dome's edge, bent across the link: there the
        # thin dome's open state read 7.7 % wide of the reference's, at the block 2.2 % (64 el.)
        "record": [{"node": dome_elements + 1, "dof": "rot"}],
    }
    if load == "point":
        case["loads"] = {"apex": -1.0}
        # every metric of this path lies at or before the open state; past it the everted dome only
        # stiffens (a monostable palm's path runs on to the control's end)
        case["solver"] = {"until_open": True}
    elif load in ("pressure", "vacuum"):
        # the meridian runs outwards from the apex then up the wall: its left is the chamber side,
        # and chamber pressure pushes away from the chamber, hence negative. The air presses on the
        # chamber-side skin, as in the reference: t/2 off the mid-surface, its area and the load
        # differ by ~t/R = 6 %, but its surface tension |p| t/2 nearly cancels that at the snap
        # (opening pressure +0.1 to +0.3 % against the mid-surface load)
        case["loads"] = {"pressure": -KPA, "pressure_on": "skin"}
        # the opening pressure is the path's first maximum; the closing pressure is the vacuum
        # path's, from the open state, so nothing past the snap is needed (a thin dome's path
        # ripples on through seven lobes between unstable shapes): the vacuum is the same load
        # traced from the open state (`trace_shell(case, start=open_state(...).u)`) with the pressure
        # falling below zero, up to its first minimum, where the open palm gives way
        case["solver"] = {"until_limit": True}
        if load == "vacuum":
            case["solver"]["decreasing"] = True
            case["control"]["max_abs"] = 2 * case["control"]["max_abs"]  # it starts near the point path's end
    else:
        raise ValueError(f"unknown load {load!r}")
    if harmonics:
        case["harmonics"] = {"n_max": harmonics}
    return case


def dome_case(spec: GripperSpec, dome_elements: int = 64, edge: str = "roller", load: str = "pressure") -> dict:
    """The palm's dome alone as a shell case under chamber pressure or the apex load (`shell_case`'s
    "pressure" or "point" load, material and sheet), its rim "clamped" or on a "roller" (held
    axially, free to slide and turn): the textbook caps the reference level also runs
    (`reference.dome_opening_pressure`, `reference.dome_point_path`), to measure the dome's own
    error apart from the rim junction's. Elements graded towards the rim as the palm's unfused dome
    is (RIM_GRADING)."""
    case = shell_case(spec, dome_elements, load)
    m = palm_meridian(spec, 2)
    s = np.linspace(0.0, 1.0, dome_elements + 1)
    r, z = m.dome_point(m.rim_angle * (s + RIM_GRADING / np.pi * np.sin(np.pi * s)))
    r[-1], z[-1] = m.base_radius, 0.0
    t = float(m.thickness[-1])
    return case | {"meridian": np.column_stack([r, z]).tolist(), "thickness": [t] * dome_elements,
                   "bending_thickness": [t] * dome_elements, "transverse_shear": ["kirchhoff"] * dome_elements,
                   "edges": {"start": "apex", "end": edge}, "record": []}


def open_state(point: ShellTrace) -> Equilibrium | None:
    """The palm-centre path's open state: the first stable unloaded state beyond its first load
    maximum in the apex's travel (-z), as `analysis.metrics.read_path` reads it; None if the palm
    does not stay open."""
    res = point.result
    top = next((c for c in res.followed.critical if c.kind == "max"), None)
    beyond = [e for e in res.stable_states if top is not None and -e.control > -top.control]
    return min(beyond, key=lambda e: -e.control, default=None)
