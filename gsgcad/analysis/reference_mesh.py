"""Structured bi-quadratic (quad9) mesh of the palm's (r, z) section for the reference FE model.

Two blocks share the section of `gsgcad.geometry.palm.palm_outline`: the dome, between the two skins
concentric with the mid-surface sphere (the same construction as the solid's `_skin`), from the
apex to its end face on the rim wall's inner face r = a; and the rim wall, r in [a, D/2], from the
wall's bottom up to the cap's underside. The wall's rows across the dome's end face are the dome's
own through-thickness nodes, so the blocks are conforming. Quad9 elements: quadratic displacement
keeps a thin dome free of the shear locking that bilinear quads show in bending. Lengths mm.

felupe's axisymmetric fields take the first coordinate as axial and the second as radial, so the
mesh's points are (z, r) and a displacement's components are (u_z, u_r): see AXIAL and RADIAL.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from felupe import Mesh

from gsgcad.geometry.profile import palm_meridian
from gsgcad.spec import GripperSpec

# Meridional element length over through-thickness element size: quad9 elements stay accurate in
# bending up to about this aspect ratio, and it keeps the meridian fine enough for the contact patch.
ASPECT = 1.5
AXIAL, RADIAL = 0, 1


@dataclass(frozen=True)
class PalmMesh:
    """The mesh and the point sets the loads and supports act on (indices into `mesh.points`).

    `upper`/`lower`: dome skins from apex to rim (chamber side / object side); `chamber_wall`: the
    rim wall's inner face from the dome up to the cap; `clamped`: points held in both directions;
    `pinned`: points held axially only; `axis`: points on r = 0; `apex`: mid-surface apex point;
    `rim`: a line of points across the rim block (the wall's bottom face, inner to outer; the dome's
    end face, lower to upper, when the dome is meshed alone), whose turn is the rim's rotation;
    `thickness`: dome wall, mm."""

    mesh: Mesh
    upper: np.ndarray
    lower: np.ndarray
    chamber_wall: np.ndarray
    clamped: np.ndarray
    pinned: np.ndarray
    axis: np.ndarray
    apex: int
    rim: np.ndarray
    thickness: float
    resolution: int


def _quad9_cells(index: np.ndarray) -> np.ndarray:
    """Quad9 cells (VTK order) of a grid of point indices shaped (2m+1, 2n+1); the grid's first axis
    and second axis must be right-handed in the mesh's (z, r) so the cells are counter-clockwise."""
    m, n = (index.shape[0] - 1) // 2, (index.shape[1] - 1) // 2
    i, j = np.meshgrid(2 * np.arange(m), 2 * np.arange(n), indexing="ij")
    i, j = i.ravel(), j.ravel()
    order = [(0, 0), (2, 0), (2, 2), (0, 2), (1, 0), (2, 1), (1, 2), (0, 1), (1, 1)]
    return np.column_stack([index[i + di, j + dj] for di, dj in order])


Rim = Literal["wall", "clamped", "roller"]


def _ends(length: float, n: int, grading: float = 1.0, at: str = "start", zone: float = 0.0) -> np.ndarray:
    """Ends of the elements of a line of `length` mm: `n` equal ones, or with `grading` > 1 the
    first `zone` mm from `at` ("start", "end" or "both") graded radically (the k-th of m ends at
    zone (k/m)^grading, m such that the zone's outermost element keeps the size length/n): its
    smallest element shrinks as size^grading when the mesh is refined."""
    if grading == 1.0:
        return np.linspace(0.0, length, n + 1)
    size = length / n
    if at == "end":
        return length - _ends(length, n, grading, "start", zone)[::-1]
    half = length / 2 if at == "both" else length
    zone = min(zone, half)
    m = max(1, math.ceil(grading * zone / size - 1e-9))
    rest = half - zone
    k = math.ceil(rest / size - 1e-9) if rest > 1e-9 * half else 0
    ends = np.concatenate([zone * (np.arange(m + 1) / m) ** grading, zone + np.linspace(0.0, rest, k + 1)[1:]])
    return np.concatenate([ends, length - ends[-2::-1]]) if at == "both" else ends


def _quadratic(ends: np.ndarray) -> np.ndarray:
    """Quad9 node coordinates along a line of elements: the ends and their midpoints."""
    return np.append(np.column_stack([ends[:-1], (ends[:-1] + ends[1:]) / 2]).ravel(), ends[-1])


