"""Specs that cannot be molded are refused with the stage and the reason, before anything is written."""

import pytest

from gsgcad.cli import main
from gsgcad.errors import InputError
from gsgcad.molds import mold_set
from gsgcad.spec import spec_from_dict, spec_to_dict


def _edit(spec, **sections):
    d = spec_to_dict(spec)
    for section, values in sections.items():
        d[section].update(values)
    return spec_from_dict(d)


def test_bed_too_small(templates):
    spec = _edit(templates["berry_small"], mold={"bed": [40, 40, 40]})
    with pytest.raises(InputError, match=r"^stage 1: piece core laid flat is [\d.]+ x [\d.]+ x [\d.]+ mm, larger "
                                         r"than the printer bed \(mold.bed 40 x 40 x 40 mm\)$"):
        mold_set(spec)


def test_dome_too_high_for_the_core(templates):
    p = spec_to_dict(templates["gsg_paper"])["palm"]
    spec = _edit(templates["gsg_paper"], palm={"chamber_height": p["dome_rise"] + p["wall_thickness"]})
    with pytest.raises(InputError, match=r"^stage 1: dome too high for the chamber core: it would be 0\.50 mm thick"):
        mold_set(spec)


def test_joint_too_short_for_the_finger_mold(templates):
    spec = _edit(templates["berry_small"], joint={"length": 0.5})
    with pytest.raises(InputError, match=r"^stage 2: joint.length \(0.5 mm\) is too short"):
        mold_set(spec)


def test_cli_refuses_with_one_line_and_writes_nothing(templates, tmp_path, capsys):
    d = spec_to_dict(templates["berry_small"])
    d["mold"]["bed"] = [40, 40, 40]
    import yaml

    f = tmp_path / "small_bed.yaml"
    f.write_text(yaml.safe_dump(d))
    out = tmp_path / "out"
    assert main(["molds", str(f), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: stage 1: piece core laid flat")
    assert not out.exists() and [p.name for p in tmp_path.iterdir()] == ["small_bed.yaml"]


def test_ring_without_two_holes_cannot_be_located(templates):
    spec = _edit(templates["berry_small"], cap={"ring": {**spec_to_dict(templates["berry_small"])["cap"]["ring"], "holes": 1}})
    with pytest.raises(InputError, match=r"^stage 3: the ring has 1 hole: .* needs two \(cap\.ring\.holes >= 2\)$"):
        mold_set(spec)


def test_ring_holes_too_small_for_pins(templates):
    ring = {**spec_to_dict(templates["berry_small"])["cap"]["ring"], "hole_diameter": 1.0}
    spec = _edit(templates["berry_small"], cap={"ring": ring})
    with pytest.raises(InputError, match=r"^stage 3: cap\.ring\.hole_diameter \(1 mm\) is too small for the ring's "
                                         r"locating pins: a pin 0\.4 mm narrower \(mold\.clearance\) is 0\.6 mm"):
        mold_set(spec)


def test_fingers_leaving_the_core_too_little_to_rest_on():
    """Six 4 mm fingers on a 14 mm palm (found by the random survey): between them the shell's
    fins under the core's roof are 6.2 mm2 in all, less than a key's footprint (the held check
    measured 2.3 mm3 for a 0.3 mm move, 2.7 needed)."""
    d = {"name": "h",
         "palm": {"outer_diameter": 14.0, "wall_thickness": 0.4, "dome_rise": 0.696, "chamber_height": 8.56,
                  "rim_thickness": 1.0},
         "joint": {"thickness": 0.8, "length": 4.0},
         "fingers": {"count": 6, "length": 22.356, "width": 4.062, "root_thickness": 1.482, "tip_thickness": 0.444,
                     "curl_deg": 36.0, "gap": 0.409},
         "cap": {"thickness": 1.5, "port_diameter": 1.992, "ring": {"holes": 2, "hole_diameter": 1.829, "thickness": 0.871}}}
    with pytest.raises(InputError, match=r"^stage 2: the finger mold's core would rest on only 6\.\d mm2 of the shell .* "
                                         r"\(at least mold\.key_diameter\^2 = 9 mm2\): 6 fingers of 4\.062 mm"):
        mold_set(spec_from_dict(d))
    d["fingers"]["count"] = 4  # wider gaps between the fingers: it molds
    assert [cs.stage.number for cs in mold_set(spec_from_dict(d))] == [1, 2, 3]
