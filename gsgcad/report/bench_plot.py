"""Time against error of the reduced palm levels (the `gsgcad bench` picture)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot_bench(result: dict, path: str) -> None:
    """Both panels are the palm-centre path's metrics: plotted against that path's own time
    (`point_time_s`, the trigger-force goal's), not both paths' (`wall_time_s`)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), dpi=120, sharey=True)
    markers = {"arch": "o", "shell": "s"}
    cases = [c for c, ref in result["reference"].items() if ref["status"] == "ok"]
    for ax, key, title in ((axes[0], "opening_rel_error", "opening force"), (axes[1], "trigger_rel_error", "trough (F_min)")):
        for ci, case in enumerate(cases):
            for level, mk in markers.items():
                rows = [r for r in result["rows"] if r["case"] == case and r["level"] == level
                        and r["status"] == "ok" and r[key] is not None]
                if rows:
                    ax.plot([r[key] for r in rows], [r["point_time_s"] for r in rows], marker=mk, color=f"C{ci}",
                            ls="-" if level == "arch" else "--", label=f"{case} {level}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(f"relative error of the {title} vs reference")
        ax.axvline(0.01, color="k", lw=0.6, ls=":")
        ax.set_title(title)
    axes[0].set_ylabel("median wall time of the palm-centre path (s)")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
