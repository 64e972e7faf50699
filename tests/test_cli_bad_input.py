"""Every command meets bad input with exit 2 and one line naming what is wrong, and writes nothing."""

import json
import math

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from gsgcad.cli import main
from tests.conftest import ROOT

PAPER = yaml.safe_load((ROOT / "templates" / "gsg_paper.yaml").read_text())
COMMANDS = ["build", "molds", "make", "analyze"]


def run(capsys, argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_clean_refusal(code, err, tmp_path, *must):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    for m in must:
        assert m in lines[0]
    assert not (tmp_path / "o").exists()


def argv_for(command, spec_path, tmp_path):
    return [command, spec_path] if command == "analyze" else [command, spec_path, "-o", tmp_path / "o"]


BAD_FILES = {
    "empty": (b"", "expected a mapping"),
    "binary": (bytes(range(256)), "not a UTF-8 text file"),
    "list": (b"- 1\n- 2\n", "expected a mapping"),
    "alias_bomb": (b"a: &a [x, x]\nb: &b [*a, *a]\nc: &c [*b, *b]\n", "aliases are not allowed"),
    "python_tag": (b"name: !!python/object/apply:os.system [echo hi]\n", "not valid YAML"),
    "broken": (b"palm: {outer_diameter: 31\n", "not valid YAML"),
}


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_files(capsys, tmp_path, command, case):
    content, msg = BAD_FILES[case]
    p = tmp_path / "s.yaml"
    p.write_bytes(content)
    code, _, err = run(capsys, argv_for(command, p, tmp_path))
    assert_clean_refusal(code, err, tmp_path, msg)


@pytest.mark.parametrize("command", COMMANDS)
def test_missing_file_and_unknown_option(capsys, tmp_path, command):
    code, _, err = run(capsys, argv_for(command, tmp_path / "none.yaml", tmp_path))
    assert_clean_refusal(code, err, tmp_path, "no such file")
    code, _, err = run(capsys, argv_for(command, ROOT / "templates" / "gsg_paper.yaml", tmp_path) + ["--frobnicate"])
    assert_clean_refusal(code, err, tmp_path, "unrecognized arguments: --frobnicate")


def test_huge_file_refused(capsys, tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("name: x\n" + "# pad\n" * 300_000)
    code, _, err = run(capsys, ["build", p, "-o", tmp_path / "o"])
    assert_clean_refusal(code, err, tmp_path, "larger than")


def test_unwritable_output(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = run(capsys, ["build", ROOT / "templates" / "gsg_paper.yaml", "-o", blocker / "o"])
    assert code == 2 and "cannot create its parent folder" in err


def leaf_paths(d, prefix=""):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from leaf_paths(v, f"{prefix}{k}.")
        elif not isinstance(v, list):
            yield f"{prefix}{k}"


LEAVES = sorted(leaf_paths(PAPER))
NASTY = st.one_of(st.just(float("nan")), st.just(math.inf), st.just(-math.inf), st.just(1e300), st.just(-1e300),
                  st.just(-1), st.text(max_size=5), st.lists(st.integers(), max_size=2), st.none(),
                  st.dictionaries(st.text(max_size=3), st.integers(), max_size=1), st.booleans())


@settings(max_examples=40, deadline=None)
@given(path=st.sampled_from(LEAVES), value=NASTY, command=st.sampled_from(COMMANDS))
def test_generated_bad_values(tmp_path_factory, path, value, command):
    import io
    import contextlib

    tmp_path = tmp_path_factory.mktemp("bad")
    d = json.loads(json.dumps(PAPER))
    node = d
    *head, last = path.split(".")
    for k in head:
        node = node[k]
    node[last] = value
    from gsgcad.errors import InputError
    from gsgcad.spec import spec_from_dict

    try:
        spec_from_dict(d)
        return  # the value happened to be valid (a name string, say): not a bad input
    except InputError:
        pass
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(d))
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main([str(a) for a in argv_for(command, p, tmp_path)])
    assert code == 2, err.getvalue()
    lines = err.getvalue().strip().splitlines()
    assert len(lines) == 1 and path in lines[0], lines
    assert not (tmp_path / "o").exists()


@settings(max_examples=25, deadline=None)
@given(key=st.text(alphabet="abcdefghijklmnopqrstuvwxyz_", min_size=1, max_size=8),
       section=st.sampled_from(["", "palm", "joint", "fingers", "cap", "cap.ring", "mold", "scene"]))
def test_generated_unknown_keys(key, section):
    from gsgcad.errors import InputError
    from gsgcad.spec import spec_from_dict

    d = json.loads(json.dumps(PAPER))
    node = d
    for k in filter(None, section.split(".")):
        node = node[k]
    if key in node:
        return
    node[key] = 1
    with pytest.raises(InputError) as e:
        spec_from_dict(d)
    where = f"{section}.{key}" if section else key
    assert str(e.value) == f"spec: {where}: unknown key"


def test_reader_that_leaves_early_gets_no_traceback(tmp_path):
    """`gsgcad ... | head` closes the pipe before the output is written: quiet exit 0."""
    import subprocess
    import sys

    from gsgcad.mechanics.examples import lee_frame

    case = tmp_path / "lee.json"
    case.write_text(json.dumps(lee_frame(5)))
    p = subprocess.Popen([sys.executable, "-m", "gsgcad", "frame", str(case), "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=ROOT)
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait() == 0 and err == "", err
