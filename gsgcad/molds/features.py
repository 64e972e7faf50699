"""Mold features shared by the three stages, as solids in the gripper frame (mm): the mold block and
its layout rings, hemispherical registration keys and their sockets, clamp-bolt holes, and the pour
channels (a ring runner round the part, a radial gate and a vertical runner; vertical vents).

Layout of every stage, outwards from the axis: the cast features end at radius `features`; the keys
sit `mold.wall` beyond them; the clamp bolts `mold.wall / 2` beyond the keys; the block's edge
`mold.wall` beyond the bolts. Bolts are M3 (3.4 mm clearance holes), a choice: the spec names none.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from manifold3d import Manifold, OpType

from gsgcad.geometry.primitives import cylinder, revolve
from gsgcad.geometry.profile import PalmMeridian, arc_segments, palm_meridian
from gsgcad.spec import GripperSpec

BOLT_HOLE = 3.4          # M3 clearance hole, mm
RUNNER_GAP = 1.0         # mold material between the ring runner and the vertical runner, mm
KEY_AZIMUTHS = (60.0, 120.0, 240.0, 300.0)  # deg: clear of the runner (0 deg) and the bolts (diagonals)
BOLT_AZIMUTHS = (45.0, 135.0, 225.0, 315.0)
KEY_SEGMENTS = 16   # around a 3 mm key: 0.03 mm chord error
# odd, so no vertex of a channel on the axis lies in a plane where fingers meet
CHANNEL_SEGMENTS = 25


@dataclass(frozen=True)
class Layout:
    """Radii of one stage's layout rings, mm (see the module docstring)."""

    features: float
    keys: float
    bolts: float
    half_width: float


def layout(spec: GripperSpec, features: float) -> Layout:
    m = spec.mold
    keys = features + m.wall + m.key_diameter / 2
    bolts = keys + m.key_diameter / 2 + m.wall / 2 + BOLT_HOLE / 2
    return Layout(features, keys, bolts, bolts + BOLT_HOLE / 2 + m.wall)


def cut_meridian(spec: GripperSpec) -> PalmMeridian:
    """The palm meridian the pieces are cut along where they part inside the dome (its
    mid-surface): stations enough that its chords stay within an eighth of the wall of the true
    mid-surface, so the cut runs inside the silicone. A cut needs no more: its facets lie in the
    cast, so no piece keeps them, but every boolean through the zones cut along it works on them
    (65 stations: the same pieces, the checked gsg_paper set 2.43 s instead of 2.01 s)."""
    p = spec.palm
    n = arc_segments(p.sphere_radius, p.wall_thickness / 8, math.asin(p.base_radius / p.sphere_radius))
    return palm_meridian(spec, max(n, 2) + 1)


def union(solids) -> Manifold:
    """Union of any number of solids (the empty solid for none)."""
    solids = list(solids)
    return Manifold.batch_boolean(solids, OpType.Add) if solids else Manifold()


def box(x0: float, y0: float, z0: float, x1: float, y1: float, z1: float) -> Manifold:
    return Manifold.cube([x1 - x0, y1 - y0, z1 - z0]).translate([x0, y0, z0])


def block(lay: Layout, z0: float, z1: float) -> Manifold:
    """The square mold block of a stage, centred on the axis, from z0 to z1."""
    b = lay.half_width
    return box(-b, -b, z0, b, b, z1)


def slab(z0: float, z1: float, half: float = 1e3) -> Manifold:
    """Everything between two heights (a box far wider than any mold)."""
    return box(-half, -half, z0, half, half, z1)


def solid_cylinder(radius: float, z0: float, z1: float, segments: int) -> Manifold:
    """Solid of revolution r <= radius: same facets as every revolved part with `segments`."""
    return revolve(np.array([[0.0, z0], [radius, z0], [radius, z1], [0.0, z1]]), segments)


def polar(radius: float, azimuth_deg: float) -> tuple[float, float]:
    a = math.radians(azimuth_deg)
    return radius * math.cos(a), radius * math.sin(a)


