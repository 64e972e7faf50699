"""Checks run on every mold set; each failure raises GeometryError naming the stage and piece, a
passing stage returns what it measured (for the manifest and the tests). Lengths mm, volumes mm³.

- every piece and the cast are closed manifolds (as STL readers see them), each one body;
- nothing overlaps: piece with piece, piece with the cast, piece with an insert (<= OVERLAP mm³);
- the cavity that the pieces and inserts enclose below the fill level is the cast (part + sprue +
  vents): volume within 1 % and the two solids' symmetric difference within 1 % of the cast (read
  again with the mold grown by SEAL where a seam of no thickness joins the cavity to other voids);
- air cannot be trapped: every local high point of the part's upper surfaces (in the pour's
  up direction) lies in a vent or the runner, or at the fill level;
- demolding: in order, each piece slides along its pull past the pieces still in place and the
  inserts, and past the cast unless it is released by flexing the silicone (sweep.py);
- the mold wall between the part and the mold's outside (beyond its blocks and inserts, and in
  its bolt holes) is >= mold.wall;
- what no bolt clamps (stage 2's core, stage 3's ring) is held: moved HELD_STEP mm beyond the fit
  clearance along each axis (the ring: across the axis, and turned about it), it runs into the
  other pieces and inserts (the core: over at least a key's footprint each way).
"""

from __future__ import annotations

import numpy as np
from manifold3d import Manifold
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from gsgcad.errors import GeometryError
from gsgcad.geometry.checks import solid_facts
from gsgcad.molds.features import box, union
from gsgcad.molds.stage import Stage
from gsgcad.molds.sweep import blocking
from gsgcad.spec import GripperSpec

OVERLAP = 1e-3        # mm³: pieces that touch may share this much volume through round-off
CAVITY_TOL = 0.01     # relative
SWEEP_SPACING = 0.25  # mm between raster columns of the demolding test
SWEEP_TOL = 1e-3      # mm
WALL_TOL = 1e-3       # mm
FILL_INSET = 1e-3     # mm
HELD_STEP = 0.1       # mm beyond mold.clearance
SEAL = 1e-6           # mm: what the cavity check's second reading grows the closed mold by


def _fail(stage: Stage, what: str) -> None:
    raise GeometryError(f"stage {stage.number}: {what}")


def check_stage(spec: GripperSpec, stage: Stage) -> dict:
    """Run every check on one stage; returns its measured facts."""
    facts = {"cast": solid_facts(f"stage {stage.number} cast", stage.cast)}
    if facts["cast"]["bodies"] != 1:
        _fail(stage, f"the cast is {facts['cast']['bodies']} bodies, not one")
    for p in stage.pieces:
        f = solid_facts(f"stage {stage.number} {p.name}", p.solid)
        if f["bodies"] != 1:
            _fail(stage, f"piece {p.name} is {f['bodies']} bodies, not one")
        facts[p.name] = f
    mold = union([p.solid for p in stage.pieces] + [s for _, s in stage.inserts])
    _check_overlaps(stage, mold, mold + stage.cast)
    facts["cavity"] = _check_cavity(stage, mold)
    facts["air_traps"] = _check_air(stage, spec.mesh.chord_tolerance)
    facts["demolding"] = _check_demolding(stage)
    facts["min_wall_mm"] = _check_wall(spec, stage)
    facts["held"] = _check_held(spec, stage)
    return facts


