"""`gsgcad bench`'s error bookkeeping on hand-made rows: what the model-form errors are made of."""

import pytest

from gsgcad.analysis.bench import (BENCH_RESOLUTIONS, _errors, _own_error, _relative_error, bench_table, goal_lines,
                                   level_form_errors)
from gsgcad.analysis.model_form import OWN_ERRORS

BARRIER = next(own for own in OWN_ERRORS if own.metric == "energy_barrier_mJ")


def test_errors_are_relative_to_the_reference_opening_force():
    ref = {"opening_force_N": 0.30, "F_min_N": 0.02}  # a monostable reference
    # a bistable level: its trough is minus its trigger force
    eo, et = _errors({"opening_force_N": 0.33, "trigger_force_N": 0.10}, ref)
    assert eo == pytest.approx(0.1) and et == pytest.approx(0.12 / 0.30)
    # a monostable level reports its positive trough
    eo, et = _errors({"opening_force_N": 0.27, "trigger_force_N": None, "F_min_N": 0.05}, ref)
    assert eo == pytest.approx(0.1) and et == pytest.approx(0.1)
    assert _errors({"opening_force_N": None}, ref) == (None, None)


def _row(case, level, n, eo=None, et=None, status="ok", ep=None):
    return {"case": case, "level": level, "resolution": n, "status": status, "wall_time_s": 0.01,
            "opening_rel_error": eo, "trigger_rel_error": et, "pressure_rel_error": ep}


def test_pressure_error_enters_the_model_form_error_and_the_finger_error_its_own():
    p, c = "opening_pressure_kPa", "closing_pressure_kPa"
    assert _relative_error({p: 2.2}, {p: 2.0}, p) == pytest.approx(0.1)
    assert _relative_error({p: None}, {p: 2.0}, p) is None
    # the closing pressure's error is relative to the opening pressure: it stays defined near zero
    assert _relative_error({c: -0.02}, {p: 2.0, c: 0.0}, c, p) == pytest.approx(0.01)
    fine = BENCH_RESOLUTIONS["shell"][-1]
    rows = [_row("a", "shell", fine, 0.02, 0.01, ep=0.3), _row("b", "shell", fine, 0.05, 0.04)]
    assert level_form_errors(rows)["shell"]["rel_error"] == pytest.approx(0.3)
    rows[0]["closing_rel_error"] = 0.35
    assert level_form_errors(rows)["shell"]["rel_error"] == pytest.approx(0.35)
    rows[1]["finger_rel_error"] = 0.4
    out = level_form_errors(rows)["shell"]
    assert out["rel_error"] == pytest.approx(0.35) and out["finger_rel_error"] == pytest.approx(0.4)


def test_the_stroke_and_the_energy_barrier_carry_their_own_errors_the_barrier_s_of_the_work_scale():
    ref = {"bistable": True, "opening_force_N": 0.3, "open_stroke_mm": 15.0, "energy_barrier_mJ": 0.09}
    mine = {"bistable": True, "opening_force_N": 0.31, "open_stroke_mm": 14.7, "energy_barrier_mJ": 0.0855}
    assert _relative_error(mine, ref, "open_stroke_mm") == pytest.approx(0.02)
    # 5 % of the barrier, 0.1 % of F_open x stroke (4.5 mJ): near the border the barrier goes to 0
    assert _own_error(mine, ref, BARRIER) == pytest.approx(0.0045 / 4.5)
    assert _own_error(mine | {"bistable": False}, ref, BARRIER) is None
    assert _own_error(mine, ref | {"bistable": False}, BARRIER) is None
    fine = BENCH_RESOLUTIONS["shell"][-1]
    rows = [_row("a", "shell", fine, 0.01, 0.01) | {"stroke_rel_error": 0.02, "barrier_rel_error": 0.001},
            _row("b", "shell", fine, 0.01, 0.01) | {"stroke_rel_error": 0.01, "barrier_rel_error": None},
            _row("c", "shell", BENCH_RESOLUTIONS["shell"][0], 0.01, 0.01) | {"stroke_rel_error": 0.5}]
    out = level_form_errors(rows)["shell"]
    # neither enters the forces' and pressures' model-form error; each is its own worst at the finest
    assert out["rel_error"] == pytest.approx(0.01)
    assert out["stroke_rel_error"] == pytest.approx(0.02) and out["barrier_rel_error"] == pytest.approx(0.001)
    table = bench_table({"rows": rows, "reference": {}, "level_errors": {"shell": out}})
    assert "open stroke 0.0200; energy barrier 0.0010" in table


