"""Outputs of `gsgcad optimize` in a folder: `optimized.yaml` (a spec that build, molds and analyze
take as is), `report.md` (design table baseline against optimum, every target's value and margin,
force–displacement curves of both, convergence, evaluations and time), `history.csv` (every IPOPT
iteration of every solve) and the plots `curves.png`, `convergence.png` (matplotlib Agg)."""

from __future__ import annotations

import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

from gsgcad.design.arch_casadi import PALM_FIELDS  # noqa: E402
from gsgcad.design.optimize import Outcome  # noqa: E402
from gsgcad.design.run import spec_value  # noqa: E402
from gsgcad.design.sand import grasped  # noqa: E402
from gsgcad.report.analysis_text import value_text  # noqa: E402
from gsgcad.spec import spec_to_dict  # noqa: E402


def write_outputs(out: Outcome, folder: Path) -> None:
    folder = Path(folder)
    (folder / "optimized.yaml").write_text(
        f"# gsgcad optimize {out.run.source}: verified at the {out.run.model.verify.level} level (see report.md)\n"
        + yaml.safe_dump(spec_to_dict(out.spec), sort_keys=False), encoding="utf-8")
    _history(out, folder / "history.csv")
    _curves(out, folder / "curves.png")
    _convergence(out, folder / "convergence.png")
    (folder / "report.md").write_text(report_text(out), encoding="utf-8")


def _history(out: Outcome, path: Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["solve", "round", "iteration", "objective", "inf_pr", "inf_du"])
        for k, (rnd, res) in enumerate(out.rounds):
            for row in res.iterations:
                w.writerow([k, rnd, row["iteration"], f"{row['objective']:.10g}", f"{row['inf_pr']:.3e}",
                            f"{row['inf_du']:.3e}"])


def _curves(out: Outcome, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7.0, 4.4), dpi=120)
    for ver, label, color in ((out.baseline, "baseline", "0.5"), (out.optimum, "optimum", "C0")):
        ans = ver.runs[0].point
        d, F = -np.asarray(ans["path"]["displacement"]), np.asarray(ans["path"]["load_factor"])
        stroke = ver.metrics.get("open_stroke_mm")
        if stroke:  # past the open state the everted dome only stiffens: show the snap, not that wall
            keep = d <= 1.1 * stroke
            d, F = d[keep], F[keep]
        ax.plot(d, F, color=color, lw=1.6, label=f"{label} ({ver.models[0]['resolution']} elements)")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("palm-centre travel towards the open state, mm")
    ax.set_ylabel("force, N")
    ax.set_title(f"palm-centre path, {out.optimum.models[0]['level']} level")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _convergence(out: Outcome, path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7.0, 4.0), dpi=120)
    k0 = 0
    for k, (_, res) in enumerate(out.rounds):
        it = np.arange(len(res.iterations)) + k0
        ax.semilogy(it, [max(r["inf_pr"], 1e-16) for r in res.iterations], color="C0", lw=1.2,
                    label="primal infeasibility" if k == 0 else None)
        ax.semilogy(it, [max(r["inf_du"], 1e-16) for r in res.iterations], color="C1", lw=1.2,
                    label="dual infeasibility" if k == 0 else None)
        k0 += len(res.iterations)
        ax.axvline(k0 - 0.5, color="0.8", lw=0.8)
    ax.set_xlabel("IPOPT iteration (all solves in order; grey: a new solve)")
    ax.set_ylabel("infeasibility")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def target_rows(out: Outcome) -> list[tuple]:
    """(target, side, bound, verified worst value, margin, met) of every target bound."""
    rows = []
    for (name, side), v in out.optimum.worst.items():
        bound = getattr(out.run.targets[name], side)
        margin = None if v is None else (v - bound if side == "min" else bound - v)
        met = v is not None and margin >= -out.optimum.error * abs(bound)
        rows.append((name, side, bound, v, margin, met))
    return rows


def _mapping(out: Outcome) -> list[str]:
    """The space-mapping rounds: each target's arch value in the solve, the correction the solve
    applied to it and the value verified at the other level, and the time the verifications took."""
    level = out.optimum.models[0]["level"]
    L = ["", f"## Space mapping (the arch solve corrected to the {level} level)", "",
         f"Each round solves at the arch level with every target's value and the objective's corrected (times "
         f"the factor, a power law in the variables, plus the shift) so it equals the {level} level's at the last "
         f"design verified, then verifies there; `start` is the start's verification, where the first correction "
         f"was formed (its exponents by differences over each variable).", "",
         f"| round | target | arch value (solve) | factor | shift | {level} value |", "|---|---|---|---|---|---|"]
    for r in out.mapping:
        for k, c in r["correction"].items():
            L.append(f"| {r['round']} | `{k}` | {value_text(r['model'].get(k))} | {c['factor']:.4g} | "
                     f"{value_text(c['shift'])} | {value_text(r['verified'].get(k))} |")
    t = sum(r["verify_time_s"] for r in out.mapping)
    L += ["", f"{len(out.mapping)} verifications (the start's included); the {level}-level verifications took {t:.1f} s "
          f"of the {out.wall_time_s:.1f} s."]
    return L