def _check_overlaps(stage: Stage, mold: Manifold, with_cast: Manifold) -> None:
    """No two of the pieces, inserts and the cast share more than OVERLAP mm³. Fast path: the
    volumes add up to their union's (the pieces' and inserts' to `mold`'s, the mold's and the
    cast's to `with_cast`'s). Where they do not, every pair is intersected, and that decides: a
    union of solids that touch over large faces can come out short by a sliver along a face (0.75
    mm3 on 183 mm2, 4 um thick, seen on stage 2 with a 0.45 mm rim) where no two solids overlap."""
    solids = [(p.name, p.solid) for p in stage.pieces] + list(stage.inserts)
    spare = sum(s.volume() for _, s in solids) - mold.volume()
    if spare <= OVERLAP and mold.volume() + stage.cast.volume() - with_cast.volume() <= OVERLAP:
        return
    solids.append(("the cast", stage.cast))
    for i, (a, sa) in enumerate(solids):
        for b, sb in solids[i + 1:]:
            v = (sa ^ sb).volume()
            if v > OVERLAP:
                _fail(stage, f"{a} overlaps {b} by {v:.4f} mm3")


def _fill_box(stage: Stage, solids: list[Manifold]) -> Manifold:
    """A box round everything, cut FILL_INSET below the fill level (on the pour's up side): cut at the
    level itself, its face would lie in the mold's top face and the mouths would not separate."""
    lo = np.min([s.bounding_box()[:3] for s in solids], axis=0) - 2
    hi = np.max([s.bounding_box()[3:] for s in solids], axis=0) + 2
    if stage.up > 0:
        hi[2] = stage.fill_level - FILL_INSET
    else:
        lo[2] = stage.fill_level + FILL_INSET
    return box(*lo, *hi)


def _cast_void(closed: Manifold, cast: Manifold) -> Manifold:
    """The voids of the closed mold the cast is in (not the keys' clearance gaps, nor the air under
    the dome): every shell filled less the mold; a void's shell filled may hold an insert (the
    ring), which the voids leave out."""
    voids = union(b for b in closed.decompose() if b.volume() > 0) - closed
    return voids ^ union(b for b in voids.decompose() if b.volume() > OVERLAP and (b ^ cast).volume() > OVERLAP)


def _sealed(solid: Manifold) -> Manifold:
    """The solid with its copies moved SEAL along x, y and z: a slit between two of its faces
    thinner than SEAL / sqrt(3) is filled, whichever way it faces; it loses at most sqrt(3) SEAL of
    its voids' skin."""
    return union([solid] + [solid.translate(v) for v in SEAL * np.eye(3)])


def _cavity_facts(cavity: Manifold, cast: Manifold) -> dict:
    v_cast, v_cav = cast.volume(), cavity.volume()
    return {"cavity_mm3": v_cav, "cast_mm3": v_cast, "volume_error": (v_cav - v_cast) / v_cast,
            "mismatch_mm3": v_cav + v_cast - 2 * (cavity ^ cast).volume()}


def _is_cast(facts: dict) -> bool:
    return abs(facts["volume_error"]) <= CAVITY_TOL and facts["mismatch_mm3"] / facts["cast_mm3"] <= CAVITY_TOL


def _check_cavity(stage: Stage, mold: Manifold) -> dict:
    """The space the pieces and inserts enclose below the fill level, where the cast is, against the
    cast. Closing the mold at the fill level turns the cavity into a void: filling every shell of
    the closed mold and taking the mold away leaves the voids (a leak would leave none there).

    A piece cut along an insert's faceted face and united with it again can leave a seam of no
    thickness between them (under 1e-9 mm) where the cut retriangulated the facets; one that runs
    from the cavity's edge to the outside joins them (stage 2 of a 22 mm palm with four 5.8 mm
    fingers: a seam up the palm's outer face from two joints' bottom edges to the collar's top,
    a 39622 mm3 void for an 897 mm3 cast). So a cavity that is not the cast is read again on the
    closed mold grown by SEAL, which fills such seams and no opening a silicone could run through
    (the cavity then loses its skin, a few 1e-6 of its volume); the check fails if that reading is
    not the cast either."""
    fill = _fill_box(stage, [mold, stage.cast])
    lo, hi = np.array(fill.bounding_box()[:3]) - 1, np.array(fill.bounding_box()[3:]) + 1
    closed = mold + (box(*lo, *hi) - fill)
    cast = stage.cast ^ fill  # the cast below the box's face
    facts = _cavity_facts(_cast_void(closed, stage.cast), cast)
    if not _is_cast(facts):
        facts = _cavity_facts(_cast_void(_sealed(closed), stage.cast), cast)
    if not _is_cast(facts):
        f = facts
        _fail(stage, f"the cavity ({f['cavity_mm3']:.1f} mm3) is not the cast ({f['cast_mm3']:.1f} mm3): volume "
                     f"error {100 * f['volume_error']:.2f} %, shapes differ by {f['mismatch_mm3']:.1f} mm3")
    return facts


