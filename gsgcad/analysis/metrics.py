"""Snap-through metrics (DESIGN.md §2) from the traced paths of a palm model.

Conventions: d >= 0 is the palm centre's travel towards the open state (mm); F is the force
pushing it there (N), positive while the palm resists. The path starts closed at (0, 0); a
bistable palm's F rises to F_open, falls through zero (the unstable equilibrium), reaches F_min < 0
and climbs back through zero at the open stable state. The same reading of the pressure path
gives the opening pressure (its F_open) and the closing pressure (the trough of the lobe that ends
at the open state).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SnapReading:
    """The extremes of one path: first maximum, the minimum after it, the open stable state.

    peak, trough: load factors (None when the path has no maximum / no later minimum);
    open_at: travel of the first stable zero-load state after the peak (None if there is none)."""

    peak: float | None
    peak_travel: float | None
    trough: float | None
    trough_travel: float | None
    open_at: float | None


def read_path(answer: dict, sign: float = -1.0) -> tuple[np.ndarray, np.ndarray, SnapReading]:
    """Travel d = sign × control and load F of a frame/shell answer, and its snap reading.

    The peak is the first critical point on the followed path that is a maximum (a limit point,
    or a bifurcation the path switched at, which a real structure takes as its maximum); the
    trough is the lowest load between the peak and the open stable state (refined critical points
    are path samples, so the lowest sample is the refined trough when there is one)."""
    d = sign * np.asarray(answer["path"]["displacement"], float)
    F = np.asarray(answer["path"]["load_factor"], float)
    crit = [c for c in answer["limit_points"] + answer["bifurcations"]
            if c["kind"] == "max" or c.get("switched")]
    index = {}
    for c in crit:
        hits = np.flatnonzero((F == c["load_factor"]) & (d == sign * c["displacement"]))
        if hits.size:
            index[hits[0]] = c
    if not index:
        return d, F, SnapReading(None, None, None, None, None)
    i_peak = min(index)
    opens = [sign * s["displacement"] for s in answer["stable_states"] if sign * s["displacement"] > d[i_peak]]
    open_at = min(opens) if opens else None
    end = len(F) if open_at is None else int(np.searchsorted(np.maximum.accumulate(d), open_at)) + 1
    seg = slice(i_peak, max(end, i_peak + 1))
    i_tr = i_peak + int(np.argmin(F[seg]))
    has_trough = i_tr > i_peak and F[i_tr] < F[i_peak]
    return d, F, SnapReading(
        peak=float(F[i_peak]), peak_travel=float(d[i_peak]),
        trough=float(F[i_tr]) if has_trough else None, trough_travel=float(d[i_tr]) if has_trough else None,
        open_at=open_at)


def _barrier(d: np.ndarray, F: np.ndarray, d_open: float) -> float:
    """Area of the negative lobe of F(d) ending at the open state, N·mm = mJ."""
    i_open = int(np.searchsorted(np.maximum.accumulate(d), d_open))
    i = i_open - 1
    while i > 0 and F[i] < 0:
        i -= 1
    # from the zero crossing before the lobe to the open state, both ends at F = 0
    w = F[i] / (F[i] - F[i + 1])
    d0 = d[i] + w * (d[i + 1] - d[i])
    dd = np.concatenate([[d0], d[i + 1:i_open], [d_open]])
    ff = np.concatenate([[0.0], F[i + 1:i_open], [0.0]])
    return float(-np.trapezoid(ff, dd))


def palm_centre_metrics(answer: dict) -> dict:
    """Metrics of the palm-centre (point load, load factors in N) path."""
    d, F, r = read_path(answer)
    out = {"opening_force_N": r.peak, "trigger_force_N": None, "bistable": False,
           "bistability_margin": 0.0, "energy_barrier_mJ": 0.0, "open_stroke_mm": None,
           "finger_opening_deg": None}
    if r.peak is None or r.trough is None or r.trough >= 0 or r.open_at is None:
        return out
    out.update(trigger_force_N=-r.trough, bistable=True, bistability_margin=-r.trough / r.peak,
               energy_barrier_mJ=_barrier(d, F, r.open_at), open_stroke_mm=r.open_at)
    rim = [s["record"] for s in answer["stable_states"] if "record" in s and abs(s["displacement"]) == r.open_at]
    if rim:
        # the joint and finger turn rigidly with the rim (nothing loads them on this path)
        out["finger_opening_deg"] = abs(math.degrees(next(iter(rim[0].values()))))
    return out


def pressure_metrics(answer: dict) -> dict:
    """Opening pressure (first maximum of the pressure path, kPa) and closing pressure (kPa): the
    vacuum that snaps the open state closed (DESIGN.md §2), the minimum of the negative lobe that
    ends at the open stable state (followed back from the open state, the path is the palm's under
    a growing vacuum, and the lobe's minimum is where it gives way). Reported only when the palm
    stays open at zero pressure. Between the opening pressure and the open state the path may pass
    other lobes (the shell's thin dome seven, gsg_paper two): they lie on unstable parts of the path
    (their zero crossings are unstable states), which no palm under a pump follows, so the first
    lobe past the opening pressure is no closing pressure (gsg_paper, shell: -0.26 kPa there, -0.145
    from the open state)."""
    d, p, r = read_path(answer)
    closing = None
    if r.trough is not None and r.trough < 0 and r.open_at is not None:
        peak = int(np.flatnonzero((p == r.peak) & (d == r.peak_travel))[0])
        closing = open_lobe(d, p, peak, r.open_at)
    return {"opening_pressure_kPa": r.peak, "closing_pressure_kPa": closing}


def open_lobe(d: np.ndarray, p: np.ndarray, start: int, open_at: float) -> float | None:
    """The lowest load of the negative lobe that ends where the path comes up through zero at
    travel `open_at` (the crossing after sample `start` nearest to it); None without one."""
    up = [i for i in range(start, len(p) - 1) if p[i] < 0 <= p[i + 1]]
    if not up:
        return None
    at = lambda i: d[i] + p[i] / (p[i] - p[i + 1]) * (d[i + 1] - d[i])  # noqa: E731
    end = min(up, key=lambda i: abs(at(i) - open_at))
    begin = end
    while begin > start and p[begin - 1] < 0:
        begin -= 1
    return float(p[begin:end + 1].min())


def vacuum_metrics(answer: dict) -> dict:
    """Closing pressure (kPa, negative) of a vacuum path: the chamber pressure traced from the open
    state falling below zero, to its first minimum, where the open palm gives way; None without one."""
    low = next((c for c in answer["limit_points"] if c["kind"] == "min"), None)
    return {"closing_pressure_kPa": None if low is None or low["load_factor"] >= 0 else low["load_factor"]}
