"""Stage 1, the palm (dome, rim wall and joints in the palm's silicone), in the gripper frame, mm.

Poured upright (world up = gripper +z). Four pieces:
- `core` (pull +z, first): the chamber core and the top plate over the rim wall, in one piece;
- `base` (pull -z, second): under the dome and round the joints, down to a floor below them;
- `outer_a`, `outer_b` (pull +y / -y, last): the ring round the palm's outer cylinder, split by
  the plane y = 0, which holds the runner and passes through the first joint.
The cavity fills from the bottom: the sprue runs down outside the palm into a ring runner round the
joints, a collar of silicone from just below the joints to just above the rim wall's bottom, so
every joint fills from below. Air leaves through a vent at the dome's apex (through the core) and
two on the rim wall's top (through the plate): the cavity's high points. The ring is trimmed off
with the sprue. Keys: the outer halves bulge up into the plate, the base bulges up into the outer
halves, outer_a bulges into outer_b; clamping: four vertical bolts through the stack and two
across the split (the keys and bolts across the split only where the outer ring is tall enough).

Where a joint is thicker than the rim wall it reaches in under the dome; the kernel's joint fills
the crevice its top would leave under the dome's underside (geometry.palm.joints), since no mold
piece could come out of it, so the cavity is exactly the kernel's palm.

The pieces are cut apart along surfaces that run inside the cast silicone wherever they meet it
(the dome's mid-surface, the rim wall's mid-radius, the ring), never along its skin: a cut along a
skin would leave coincident faces, and those break STL output.
"""

from __future__ import annotations

import numpy as np
from manifold3d import Manifold

from gsgcad.errors import InputError
from gsgcad.geometry.palm import palm, segments
from gsgcad.geometry.primitives import cylinder, revolve
from gsgcad.molds.features import (BOLT_HOLE, KEY_AZIMUTHS, Channel, bolt_holes, block, cut_meridian, gate_size,
                                   key_pair, keys_on_plane, layout, polar, radial_gate, ring_runner, runner_radius,
                                   union)
from gsgcad.molds.stage import Piece, Stage, welded
from gsgcad.spec import GripperSpec

MIN_CORE = 0.8  # thinnest printable core, mm (two 0.4 mm FDM perimeters)
MIN_VENT = 0.3  # narrowest vent worth printing, mm


def feasible(spec: GripperSpec) -> None:
    """Refuse (InputError naming the stage and the fields) a spec this stage cannot mold."""
    p = spec.palm
    over_apex = p.chamber_height - p.dome_rise - p.wall_thickness / 2
    if over_apex < MIN_CORE:
        raise InputError(f"stage 1: dome too high for the chamber core: it would be {over_apex:.2f} mm thick over "
                         f"the apex (chamber_height - dome_rise - wall_thickness/2), a printed core needs "
                         f"{MIN_CORE} mm; raise palm.chamber_height or lower palm.dome_rise")
    if rim_vent_radius(spec) < MIN_VENT / 2:
        raise InputError(f"stage 1: palm.rim_thickness ({p.rim_thickness:g} mm) leaves no room for a vent on the "
                         f"rim wall's top: a vent of {MIN_VENT} mm needs a rim of {MIN_VENT / 0.8:g} mm")


def rim_vent_radius(spec: GripperSpec) -> float:
    """The rim vents stand on the rim wall's top: mold.vent_diameter, or 80 % of the rim if thinner, mm."""
    return min(spec.mold.vent_diameter, 0.8 * spec.palm.rim_thickness) / 2


def below_mid_surface(spec: GripperSpec, m, z_low: float) -> Manifold:
    """Everything under the dome's mid-surface, out to the rim wall's mid-radius, down to z_low."""
    rm = spec.palm.outer_diameter / 2 - spec.palm.rim_thickness / 2
    mid = np.column_stack([m.r, m.z])
    return revolve(np.vstack([[[0.0, z_low], [rm, z_low], [rm, 0.0]], mid[::-1]]), segments(spec))


