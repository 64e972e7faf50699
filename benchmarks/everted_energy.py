"""Accuracy study (issue 4): where the shell's everted palm is stiffer than felupe's. Both palm-centre
paths near the open state, at the same apex travel d: felupe's strain energy by region from its
displacements (the isochoric Yeoh energy of F at each quadrature point, the volumetric one at each
cell's mean volume ratio, the u-p-J variation's), the shell's from its strains, and the rates
dE/dd of each region, whose sum is the path's force. Regions: the dome inside r = 12 mm, the rest
of the dome, the rim block (felupe: the wall below the dome's end face; the shell: the link and
the block element) and the rim wall above it.

Run:  .venv/bin/python benchmarks/everted_energy.py [--case gsg_paper] [--reference 4] [--shell 64]
(felupe's path: ~25 s at 4 quad9 elements through the wall on one core).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from gsgcad.analysis import reference
from gsgcad.analysis.bench import REFERENCE_INDENTER_MM, hard_cases
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.analysis.reference_material import hyperelastic
from gsgcad.analysis.reference_mesh import AXIAL, RADIAL, palm_mesh
from gsgcad.analysis.reference_model import palm_model
from gsgcad.geometry.profile import palm_meridian
from gsgcad.materials import material
from gsgcad.mechanics.shell import trace_shell
from gsgcad.mechanics.shell_element import strains
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
REGIONS = ("dome r<12", "dome rest", "block", "wall")
INNER = 12.0  # mm


def felupe_states(spec, resolution: int):
    """felupe's palm-centre path and the displacement field at each of its samples (the path's own
    `_values` calls, wrapped), with a function giving the strain energy by region of a state."""
    law = hyperelastic(material(spec.palm.material))
    pm = palm_mesh(spec, resolution)
    model = palm_model(pm, law, REFERENCE_INDENTER_MM)
    snaps, values = [], reference._values

    def keep(field):
        snaps.append(np.array(field[0].values, copy=True))
        return values(field)

    reference._values = keep
    try:
        path = reference.palm_centre_path(model, REFERENCE_INDENTER_MM, 2.5 * spec.palm.dome_rise)
    finally:
        reference._values = values
    pts, cells = model.field.region.mesh.points, model.field.region.mesh.cells
    cz, cr = pts[cells[:, :4], AXIAL].mean(1), pts[cells[:, :4], RADIAL].mean(1)
    a, z_top = palm_meridian(spec, 2).base_radius, pts[pm.upper[-1], AXIAL]
    region = np.where(cr < a - 1e-9, np.where(cr < INNER, 0, 1), np.where(cz <= z_top + 1e-9, 2, 3))

    def energy(snap):
        model.field[0].values[:] = snap
        F = model.field.extract()[0]
        J = np.linalg.det(F.transpose(2, 3, 0, 1))
        x = J ** (-2 / 3) * np.einsum("kixy,kixy->xy", F, F) - 3
        dV = model.field.region.dV * 2 * np.pi * model.field[0].radius
        j_cell = (J * dV).sum(0) / dV.sum(0)
        e = ((law.C10 * x + law.C20 * x**2 + law.C30 * x**3) * dV).sum(0) + 0.5 * law.bulk * (j_cell - 1) ** 2 * dV.sum(0)
        return np.array([e[region == k].sum() for k in range(4)])

    return path, [-s[pm.apex, AXIAL] for s in snaps], snaps, energy


def shell_states(spec, elements: int):
    """The shell's palm-centre path, a function giving its state at travel d past the opening
    force (linear between samples), and the strain energy by region of a state."""
    traced = trace_shell(shell_case(spec, elements, "point"))
    path, model = traced.result.followed, traced.model
    mesh = model.mesh
    area = 2 * np.pi * mesh.rmid * mesh.length
    group = np.full(mesh.t.size, 3)
    group[:elements] = np.where(mesh.rmid[:elements] < INNER, 0, 1)
    group[elements:elements + 2] = 2
    d = -path.control
    top = int(np.argmax(path.lam))

    def at(x):
        for i in range(top, len(d) - 1):
            if (d[i] - x) * (d[i + 1] - x) <= 0 and d[i + 1] != d[i]:
                w = (x - d[i]) / (d[i + 1] - d[i])
                return (1 - w) * path.states[i] + w * path.states[i + 1], path.lam[i] + w * (path.lam[i + 1] - path.lam[i])
        return None, None

    def energy(u):
        e, _, _ = strains(mesh, model.full(u), 0, 1.0, 0.0)
        total = np.zeros(e.shape[0])
        for s, w in zip(*np.polynomial.legendre.leggauss(10)):  # W(e) = integral of sig(s e).e ds
            sig, _ = mesh.stress(e * (0.5 * s + 0.5))
            total += 0.5 * w * np.einsum("ei,ei->e", sig, e) * area
        return np.array([total[group == k].sum() for k in range(4)])

    return at, energy


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="gsg_paper")
    ap.add_argument("--reference", type=int, default=4, help="felupe's quad9 elements through the wall")
    ap.add_argument("--shell", type=int, default=64, help="the shell's dome elements")
    ap.add_argument("--from-fraction", type=float, default=0.9, help="rows from this fraction of felupe's last travel")
    args = ap.parse_args()
    base = load_spec(ROOT / "templates" / "gsg_paper.yaml")
    cases = hard_cases(base) | {t: load_spec(ROOT / "templates" / f"{t}.yaml") for t in ("berry_small", "large_50")}
    spec = cases[args.case]
    path, d_ref, snaps, ref_energy = felupe_states(spec, args.reference)
    at, shell_energy = shell_states(spec, args.shell)
    rows = []
    for d, snap in zip(d_ref, snaps):
        u, force = at(d)
        if d >= args.from_fraction * max(d_ref) and u is not None:
            rows.append((d, force, ref_energy(snap), shell_energy(u)))
    pd, pf = np.asarray(path["d_mm"]), np.asarray(path["F_N"])
    late = pd > 0.5 * pd.max()
    print(f"{args.case}: felupe at {args.reference} through the wall against the shell at {args.shell}; "
          f"dE/dd by region (N), felupe / shell, and the paths' forces")
    print(f"{'d mm':>7}" + "".join(f"{r:>20}" for r in REGIONS) + f"{'sum':>18}{'F felupe / shell':>20}")
    for (d0, f0, r0, s0), (d1, f1, r1, s1) in zip(rows, rows[1:]):
        if d1 - d0 < 1e-3:
            continue
        rr, rs = (r1 - r0) / (d1 - d0), (s1 - s0) / (d1 - d0)
        dm = 0.5 * (d0 + d1)
        print(f"{dm:7.2f}" + "".join(f"{a:>10.4f} /{b:>8.4f}" for a, b in zip(rr, rs))
              + f"{rr.sum():>9.4f} /{rs.sum():>7.4f}{np.interp(dm, pd[late], pf[late]):>10.4f} /{0.5 * (f0 + f1):>8.4f}")


if __name__ == "__main__":
    main()