def report_text(out: Outcome) -> str:
    run = out.run
    L = [f"# Optimisation of `{run.base.name}` ({run.source})", ""]
    L += ["## Design", "", "| variable | bounds | baseline | start | optimum |", "|---|---|---|---|---|"]
    for p, (lo, hi) in run.variables.items():
        base = spec_value(run.base, p)
        L.append(f"| `{p}` | [{lo:g}, {hi:g}] | {base:.4g} | {out.x_start[p]:.4g} | {out.x[p]:.4g} |")
    # the grasp's closure depends on every dimension (joint and fingers too): nothing is idle then
    idle = [] if grasped(run) else [p for p in run.variables if p.removeprefix("palm.") not in PALM_FIELDS]
    if idle:
        L += ["", "No metric of the arch model depends on " + ", ".join(f"`{p}`" for p in idle) +
              " (the arch is the palm's section): only the spec's rules and the start move "
              + ("it." if len(idle) == 1 else "them.")]
    level = out.optimum.models[0]["level"]
    L += ["", f"## Targets (verified with the full traced path, {level} level)", "",
          "| target | bound | verified value | margin | met |", "|---|---|---|---|---|"]
    for name, side, bound, v, margin, met in target_rows(out):
        L.append(f"| `{name}` | {side} {bound:g} | {value_text(v)} | {value_text(margin)} | {'yes' if met else 'NO'} |")
    if run.model.robust:
        box = ", ".join(f"{k} ±{v:g}" for k, v in run.model.robust.items())
        L += ["", f"Values are the worst over the robust box ({box}; {len(out.optimum.runs)} corner analyses, "
              "E_rel applied by scaling the force-like metrics and the grasp's elastic drive terms, exact in this "
              "linear-elastic model)."]
    ob = run.model.objective
    if ob is not None:
        key = "minimize" if ob.sign > 0 else "maximize"
        b = out.baseline.metrics.get(ob.name, None) if ob.name not in run.variables else spec_value(run.base, ob.name)
        o = out.optimum.metrics.get(ob.name, None) if ob.name not in run.variables else out.x[ob.name]
        L += ["", f"Objective: {key} `{ob.name}`: baseline {value_text(b)}, optimum {value_text(o)}."]
    L += ["", "## Metrics", "", "| metric | baseline | optimum |", "|---|---|---|"]
    for k in out.optimum.metrics:
        L.append(f"| `{k}` | {value_text(out.baseline.metrics.get(k))} | {value_text(out.optimum.metrics[k])} |")
    m = out.optimum.models[0]
    L += ["", f"Model: {level} level, {m['resolution']} elements (compared with {m['compared_with_resolution']}), "
          f"estimated discretisation error {value_text(m['discretisation_rel_error'])} (relative); model-form error "
          f"against the reference level: {value_text(m['model_form_rel_error'])} ({m['model_form_source']}): the targets "
          f"hold for the {level} model; that error is not in the margins. A target counts as met within the "
          f"verification's discretisation error ({out.optimum.error:.2g} relative)."]
    if level != "arch":
        L += _mapping(out)
    objs = grasped(run)
    if objs:
        L += ["", "Scene objects (" + ", ".join(f"`{o}`" for o in objs) + "): verified by the analysis's own grasp "
              "(finger drive from the traced path, contacts, force-balance SOCP). The solve used the holding force's "
              "closed form (C × the binding finger's moment limit, exact for a fixed closure by the SOCP's "
              "homogeneity) with the closure fitted over the variables at each step's start; the grasp model's own "
              "error (rigid fingers, the palm's drive through virtual work) is not in the margins either."]
    L += ["", "## Force–displacement", "", "![palm-centre paths](curves.png)", ""]
    L += ["## Convergence", "", "![IPOPT convergence](convergence.png)", "",
          "Every IPOPT iteration is in `history.csv`.", "",
          "Each solve is one trust-region step (radius and step as fractions of the variables' ranges); "
          "a round ends with a full-path verification.", "",
          "| solve | round | status | radius | step | iterations | f evals | g evals | Hessian evals | time, s |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for k, (rnd, res) in enumerate(out.rounds):
        e = res.evaluations
        L.append(f"| {k} | {rnd} | {res.status} | {res.radius:.3g} | {res.step:.3g} | {len(res.iterations)} | "
                 f"{e.get('nlp_f', 0)} | {e.get('nlp_g', 0)} | {e.get('nlp_hess_l', 0)} | {res.wall_time_s:.3f} |")
    ev = sum(len(r.iterations) for _, r in out.rounds)
    ver = sum(mm["wall_time_s"] for mm in out.baseline.models + out.optimum.models)
    L += ["", f"{len(out.rounds)} solves, {ev} IPOPT iterations; full-path analyses in the last verification: "
          f"{len(out.optimum.runs)}; total wall time {out.wall_time_s:.1f} s (path tracing of the baseline and "
          f"last verification {ver:.1f} s)."]
    if out.gp is not None:
        L += ["", "## Global start (geometric program)", "", out.gp["summary"]]
    return "\n".join(L) + "\n"

