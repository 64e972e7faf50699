"""`gsgcad make` and `gsgcad analyze` through the console script, as a user meets them."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

GSGCAD = str(Path(sys.executable).with_name("gsgcad"))
FAST = ["--level", "shell", "--tolerance", "0.5"]  # coarse shell: the pipeline, not the accuracy


def run(*args):
    return subprocess.run([GSGCAD, *map(str, args)], capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("make") / "paper"
    r = run("make", ROOT / "templates" / "gsg_paper.yaml", "-o", out, "--json", *FAST)
    assert r.returncode == 0, r.stderr
    return out, json.loads(r.stdout), r.stderr


def test_make_writes_everything_consistently(made):
    out, summary, progress = made
    names = sorted(p.name for p in out.iterdir())
    assert names == ["analysis.json", "images", "manifest.json", "molds", "parts", "report.html", "report.md"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest == summary["manifest"]
    for entry in manifest["parts"]:
        assert (out / entry["file"]).is_file()
    for stage in manifest["stages"]:
        assert (out / stage["part"]).is_file()
        for piece in stage["pieces"]:
            assert (out / piece["file"]).is_file()
    assert json.loads((out / "analysis.json").read_text()) == summary["analysis"]
    # progress: numbered step lines, each closed with its time (stderr is not a terminal here)
    steps = [ln for ln in progress.splitlines() if ln.startswith("[")]
    assert [s.split("] ")[0] for s in steps] == [f"[{i}/6" for i in range(1, 7)]


def test_report_is_self_contained_and_shows_the_numbers(made):
    out, summary, _ = made
    html = (out / "report.html").read_text()
    md = (out / "report.md").read_text()
    assert "src='images/" not in html and html.count("data:image/png;base64,") == md.count("![")
    a = summary["analysis"]
    assert f"{a['opening_force_N']:.4g} N" in md
    for o in a["objects"]:
        assert f"| {o['name']} |" in md
    for s in summary["manifest"]["stages"]:
        assert f"### Stage {s['stage']}" in md and f"{s['pour_volume_ml']:.2f}" in md
    for img in (out / "images").iterdir():
        assert img.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and img.stat().st_size > 5000


def test_make_refuses_an_existing_folder_untouched(made, tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    r = run("make", ROOT / "templates" / "gsg_paper.yaml", "-o", out, "--quiet", *FAST)
    assert r.returncode == 2 and r.stderr.strip() == f"error: {out}: already exists (use --force to replace it)"
    assert list(out.iterdir()) == []


@pytest.mark.parametrize("template", ["berry_small", "large_50"])
def test_analyze_json_on_every_template(template):
    r = run("analyze", ROOT / "templates" / f"{template}.yaml", "--json", *FAST)
    assert r.returncode == 0, r.stderr
    a = json.loads(r.stdout)
    assert a["model"]["level"] == "shell" and a["bistable"]
    assert {o["name"] for o in a["objects"]} == {"grape_18", "blueberry_12"} if template == "berry_small" else True
    for o in a["objects"]:
        assert set(o) >= {"name", "grasp_mode", "holding_force_N", "safety_factor", "feasible"}


def _timeless(x):
    """An analysis record without its measured times (the one thing a rerun may change)."""
    if isinstance(x, dict):
        return {k: _timeless(v) for k, v in x.items() if k != "wall_time_s"}
    if isinstance(x, list):
        return [_timeless(v) for v in x]
    return x


def test_same_spec_same_bytes_but_the_measured_time(made, tmp_path):
    import re

    first = made[0]
    again = tmp_path / "again"
    r = run("make", ROOT / "templates" / "gsg_paper.yaml", "-o", again, "--quiet", *FAST)
    assert r.returncode == 0, r.stderr
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    timed = re.compile(r"; [0-9.e+-]+ s\.")  # the report's model line ends with the analysis's time
    for f in files:
        a, b = (first / f).read_bytes(), (again / f).read_bytes()
        if f.name == "analysis.json":
            assert _timeless(json.loads(a)) == _timeless(json.loads(b))
        elif f.name in ("report.md", "report.html"):
            assert timed.sub("", a.decode()) == timed.sub("", b.decode()), f
        else:
            assert a == b, f
