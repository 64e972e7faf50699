"""Stage 3, the cap, cast onto the palm's rim wall, in the gripper frame, mm.

The paper's procedure: the printed ring lies on the floor of the bottom mold, the cap's silicone is
poured into the open dish, and the palm with its fingers, turned over, is closed onto it: the rim
wall's top meets the silicone, the chamber's air holds the silicone's free surface flat, and the
cured cap seals the chamber. So the stage is poured inverted (world up = gripper -z) to the fill
level z = chamber_height, the cap's underside; the measured pour (pour_volume_ml) fills the dish to
exactly that level, and no sprue or vent is needed: the surface is open until the palm comes down.
Two pieces:
- `plate` (pull +z, first): the floor under the cap's top face and the ring, with the core pin
  that keeps the air port open; the pin reaches half way from the cap's underside to the dome;
- `collar` (pull -z, second): the dish's wall, forming the cap's rim, and a guide that hugs the
  palm's outer cylinder for `mold.wall` mm so the palm comes down centred; it slides off over the
  fingers, which stay inside the palm's cylinder.
Keys on the plate/collar plane; four vertical bolts clamp them.
The ring lies on the plate with a pin of the plate in each of its holes (mold.clearance narrower
than the hole, half the ring's thickness deep), which centres it and stops it turning; it rests on
the plate by its weight. The silicone fills the rest of each hole and locks round the ring; the
pins' pockets in the cap's top face are part of the kernel's cap.
"""

from __future__ import annotations

from gsgcad.errors import InputError
from gsgcad.geometry.cap import cap
from gsgcad.geometry.fingers import fingers
from gsgcad.geometry.palm import palm, segments
from gsgcad.geometry.profile import palm_meridian
from gsgcad.geometry.ring import locating_pins, pin_radius, ring
from gsgcad.molds.features import block, bolt_holes, keys_on_plane, layout, solid_cylinder, union
from gsgcad.molds.stage import Piece, Stage, welded
from gsgcad.spec import GripperSpec


MIN_PIN = 0.8  # thinnest printable locating pin, mm (as stage 1's thinnest core)


def feasible(spec: GripperSpec) -> None:
    """Refuse (InputError naming the stage and the fields) a spec this stage cannot mold."""
    m, wall, rg = palm_meridian(spec, 2), spec.mold.wall, spec.cap.ring
    if rg.holes < 2:
        raise InputError(f"stage 3: the ring has {rg.holes} hole{'s' * (rg.holes != 1)}: the cap mold locates it on "
                         f"pins in its holes and needs two (cap.ring.holes >= 2)")
    if 2 * pin_radius(spec) < MIN_PIN:
        raise InputError(f"stage 3: cap.ring.hole_diameter ({rg.hole_diameter:g} mm) is too small for the ring's "
                         f"locating pins: a pin {2 * spec.mold.clearance:g} mm narrower (mold.clearance) is "
                         f"{2 * pin_radius(spec):.2g} mm, a printed pin needs {MIN_PIN} mm")
    outside = spec.palm.chamber_height - m.rim_wall.z_bottom
    if outside < wall + 0.5:
        raise InputError(f"stage 3: the rim wall is only {outside:.2f} mm tall outside: a {wall:g} mm guide "
                         f"round the palm (mold.wall) needs {wall + 0.5:g} mm; raise palm.chamber_height")


def stage3(spec: GripperSpec) -> Stage:
    feasible(spec)
    mold, seg = spec.mold, segments(spec)
    p, c = spec.palm, spec.cap
    D2, H = p.outer_diameter / 2, p.chamber_height
    top = H + c.thickness
    guide = mold.wall
    apex = p.dome_rise + p.wall_thickness / 2
    pin = (H - apex) / 2
    gripper = union([palm(spec), fingers(spec)])
    part = cap(spec)
    lay = layout(spec, D2)
    z_low, z_high = H - guide, top + mold.wall
    holes = bolt_holes(lay, z_low, z_high)
    rp = c.port_diameter / 2
    # the ring's locating pins: the kernel cap's pockets, reaching into the plate
    pins = locating_pins(spec, top + mold.wall / 2)
    plate = (block(lay, top, z_high) + solid_cylinder(rp, H - pin, top + mold.wall / 2, seg) + pins) - holes
    collar = block(lay, z_low, top) - solid_cylinder(D2, z_low - 1, top + 1, seg) - holes
    keys = keys_on_plane(spec, lay, top)
    collar = collar + union(k for k, _ in keys)
    plate = plate - union(s for _, s in keys)
    return Stage(number=3, casts="cap", material=c.material, part=part, cast=part,
                 inserts=(("gripper", gripper), ("ring", ring(spec))),
                 pieces=(Piece("plate", welded(plate), (0, 0, 1), 1), Piece("collar", welded(collar), (0, 0, -1), 2)),
                 vents=(), runner=None, up=-1, fill_level=H,
                 envelope=block(lay, z_low, z_high), through=holes, held=(("ring", "sideways"),))

