"""Each check fails when its condition is broken: the same stages with one thing spoiled."""

from dataclasses import replace

import pytest
from manifold3d import Manifold

from gsgcad.errors import GeometryError
from gsgcad.molds.checks import check_stage
from gsgcad.molds.sweep import blocking


@pytest.fixture(scope="module")
def berry(templates):
    from gsgcad.molds.stage1 import stage1
    from gsgcad.molds.stage2 import stage2

    spec = templates["berry_small"]
    return spec, stage1(spec), stage2(spec)


def _with_piece(stage, name, **change):
    return replace(stage, pieces=tuple(replace(p, **change) if p.name == name else p for p in stage.pieces))


def test_pulling_a_piece_the_wrong_way_is_caught(berry):
    spec, s1, _ = berry
    with pytest.raises(GeometryError, match=r"stage 1: piece core cannot be pulled along \[0, 0, -1\]"):
        check_stage(spec, _with_piece(s1, "core", pull=(0, 0, -1)))


def test_wrong_order_is_caught(berry):
    spec, s1, _ = berry
    # outer_a first: the plate's sockets still hold its keys
    with pytest.raises(GeometryError, match="stage 1: piece outer_a cannot be pulled"):
        check_stage(spec, replace(s1, pieces=tuple(replace(p, order={"outer_a": 1, "core": 3}.get(p.name, p.order))
                                                   for p in s1.pieces)))


def test_a_missing_piece_leaks_the_cavity(berry):
    spec, s1, _ = berry
    leaky = replace(s1, pieces=tuple(p for p in s1.pieces if p.name != "base"))
    with pytest.raises(GeometryError, match="stage 1: the cavity"):
        check_stage(spec, leaky)


def test_a_slit_leaks_the_cavity_and_a_seam_of_no_thickness_does_not(berry):
    """Pieces moved apart by 1e-4 mm leave a slit the cavity leaks through; by 1e-7 mm (a seam such
    as a cut along an insert's facets leaves, under the check's SEAL) they close the mold."""
    spec, s1, _ = berry
    outer_a = next(p.solid for p in s1.pieces if p.name == "outer_a")
    with pytest.raises(GeometryError, match="stage 1: the cavity"):
        check_stage(spec, _with_piece(s1, "outer_a", solid=outer_a.translate([0, 1e-4, 0])))
    cavity = check_stage(spec, _with_piece(s1, "outer_a", solid=outer_a.translate([0, 1e-7, 0])))["cavity"]
    assert abs(cavity["volume_error"]) < 1e-5


def test_overlapping_pieces_are_caught(berry):
    spec, s1, _ = berry
    moved = _with_piece(s1, "outer_a", solid=next(p.solid for p in s1.pieces if p.name == "outer_a").translate([0, -0.5, 0]))
    with pytest.raises(GeometryError, match="overlaps"):
        check_stage(spec, moved)


def test_unvented_high_points_are_caught(berry):
    spec, s1, _ = berry
    with pytest.raises(GeometryError, match="stage 1: air would be trapped"):
        check_stage(spec, replace(s1, vents=s1.vents[1:]))  # no apex vent


def test_thin_wall_is_caught(berry):
    spec, _, s2 = berry
    thick = spec.model_copy(update={"mold": spec.mold.model_copy(update={"wall": spec.mold.wall + 1})})
    with pytest.raises(GeometryError, match=r"stage 2: the mold wall is only 3\.0\d* mm"):
        check_stage(thick, s2)


def test_flex_release_is_only_for_the_core(berry):
    spec, _, s2 = berry
    with pytest.raises(GeometryError, match="stage 2: piece core cannot be pulled .* into the cast"):
        check_stage(spec, _with_piece(s2, "core", release="slide"))