def stage1(spec: GripperSpec) -> Stage:
    feasible(spec)
    m, seg, mold = cut_meridian(spec), segments(spec), spec.mold
    p, jt = spec.palm, spec.joint.thickness
    D2, a, H, rim = p.outer_diameter / 2, p.base_radius, m.chamber_top, p.rim_thickness
    zwb, zjb = m.rim_wall.z_bottom, m.joint.z_bottom
    part = palm(spec)
    g = gate_size(spec, spec.joint.length)
    up = min(g / 2, (H - zwb) / 4)  # the ring reaches this far up into the rim wall
    ring = ring_runner(spec, seg, D2 - min(jt, rim) / 2, g, zjb - g / 2, zwb + up)
    gate = radial_gate(spec, g, zjb - 3 * g / 8)
    rs = mold.sprue_diameter / 2
    lay = layout(spec, runner_radius(spec, g) + rs)
    z_bot, z_top = zjb - g / 2 - mold.wall, H + mold.wall
    runner = Channel(runner_radius(spec, g), 0.0, rs, zjb - g / 8, z_top)
    rv, rm = rim_vent_radius(spec), D2 - rim / 2
    vents = (Channel(0.0, 0.0, mold.vent_diameter / 2, p.dome_rise + p.wall_thickness / 4, z_top),
             Channel(*polar(rm, 90.0), rv, H - rim / 4, z_top), Channel(*polar(rm, 270.0), rv, H - rim / 4, z_top))
    cast = union([part, ring, gate, runner.solid(), *(v.solid() for v in vents)])

    # parting surfaces: plate/outer at z_p and base/outer at z_pb cross the rim wall and the ring
    z_p, z_pb = H - min(1.0, (H - zwb) / 3), zjb - g / 4
    zm, far = (z_pb + z_p) / 2, 2 * lay.half_width
    mid = np.column_stack([m.r, m.z])  # dome mid-surface, apex to rim (a, 0)
    core_zone = revolve(np.vstack([[[0.0, z_top + 1]], mid, [[rm, 0.0], [rm, z_p], [far, z_p], [far, z_top + 1]]]),
                        seg)
    base_zone = revolve(np.vstack([[[0.0, z_bot - 1], [far, z_bot - 1], [far, z_pb], [D2, z_pb],
                                    [D2, zwb + up / 2], [rm, zwb + up / 2], [rm, 0.0]], mid[::-1]]), seg)
    # bolts and keys across the split need the outer ring's height: a bolt hole with half a wall
    # above and below it. A lower ring (a shallow chamber on short joints) would be cut in pieces
    # by them; its halves are then held by the plate's and the base's keys and the vertical bolts.
    across = z_p - z_pb >= BOLT_HOLE + mold.wall
    cross = [cylinder(BOLT_HOLE / 2, -far, far, 24).rotate([90, 0, 0]).translate([x, 0, zm])
             for x in (-lay.bolts, lay.bolts) if across]
    envelope, through = block(lay, z_bot, z_top), bolt_holes(lay, z_bot, z_top) + union(cross)
    body = envelope - cast - union(c.solid(+1) for c in (runner, *vents)) - through
    outer = body - core_zone - base_zone
    solids = {"core": body ^ core_zone, "base": body ^ base_zone,
              +1: outer.trim_by_plane([0, 1, 0], 0.0), -1: outer.trim_by_plane([0, -1, 0], 0.0)}

    # each key: the piece it stands on and the piece with its socket (y > 0 is outer_a, side +1)
    add = {k: [] for k in solids}
    sub = {k: [] for k in solids}
    for az, (key, sock) in zip(KEY_AZIMUTHS, keys_on_plane(spec, lay, z_p)):
        add[1 if az < 180 else -1].append(key)
        sub["core"].append(sock)
    for az, (key, sock) in zip(KEY_AZIMUTHS, keys_on_plane(spec, lay, z_pb)):
        add["base"].append(key)
        sub[1 if az < 180 else -1].append(sock)
    for x in (-lay.keys, lay.keys) if across else ():
        key, sock = key_pair(spec, (x, 0.0, zm), (0, -1, 0))
        add[+1].append(key)
        sub[-1].append(sock)
    done = {k: (s + union(add[k])) - union(sub[k]) for k, s in solids.items()}

    pieces = (Piece("core", welded(done["core"]), (0, 0, 1), 1), Piece("base", welded(done["base"]), (0, 0, -1), 2),
              Piece("outer_a", welded(done[+1]), (0, 1, 0), 3), Piece("outer_b", welded(done[-1]), (0, -1, 0), 4))
    return Stage(number=1, casts="palm", material=p.material, part=part, cast=cast, inserts=(),
                 pieces=pieces, vents=vents, runner=runner, up=+1, fill_level=z_top, envelope=envelope,
                 through=through)
