"""Stage 2, the fingers, cast onto the cured palm, in the gripper frame, mm.

The stage-1 palm sits in the mold as an insert in its molded position (the gripper frame is both
stages' assembly frame), and its joints' bottoms and underside are part of the cavity wall. The
fingers are cast as one part: each is its kernel solid widened to its full sector, so neighbours
meet where their tips come together and the `fingers.gap` slots between them are filled by thin
walls (`fingers.gap` thick) that are cut along the slots after demolding.

Poured inverted (world up = gripper -z: the palm at the bottom, the fingertips on top). The sprue
stands on the axis under the tips, the cavity's one high point, so the air leaves through it.
Three pieces:
- `collar` (pull +z, first): round the palm's rim wall above the shell; it locates the palm;
- `shell` (pull -z, second): under and round the fingers, up between them to the palm's
  underside, round the joints and the bottom of the rim wall;
- `core` (pull -z, last): inside the curl of each finger up to the dome, one body joined above the
  tips and, under the dome, by a roof over the shell's fins that rests on them (`_roof`). The curled fingers hold it like a cage, so it is released by flexing: cut the thin walls,
  bend the fingers open about their joints (their own opening motion) and lift the core out. Its
  check is against the pieces and the palm, not the fingers. It is held by the dome above, the
  fins' tops below its roof and their sides, so it has no keys (the `held` check moves it).
Keys on the collar/shell plane; four vertical bolts clamp the collar to the shell.

Cut surfaces run inside material wherever they meet a part or the insert: the fingers'
centre-lines, the joints, the rim wall and the dome's mid-surface (see stage1.py).
"""

from __future__ import annotations

import math

import numpy as np
from manifold3d import CrossSection, FillRule, Manifold

from gsgcad.errors import InputError
from gsgcad.geometry.fingers import finger_outline
from gsgcad.geometry.palm import finger_azimuths, palm, segments
from gsgcad.geometry.primitives import radial_strip, sector
from gsgcad.geometry.profile import finger_centreline, palm_meridian
from gsgcad.molds.features import cut_meridian, Channel, block, bolt_holes, keys_on_plane, layout, solid_cylinder, union
from gsgcad.molds.stage import Piece, Stage, welded
from gsgcad.molds.stage1 import below_mid_surface
from gsgcad.spec import GripperSpec

SIDE = 0.04  # the core reaches this far past each finger's sides and sector, mm (no shared faces)


def sector_strips(spec: GripperSpec, outline: np.ndarray, width: float, overlap: float) -> Manifold:
    """An (r, z) outline swept across each finger's plane, `width` wide, each trimmed to its sector
    widened by `overlap` / 2 so neighbours overlap rather than touch. Two fingers lie in one plane,
    so their strips' sides would be coplanar: there the outline and its mirror image are one strip."""
    n, R = spec.fingers.count, spec.palm.outer_diameter / 2
    if n == 2:
        big = 10 * (R + np.abs(outline).max())
        own_side = CrossSection.square([big, big]).translate([-overlap / 2, -big / 2])  # x >= -overlap/2
        half = CrossSection([outline], FillRule.NonZero) ^ own_side  # either winding
        (poly,) = (half + half.mirror([1.0, 0.0])).to_polygons()
        return radial_strip(np.asarray(poly), width, 0.0)
    z0, z1 = outline[:, 1].min() - 1.0, outline[:, 1].max() + 1.0
    return union(radial_strip(outline, width, a) ^ sector(a, math.pi / n, -overlap, R, z0, z1)
                 for a in finger_azimuths(spec))


def joined_fingers(spec: GripperSpec) -> Manifold:
    """The fingers, each widened to its full sector: the fingers plus the thin walls that join them
    where they meet."""
    outline, R = finger_outline(spec), spec.palm.outer_diameter / 2
    z0, z1 = outline[:, 1].min() - 1.0, outline[:, 1].max() + 1.0
    return sector_strips(spec, outline, spec.fingers.width, 0.02) ^ solid_cylinder(R, z0, z1, segments(spec))