def _check_air(stage: Stage, tol: float) -> int:
    """High points of the part's upward-facing skin must be vented; returns how many there are."""
    mesh = stage.part.to_mesh()
    v = np.asarray(mesh.vert_properties, dtype=float)[:, :3]
    tri = np.asarray(mesh.tri_verts)
    h = stage.up * v[:, 2]
    n = np.cross(v[tri[:, 1]] - v[tri[:, 0]], v[tri[:, 2]] - v[tri[:, 0]])
    up_area = np.zeros(len(v))
    for k in range(3):
        np.add.at(up_area, tri[:, k], stage.up * n[:, 2])
    e = np.vstack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    flat = np.abs(h[e[:, 0]] - h[e[:, 1]]) <= 1e-9
    g = coo_matrix((np.ones(flat.sum()), (e[flat, 0], e[flat, 1])), shape=(len(v), len(v)))
    _, label = connected_components(g, directed=False)
    higher = np.zeros(len(v), dtype=bool)
    np.logical_or.at(higher, e[:, 0], h[e[:, 1]] > h[e[:, 0]] + 1e-9)
    np.logical_or.at(higher, e[:, 1], h[e[:, 0]] > h[e[:, 1]] + 1e-9)
    blocked = np.bincount(label, weights=higher, minlength=label.max() + 1) > 0
    facing_up = np.bincount(label, weights=up_area, minlength=label.max() + 1) > 0
    channels = [*stage.vents, *([stage.runner] if stage.runner else [])]
    fill = stage.up * stage.fill_level
    peaks = 0
    for plateau in np.flatnonzero(~blocked & facing_up):
        peaks += 1
        inside = label == plateau
        pts = v[inside]
        if np.all(stage.up * pts[:, 2] >= fill - 1e-6):
            continue
        faces = v[tri[inside[tri].all(axis=1)]]
        edges = v[e[inside[e].all(axis=1)]]
        if not any(_vented(c, pts, edges, faces, tol) for c in channels):
            p = pts[0]
            _fail(stage, f"air would be trapped at the part's high point ({p[0]:.2f}, {p[1]:.2f}, {p[2]:.2f}) mm: "
                         f"no vent there")
    return peaks


def _vented(c, pts: np.ndarray, edges: np.ndarray, faces: np.ndarray, tol: float) -> bool:
    """Does the channel c reach the plateau: a plateau vertex or edge within its radius, or its
    axis over a plateau face?"""
    p = np.array([c.x, c.y])
    if np.any(np.hypot(pts[:, 0] - c.x, pts[:, 1] - c.y) <= c.r + tol):
        return True
    if len(edges):
        a, d = edges[:, 0, :2], edges[:, 1, :2] - edges[:, 0, :2]
        u = np.clip(np.einsum("ij,ij->i", p - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300), 0, 1)
        if np.any(np.linalg.norm(a + u[:, None] * d - p, axis=1) <= c.r + tol):
            return True
    if len(faces) == 0:
        return False
    a, b, d = faces[:, 0, :2], faces[:, 1, :2], faces[:, 2, :2]
    cross = lambda u, w: u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]  # noqa: E731
    s1, s2, s3 = cross(b - a, p - a), cross(d - b, p - b), cross(a - d, p - d)
    return bool(np.any(((s1 >= 0) & (s2 >= 0) & (s3 >= 0)) | ((s1 <= 0) & (s2 <= 0) & (s3 <= 0))))