def test_sweep_measures_how_far_an_obstacle_stands_ahead():
    cup = Manifold.cube([10, 10, 10]).translate([-5, -5, 0]) - Manifold.cube([6, 6, 8]).translate([-3, -3, 2])
    plug = Manifold.cube([6, 6, 8]).translate([-3, -3, 2])
    assert blocking(plug, (0, 0, 1), [cup], 0.25) == [pytest.approx(0.0, abs=1e-9)]  # flush floor, open top
    # reported: how far the obstacle's far side stands ahead of the piece's trailing side
    down, = blocking(plug, (0, 0, -1), [cup], 0.25)
    assert down == pytest.approx(10.0)  # from the plug's top (z = 10) to the floor's underside (z = 0)
    side, = blocking(plug, (1, 0, 0), [cup], 0.25)
    assert side == pytest.approx(8.0)  # from the plug's side at x = -3 to the wall's outside at x = 5


def test_core_without_its_roof_is_not_held(berry):
    """The stage-2 core's lobes alone touch the dome and the fins' sides: pushed by the silicone
    away from the dome (a printed core floats), nothing stops it."""
    from gsgcad.molds.features import cut_meridian
    from gsgcad.molds.stage2 import _core_zone

    spec, _, s2 = berry
    (_, insert), = s2.inserts
    bare = _core_zone(spec, cut_meridian(spec), s2.fill_level - 1) - insert - s2.cast
    with pytest.raises(GeometryError, match=r"^stage 2: core is not held in place: moved 0\.3 mm along \[0, 0, -1\] it "
                                            r"runs only 0\.6\d mm3 into the mold \(needs 2\.7\)"):
        check_stage(spec, _with_piece(s2, "core", solid=bare))
    assert check_stage(spec, s2)["held"]["core"] > 10 * 2.7  # mm3: with its roof it bears on the fins


def test_ring_without_pins_is_not_located(templates):
    """Stage 3 with a plate that has no locating pins: the ring lies loose on it and slides."""
    from gsgcad.geometry.ring import locating_pins
    from gsgcad.molds.features import slab
    from gsgcad.molds.stage3 import stage3

    spec = templates["berry_small"]
    s3 = stage3(spec)
    plate = next(p.solid for p in s3.pieces if p.name == "plate")
    top = spec.palm.chamber_height + spec.cap.thickness
    # the pins' parts below the plate's face (their pockets in the cap stay air: 0.4 % of the cast,
    # within the cavity check's 1 %)
    bare = plate - (locating_pins(spec, top + spec.mold.wall) ^ slab(top - 10, top))
    assert plate.volume() - bare.volume() > 0  # the pins were there
    with pytest.raises(GeometryError, match=r"^stage 3: ring is not held in place: moved 0\.3 mm along \[1, 0, 0\]"):
        check_stage(spec, _with_piece(s3, "plate", solid=bare))
    # with its pins, a move or a turn by the clearance and 0.1 mm runs into them
    assert check_stage(spec, s3)["held"]["ring"] > 0.01


def test_locating_pins_centre_the_ring(templates):
    """The pins stand on the ring's hole centres, which are on a circle about the axis: the pins'
    centroid is on the axis, each pin is mold.clearance clear of its hole all round."""
    import numpy as np

    from gsgcad.geometry.ring import locating_pins, ring, ring_hole_centres

    spec = templates["gsg_paper"]
    pins = locating_pins(spec, spec.palm.chamber_height + spec.cap.thickness + 1)
    bodies = pins.decompose()
    assert len(bodies) == spec.cap.ring.holes
    centres = np.array([[(b.bounding_box()[0] + b.bounding_box()[3]) / 2, (b.bounding_box()[1] + b.bounding_box()[4]) / 2]
                        for b in bodies])
    assert np.abs(centres.mean(axis=0)).max() < 1e-9
    assert sorted(map(tuple, np.round(centres, 6))) == sorted(map(tuple, np.round(ring_hole_centres(spec), 6)))
    gap = pins.min_gap(ring(spec), 1.0)
    # polygons of the same segment count and phase: the gap across a flat is clearance x cos(pi/n)
    assert spec.mold.clearance * 0.95 < gap <= spec.mold.clearance + 1e-9
