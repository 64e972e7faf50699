"""`gsgcad sweep` on a dask cluster: the same numbers as the points run one by one, a resumed sweep
equal to an uninterrupted one, failed points recorded with their reason. Tiny arch sweeps (8
elements, no pressure path) on one in-process cluster for the module."""

import json

import pyarrow.parquet as pq
import pytest

from gsgcad.analysis.palm import run_level
from gsgcad.cli import main
from gsgcad.design import sweep as sweep_mod
from gsgcad.design.sweep import run_sweep
from gsgcad.design.sweep_file import sweep_from_dict
from gsgcad.errors import AnalysisError, InputError
from gsgcad.spec import load_spec
from tests.conftest import ROOT

METRICS = ["opening_force_N", "trigger_force_N", "bistable", "bistability_margin"]
BORDER_BASE = ROOT / "tests" / "design" / "paper_rim08.yaml"  # a base whose bistability border is in the box


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    # threads, not processes: starts in a blink, and monkeypatches reach the workers
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                      dashboard_address=":0") as cluster, Client(cluster) as c:
        yield c


def make(thickness=(0.8, 1.4, 3), rise=(6.0, 9.0, 2), **over):
    data = {"base": "gsg_paper.yaml", "metrics": METRICS, "level": "arch", "resolution": 8,
            "variables": {"palm.wall_thickness": {"range": list(thickness[:2]), "count": thickness[2]},
                          "palm.dome_rise": {"range": list(rise[:2]), "count": rise[2]}}}
    return sweep_from_dict(data | over, "test sweep", ROOT / "templates")


def answers(rows):
    """Rows without the wall time, the one column that is measured, not computed."""
    return [{k: v for k, v in r.items() if k != "wall_time_s"} for r in rows]


def test_sweep_equals_points_run_one_by_one(client, tmp_path):
    s = make(base=str(BORDER_BASE))
    result = run_sweep(s, tmp_path / "o", client=client)
    base = load_spec(BORDER_BASE)
    assert [r["index"] for r in result.rows] == list(range(6))
    for r, (t, h) in zip(result.rows, [(t, h) for t in (0.8, 1.1, 1.4) for h in (6.0, 9.0)]):
        assert (r["palm.wall_thickness"], r["palm.dome_rise"]) == pytest.approx((t, h), abs=1e-12)
        spec = base.model_copy(update={"palm": base.palm.model_copy(update={"wall_thickness": r["palm.wall_thickness"],
                                                                            "dome_rise": r["palm.dome_rise"]})})
        alone = run_level(spec, "arch", 8, pressure=False).metrics
        assert r["status"] == "ok" and (r["level"], r["resolution"]) == ("arch", 8)
        assert {m: r[m] for m in METRICS} == {m: alone[m] for m in METRICS}
    bistable = [r["bistable"] for r in result.rows]
    assert bistable == [False, False, True, True, True, True]  # the border lies in this box
    assert all((r["signed_margin"] > 0) == r["bistable"] for r in result.rows)

    out = tmp_path / "o"
    assert pq.read_table(out / "results.parquet").to_pylist() == result.rows  # typed, in point order
    assert (out / "results.csv").read_text().splitlines()[0] == (
        "index,palm.wall_thickness,palm.dome_rise,status,reason,opening_force_N,trigger_force_N,bistable,"
        "bistability_margin,signed_margin,level,resolution,wall_time_s")
    meta = json.loads((out / "sweep.json").read_text())
    assert meta["complete"] and meta["counts"] == {"ok": 6} and meta["sweep"]["base"]["name"] == "paper_rim08"
    assert sorted(p.name for p in (out / "plots").iterdir()) == [
        "bistability_margin.png", "opening_force_N.png", "trigger_force_N.png"]


class Stop(KeyboardInterrupt):
    pass


def test_resumed_sweep_equals_uninterrupted(client, tmp_path):
    s = make(thickness=(0.9, 1.3, 3))
    whole = run_sweep(s, tmp_path / "whole", client=client, plots=False)

    def interrupt(done, total, failed):
        if done == 2:
            raise Stop

    with pytest.raises(Stop):
        run_sweep(s, tmp_path / "cut", client=client, progress=interrupt, plots=False)
    journal = tmp_path / "cut" / "results.csv"
    assert len(journal.read_text().splitlines()) == 1 + 2  # header and the two finished points
    assert not json.loads((tmp_path / "cut" / "sweep.json").read_text())["complete"]
    with open(journal, "a") as f:
        f.write("5,1.3,9.0,ok,,0.1")  # a write torn by the kill: no newline, must not count
    with pytest.raises(InputError, match="already exists"):
        run_sweep(s, tmp_path / "cut", client=client)  # neither resume nor force: refused
    resumed = run_sweep(s, tmp_path / "cut", client=client, resume=True, plots=False)
    assert resumed.ran == 4
    assert answers(resumed.rows) == answers(whole.rows)
    assert answers(pq.read_table(tmp_path / "cut" / "results.parquet").to_pylist()) == answers(whole.rows)
    assert run_sweep(s, tmp_path / "cut", client=client, resume=True, plots=False).ran == 0


def test_resume_refuses_another_sweep(client, tmp_path):
    run_sweep(make(rise=(6.0, 9.0, 1 + 1)), tmp_path / "o", client=client, plots=False)
    with pytest.raises(InputError, match=r"holds a different sweep \(metrics changed\): use --force"):
        run_sweep(make(metrics=["opening_force_N"]), tmp_path / "o", client=client, resume=True)
    (tmp_path / "plain").mkdir()
    with pytest.raises(InputError, match="not a sweep folder"):
        run_sweep(make(), tmp_path / "plain", client=client, resume=True)


