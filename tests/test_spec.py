"""The spec: templates load, ranges and cross-field rules refuse bad values naming the field."""

import copy
import math

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from gsgcad.errors import InputError
from gsgcad.spec import load_spec, parse_yaml, spec_from_dict, spec_to_dict
from tests.conftest import ROOT

PAPER = yaml.safe_load((ROOT / "templates" / "gsg_paper.yaml").read_text())


def refuse(data) -> str:
    with pytest.raises(InputError) as e:
        spec_from_dict(data)
    msg = str(e.value)
    assert "\n" not in msg
    return msg


def with_value(path: str, value):
    d = copy.deepcopy(PAPER)
    node = d
    *head, last = path.split(".")
    for k in head:
        node = node[int(k)] if isinstance(node, list) else node[k]
    node[last] = value
    return d


def test_templates_roundtrip(templates):
    for spec in templates.values():
        assert spec_from_dict(spec_to_dict(spec)) == spec


def test_paper_template_is_the_papers_gripper(templates):
    s = templates["gsg_paper"]
    assert (s.palm.outer_diameter, s.fingers.count, s.cap.ring.holes) == (31.0, 3, 6)
    assert (s.palm.material, s.fingers.material, s.cap.material) == ("dragon_skin_30", "smooth_sil_960", "smooth_sil_960")


@pytest.mark.parametrize("path,value,expect", [
    ("palm.wall_thickness", -1.0, "palm.wall_thickness: Input should be greater than 0"),
    ("palm.wall_thickness", float("nan"), "palm.wall_thickness: Input should be a finite number"),
    ("palm.outer_diameter", "big", "palm.outer_diameter: Input should be a valid number"),
    ("palm.material", "unobtainium", "palm.material: unknown material 'unobtainium'"),
    ("palm.material", "pla", "palm.material: 'pla' is not a castable silicone"),
    ("fingers.count", 7, "fingers.count: Input should be less than or equal to 6"),
    ("fingers.count", 1, "fingers.count: Input should be greater than or equal to 2"),
    ("fingers.tip_thickness", 3.0, "fingers.tip_thickness: must be thinner than root_thickness"),
    ("fingers.length", 15.0, "fingers.length: too short to close"),
    ("fingers.width", 26.0, "fingers.width: 3 fingers of this width do not fit"),
    ("palm.wall_thickness", 8.0, "palm.wall_thickness: must be less than half the dome's radius"),
    ("palm.dome_rise", 11.8, "palm.dome_rise: must be less than"),
    ("palm.chamber_height", 6.5, "palm.chamber_height: must be at least dome_rise + wall_thickness"),
    ("cap.ring.thickness", 2.8, "cap.ring.thickness: must leave at least 0.5 mm of cap"),
    ("cap.ring.holes", 20, "cap.ring.holes: 20 holes of 2 mm do not fit"),
    ("cap.port_diameter", 26.0, "cap.port_diameter: must leave 2 mm of cap"),
    ("scene.objects.0.shape", "pyramid", "scene.objects.0.shape: Input should be"),
    ("scene.vacuum_kPa", 20, "scene.vacuum_kPa: Input should be less than or equal to 0"),
])
def test_bad_value_names_field(path, value, expect):
    assert expect in refuse(with_value(path, value))


def test_unknown_key_refused():
    d = copy.deepcopy(PAPER)
    d["palm"]["colour"] = "red"
    assert refuse(d) == "spec: palm.colour: unknown key"


def test_missing_section_refused():
    d = copy.deepcopy(PAPER)
    del d["joint"]
    assert refuse(d) == "spec: joint: Field required"


def test_duplicate_object_names_refused():
    d = copy.deepcopy(PAPER)
    d["scene"]["objects"][1]["name"] = "sphere_30"
    assert "scene.objects.1.name: duplicate object name" in refuse(d)


def test_yaml_aliases_and_tags_refused(tmp_path):
    with pytest.raises(InputError, match="aliases are not allowed"):
        parse_yaml("a: &x [1, 2]\nb: *x\n", "f")
    with pytest.raises(InputError, match="not valid YAML"):
        parse_yaml("a: !!python/object/apply:os.system ['true']\n", "f")


@pytest.mark.parametrize("content,expect", [
    (b"", "expected a mapping"), (b"\x00\xff\xfe", "not a UTF-8 text file"), (b"[1, 2]", "expected a mapping"),
])
def test_bad_files_refused(tmp_path, content, expect):
    p = tmp_path / "s.yaml"
    p.write_bytes(content)
    with pytest.raises(InputError, match=expect):
        load_spec(p)


LEAVES = ["palm.outer_diameter", "palm.wall_thickness", "palm.dome_rise", "palm.chamber_height",
          "palm.rim_thickness", "joint.thickness", "joint.length", "fingers.length", "fingers.width",
          "fingers.root_thickness", "fingers.tip_thickness", "fingers.curl_deg", "cap.thickness",
          "cap.port_diameter", "cap.ring.hole_diameter", "cap.ring.thickness", "mold.wall",
          "mold.clearance", "scene.objects.0.mass_g", "analysis.tolerance"]


@settings(max_examples=60, deadline=None)
@given(path=st.sampled_from(LEAVES),
       bad=st.sampled_from([-1.0, 0.0, float("inf"), float("-inf"), float("nan"), 1e12, "x", None, [1]]))
def test_any_bad_leaf_is_refused_naming_it(path, bad):
    if path in ("mold.clearance",) and bad == 0.0:
        return  # zero clearance is a valid (if tight) fit
    assert f"spec: {path}:" in refuse(with_value(path, bad))


def test_reason_is_numeric_where_a_limit_is_derived():
    msg = refuse(with_value("fingers.length", 10.0))
    need = math.radians(80) * (15.5 - 1.25) / (1 - math.cos(math.radians(80)))
    assert f"{need:.3g} mm" in msg
