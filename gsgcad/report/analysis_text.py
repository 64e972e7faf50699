"""The `gsgcad analyze` answer as text."""

from __future__ import annotations

from gsgcad.analysis.uncertainty import margin_within_error

MAY_BE_MONOSTABLE = "(by a margin within its error: it may be monostable)"

ROWS = (("opening_force_N", "opening force", "N"), ("trigger_force_N", "trigger force", "N"),
        ("bistable", "bistable", ""), ("bistability_margin", "bistability margin", ""),
        ("energy_barrier_mJ", "energy barrier", "mJ"), ("open_stroke_mm", "open stroke", "mm"),
        ("opening_pressure_kPa", "opening pressure", "kPa"), ("closing_pressure_kPa", "closing pressure", "kPa"),
        ("finger_opening_deg", "finger opening", "deg"))


def value_text(x, unit: str = "") -> str:
    """A metric as people read it: — for none, yes/no for flags, 4 significant digits and its unit."""
    if x is None:
        return "—"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.4g} {unit}".strip()


def onset_lines(result: dict) -> list[str]:
    """A sentence per path on which the shell finds the palm bifurcating before its maximum."""
    out = []
    onset = result.get("asymmetric_onset") or {}
    for path, label, unit in (("point", "opening force", "N"), ("pressure", "opening pressure", "kPa")):
        o = onset.get(path)
        if o and o["n"] is not None:
            out.append(f"uneven opening: cos {o['n']}θ bifurcation at {o['load']:.4g} {unit}, "
                       f"{o['fraction_of_opening']:.1%} of the axisymmetric {label} (shell check; "
                       f"a real palm starts to open unevenly there)")
    o = onset.get("vacuum")
    if o and o["n"] is not None:
        out.append(f"uneven closing: cos {o['n']}θ bifurcation at {o['load']:.4g} kPa, "
                   f"{o['fraction_of_closing']:.1%} of the axisymmetric closing pressure (shell check; "
                   f"under vacuum the open palm starts to close unevenly there)")
    return out


def analysis_summary(result: dict) -> str:
    lines = [f"{result['name']}"]
    for key, label, unit in ROWS:
        if key in result:
            pm = error_text(result, key)
            lines.append(f"  {label:<20}{value_text(result[key]):>10} {unit:<4}{' ' + pm if pm else ''}".rstrip())
    lines += [f"  {result['bistability_note']}"] if result.get("bistability_note") else []
    lines += [f"  {line}" for line in onset_lines(result)]
    m = result["model"]
    met = "meets" if m["tolerance_met"] else "DOES NOT meet"
    e = lambda x: "unknown" if x is None else f"{x:.2g}"  # noqa: E731
    lines.append(f"model: {m['level']} level, {m['resolution']} elements, estimated relative error "
                 f"{e(m['estimated_rel_error'])} (discretisation {e(m['discretisation_rel_error'])} + model form "
                 f"{e(m['model_form_rel_error'])}: {m['model_form_source']}); {met} the tolerance {m['tolerance']:g}; "
                 f"{own_estimates(m)}; {m['wall_time_s']:.3g} s")
    return "\n".join(lines)


def error_text(result: dict, key: str) -> str | None:
    """A metric's estimated error as the answer prints it: "± e" in the metric's unit
    (model.error_by_metric), for `bistable` the note that its margin lies within its error, None
    where there is no estimate."""
    if key == "bistable" and margin_within_error(result):
        return MAY_BE_MONOSTABLE
    e = result["model"].get("error_by_metric", {}).get(key)
    return None if e is None else f"± {e:.2g}"


def own_estimates(model: dict) -> str:
    """The metrics with their own estimated relative error (`model_form.OWN_ERRORS`), in words."""
    e = lambda x: "unknown" if x is None else f"{x:.2g}"  # noqa: E731
    return (f"their own estimates: finger opening {e(model.get('finger_opening_rel_error'))}, open stroke "
            f"{e(model.get('open_stroke_rel_error'))}, energy barrier {e(model.get('energy_barrier_rel_error'))}")
