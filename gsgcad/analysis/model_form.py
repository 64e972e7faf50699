"""A reduced level's model-form error for one design, from what `gsgcad bench` measured.

The bench measures each level's error against the reference level on a handful of palms
(`level_errors.json`). One number for all of them, the worst, claimed too little where the rim
is stiff: the shell's junction was fitted on rims thinner than the dome, and on the paper's palm
with its rim wall 2 and 3.5 times as thick (1.2 and 2.1 mm) its opening pressure is 2.5 and 6.2 %
low against 1.2 % high (64 elements against the references at 8): the dome, held nearer clamped,
is where the shell's dome alone opens low (2.0-6.6 % clamped, 0.9-3.2 % high on a roller; README,
the dome alone).
So the error is read against the rim's stiffness, the rim-to-dome wall thickness ratio
rim_thickness / wall_thickness: the worst error the bench measured on any palm whose rim is no
stiffer than the design's, linear between the ratios where that worst rises (a running maximum
over the measured palms in order of the ratio). Outside the measured ratios no error is claimed.
"""

from __future__ import annotations

from typing import Callable, NamedTuple

from gsgcad.spec import GripperSpec


def work_scale(metrics: dict) -> float | None:
    """F_open x open stroke (N mm = mJ), the scale of the energy barrier's error; None unless the
    palm is bistable (a monostable palm's barrier is no barrier)."""
    f, s = metrics.get("opening_force_N"), metrics.get("open_stroke_mm")
    return None if not metrics.get("bistable") or f is None or s is None else f * s


class OwnError(NamedTuple):
    """A metric with its own error estimate: `key` in level_errors.json and the bench's rows, the
    `metric`, `name` in the answer's `model`, and the `scale` its error is measured against (None:
    the metric itself)."""

    key: str
    metric: str
    name: str
    scale: Callable[[dict], float | None] | None = None


# The metrics that carry their own error estimate, apart from the forces and pressures the
# tolerance is about. Each is the worst the bench measured over every palm (these follow the dome,
# not the rim: the finger opening's and the stroke's worst are on templates, the barrier's on the
# thin dome). The energy barrier's is relative to the work scale F_open x open stroke (as the
# trough's to F_open): near the monostable border the barrier itself goes to zero.
OWN_ERRORS = (OwnError("finger_rel_error", "finger_opening_deg", "finger_opening_rel_error"),
              OwnError("stroke_rel_error", "open_stroke_mm", "open_stroke_rel_error"),
              OwnError("barrier_rel_error", "energy_barrier_mJ", "energy_barrier_rel_error", work_scale))


def rim_ratio(spec: GripperSpec) -> float:
    """The rim wall's thickness over the dome's (dimensionless): how stiffly the rim holds the dome.
    Rounded to 9 digits, as stored: a design on a measured ratio reads as that ratio (0.6 / 1.5,
    the thick dome's, is 0.39999999999999997 unrounded, which fell outside the measured 0.4-2.1)."""
    return round(spec.palm.rim_thickness / spec.palm.wall_thickness, 9)


def rim_envelope(points: list[tuple[float, float]], ratio: float) -> float | None:
    """The worst error of the measured (rim ratio, error) `points` among rims no stiffer than
    `ratio`, linear between the ratios where it rises; None outside the measured ratios."""
    if not points:
        return None
    worst_at: dict[float, float] = {}
    for x, e in points:
        worst_at[x] = max(e, worst_at.get(x, e))
    xs = sorted(worst_at)
    if not xs[0] <= ratio <= xs[-1]:
        return None
    records = []  # (ratio, running maximum) where the running maximum rises
    for x in xs:
        if not records or worst_at[x] > records[-1][1]:
            records.append((x, worst_at[x]))
    below = [r for r in records if r[0] <= ratio]
    above = [r for r in records if r[0] > ratio]
    (x0, e0) = below[-1]
    if not above:
        return e0
    (x1, e1) = above[0]
    return e0 + (e1 - e0) * (ratio - x0) / (x1 - x0)


def design_error(level_table: dict, spec: GripperSpec) -> dict:
    """One level's entry of `level_errors.json` for `spec`: `rel_error` from its measured points
    (`by_rim`) at the spec's rim ratio (None outside them), the OWN_ERRORS as measured (their worst
    over every palm), and `source` saying which. A table without points (an old one) gives its
    single worst error."""
    points = level_table.get("by_rim")
    if not points:
        return dict(level_table)
    ratio = rim_ratio(spec)
    measured = [(p["rim_ratio"], p["rel_error"]) for p in points if p["rel_error"] is not None]
    e = rim_envelope(measured, ratio)
    if not measured:
        where = "no palm measured by rim: no error measured"
    else:
        span = f"{min(x for x, _ in measured):.3g}-{max(x for x, _ in measured):.3g}"
        where = (f"rim/wall thickness {ratio:.3g}: the worst of the measured palms with rims no stiffer "
                 f"(measured at {span})" if e is not None else
                 f"rim/wall thickness {ratio:.3g} is outside the measured {span}: no error measured")
    return {"rel_error": e, **{own.key: level_table.get(own.key) for own in OWN_ERRORS},
            "source": f"{level_table['source']}; {where}"}
