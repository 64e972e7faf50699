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
from scipy.interpolate import CubicSpline

from gsgcad.analysis.snap_metrics import linear_zero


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


_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(5)  # exact on each step: F d' is a quintic there


def _barrier(d: np.ndarray, F: np.ndarray, d_open: float, branch: np.ndarray | None = None) -> float:
    """Area of the negative lobe of F(d) ending at the open state, N·mm = mJ.

    The lobe's samples are the continuation's steps, a dozen or two: the trapezoidal rule on them
    read the barrier 0.4-1.5 % low on the bench's bistable palms at 16 shell elements (5.6 % near
    the border) against steps a quarter as long. Cubic splines of d and F in the samples' chord
    length (the path may turn back in d) read it within 0.05 % there. A path that switches branch
    (`branch`, per sample) turns a corner there: one spline per branch, straight between them. The
    lobe runs from F's zero where it falls below zero before the lobe to its zero at the open state
    (a refined zero-load state lies within ~1e-10 of F = 0, on either side)."""
    i_open = int(np.searchsorted(np.maximum.accumulate(d), d_open))
    i = i_open - 1
    while i > 0 and F[i] < 0:
        i -= 1
    lo, hi = max(i - 1, 0), min(i_open + 2, len(d))
    neg = F[lo:hi] < 0
    falls = lo + np.flatnonzero(~neg[:-1] & neg[1:])
    rises = lo + np.flatnonzero(neg[:-1] & ~neg[1:])
    rises = rises[rises > falls[0]] if falls.size else rises
    if not falls.size or not rises.size or not np.all(np.isfinite(d[lo:hi]) & np.isfinite(F[lo:hi])):
        return _trapezoid_barrier(d, F, i, i_open, d_open)  # the lobe is not bracketed by samples
    a, b = falls[0], rises[0]
    br = np.zeros(len(d), int) if branch is None else np.asarray(branch)
    # pieces as index ranges: each branch's run of samples, and the straight step between two runs
    new = lo + 1 + np.flatnonzero(np.diff(br[lo:hi]) != 0)
    runs = list(zip([lo, *new], [*(new - 1), hi - 1]))
    pieces = runs + [(j1, j1 + 1) for _, j1 in runs[:-1]]
    return -sum(_piece_area(d[j0:j1 + 1], F[j0:j1 + 1], a - j0, b - j0) for j0, j1 in pieces)


def _piece_area(dd: np.ndarray, ff: np.ndarray, fall: int, rise: int) -> float:
    """∫ F dd over the part of one smooth piece of the path inside the lobe, whose F falls through
    zero in the piece's step `fall` (from sample fall to fall + 1) and rises back in step `rise`
    (indices local to the piece; out of range where the lobe begins before it or ends after it):
    on cubic splines in chord length from 4 samples up, else straight."""
    last = len(dd) - 1
    if fall > last - 1 or rise < 0 or last < 1:
        return 0.0
    if len(dd) >= 4:
        span = lambda x: max(float(np.ptp(x)), 1e-300)  # noqa: E731
        tau = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(dd) / span(dd), np.diff(ff) / span(ff)))])
        if np.all(np.diff(tau) > 0):
            spline = CubicSpline(tau, np.column_stack([dd, ff]))  # (d, F) of the chord length
            t0 = _zero(spline, tau, ff, fall) if fall >= 0 else tau[0]
            t1 = _zero(spline, tau, ff, rise) if rise <= last - 1 else tau[-1]
            knots = np.concatenate([[t0], tau[(tau > t0) & (tau < t1)], [t1]])
            mid, half = (knots[1:] + knots[:-1]) / 2, (knots[1:] - knots[:-1]) / 2
            t = (mid[:, None] + half[:, None] * _GAUSS_X).ravel()
            integrand = (spline(t)[:, 1] * spline(t, 1)[:, 0]).reshape(mid.size, -1)
            return float(np.sum(half * (integrand @ _GAUSS_W)))
    start, end = max(fall, 0), min(rise + 1, last)
    x, y = np.array(dd[start:end + 1], float), np.array(ff[start:end + 1], float)
    if fall >= 0:  # the linear zero in the first step
        x[0], y[0] = linear_zero(dd, ff, fall), 0.0
    if rise <= last - 1:
        x[-1], y[-1] = linear_zero(dd, ff, rise), 0.0
    return float(np.trapezoid(y, x))


def _zero(spline: CubicSpline, tau: np.ndarray, ff: np.ndarray, k: int) -> float:
    """The spline's zero of F between samples k and k + 1, where F changes sign (the linear one if
    the cubic has none there: it can only be within rounding of a sample that is itself ~0)."""
    h = tau[k + 1] - tau[k]
    roots = np.roots(spline.c[:, k, 1])  # F's cubic on step k, in tau - tau[k]
    real = roots[np.isreal(roots)].real
    inside = real[(real >= 0) & (real <= h)]
    return float(tau[k] + inside[0]) if inside.size else linear_zero(tau, ff, k)


def _trapezoid_barrier(d: np.ndarray, F: np.ndarray, i: int, i_open: int, d_open: float) -> float:
    """The lobe's area by the trapezoidal rule, from the linear zero crossing after sample i to
    the open state at d_open."""
    dd = np.concatenate([[linear_zero(d, F, i)], d[i + 1:i_open], [d_open]])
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
               energy_barrier_mJ=_barrier(d, F, r.open_at, answer["path"].get("branch")), open_stroke_mm=r.open_at)
    rim = [s["record"] for s in answer["stable_states"] if "record" in s and abs(s["displacement"]) == r.open_at]
    if rim:
        # the joint and finger turn rigidly with the rim (nothing loads them on this path)
        out["finger_opening_deg"] = abs(math.degrees(next(iter(rim[0].values()))))
    return out


def bistability_note(answer: dict) -> str | None:
    """Why a palm-centre path (point load, load factors in N) shows no bistable palm, in words a
    designer can act on (how far from bistable it is); None when it is bistable."""
    d, F, r = read_path(answer)
    if r.peak is None:
        return (f"no snap-through: the palm-centre force rises to {F[-1]:.3g} N over the {d[-1]:.3g} mm traced "
                f"without a maximum (the dome dimples, it does not snap)")
    if r.trough is None or r.trough >= 0:
        low = r.trough if r.trough is not None else r.peak
        return (f"snaps but does not stay open: past the opening force the palm-centre force falls only to "
                f"{low:.3g} N ({low / r.peak:.0%} of it); a bistable palm's falls below zero")
    if r.open_at is None:
        return (f"the palm-centre force falls below zero past its peak (to {r.trough:.3g} N) but does not come "
                f"back to zero over the {d[-1]:.3g} mm traced: no open state found")
    return None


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
