"""The palm-centre path as a designer wants to see it: force against travel with the critical
points and the stable states, the stored energy beneath, and, where they were traced, the pump's
two paths: the chamber pressure from the closed state to the opening pressure, and the vacuum from
the open state to the closing pressure (matplotlib Agg)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.integrate import cumulative_trapezoid  # noqa: E402

from gsgcad.report.analysis_text import error_text  # noqa: E402


def plot_palm(result: dict, point_answer: dict, path: str, pressure: dict | None = None,
              vacuum: dict | None = None) -> None:
    """PNG: F (N) and energy (mJ) against the palm centre's travel towards the open state (mm), and
    the chamber pressure (kPa) of the `pressure` and `vacuum` answers (path load factors in kPa)."""
    d = -np.asarray(point_answer["path"]["displacement"], float)
    F = np.asarray(point_answer["path"]["load_factor"], float)
    stable = np.asarray(point_answer["path"]["stable"], bool)
    if result["open_stroke_mm"] is not None:
        # past the open state the everted dome only stiffens: show the snap, not that wall
        keep = d <= 1.15 * result["open_stroke_mm"]
        d, F, stable = d[keep], F[keep], stable[keep]
    pump = [a for a in (pressure, vacuum) if a is not None]
    fig, axes = plt.subplots(2 + bool(pump), 1, figsize=(7.0, 6.4 + 2.4 * bool(pump)), dpi=120, sharex=True,
                             gridspec_kw={"height_ratios": [2, 1] + [1.2] * bool(pump)})
    ax, ae = axes[:2]
    # one line per style, NaN where the other style runs, so dashes keep their rhythm
    both = np.r_[stable[:-1] & stable[1:], False]
    solid = np.where(both | np.r_[False, both[:-1]], F, np.nan)
    dashed = np.where(~both | np.r_[False, ~both[:-1]], F, np.nan)
    ax.plot(d, solid, color="C0", lw=1.8, label="palm-centre path, stable")
    ax.plot(d, dashed, color="C0", lw=1.8, ls="--", label="unstable")
    ax.axhline(0, color="k", lw=0.5)
    # each marked value with its estimated error as a bar (model.error_by_metric; none: no bar)
    bar = result["model"].get("error_by_metric", {}).get
    pm = lambda key: f" {error_text(result, key)}" if bar(key) is not None else ""  # noqa: E731
    if result["opening_force_N"] is not None:
        i = int(np.argmax(F == result["opening_force_N"]))
        ax.errorbar(d[i], F[i], yerr=bar("opening_force_N"), fmt="v", color="C3", ms=8, capsize=3,
                    label=f"opening force {result['opening_force_N']:.3g}{pm('opening_force_N')} N")
    if result["trigger_force_N"] is not None:
        i = int(np.argmax(F == -result["trigger_force_N"]))
        ax.errorbar(d[i], F[i], yerr=bar("trigger_force_N"), fmt="^", color="C1", ms=8, capsize=3,
                    label=f"trigger force {result['trigger_force_N']:.3g}{pm('trigger_force_N')} N")
    ax.plot([0], [0], "o", color="C2", ms=8, mfc="none", mew=2, label="closed (as molded)")
    if result["open_stroke_mm"] is not None:
        ax.errorbar([result["open_stroke_mm"]], [0], xerr=bar("open_stroke_mm"), fmt="o", color="C4", ms=8, mfc="none",
                    mew=2, capsize=3, label=f"open, stroke {result['open_stroke_mm']:.3g}{pm('open_stroke_mm')} mm")
    ax.set_ylabel("force on the palm centre (N)")
    m = result["model"]
    ax.set_title(f"{result['name']}: {m['level']} level, {m['resolution']} elements, "
                 "est. error " + ("unknown" if m["estimated_rel_error"] is None else f"{m['estimated_rel_error']:.2g}"))
    ax.legend(fontsize=8)
    energy = cumulative_trapezoid(F, d, initial=0.0)
    ae.plot(d, energy, color="C5")
    ae.set_ylabel("stored energy (mJ)")
    if pump:
        ap = axes[2]
        for answer, label, key, colour in ((pressure, "pressure from the closed state", "opening_pressure_kPa", "C3"),
                                           (vacuum, "vacuum from the open state", "closing_pressure_kPa", "C1")):
            if answer is None:
                continue
            dp = -np.asarray(answer["path"]["displacement"], float)
            p = np.asarray(answer["path"]["load_factor"], float)
            ap.plot(dp, p, color=colour, lw=1.6, label=label)
            if result.get(key) is not None:
                i = int(np.argmin(np.abs(p - result[key])))
                ap.errorbar(dp[i], p[i], yerr=bar(key), fmt="v" if key.startswith("opening") else "^", color=colour,
                            ms=8, capsize=3, label=f"{key.split('_')[0]} pressure {result[key]:.3g}{pm(key)} kPa")
        ap.axhline(0, color="k", lw=0.5)
        ap.set_ylabel("chamber pressure (kPa)")
        ap.legend(fontsize=8)
    axes[-1].set_xlabel("palm-centre travel towards the open state (mm)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
