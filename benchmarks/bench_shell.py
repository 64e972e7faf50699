"""Shell level of the palm model: speed of the compiled axisymmetric element against the numpy
implementation it replaced, measured in the same process (issue 4).

For the default template (templates/gsg_paper.yaml) at 8, 16 and 32 dome elements:
(a) the palm-centre path up to the trigger force (the whole point-load path and its metrics),
(b) all metrics (palm-centre and pressure paths, `analysis.palm.run_level`).
The baseline is the shell code of git revision --baseline (default: the last numpy one), loaded
from git into a private package beside the current modules; it runs on the same continuation
engine, so the ratio is the element and assembly's alone. Also printed: the steps and
assemblies (factorisations) of each path, and the largest relative difference of the metrics
between the two (round-off in the Newton iterates moves the adaptive steps: the refined critical
points agree to ~1e-9; the energy barrier, a quadrature over the path's samples, to ~1e-3).

Run:  .venv/bin/python benchmarks/bench_shell.py [--repeat 7] [--baseline REV]
Machine noise is large on 2 shared cores: read the medians and their ratio, measured back to back.
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from unittest import mock

from gsgcad.analysis import palm
from gsgcad.analysis.metrics import palm_centre_metrics
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "fbdac69"  # main before the compiled shell element: numpy energy_terms / pressure_terms
MODULES = ("shell", "shell_model", "shell_element", "harmonics")


def baseline_solver(rev: str):
    """analyze_shell of revision rev, its shell modules imported under a private package name."""
    pkg = Path(tempfile.mkdtemp()) / "_baseline_shell"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    for name in MODULES:
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:gsgcad/mechanics/{name}.py"],
                             capture_output=True, text=True, check=True).stdout
        for other in MODULES:
            src = src.replace(f"gsgcad.mechanics.{other} import", f"_baseline_shell.{other} import")
        (pkg / f"{name}.py").write_text(src)
    sys.path.insert(0, str(pkg.parent))
    return importlib.import_module("_baseline_shell.shell").analyze_shell


def _median(fun, repeat: int):
    """Median wall and CPU (this process) time of fun() over `repeat` calls after one untimed call,
    and that call's result. On a shared machine the CPU time is the steadier of the two."""
    out = fun()
    wall, cpu = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fun()
        wall.append(time.perf_counter() - w)
        cpu.append(time.process_time() - c)
    return statistics.median(wall), statistics.median(cpu), out


def _point(spec, n: int, solve):
    answer = solve(shell_case(spec, n, "point"))
    return answer, palm_centre_metrics(answer)


def _all(spec, n: int, solve):
    with mock.patch.dict(palm.LEVELS, {"shell": (shell_case, solve)}):
        return palm.run_level(spec, "shell", n)


def _work(answer: dict) -> str:
    return f"{answer['model']['steps']}/{answer['model']['factorizations']}"


def _diff(a: dict, b: dict) -> str:
    """Largest relative difference of the metrics both give (the energy barrier aside), and the
    names of those only one of them gives."""
    keys = [k for k, v in a.items() if isinstance(v, float) and isinstance(b[k], float) and k != "energy_barrier_mJ"]
    worst = max(abs(a[k] - b[k]) / max(abs(b[k]), 1e-300) for k in keys)
    odd = [k for k in a if (a[k] is None) != (b[k] is None)]
    return f"{worst:.1e}" + "".join(f" ({k}: {a[k]} here, {b[k]} there)" for k in odd)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--baseline-repeat", type=int, default=3)
    ap.add_argument("--baseline", default=BASELINE, help="git revision of the baseline shell code ('' for none)")
    ap.add_argument("--sizes", type=int, nargs="*", default=[8, 16, 32])
    args = ap.parse_args()
    spec = load_spec(ROOT / "templates" / "gsg_paper.yaml")
    old = baseline_solver(args.baseline) if args.baseline else None

    t = time.perf_counter()
    _point(spec, 8, analyze_shell)  # numba's kernels from the on-disk cache, or compiled
    first_call = time.perf_counter() - t

    print(f"{'elements':>8} {'what':>8} {'steps/asm':>18} {'ms':>7} {'cpu ms':>7} {'base steps/asm':>18} {'base ms':>8}"
          f" {'ratio':>6} {'max rel diff':>12}")
    for n in args.sizes:
        for what, run in (("trigger", _point), ("all", _all)):
            t_new, cpu, out = _median(lambda: run(spec, n, analyze_shell), args.repeat)
            answers, metrics = ((out[0],), out[1]) if what == "trigger" else ((out.point, out.pressure), out.metrics)
            work = " ".join(_work(a) for a in answers)
            row = f"{n:>8} {what:>8} {work:>18} {1e3 * t_new:>7.1f} {1e3 * cpu:>7.1f}"
            if old is not None:
                t_old, _, ref = _median(lambda: run(spec, n, old), args.baseline_repeat)
                ref_answers, ref_metrics = ((ref[0],), ref[1]) if what == "trigger" else ((ref.point, ref.pressure), ref.metrics)
                base_work = " ".join(_work(a) for a in ref_answers)
                row += f" {base_work:>18} {1e3 * t_old:>8.0f} {t_old / t_new:>6.1f} {_diff(metrics, ref_metrics):>12}"
            print(row, flush=True)
    print(f"first call (numba kernels from the on-disk cache, or compiled if none): {first_call:.2f} s, not in the medians")
    print("trigger: palm-centre path and its metrics; all: palm-centre and pressure paths (steps/assemblies of each).")
    print("ms: median wall time; cpu ms: median CPU time of this process; ratio: of the wall-time medians.")
    print("max rel diff: largest relative difference of the metrics (but the energy barrier) against the baseline,"
          " and any metric only one of them finds.")


if __name__ == "__main__":
    main()
