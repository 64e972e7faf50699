"""The palm meridian: the one source of every palm, joint and finger-root dimension.

Frame: z is the gripper axis, pointing from the palm towards the cap; z = 0 is the plane of the dome's
rim on its mid-surface; r is the distance from the axis. As molded (closed), the dome bulges up into
the chamber: apex mid-surface at z = dome_rise. Below the palm hang the joints and then the fingers,
which curl inwards until their tips meet on the axis. The solids (palm.py, fingers.py, cap.py) and the
mechanics (analysis) both read these numbers; nothing here is recomputed elsewhere. All lengths mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gsgcad.spec import GripperSpec


@dataclass(frozen=True)
class Box:
    """An axisymmetric rectangle in the (r, z) half-plane, mm."""

    r_in: float
    r_out: float
    z_bottom: float
    z_top: float


@dataclass(frozen=True)
class PalmMeridian:
    """Mid-surface of the dome from apex (index 0) to rim, with its wall thickness, plus the sites
    of the rim wall, the joints, the cap and the finger roots.

    `r`, `z`, `thickness` are arrays of the same length (stations), mm. `sphere_radius` and
    `center_z` describe the mid-surface sphere (centre on the axis). `rim_angle` is the mid-surface
    slope at the rim, rad (0 = flat)."""

    r: np.ndarray
    z: np.ndarray
    thickness: np.ndarray
    sphere_radius: float
    center_z: float
    rim_angle: float
    rim_wall: Box
    joint: Box
    cap: Box
    chamber_top: float
    finger_root: tuple[float, float]

    @property
    def base_radius(self) -> float:
        return float(self.r[-1])

    @property
    def rise(self) -> float:
        return float(self.z[0] - self.z[-1])

    @property
    def fused_angle(self) -> float:
        """Mid-surface angle (rad) where the dome's chamber-side skin, of radius R + t/2, meets the
        rim wall's inner face r = a: from there to the rim the dome is fused into the wall."""
        t = float(self.thickness[-1])
        return math.asin(self.base_radius / (self.sphere_radius + t / 2))

    def dome_point(self, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mid-surface (r, z) at angles phi (rad) from the apex, mm."""
        return self.sphere_radius * np.sin(phi), self.center_z + self.sphere_radius * np.cos(phi)


def palm_meridian(spec: GripperSpec, stations: int = 33) -> PalmMeridian:
    """The palm's meridian sampled at `stations` points equally spaced in arc length (>= 2)."""
    if stations < 2:
        raise ValueError("stations must be >= 2")
    p = spec.palm
    a, H, t = p.base_radius, p.dome_rise, p.wall_thickness
    R = p.sphere_radius
    zc = H - R
    phi_rim = math.asin(a / R)
    phi = np.linspace(0.0, phi_rim, stations)
    r = R * np.sin(phi)
    z = zc + R * np.cos(phi)
    r[-1], z[-1] = a, 0.0  # exact rim, not a rounded sine
    # The rim wall's bottom is where the dome's outer (lower) skin meets its inner face r = a, so the
    # dome runs into solid wall and the palm's underside has no step.
    z_wall_bottom = zc + math.sqrt((R - t / 2) ** 2 - a * a)
    D2 = p.outer_diameter / 2
    rim_wall = Box(a, D2, z_wall_bottom, p.chamber_height)
    j = spec.joint
    joint = Box(D2 - j.thickness, D2, z_wall_bottom - j.length, z_wall_bottom)
    cap = Box(0.0, D2, p.chamber_height, p.chamber_height + spec.cap.thickness)
    root = (D2 - spec.fingers.root_thickness / 2, joint.z_bottom)
    return PalmMeridian(
        r=r, z=z, thickness=np.full(stations, t), sphere_radius=R, center_z=zc, rim_angle=phi_rim,
        rim_wall=rim_wall, joint=joint, cap=cap, chamber_top=p.chamber_height, finger_root=root,
    )


@dataclass(frozen=True)
class FingerCentreline:
    """A finger's centreline in its own (r, z) plane, root first, and its thickness along it, mm.

    The finger leaves the joint straight down for `straight` mm, then curls towards the axis on a
    circular arc of radius `curl_radius` through the spec's curl angle, ending on the axis."""

    s: np.ndarray          # arc length from the root, mm
    r: np.ndarray
    z: np.ndarray
    angle: np.ndarray      # direction of the centreline from straight down, rad (towards the axis > 0)
    thickness: np.ndarray
    straight: float
    curl_radius: float


def finger_centreline(spec: GripperSpec, chord_tolerance: float | None = None) -> FingerCentreline:
    """Sampled finger centreline; arc sampled so the inner skin deviates <= chord_tolerance (mm)."""
    f = spec.fingers
    tol = spec.mesh.chord_tolerance if chord_tolerance is None else chord_tolerance
    r0, z0 = palm_meridian(spec, 2).finger_root
    theta = math.radians(f.curl_deg)
    rho = r0 / (1 - math.cos(theta))
    straight = max(f.length - theta * rho, 0.0)
    inner = max(rho - f.root_thickness / 2, tol)
    n_arc = arc_segments(inner, tol, theta)
    psi = np.linspace(0.0, theta, n_arc + 1)
    s = np.concatenate([[0.0], straight + rho * psi]) if straight > 0 else rho * psi
    ang = np.concatenate([[0.0], psi]) if straight > 0 else psi
    r = r0 - rho * (1 - np.cos(ang))
    z = z0 - np.minimum(s, straight) - rho * np.sin(ang)
    r[-1] = 0.0
    frac = s / s[-1]
    thick = f.root_thickness + (f.tip_thickness - f.root_thickness) * frac
    return FingerCentreline(s=s, r=r, z=z, angle=ang, thickness=thick, straight=straight, curl_radius=rho)


def arc_segments(radius: float, chord_tolerance: float, angle: float = 2 * math.pi) -> int:
    """Segments for an arc of `radius` (mm) through `angle` (rad) with sagitta <= chord_tolerance."""
    if chord_tolerance >= radius:
        return max(3, math.ceil(angle / (2 * math.pi) * 3))
    step = 2 * math.acos(1 - chord_tolerance / radius)
    return max(1, math.ceil(angle / step))