def test_model_form_error_is_the_worst_at_the_finest_resolution_and_names_failures():
    fine_arch, fine_shell = BENCH_RESOLUTIONS["arch"][-1], BENCH_RESOLUTIONS["shell"][-1]
    rows = [
        _row("a", "arch", BENCH_RESOLUTIONS["arch"][0], 0.9, 0.9),  # coarse: not the level's form error
        _row("a", "arch", fine_arch, 0.2, 0.4),
        _row("b", "arch", fine_arch, 0.5, None),
        _row("c", "arch", fine_arch, status="no equilibrium"),
        _row("a", "shell", fine_shell, status="no equilibrium"),
    ]
    out = level_form_errors(rows, {"a": {"status": "ok"}, "d": {"status": "no equilibrium"}})
    assert out["arch"]["rel_error"] == pytest.approx(0.5)
    assert out["arch"]["source"].endswith("the reference failed on d")
    assert "on a, b" in out["arch"]["source"] and "arch failed on c" in out["arch"]["source"]
    # a level no geometry answered has no measured error: unknown, never small
    assert out["shell"]["rel_error"] is None and "shell failed on a" in out["shell"]["source"]
    table = bench_table({"rows": rows, "reference": {}, "level_errors": out})
    assert "failed: no equilibrium" in table and "model-form error, shell: unknown" in table


def test_each_geometry_s_worst_error_is_kept_with_its_rim_ratio():
    fine = BENCH_RESOLUTIONS["shell"][-1]
    rows = [_row("a", "shell", fine, 0.01, 0.02, ep=0.015), _row("b", "shell", fine, 0.03, 0.01, ep=0.06),
            _row("c", "shell", fine, 0.02, 0.02)]
    ref = {"a": {"status": "ok", "rim_ratio": 0.6}, "b": {"status": "ok", "rim_ratio": 2.0}, "c": {"status": "ok"}}
    out = level_form_errors(rows, ref)["shell"]
    assert out["rel_error"] == pytest.approx(0.06)
    # c has no rim ratio: it counts in the worst, not among the points read by rim
    assert out["by_rim"] == [{"case": "a", "rim_ratio": 0.6, "rel_error": pytest.approx(0.02)},
                             {"case": "b", "rim_ratio": 2.0, "rel_error": pytest.approx(0.06)}]


def test_the_goal_lines_name_each_case_s_fastest_row_within_1_percent_and_its_time():
    ref = {"a": {"status": "ok", "opening_force_N": 0.3, "F_min_N": -0.05, "opening_pressure_kPa": 1.8,
                 "closing_pressure_kPa": -0.1, "finger_opening_deg": 45.0, "open_stroke_mm": 15.0},
           "m": {"status": "ok", "opening_force_N": 0.3, "F_min_N": 0.1, "opening_pressure_kPa": 2.8,
                 "closing_pressure_kPa": None, "finger_opening_deg": None, "open_stroke_mm": None}}
    errs = {"opening_rel_error": 0.005, "trigger_rel_error": 0.004, "pressure_rel_error": 0.009,
            "closing_rel_error": 0.001, "finger_rel_error": 0.008, "stroke_rel_error": 0.002, "barrier_rel_error": 0.0001}
    rows = [_row("a", "shell", 16) | errs | {"point_time_s": 0.015, "wall_time_s": 0.03},
            _row("a", "shell", 8) | errs | {"trigger_rel_error": 0.02, "point_time_s": 0.008, "wall_time_s": 0.015},
            # a monostable reference has no finger opening: none needed; its opening pressure is 2 % off
            _row("m", "shell", 16) | errs | {"finger_rel_error": None, "stroke_rel_error": None, "barrier_rel_error": None,
                                           "closing_rel_error": None, "pressure_rel_error": 0.02,
                                           "point_time_s": 0.025, "wall_time_s": 0.04}]
    trigger, every = goal_lines(rows, ref)
    assert trigger.endswith("a shell 16 (15 ms); m shell 16 (25 ms, too slow)")
    assert every.endswith("a shell 16 (30 ms); m none")
    # a row missing an error the reference has (no open state at this level) does not meet it
    rows[0]["finger_rel_error"] = None
    assert goal_lines(rows, ref)[1].endswith("a none; m none")
