"""Optimiser speed: median wall time of whole runs (goal: a five-variable run with three targets,
optimize/strong_200g.yaml, in <= 30 s on the 2-core machine), with the work counted: SAND solves,
IPOPT iterations and function evaluations, the NLPs built, the arch paths traced for warm starts and checks, the
full-path analyses of the verification (at the run's verify.level, the shell by default), the space-mapping
rounds, the level runs (every arch or shell trace of `analysis.palm.run_level`: verification ladders, GP
samples at the shell, the start's differences), and where the time went.

    .venv/bin/python benchmarks/bench_optimize.py [--repeat 3] [--all]
"""

import argparse
import statistics
import time
from dataclasses import replace
from pathlib import Path

import gsgcad.analysis.grasp as grasp
import gsgcad.design.grasp_model as grasp_model
import gsgcad.design.optimize as opt
import gsgcad.design.verification as verification
from gsgcad.design.run import load_run

ROOT = Path(__file__).resolve().parents[1]


class Counter:
    """Counts calls and time of a module function (patched in place for the benchmark only)."""

    def __init__(self, module, name):
        self.module, self.name, self.fn = module, name, getattr(module, name)
        self.calls, self.seconds = 0, 0.0

        def wrapped(*a, **k):
            t0 = time.perf_counter()
            try:
                return self.fn(*a, **k)
            finally:
                self.calls += 1
                self.seconds += time.perf_counter() - t0

        setattr(module, name, wrapped)

    def restore(self):
        setattr(self.module, self.name, self.fn)


def one(run):
    traces = Counter(opt, "_guesses")
    checks = [Counter(verification, "arch_verified"), Counter(verification, "shell_verified")]
    levels = [Counter(opt, "run_level"), Counter(verification, "run_level")]  # start samples; verifications
    fits = Counter(opt, "fit")  # closure fits of a holding force (a fit kept inside its box is not one)
    builds = Counter(opt, "Sand")  # NLPs built (casadi's exact Hessian is generated once per structure)
    # every grasp closure: traces and fits (grasp_model), verification (analysis.grasp)
    closures = [Counter(grasp_model, "close_on"), Counter(grasp, "close_on")]
    try:
        t0 = time.perf_counter()
        out = opt.optimize(run)
        wall = time.perf_counter() - t0
    finally:
        traces.restore()
        for c in checks + levels:
            c.restore()
        fits.restore()
        builds.restore()
        for c in closures:
            c.restore()
    solves = [r for _, r in out.rounds]
    ev = lambda k: sum(r.evaluations.get(k, 0) for r in solves)  # noqa: E731
    return {"wall": wall, "solves": len(solves), "iterations": sum(len(r.iterations) for r in solves),
            "f": ev("nlp_f"), "g": ev("nlp_g"), "jac": ev("nlp_jac_g"), "hess": ev("nlp_hess_l"),
            "solve_s": sum(r.wall_time_s for r in solves), "traces": traces.calls, "trace_s": traces.seconds,
            "verify": sum(c.calls for c in checks), "verify_s": sum(c.seconds for c in checks),
            "rounds": len(out.mapping), "levels": sum(c.calls for c in levels),
            "level_s": sum(c.seconds for c in levels),
            "level": out.optimum.models[0]["level"], "fits": fits.calls, "fit_s": fits.seconds,
            "builds": builds.calls, "build_s": builds.seconds,
            "closures": sum(c.calls for c in closures), "closure_s": sum(c.seconds for c in closures)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--all", action="store_true", help="also the other examples (once each)")
    args = ap.parse_args()
    # the run file as it is (verified at the shell, the default: its start always from shell samples), then
    # the same run verified at the arch (the baseline), from the base and from a 16-sample arch GP start
    cases = [("strong_200g", False, None, args.repeat), ("strong_200g", False, "arch", args.repeat),
             ("strong_200g", True, "arch", args.repeat)]
    if args.all:
        cases += [("cherry_tomato", False, None, 1), ("large_54mm", False, None, 1)]
    print(f"{'run':<15}{'GP':>4}{'vars':>5}{'tgts':>5}{'level':>6}{'median s':>10}{'rounds':>7}{'solves':>7}{'IPOPT it':>9}{'f ev':>6}"
          f"{'hess ev':>8}{'solve s':>8}{'NLPs':>5}{'build s':>8}{'traces':>7}{'trace s':>8}{'verify':>7}{'verify s':>9}{'runs':>6}{'runs s':>7}{'fits':>5}{'fit s':>6}"
          f"{'closures':>9}{'closure s':>10}")
    for name, gp, level, repeat in cases:
        run = load_run(ROOT / "optimize" / f"{name}.yaml")
        if gp:
            run = replace(run, model=run.model.model_copy(
                update={"solver": run.model.solver.model_copy(update={"gp_samples": 16})}))
        if level:
            run = replace(run, model=run.model.model_copy(update={"verify": run.model.verify.model_copy(
                update={"level": level})}))
        rows = [one(run) for _ in range(repeat)]
        med = statistics.median(r["wall"] for r in rows)
        r = rows[0]  # deterministic: the counts are the same every time
        shell = run.model.verify.level == "shell"
        start = f"{max(run.model.solver.gp_samples, opt.SHELL_SAMPLES)}s" if shell else f"{run.model.solver.gp_samples}a"
        print(f"{name:<15}{start:>4}{len(run.variables):>5}{len(run.targets):>5}{r['level']:>6}{med:>10.1f}"
              f"{r['rounds']:>7}"
              f"{r['solves']:>7}{r['iterations']:>9}{r['f']:>6}{r['hess']:>8}{r['solve_s']:>8.1f}{r['builds']:>5}"
              f"{r['build_s']:>8.1f}{r['traces']:>7}"
              f"{r['trace_s']:>8.1f}{r['verify']:>7}{r['verify_s']:>9.1f}{r['levels']:>6}{r['level_s']:>7.1f}{r['fits']:>5}{r['fit_s']:>6.1f}"
              f"{r['closures']:>9}{r['closure_s']:>10.1f}")
    print("GP: the start's samples (s: shell, a: arch; 0a: the base); "
          "goal: a five-variable run with three targets <= 30 s (strong_200g: five variables, four targets, one a "
          "holding force); NLPs: SAND problems built (casadi generates each one's exact derivatives once); traces: warm starts and step checks (each traces every corner's paths and closes on the "
          "grasped objects), verify: full-path analyses (baseline, start and every round), rounds: verifications of the "
          "space mapping (the start's included), runs: level runs (arch or shell traces of analysis.palm.run_level), fits: closure fits of the holding "
          "force's model at each step's start, closures: every grasp closure (contact.close_on) in all of them")


if __name__ == "__main__":
    main()
