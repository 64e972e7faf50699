"""`gsgcad molds`: the three stages' molds, checked, with their print-ready copies, written as
STLs with the manifest (DESIGN.md §5). Lengths mm, volumes mm³ (pour volumes ml), masses g.

Files, under DIR/molds/stage{N}/: `cast.stl` (the silicone the stage is filled with: part, sprue
and vents), `insert_<name>.stl` (what sits in the mold), `<piece>.stl` (in the assembly frame) and
`print/<piece>.stl` (laid on its largest flat face). Mix masses are for the pour volume plus 10 %.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from manifold3d import Manifold

from gsgcad.errors import InputError
from gsgcad.io.manifest import spec_record, write_manifest
from gsgcad.io.outdir import atomic_dir, check_target
from gsgcad.io.stl import write_stl
from gsgcad.materials import material
from gsgcad.molds.checks import check_stage
from gsgcad.molds.printable import footprint, print_ready
from gsgcad.molds.stage import Stage
from gsgcad.molds.stage1 import feasible as feasible1, stage1
from gsgcad.molds.stage2 import feasible as feasible2, stage2
from gsgcad.molds.stage3 import feasible as feasible3, stage3
from gsgcad.spec import GripperSpec

EXCESS = 0.10  # silicone mixed beyond the pour volume


@dataclass(frozen=True)
class CheckedStage:
    """A stage, the facts its checks measured, and each piece's print-ready copy."""

    stage: Stage
    facts: dict
    prints: dict[str, Manifold]


def _fits(size, bed) -> bool:
    x, y, z = size
    return z <= bed[2] and ((x <= bed[0] and y <= bed[1]) or (y <= bed[0] and x <= bed[1]))


def checked(spec: GripperSpec, stage: Stage) -> CheckedStage:
    """Run the stage's checks and lay its pieces out for printing; a piece too big for the bed is
    refused (InputError) with its size."""
    facts = check_stage(spec, stage)
    prints = {p.name: print_ready(p.solid) for p in stage.pieces}
    bed = spec.mold.bed
    for name, m in prints.items():
        size = footprint(m)
        if not _fits(size, bed):
            raise InputError(f"stage {stage.number}: piece {name} laid flat is "
                             f"{' x '.join(f'{s:.1f}' for s in size)} mm, larger than the printer bed "
                             f"(mold.bed {' x '.join(f'{b:g}' for b in bed)} mm)")
    return CheckedStage(stage, facts, prints)


def mold_set(spec: GripperSpec) -> tuple[CheckedStage, ...]:
    """The three stages' molds, each checked (GeometryError or InputError naming the stage). A spec
    some stage cannot mold is refused before any stage is built."""
    for refuse in (feasible1, feasible2, feasible3):
        refuse(spec)
    return tuple(checked(spec, make(spec)) for make in (stage1, stage2, stage3))


def pour(material_name: str, cast_mm3: float) -> tuple[float, dict]:
    """Pour volume (ml) and the masses of parts A and B (g) to mix, with EXCESS, by the material's
    mix ratio by weight and its density."""
    mat = material(material_name)
    ml = cast_mm3 / 1000
    mass = ml * mat.density * (1 + EXCESS)
    a, b = mat.mix
    return ml, {"A": round(mass * a / (a + b), 3), "B": round(mass * b / (a + b), 3)}


def stage_record(cs: CheckedStage) -> dict:
    st, f = cs.stage, cs.facts
    d = f"molds/stage{st.number}"
    ml, mix = pour(st.material, st.cast.volume())
    demold = {r["piece"]: r["clearance_mm"] for r in f["demolding"]}
    return {
        "stage": st.number, "casts": st.casts, "material": st.material, "part": f"{d}/cast.stl",
        "part_volume_mm3": round(st.part.volume(), 3), "cast_volume_mm3": round(st.cast.volume(), 3),
        "inserts": [{"name": n, "file": f"{d}/insert_{n}.stl"} for n, _ in st.inserts],
        "pieces": [{"name": p.name, "file": f"{d}/{p.name}.stl", "print_file": f"{d}/print/{p.name}.stl",
                    "pull": list(p.pull), "order": p.order, "release": p.release,
                    "volume_mm3": round(p.solid.volume(), 3), "triangles": p.solid.num_tri(),
                    "print_size_mm": [round(x, 3) for x in footprint(cs.prints[p.name])],
                    "demold_clearance_mm": None if demold[p.name] == float("inf") else round(demold[p.name], 6)}
                   for p in sorted(st.pieces, key=lambda p: p.order)],
        "pour_up": [0, 0, st.up], "fill_level_mm": round(st.fill_level, 4),
        "pour_volume_ml": round(ml, 3), "mix_g": mix,
        "checks": {"cavity_volume_error": f["cavity"]["volume_error"],
                   "cavity_mismatch_mm3": round(f["cavity"]["mismatch_mm3"], 6),
                   "air_high_points": f["air_traps"], "min_wall_mm": round(f["min_wall_mm"], 4)},
    }


def write_molds(spec: GripperSpec, output: str | Path, spec_file: str | Path | None = None,
                force: bool = False) -> dict:
    """Build, check and write DIR/molds/stage{1,2,3}/ and DIR/manifest.json atomically; returns the
    manifest."""
    check_target(output, force)
    stages = mold_set(spec)
    with atomic_dir(output, force) as tmp:
        return write_manifest(tmp / "manifest.json", {
            "spec": spec_record(spec_file, spec), "name": spec.name, "stages": write_stages(stages, tmp)})


def write_stages(stages: tuple[CheckedStage, ...], folder: Path) -> list[dict]:
    """Write every stage's STLs under folder/molds/; returns their manifest records."""
    for cs in stages:
        st, d = cs.stage, folder / "molds" / f"stage{cs.stage.number}"
        write_stl(st.cast, d / "cast.stl")
        for name, solid in st.inserts:
            write_stl(solid, d / f"insert_{name}.stl")
        for p in st.pieces:
            write_stl(p.solid, d / f"{p.name}.stl")
            write_stl(cs.prints[p.name], d / "print" / f"{p.name}.stl")
    return [stage_record(cs) for cs in stages]