def _check_demolding(stage: Stage) -> list[dict]:
    order = sorted(stage.pieces, key=lambda p: p.order)
    out = []
    for i, p in enumerate(order):
        obstacles = [(q.name, q.solid) for q in order[i + 1:]] + list(stage.inserts)
        if p.release == "slide":
            obstacles.append(("the cast", stage.cast))
        depth = blocking(p.solid, p.pull, [s for _, s in obstacles], SWEEP_SPACING)
        for (name, _), d in zip(obstacles, depth):
            if d > SWEEP_TOL:
                _fail(stage, f"piece {p.name} cannot be pulled along {list(p.pull)}: it runs {d:.3f} mm into {name}")
        out.append({"piece": p.name, "clearance_mm": -max(depth, default=float("-inf"))})
    return out


def _check_wall(spec: GripperSpec, stage: Stage) -> float:
    """Distance from the part to the mold's outside: beyond its envelope and the inserts, and in
    its bolt holes."""
    hull = stage.envelope + union(s for _, s in stage.inserts)
    lo, hi = np.array(hull.bounding_box()[:3]) - 2, np.array(hull.bounding_box()[3:]) + 2
    outside = (box(*lo, *hi) - hull) + stage.through
    gap = stage.part.min_gap(outside, spec.mold.wall + 1)
    if gap < spec.mold.wall - WALL_TOL:
        _fail(stage, f"the mold wall is only {gap:.3f} mm thick somewhere (mold.wall {spec.mold.wall:g} mm)")
    return gap


AXES = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))


def _check_held(spec: GripperSpec, stage: Stage) -> dict:
    """Each held solid, moved clearance + HELD_STEP along each axis (a "sideways" one: along x and
    y, and turned about the axis by that much at half its radius), must run into the rest of the
    mold; returns, per solid, the smallest overlap volume any move made, mm³."""
    solids = [(p.name, p.solid) for p in stage.pieces] + list(stage.inserts)
    step = spec.mold.clearance + HELD_STEP
    out = {}
    for name, how in stage.held:
        solid = next(s for n, s in solids if n == name)
        # only the rest within reach of a move matters: trimmed once to the solid's box grown by
        # twice the step, each of the moves' booleans works on far fewer triangles
        lo, hi = np.array(solid.bounding_box()[:3]) - 2 * step, np.array(solid.bounding_box()[3:]) + 2 * step
        rest = union(s for n, s in solids if n != name) ^ box(*lo, *hi)
        moves = [(f"along {list(d)}", solid.translate([step * c for c in d]))
                 for d in (AXES if how == "all" else AXES[:4])]
        if how == "sideways":
            b = solid.bounding_box()
            turn = np.degrees(step / (0.25 * max(b[3] - b[0], b[4] - b[1])))
            moves += [(f"turned {sign * turn:.2f} deg about the axis", solid.rotate([0.0, 0.0, sign * turn]))
                      for sign in (1, -1)]
        # a solid held every way (the core) must bear on the mold over at least a key's footprint
        # each way, not on slivers: the core's lobes alone rest on the shell along 0.04 mm ledges
        # beside the fingers (0.6-1.5 mm3 moved down 0.3 mm on the templates, 33-129 with its roof);
        # a sideways one (the ring on its pins) just must not move freely
        need = step * spec.mold.key_diameter ** 2 if how == "all" else OVERLAP
        worst = float("inf")
        for what, moved in moves:
            v = (moved ^ rest).volume()
            if v <= need:
                moved_by = f"moved {step:g} mm {what}" if what.startswith("along") else what
                _fail(stage, f"{name} is not held in place: {moved_by} it runs only {v:.2g} mm3 into the "
                             f"mold (needs {need:.2g})")
            worst = min(worst, v)
        out[name] = worst
    return out