def key_pair(spec: GripperSpec, centre, normal) -> tuple[Manifold, Manifold]:
    """A hemispherical key of `mold.key_diameter` standing on a flat mating face at `centre`, bulging
    along the unit axis `normal`, and its socket (radius + `mold.clearance`) for the facing piece.
    The sphere's centre sits 3 % of its radius inside the key's own piece, so no ring of its
    vertices lies in the mating plane (coplanar edges break float32 STL output)."""
    r = spec.mold.key_diameter / 2
    n = np.asarray(normal, dtype=float)
    c = np.asarray(centre, dtype=float) - 0.03 * r * n
    cap = slab(0.0, 10 * r, 10 * r)  # z >= 0, turned to face along n
    turn = np.hstack([turn_to_z(n).T, np.zeros((3, 1))]).tolist()  # +z to n
    key = (Manifold.sphere(r, KEY_SEGMENTS) ^ cap).transform(turn).translate(c)
    return key, Manifold.sphere(r + spec.mold.clearance, KEY_SEGMENTS).translate(c)


def turn_to_z(direction) -> np.ndarray:
    """3x3 rotation taking the vector `direction` to +z."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    v, c = np.cross(d, [0.0, 0.0, 1.0]), float(d[2])
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k / (1 + c)


def keys_on_plane(spec: GripperSpec, lay: Layout, z: float, up_into_upper: bool = True,
                  azimuths=KEY_AZIMUTHS) -> list[tuple[Manifold, Manifold]]:
    """Keys on the horizontal mating plane z, on the key ring; bulging up into the upper piece."""
    n = (0, 0, 1) if up_into_upper else (0, 0, -1)
    return [key_pair(spec, (*polar(lay.keys, a), z), n) for a in azimuths]


def bolt_holes(lay: Layout, z0: float, z1: float) -> Manifold:
    """Vertical clamp-bolt holes through the whole stack, on the bolt ring's diagonals."""
    holes = [cylinder(BOLT_HOLE / 2, z0 - 1, z1 + 1, 24).translate([*polar(lay.bolts, a), 0])
             for a in BOLT_AZIMUTHS]
    return union(holes)


@dataclass(frozen=True)
class Channel:
    """A vertical pour channel (vent or runner) of radius r at (x, y) from z0 to z1, mm."""

    x: float
    y: float
    r: float
    z0: float
    z1: float

    def solid(self, beyond: int = 0) -> Manifold:
        """The channel; with `beyond` = +1 (-1) run on 1 mm past its top (bottom), to cut it
        through a mold face without the coplanar faces that break STL output."""
        z0, z1 = self.z0 - (beyond < 0), self.z1 + (beyond > 0)
        return cylinder(self.r, z0, z1, CHANNEL_SEGMENTS).translate([self.x, self.y, 0])


def gate_size(spec: GripperSpec, height_limit: float) -> float:
    """Section of the ring runner and the gate, mm: half the sprue, within the space it runs in."""
    return max(spec.mold.vent_diameter, min(spec.mold.sprue_diameter / 2, height_limit, spec.fingers.width))


def runner_radius(spec: GripperSpec, gate: float) -> float:
    """Radius at which the vertical runner stands, outside a ring runner `gate` mm wide, mm."""
    return spec.palm.outer_diameter / 2 + gate + RUNNER_GAP + spec.mold.sprue_diameter / 2


def ring_runner(spec: GripperSpec, segments: int, r_in: float, gate: float, z0: float, z1: float) -> Manifold:
    """A ring channel round the palm from radius r_in to `gate` mm outside the palm, z0 to z1."""
    r_out = spec.palm.outer_diameter / 2 + gate
    return revolve(np.array([[r_in, z0], [r_out, z0], [r_out, z1], [r_in, z1]]), segments)


def radial_gate(spec: GripperSpec, gate: float, z0: float) -> Manifold:
    """The gate from inside the ring runner out to the vertical runner, at azimuth 0, z0 to z0 + gate."""
    D2 = spec.palm.outer_diameter / 2
    return box(D2 + gate / 2, -gate / 2, z0, runner_radius(spec, gate), gate / 2, z0 + gate)
