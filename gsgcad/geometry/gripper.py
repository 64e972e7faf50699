"""The assembled gripper: every part of a spec as solids, in the gripper frame (profile.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from manifold3d import Manifold, OpType

from gsgcad.geometry.cap import cap, cap_flange
from gsgcad.geometry.fingers import finger_outline, fingers
from gsgcad.geometry.palm import (finger_azimuths, finger_wedge, into_wall, joint_box, outer_cylinder, palm,
                                  palm_outline, reaches_under_dome, segments, under_dome)
from gsgcad.geometry.primitives import radial_strip, revolve, union_section
from gsgcad.geometry.profile import palm_meridian
from gsgcad.geometry.ring import ring, ring_seat
from gsgcad.spec import GripperSpec

PART_NAMES = ("palm", "fingers", "cap", "ring", "gripper")


@dataclass(frozen=True)
class Parts:
    """Solids of one spec. `gripper` is every silicone part joined (palm, fingers, cap)."""

    palm: Manifold
    fingers: Manifold
    cap: Manifold
    ring: Manifold
    gripper: Manifold

    def items(self):
        return [(n, getattr(self, n)) for n in PART_NAMES]


# Edges shorter than this (mm) are collapsed: far below the chord tolerance, above what an STL's
# float32 coordinates resolve on a gripper-sized part, so no two vertices merge when it is read back.
WELD = 1e-5


def build_parts(spec: GripperSpec) -> Parts:
    solids = {"palm": palm(spec), "fingers": fingers(spec), "cap": cap(spec), "ring": ring(spec),
              "gripper": joined(spec)}
    return Parts(**{k: m.simplify(WELD) for k, m in solids.items()})


def joined(spec: GripperSpec) -> Manifold:
    """Palm, joints, fingers and cap as one body, the same point set as their union. Built so no two
    pieces merely touch: each joint and its finger are one outline, the joints reach up into the rim
    wall and the wall up into the cap, and every piece reaches past the outer cylinder, which trims
    them all at once. Pieces that only touch along a plane join with pinched seams, which an STL
    reader turns into a non-manifold mesh."""
    m = palm_meridian(spec, 2)
    w, j, c = m.rim_wall, m.joint, m.cap
    wide = w.r_out + 1.0
    into_cap = (c.z_top - c.z_bottom - spec.cap.ring.thickness) / 2  # stays below the ring seat
    shell = revolve(palm_outline(spec, r_out=wide, z_top=w.z_top + into_cap), segments(spec))
    half = into_wall(spec)
    wall_reach = np.array([[max(w.r_in, j.r_in), j.z_top], [wide, j.z_top], [wide, half], [max(w.r_in, j.r_in), half]])
    finger = finger_outline(spec)
    z0, z1 = finger[:, 1].min() - 1.0, c.z_top + 1.0
    if reaches_under_dome(spec):
        # the joint reaches up under the dome (palm.joints): one tall box, trimmed to below the
        # dome's mid-surface inside the rim wall's mid-radius and to half the wall's height beyond
        # it, holds the joint, its reach up to the dome and its reach into the wall
        tall = np.array([[j.r_in, j.z_bottom], [wide, j.z_bottom], [wide, w.z_top], [j.r_in, w.z_top]])
        hinge_and_finger = union_section([finger, tall])
        keep = under_dome(spec, z0 - 1, wide + 1.0, half)
    else:
        hinge_and_finger = union_section([finger, joint_box(spec), wall_reach])
        keep = None
    strips = [radial_strip(hinge_and_finger, spec.fingers.width, a) ^ finger_wedge(spec, a, z0, z1)
              for a in finger_azimuths(spec)]
    if keep is not None:
        strips = [s ^ keep for s in strips]
    body = Manifold.batch_boolean([shell, cap_flange(spec, r_out=wide)] + strips, OpType.Add)
    return (body ^ outer_cylinder(spec, z0, z1)) - ring_seat(spec)


def part_materials(spec: GripperSpec) -> dict[str, str]:
    """Material of each single-material part (the gripper joins several)."""
    return {"palm": spec.palm.material, "fingers": spec.fingers.material, "cap": spec.cap.material,
            "ring": spec.cap.ring.material}
