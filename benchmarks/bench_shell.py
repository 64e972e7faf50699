"""Shell level of the palm model: speed of the ladder's paths, and of the vacuum path from the open
state against the whole pressure path it replaced, measured in the same process (issue 4).

For the default template (templates/gsg_paper.yaml) at 8, 16 and 32 dome elements:
(a) the palm-centre path up to the trigger force (the whole point-load path and its metrics),
(b) all metrics (`analysis.palm.run_level`: the palm-centre path, the pressure path to one step
past the opening pressure, the vacuum path from the open state to the closing pressure), against
the baseline of the palm-centre path and the whole pressure path from the closed state through the
snap to the open state (the closing pressure read off its lobe that ends at the open state, as
before session 7). Also printed: the steps and assemblies (factorisations) of each path, and the
largest relative difference of the metrics between the two (the energy barrier aside). (The
compiled element against the numpy one it replaced, 47-66x, was measured at fbdac69 in session 3;
today's cases, with transverse_shear and the solver's until_limit, no longer run on that code.)

Run:  .venv/bin/python benchmarks/bench_shell.py [--repeat 7]
Machine noise is large on 2 shared cores: read the medians and their ratio, measured back to back.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from gsgcad.analysis import palm
from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics
from gsgcad.analysis.palm_shell import shell_case
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]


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


def _point(spec, n: int):
    answer = analyze_shell(shell_case(spec, n, "point"))
    return answer, palm_centre_metrics(answer)


def _whole(spec, n: int):
    """All metrics from the palm-centre path and the whole pressure path (0.15 rad steps: at 0.25
    the thin dome's path jumped back onto its primary from its post-snap lobes), as a LevelRun."""
    t0 = time.perf_counter()
    point = analyze_shell(shell_case(spec, n, "point"))
    case = shell_case(spec, n, "pressure")
    case["solver"] = {"max_angle": 0.15}
    pressure = analyze_shell(case)
    metrics = palm_centre_metrics(point) | pressure_metrics(pressure)
    return palm.LevelRun("shell", n, metrics, point, pressure, time.perf_counter() - t0)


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
    ap.add_argument("--sizes", type=int, nargs="*", default=[8, 16, 32])
    args = ap.parse_args()
    spec = load_spec(ROOT / "templates" / "gsg_paper.yaml")

    t = time.perf_counter()
    _point(spec, 8)  # numba's kernels from the on-disk cache, or compiled
    first_call = time.perf_counter() - t

    print(f"{'elements':>8} {'what':>8} {'steps/asm':>24} {'ms':>7} {'cpu ms':>7} {'base steps/asm':>18} {'base ms':>8}"
          f" {'ratio':>6} {'max rel diff':>12}")
    for n in args.sizes:
        t_new, cpu, (answer, _) = _median(lambda: _point(spec, n), args.repeat)
        print(f"{n:>8} {'trigger':>8} {_work(answer):>24} {1e3 * t_new:>7.1f} {1e3 * cpu:>7.1f}", flush=True)
        t_new, cpu, out = _median(lambda: palm.run_level(spec, "shell", n), args.repeat)
        t_old, _, ref = _median(lambda: _whole(spec, n), args.repeat)
        work = " ".join(_work(a) for a in (out.point, out.pressure, out.vacuum))
        base_work = " ".join(_work(a) for a in (ref.point, ref.pressure))
        print(f"{n:>8} {'all':>8} {work:>24} {1e3 * t_new:>7.1f} {1e3 * cpu:>7.1f} {base_work:>18} {1e3 * t_old:>8.1f}"
              f" {t_old / t_new:>6.2f} {_diff(out.metrics, ref.metrics):>12}", flush=True)
    print(f"first call (numba kernels from the on-disk cache, or compiled if none): {first_call:.2f} s, not in the medians")
    print("trigger: the palm-centre path and its metrics; all: palm-centre, pressure and vacuum paths (steps/assemblies"
          " of each), baseline: the palm-centre and the whole pressure path.")
    print("ms: median wall time; cpu ms: median CPU time of this process; ratio: of the wall-time medians.")
    print("max rel diff: largest relative difference of the metrics (but the energy barrier) against the baseline,"
          " and any metric only one of them finds.")


if __name__ == "__main__":
    main()
