"""Every template's three-stage molds pass every check, and what they measure matches numbers
computed here from the spec alone."""

import math

import numpy as np
import pytest

from gsgcad.geometry.fingers import fingers
from gsgcad.geometry.palm import palm
from gsgcad.geometry.ring import ring_radii
from gsgcad.materials import material
from gsgcad.molds.features import layout
from gsgcad.molds.moldset import EXCESS, pour, stage_record

TEMPLATES = ["berry_small", "gsg_paper", "large_50"]


@pytest.mark.parametrize("name", TEMPLATES)
def test_three_stages_every_piece_closed_one_body(mold_sets, name):
    stages = mold_sets[name]
    assert [cs.stage.number for cs in stages] == [1, 2, 3]
    assert [cs.stage.casts for cs in stages] == ["palm", "fingers", "cap"]
    assert len(stages[0].stage.pieces) >= 3  # outer pieces and the chamber core
    for cs in stages:
        for p in cs.stage.pieces:
            f = cs.facts[p.name]
            assert f["bodies"] == 1 and f["volume_mm3"] > 0
            assert sorted(abs(c) for c in p.pull) == [0, 0, 1]
        assert sorted(p.order for p in cs.stage.pieces) == list(range(1, len(cs.stage.pieces) + 1))


@pytest.mark.parametrize("name", TEMPLATES)
def test_cavity_is_the_cast_and_walls_hold(mold_sets, templates, name):
    spec = templates[name]
    for cs in mold_sets[name]:
        cav = cs.facts["cavity"]
        assert abs(cav["volume_error"]) <= 0.01
        assert cav["mismatch_mm3"] <= 0.01 * cav["cast_mm3"]
        assert cs.facts["min_wall_mm"] >= spec.mold.wall - 1e-3
        assert cs.facts["air_traps"] >= 1  # each part has at least one high point, and it is vented


@pytest.mark.parametrize("name", TEMPLATES)
def test_stage3_cavity_matches_closed_form_cap(mold_sets, templates, name):
    """The cap's cavity: a disc of the palm's diameter and the cap's thickness, less the port, the
    ring (annulus less its holes) and the locating pins in the holes (clearance narrower, half the
    ring deep). Facets are inscribed with sagitta <= chord tolerance, so each faceted wall moves at
    most 2/3 of it on average: the bound is that times the walls' area."""
    spec = templates[name]
    c, D2, rg = spec.cap, spec.palm.outer_diameter / 2, spec.cap.ring
    r_in, r_out = ring_radii(spec)
    rp, rh, rpin = c.port_diameter / 2, rg.hole_diameter / 2, rg.hole_diameter / 2 - spec.mold.clearance
    ring_v = math.pi * (r_out**2 - r_in**2) * rg.thickness - rg.holes * math.pi * rh**2 * rg.thickness
    pins_v = rg.holes * math.pi * rpin**2 * rg.thickness / 2
    want = math.pi * (D2**2 - rp**2) * c.thickness - ring_v - pins_v
    walls = 2 * math.pi * ((D2 + rp) * c.thickness + (r_in + r_out + rg.holes * rh) * rg.thickness
                           + rg.holes * rpin * rg.thickness / 2)
    got = mold_sets[name][2].facts["cavity"]["cavity_mm3"]
    assert abs(got - want) <= 2 / 3 * spec.mesh.chord_tolerance * walls
    assert abs(got - want) > 0  # facets, not circles: the bound is not vacuous


@pytest.mark.parametrize("name", TEMPLATES)
def test_stage1_cast_holds_the_palm_and_stage2_joins_the_fingers(mold_sets, templates, name):
    spec = templates[name]
    s1, s2 = mold_sets[name][0].stage, mold_sets[name][1].stage
    assert (s1.cast ^ palm(spec)).volume() == pytest.approx(palm(spec).volume(), rel=1e-9)
    # the kernel's palm is what the mold forms (joints filled up to the dome): no 1 % left over
    cav = mold_sets[name][0].facts["cavity"]
    assert abs(cav["volume_error"]) < 1e-9 and abs(cav["mismatch_mm3"]) < 1e-9 * cav["cast_mm3"]
    f = fingers(spec)
    assert len(f.decompose()) == spec.fingers.count and len(s2.part.decompose()) == 1
    walls = s2.part.volume() - f.volume()
    reach = spec.fingers.width / (2 * math.sin(math.pi / spec.fingers.count))
    # thin walls: only the gap slots near the tips, bounded by count x gap x reach x root thickness
    assert 0 < walls < spec.fingers.count * (spec.fingers.gap + 0.02) * reach * spec.fingers.root_thickness
    assert (s2.part ^ f).volume() == pytest.approx(f.volume(), rel=1e-9)  # the fingers are inside it