def _outer_skin_height(spec: GripperSpec, r: float) -> float:
    """Height of a finger's outer skin at radius r from the axis (in its own plane), mm."""
    o = finger_outline(spec)
    skin = o[: len(o) // 2]
    return float(np.interp(r, skin[::-1, 0], skin[::-1, 1]))


def _core_zone(spec: GripperSpec, m, z_low: float) -> Manifold:
    """Inside each finger's curl: above its centre-line, within its strip (SIDE wider) and sector,
    out to inside the joint, under the dome's mid-surface (its step at half the rim wall's bottom
    height runs inside the rim wall)."""
    f, D2 = spec.fingers, spec.palm.outer_diameter / 2
    c = finger_centreline(spec)
    zjb = m.joint.z_bottom
    dip = 0.25 * f.root_thickness if c.straight <= 0 else min(0.25 * f.root_thickness, 0.5 * c.straight)
    below = c.z < zjb - dip
    x_dip = float(np.interp(zjb - dip, c.z[::-1], c.r[::-1]))
    x_b = D2 - min(f.root_thickness, spec.joint.thickness) / 2
    top = spec.palm.chamber_height
    line = np.column_stack([c.r[below], c.z[below]])[::-1]  # tip to root
    # The tip's end face passes through the centre-line's end, and so do its neighbours' (their
    # end faces leave a notch under the tips, open downwards, with its apex there): a core ending
    # on the centre-line would touch the shell in that notch along a line. Its bottom runs
    # tip_thickness / 4 higher instead, inside the tips' silicone (they reach tip_thickness /
    # (2 sin curl) above the apex).
    z_end = line[0, 1] + f.tip_thickness / 4
    x_end = float(np.interp(z_end, line[:, 1], line[:, 0]))
    line = np.vstack([[[x_end, z_end]], line[line[:, 1] > z_end]])
    outline = np.vstack([[[-1.0, top], [-1.0, z_end]], line, [[x_dip, zjb - dip], [x_b, zjb - dip], [x_b, top]]])
    strips = sector_strips(spec, outline, f.width + 2 * SIDE, SIDE)
    # under the dome and, below the rim wall's bottom, out to the palm's cylinder: the strips'
    # corners reach past the rim wall's mid-radius there
    z_x = m.rim_wall.z_bottom / 2
    reach = solid_cylinder(D2, z_low, z_x, segments(spec))
    return strips ^ (below_mid_surface(spec, m, z_low) + reach)


ROOF = 1.0  # the core's roof is at least this thick at its edge, mm


def _roof(spec: GripperSpec, m, z_cs: float) -> Manifold:
    """The core's roof: everything under the dome but the joints (the insert, taken away from the
    core), 0.5 mm clear of the rim wall, down to a plane ROOF below the dome's underside at its
    edge and below the shell's top. It joins the fingers' lobes of the core over the shell's fins
    and rests on them, so the core is held: up by the dome, down (a printed core floats in the
    silicone) by the fins, sideways by the dome's underside and the fins' sides. It reaches out
    between the joints to the rim wall: where wide fingers leave only narrow fins, those near the
    rim are what it bears on."""
    p = spec.palm
    r_roof = p.base_radius - 0.5
    underside = m.center_z + math.sqrt((p.sphere_radius - p.wall_thickness / 2) ** 2 - r_roof ** 2)
    # sunk at least ROOF / 2 into the fins (a roof level with the shell's top would leave coplanar
    # faces), above the finger roots
    z_r = max(min(z_cs - ROOF / 2, underside - ROOF), m.joint.z_bottom + 0.1)
    seg = segments(spec)
    return solid_cylinder(r_roof, z_r, p.chamber_height, seg) ^ below_mid_surface(spec, m, z_r - 1)


def finger_width_limit(outer_diameter: float, root_thickness: float, joint_thickness: float) -> float:
    """Widest fingers the finger mold takes, mm: the core reaches SIDE past a finger's sides out to
    inside its root and joint (radius x_b), and that corner must stay 0.05 mm inside the palm's
    cylinder, or the core and the finger or joint would share the cylinder's cut face."""
    D2 = outer_diameter / 2
    x_b = D2 - min(root_thickness, joint_thickness) / 2
    return 2 * (math.sqrt(max((D2 - 0.05) ** 2 - x_b * x_b, 0.0)) - SIDE)


def _chamber_bottom(spec: GripperSpec) -> float:
    """Height of the chamber's lowest point, where the dome's upper skin meets the rim wall, mm."""
    p, m = spec.palm, palm_meridian(spec, 2)
    return m.center_z + math.sqrt((p.sphere_radius + p.wall_thickness / 2) ** 2 - p.base_radius ** 2)


def _collar_plane(spec: GripperSpec) -> float:
    """The shell's top (the collar/shell plane): a mold wall above the finger roots, below the chamber."""
    return max(_chamber_bottom(spec) / 2, palm_meridian(spec, 2).joint.z_bottom + spec.mold.wall)


def roof_bearing(spec: GripperSpec) -> float:
    """Plan area of the shell's fins that the core's roof rests on, mm²: inside the roof's radius,
    each finger's sector less its strip of the core (the finger's width and SIDE each side)."""
    f = spec.fingers
    r_roof, h = spec.palm.base_radius - 0.5, math.pi / f.count
    disc = CrossSection.circle(r_roof, segments(spec))
    fan = np.array([[0.0, 0.0]] + [[2 * r_roof * math.cos(a), 2 * r_roof * math.sin(a)]
                                   for a in np.linspace(-h, h, 9)])
    half = f.width / 2 + SIDE
    strip = CrossSection.square([2 * r_roof + 2, 2 * half]).translate([-1.0, -half])
    return f.count * ((CrossSection([fan]) ^ disc) - strip).area()


def feasible(spec: GripperSpec) -> None:
    """Refuse (InputError naming the stage and the fields) a spec this stage cannot mold."""
    f = spec.fingers
    bearing, need = roof_bearing(spec), spec.mold.key_diameter ** 2
    if bearing < need:
        # the held check's measure: the core must bear on a key's footprint (checks._check_held)
        raise InputError(f"stage 2: the finger mold's core would rest on only {bearing:.1f} mm2 of the shell "
                         f"between the fingers (at least mold.key_diameter^2 = {need:g} mm2): {f.count} fingers of "
                         f"{f.width:g} mm leave too little room between them on the palm; lower fingers.width "
                         f"or fingers.count")
    if _collar_plane(spec) >= _chamber_bottom(spec) - 0.1:
        raise InputError(f"stage 2: joint.length ({spec.joint.length:g} mm) is too short for a {spec.mold.wall:g} mm "
                         f"mold wall above the finger roots below the palm's chamber")
    limit = finger_width_limit(spec.palm.outer_diameter, f.root_thickness, spec.joint.thickness)
    if f.width > limit:
        raise InputError(f"stage 2: fingers.width ({f.width:g} mm) too wide for the finger mold: the core beside "
                         f"the roots would meet the palm's cylinder (at most {limit:.3g} mm)")


def stage2(spec: GripperSpec) -> Stage:
    feasible(spec)
    m, mold, f = cut_meridian(spec), spec.mold, spec.fingers
    D2, H = spec.palm.outer_diameter / 2, spec.palm.chamber_height
    zjb, rim = m.joint.z_bottom, spec.palm.rim_thickness
    insert = palm(spec)
    part = joined_fingers(spec)
    z_tip = part.bounding_box()[2]
    # the sprue: on the axis, as wide as the region where the fingers cover the whole disc allows
    reach = f.width / (2 * math.sin(math.pi / f.count))
    rs = min(mold.sprue_diameter / 2, 0.8 * reach)
    runner = Channel(0.0, 0.0, rs, z_tip - mold.wall, _outer_skin_height(spec, rs) + f.tip_thickness / 2)
    cast = part + runner.solid()
    z_bot = runner.z0
    z_cs = _collar_plane(spec)
    lay = layout(spec, D2)
    z_top = H - min(1.0, (H - z_cs) / 3)
    seg = segments(spec)
    holes = bolt_holes(lay, z_bot, z_top)
    core_zone = _core_zone(spec, m, z_bot - 1) + _roof(spec, m, z_cs)
    shell = block(lay, z_bot, z_cs) - core_zone - insert - cast - runner.solid(-1) - holes
    collar = (block(lay, z_cs, z_top) - solid_cylinder(D2 - rim / 2, z_cs - 1, z_top + 1, seg)) - insert - holes
    core = core_zone - insert - cast
    keys = keys_on_plane(spec, lay, z_cs)
    shell = shell + union(k for k, _ in keys)
    collar = collar - union(s for _, s in keys)
    pieces = (Piece("collar", welded(collar), (0, 0, 1), 1), Piece("shell", welded(shell), (0, 0, -1), 2),
              Piece("core", welded(core), (0, 0, -1), 3, release="flex"))
    return Stage(number=2, casts="fingers", material=f.material, part=part, cast=cast,
                 inserts=(("palm", insert),), pieces=pieces, vents=(), runner=runner, up=-1,
                 fill_level=z_bot, envelope=block(lay, z_bot, z_top), through=holes, held=(("core", "all"),))