def test_failed_points_recorded_with_reason_bugs_retried(client, tmp_path, monkeypatch):
    real = sweep_mod.run_level

    def flaky(spec, level, resolution, pressure):
        if spec.palm.dome_rise == 6.0 and spec.palm.wall_thickness == 1.1:
            raise AnalysisError("arch level, 8 elements, palm-centre path: stopped after 2000 steps")
        if spec.palm.dome_rise == 6.0 and spec.palm.wall_thickness == 1.4:
            raise ZeroDivisionError("float division by zero")
        return real(spec, level, resolution, pressure)

    monkeypatch.setattr(sweep_mod, "run_level", flaky)
    s = make(rise=(6.0, 11.5, 2))  # dome_rise 11.5 mm needs a chamber taller than the template's 12 mm
    rows = run_sweep(s, tmp_path / "o", client=client).rows
    status = {(r["palm.wall_thickness"], r["palm.dome_rise"]): (r["status"], r["reason"]) for r in rows}
    assert len(rows) == 6
    assert status[(1.1, 6.0)] == ("analysis_failed", "arch level, 8 elements, palm-centre path: stopped after 2000 steps")
    assert status[(1.4, 6.0)] == ("error", "ZeroDivisionError: float division by zero")
    assert status[(0.8, 11.5)][0] == "invalid"
    assert status[(0.8, 11.5)][1].startswith("spec: palm.chamber_height: must be at least dome_rise + wall_thickness")
    assert status[(0.8, 6.0)] == ("ok", None)
    assert all(r["trigger_force_N"] is None and r["level"] is None for r in rows if r["status"] != "ok")

    monkeypatch.setattr(sweep_mod, "run_level", real)  # the bug is fixed: a resume runs its point again
    again = run_sweep(s, tmp_path / "o", client=client, resume=True, plots=False)
    assert again.ran == 1 and again.rows[4]["status"] == "ok"
    assert [r["status"] for r in again.rows] == ["ok", "invalid", "analysis_failed", "invalid", "ok", "invalid"]


def test_cli_sweep_on_a_running_scheduler(client, tmp_path, capsys):
    f = tmp_path / "s.yaml"
    f.write_text(f"base: {ROOT / 'templates' / 'gsg_paper.yaml'}\n"
                 "variables: {palm.wall_thickness: {range: [0.8, 1.4], count: 3}}\n"
                 "metrics: [trigger_force_N, bistability_margin]\nlevel: arch\nresolution: 8\n")
    out = tmp_path / "o"
    address = client.scheduler.address
    assert main(["sweep", str(f), "-o", str(out), "--scheduler", address]) == 0
    printed = capsys.readouterr()
    assert printed.out.splitlines() == ["3 points (3 run now): 3 ok, 0 analysis_failed, 0 invalid, 0 error",
                                        f"wrote {out}"]
    assert printed.err.splitlines()[-1].startswith("sweep: 3/3 points, 0 failed")
    assert main(["sweep", str(f), "-o", str(out), "--scheduler", address]) == 2
    assert main(["sweep", str(f), "-o", str(out), "--scheduler", address, "--resume", "--force"]) == 2
    assert main(["sweep", str(f), "-o", str(out), "--scheduler", address, "--resume"]) == 0
    assert capsys.readouterr().out.splitlines()[0] == "3 points (0 run now): 3 ok, 0 analysis_failed, 0 invalid, 0 error"
    assert sorted(p.name for p in (out / "plots").iterdir()) == ["bistability_margin.png", "trigger_force_N.png"]


def test_cli_unusable_scheduler_exit_2_nothing_written(tmp_path, capsys):
    f = tmp_path / "s.yaml"
    f.write_text(f"base: {ROOT / 'templates' / 'gsg_paper.yaml'}\n"
                 "variables: {palm.wall_thickness: {range: [0.8, 1.4], count: 3}}\n")
    assert main(["sweep", str(f), "-o", str(tmp_path / "o"), "--scheduler", "nonsense://x"]) == 2
    assert capsys.readouterr().err.startswith("error: --scheduler: cannot reach nonsense://x (unknown address scheme")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml"]


def test_cli_default_local_cluster_of_worker_processes(tmp_path, templates):
    f = tmp_path / "s.yaml"
    f.write_text(f"base: {ROOT / 'templates' / 'gsg_paper.yaml'}\n"
                 "variables: {palm.wall_thickness: {range: [1.0, 1.4], count: 2}}\n"
                 "metrics: [opening_force_N, bistability_margin]\nlevel: arch\nresolution: 8\n")
    assert main(["sweep", str(f), "-o", str(tmp_path / "o"), "--workers", "1"]) == 0
    rows = pq.read_table(tmp_path / "o" / "results.parquet").to_pylist()
    base = templates["gsg_paper"]
    for r in rows:
        alone = run_level(base.model_copy(update={"palm": base.palm.model_copy(
            update={"wall_thickness": r["palm.wall_thickness"]})}), "arch", 8, pressure=False).metrics
        # another process may sum in another order (its own BLAS threads): equal to rounding
        assert r["opening_force_N"] == pytest.approx(alone["opening_force_N"], rel=1e-9)
        assert r["bistability_margin"] == pytest.approx(alone["bistability_margin"], rel=1e-9)
    assert [r["palm.wall_thickness"] for r in rows] == [1.0, 1.4]
