"""Property-based samples of valid specs: every one gives a mold set that passes every check, or is
refused with a message naming the stage and the spec field that keeps it from being molded.

Two samples, both drawn from every valid spec (tests/strategies.py, no cap on any dimension):
- as drawn: about four in five are refused (mostly fingers too wide for a core beside thin joints,
  joints too short for a wall above the finger roots, ring holes too few or too small for the
  cap mold's locating pins, or fingers leaving the core's roof too little to rest on); the rest
  must mold;
- with room for the molds (the refusals' own conditions lifted: long joints, a deep chamber,
  fingers within the core's width limit): every one must mold, refusal is a failure.

A fixed seed and no example database: the same examples wherever the repository is checked out
(derandomize=True hashes the test's file path too, so a clone elsewhere drew other specs)."""

import re

import pytest
from hypothesis import HealthCheck, assume, example, given, seed, settings

from gsgcad.errors import InputError
from gsgcad.molds import mold_set
from gsgcad.molds.stage2 import finger_width_limit, roof_bearing
from gsgcad.molds.stage3 import MIN_PIN
from gsgcad.spec import spec_from_dict
from tests.strategies import valid_spec_dicts

# a refusal names its stage and at least one spec field to change
REFUSAL = re.compile(r"^stage [123]: .*\b(palm|joint|fingers|cap|mold)\.[a-z_]+")

SETTINGS = dict(deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _with_room(d: dict) -> dict:
    """The same spec with the room the molds need (each refused otherwise, see test_refusals):
    joints long enough for a 3 mm wall above the finger roots, a chamber deep enough for a
    printable core over the dome and a 3 mm guide round the rim wall, fingers narrow enough for
    the core beside their roots. Every other dimension stays as drawn (joints thicker than the
    roots and the rim wall, two to six fingers, any ring)."""
    d["joint"]["length"] = max(d["joint"]["length"], 4.0)
    d["palm"]["chamber_height"] += 2.5
    limit = finger_width_limit(d["palm"]["outer_diameter"], d["fingers"]["root_thickness"], d["joint"]["thickness"])
    d["fingers"]["width"] = min(d["fingers"]["width"], 0.95 * limit)
    # two ring holes at least, wide enough for printable locating pins (default 0.2 mm clearance)
    ring = d["cap"]["ring"]
    ring["holes"] = max(ring["holes"], 2)
    ring["hole_diameter"] = max(ring["hole_diameter"], MIN_PIN + 2 * 0.2 + 0.05)
    return d


# found by a seeded draw (session 7): stage 2's cavity came out 39622 mm3 for an 897 mm3 cast, the
# cavity joined to the outside by a seam of no thickness between the collar and shell and the palm
# they were cut along (up its outer face from two joints' bottom edges to the collar's top)
SMALL_PALM_FOUR_FINGERS = _with_room({
    "name": "h",
    "palm": {"outer_diameter": 22.0, "wall_thickness": 1.2985112441245108, "dome_rise": 3.8726792126784,
             "chamber_height": 9.441826499940376, "rim_thickness": 1.0},
    "joint": {"thickness": 2.0, "length": 4.0},
    "fingers": {"count": 4, "length": 44.34340824798121, "width": 5.82700982550427, "root_thickness": 1.0,
                "tip_thickness": 0.5, "curl_deg": 35.0, "gap": 1.0},
    "cap": {"thickness": 2.0, "port_diameter": 2.0, "ring": {"holes": 2, "hole_diameter": 1.2500000000000002,
                                                             "thickness": 1.0}},
})

# found (shrunk) by these seeded draws on 075c0eb's palm, whose joints reached into the rim wall
# each trimmed to the cylinder before the union: the edges their tops left on the wall's outer face
# split stage 1's outer_b where its split plane crossed them (not watertight once written as STL)
SMALL_PALM_TWO_THIN_JOINTS = {
    "name": "h",
    "palm": {"outer_diameter": 16.0, "wall_thickness": 1.0, "dome_rise": 1.0, "chamber_height": 6.5,
             "rim_thickness": 1.5},
    "joint": {"thickness": 1.0, "length": 4.0},
    "fingers": {"count": 2, "length": 25.34337614170355, "width": 4.93384281190538, "root_thickness": 1.0,
                "tip_thickness": 0.5, "curl_deg": 35.0, "gap": 1.0},
    "cap": {"thickness": 2.0, "port_diameter": 2.0, "ring": {"holes": 2, "hole_diameter": 1.2500000000000002,
                                                             "thickness": 1.0}},
}


def _passes(spec, stages) -> None:
    assert [cs.stage.number for cs in stages] == [1, 2, 3]
    for cs in stages:
        assert abs(cs.facts["cavity"]["volume_error"]) <= 0.01
        assert cs.facts["min_wall_mm"] >= spec.mold.wall - 1e-3
        assert all(f["bodies"] == 1 for n, f in cs.facts.items() if n in {p.name for p in cs.stage.pieces})


@seed(20261213)
@settings(max_examples=12, **SETTINGS)
@given(valid_spec_dicts())
def test_valid_specs_mold_or_are_refused_naming_stage_and_field(d):
    spec = spec_from_dict(d)
    try:
        stages = mold_set(spec)  # a failed check raises GeometryError: a bug, not a refusal
    except InputError as e:
        assert REFUSAL.match(str(e)), str(e)
        return
    _passes(spec, stages)


@seed(20261214)
@settings(max_examples=12, **SETTINGS)
@given(valid_spec_dicts().map(_with_room))
@example(SMALL_PALM_FOUR_FINGERS)
@example(SMALL_PALM_TWO_THIN_JOINTS)
def test_valid_specs_with_room_mold(d):
    try:
        spec = spec_from_dict(d)
    except InputError:  # wider ring holes may no longer fit the ring (spec.py's rule): not this test's
        assume(False)
    # the one refusal that depends on several fields at once (wide fingers, many, on a small palm
    # leave the core's roof too little to rest on): left out here, tested in test_refusals
    assume(roof_bearing(spec) >= spec.mold.key_diameter ** 2)
    _passes(spec, mold_set(spec))


@pytest.mark.parametrize("message", [
    "stage 1: dome too high for the chamber core: it would be 0.70 mm thick over the apex; raise palm.chamber_height",
    "stage 3: the rim wall is only 1.80 mm tall outside: a 3 mm guide round the palm (mold.wall) needs 3.5 mm",
])
def test_refusal_pattern_takes_stage_and_field(message):
    assert REFUSAL.match(message)
    assert not REFUSAL.match(message.replace("stage ", "step "))
    assert not REFUSAL.match(re.sub(r"\((mold\.wall)\)|palm\.chamber_height", "", message))