def palm_mesh(spec: GripperSpec, resolution: int = 2, rim: Rim = "wall", grading: float = 1.0) -> PalmMesh:
    """Mesh of the palm section with `resolution` quad9 elements through the dome's thickness (>= 1);
    every other element size follows from it, so one number refines the whole mesh.

    `grading` > 1 grades the mesh radically towards the re-entrant corner where the dome's chamber-
    side skin meets the rim wall (stresses there are singular, which slows uniform refinement):
    within a wall thickness of it along the meridian and up the wall, across the wall, and towards
    both skins through the thickness (`_ends`), the last two blending into equal layers a wall
    thickness away from the corner.

    `rim`: "wall" meshes the rim wall too and clamps its top (the gripper: bonded to the cap);
    "clamped" and "roller" mesh the dome alone, ending in the section normal to its mid-surface at
    the rim (as a shell's edge), that end face clamped, or its mid-surface rim point held axially
    only (free to slide and rotate): the textbook caps of DESIGN.md §4."""
    if resolution < 1:
        raise ValueError("resolution must be >= 1")
    m = palm_meridian(spec, 2)
    R, zc, a, t = m.sphere_radius, m.center_z, m.base_radius, spec.palm.wall_thickness
    w = m.rim_wall
    h = t / resolution                      # through-thickness element size
    hs = ASPECT * h                         # along the meridian and the wall
    n_s = max(2, math.ceil(R * m.rim_angle / hs))
    n_t = resolution
    # Dome grid (2 n_s + 1) x (2 n_t + 1): xi apex -> rim, eta lower -> upper skin. Each skin is the
    # sphere of radius R + eta about the mid-surface centre. In the palm each is swept to its own end
    # angle so that the last column lies on r = a, the wall's inner face; the dome alone ends, as a
    # shell's edge does, in the section normal to its mid-surface at the rim, every skin swept to
    # the mid-surface's end angle. (Cut on r = a, the clamped section is 1/cos(phi_rim) times as
    # tall and leans 62 degrees off the normal on the paper palm: its clamped dome opened at
    # 6.93 kPa against 6.17 cut normal, 12 % more, which is the junction's geometry, not the dome's.)
    length = R * m.rim_angle
    xi = _quadratic(_ends(length, n_s, grading, "end", t) / length)[:, None]
    eta = _quadratic(_ends(t, n_t, grading, "both", t / 2))
    n_s, n_t = (len(xi) - 1) // 2, (len(eta) - 1) // 2
    # The through-thickness grading blends into equal layers within a wall thickness of the corner:
    # graded along the whole meridian it would leave slivers under both skins, which slowed the
    # opening pressure's convergence (order 1.3 against 1.8 blended, grading 3 over 4, 2, 1).
    near = np.clip(1 - length * (1 - xi) / t, 0.0, 1.0)
    even = _quadratic(np.linspace(0.0, t, n_t + 1))
    rad = R - t / 2 + even + near * (eta - even)
    phi = xi * np.arcsin(a / (rad if rim == "wall" else R))
    dome = np.stack([rad * np.sin(phi), zc + rad * np.cos(phi)], axis=-1)
    if rim == "wall":
        dome[-1, :, 0] = a
    z_join = dome[-1, :, 1]                 # the dome's end face on the wall, bottom to top
    # Wall grid: radial columns a -> D/2; rows: the dome's end-face nodes, then up to the cap.
    n_w = max(resolution, math.ceil((w.r_out - w.r_in) / hs))
    n_z = max(1, math.ceil((w.z_top - z_join[-1]) / hs))
    r_w = w.r_in + _quadratic(_ends(w.r_out - w.r_in, n_w, grading, "start", t))
    z_w = np.concatenate([z_join, z_join[-1] + _quadratic(_ends(w.z_top - z_join[-1], n_z, grading, "start", t))[1:]])
    wall = np.stack(np.meshgrid(r_w, z_w, indexing="ij"), axis=-1)
    # likewise across the wall: graded near the corner, equal columns a wall thickness above it
    near = np.clip(1 - (z_w - z_join[-1]) / t, 0.0, 1.0)[None, :]
    even = w.r_in + _quadratic(np.linspace(0.0, w.r_out - w.r_in, (len(r_w) - 1) // 2 + 1))
    wall[:, :, 0] = even[:, None] + near * (r_w - even)[:, None]

    nd = dome.shape[0] * dome.shape[1]
    dome_idx = np.arange(nd).reshape(dome.shape[:2])
    wall_idx = np.full(wall.shape[:2], -1)
    wall_idx[0, : len(z_join)] = dome_idx[-1]      # shared end-face nodes
    own = wall_idx < 0
    wall_idx[own] = nd + np.arange(own.sum())
    none = np.array([], dtype=int)
    # Both grids run (towards +r, towards +z): transposed, they are right-handed in (z, r).
    if rim == "wall":
        points = np.vstack([dome.reshape(-1, 2), wall[own]])
        cells = np.vstack([_quad9_cells(dome_idx.T), _quad9_cells(wall_idx.T)])
        chamber_wall, clamped, pinned = wall_idx[0, len(z_join) - 1:].copy(), wall_idx[:, -1].copy(), none
        rim_line = wall_idx[:, 0].copy()
    else:
        rim_line = dome_idx[-1].copy()
        points, cells, chamber_wall = dome.reshape(-1, 2), _quad9_cells(dome_idx.T), none
        clamped, pinned = (dome_idx[-1].copy(), none) if rim == "clamped" else (none, dome_idx[-1, [n_t]])
    return PalmMesh(
        mesh=Mesh(np.ascontiguousarray(points[:, ::-1]), cells, "quad9"),    # (r, z) -> (z, r)
        upper=dome_idx[:, -1].copy(),
        lower=dome_idx[:, 0].copy(),
        chamber_wall=chamber_wall,
        clamped=clamped,
        pinned=pinned,
        axis=dome_idx[0].copy(),
        apex=int(dome_idx[0, n_t]),
        rim=rim_line,
        thickness=t,
        resolution=resolution,
    )