@pytest.mark.parametrize("name", TEMPLATES)
def test_block_size_from_layout_and_bed(mold_sets, templates, name):
    spec = templates[name]
    D2 = spec.palm.outer_diameter / 2
    s3 = mold_sets[name][2]
    half = layout(spec, D2).half_width
    lo, hi = np.array(s3.stage.pieces[0].solid.bounding_box()[:3]), np.array(s3.stage.pieces[0].solid.bounding_box()[3:])
    assert hi[0] - lo[0] == pytest.approx(2 * half) and hi[1] - lo[1] == pytest.approx(2 * half)
    for cs in mold_sets[name]:
        for piece in cs.stage.pieces:
            p = cs.prints[piece.name]
            b = p.bounding_box()
            assert b[0] == pytest.approx(0.0, abs=1e-9) and b[1] == pytest.approx(0.0, abs=1e-9)
            assert b[2] == pytest.approx(0.0, abs=1e-9) and b[5] <= spec.mold.bed[2]
            if piece.release == "flex":
                continue  # stage 2's core is all curves: no large face to stand on (printed on supports)
            # it stands on a face, not on the tips of its keys: most of its footprint is on the bed
            mesh = p.to_mesh()
            t = np.asarray(mesh.vert_properties)[:, :3][np.asarray(mesh.tri_verts)]
            on_bed = np.all(np.abs(t[:, :, 2]) < 1e-6, axis=1)
            area = 0.5 * np.abs(np.cross(t[on_bed, 1] - t[on_bed, 0], t[on_bed, 2] - t[on_bed, 0])[:, 2]).sum()
            assert area > 0.4 * (b[3] - b[0]) * (b[4] - b[1])


@pytest.mark.parametrize("name", TEMPLATES)
def test_pour_and_mix_from_density_and_ratio(mold_sets, name):
    for cs in mold_sets[name]:
        rec = stage_record(cs)
        mat = material(rec["material"])
        assert rec["pour_volume_ml"] == pytest.approx(cs.stage.cast.volume() / 1000, abs=1e-3)
        total = rec["mix_g"]["A"] + rec["mix_g"]["B"]
        assert total == pytest.approx(rec["pour_volume_ml"] * mat.density * (1 + EXCESS), abs=2e-3)
        assert rec["mix_g"]["A"] / rec["mix_g"]["B"] == pytest.approx(mat.mix[0] / mat.mix[1], rel=1e-2)


def test_mix_masses_by_hand():
    # 10 ml of Smooth-Sil 960 (1.25 g/cm3, 100A:10B) + 10 %: 13.75 g, 12.5 A and 1.25 B
    ml, mix = pour("smooth_sil_960", 10_000.0)
    assert ml == 10.0 and mix == {"A": 12.5, "B": 1.25}
    _, mix = pour("dragon_skin_30", 1000.0)  # 1 ml, 1.08 g/cm3, 1:1
    assert mix == {"A": 0.594, "B": 0.594}


@pytest.mark.parametrize("name", TEMPLATES)
def test_stage2_palm_insert_is_the_stage1_palm(mold_sets, name):
    s1, s2 = mold_sets[name][0].stage, mold_sets[name][1].stage
    (insert_name, insert), = s2.inserts
    assert insert_name == "palm"
    assert (insert ^ s1.part).volume() == pytest.approx(s1.part.volume(), rel=1e-9) == pytest.approx(insert.volume(), rel=1e-9)
    assert [p.release for p in s2.pieces] == ["slide", "slide", "flex"]
