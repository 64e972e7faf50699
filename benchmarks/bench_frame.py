"""Frame engine speed against OpenSeesPy, measured in the same process (issue 3).

Case: the clamped–clamped cosine arch of the reference mesh study (L 20, h 3, t 1, b 10,
E 1; central load), n elements. gsgcad traces the whole path: primary path with every
critical point detected and refined, the switch onto the real structure's branch and the
rejoin. OpenSeesPy runs elasticBeamColumn + Corotational + ArcLength on the same mesh,
seeded with an antisymmetric imperfection of 1e-4 h so that it follows the same (real)
branch, with the largest arc length that still traces the whole path (larger ones fail:
"imaginary roots" or a path that turns back; the script shows which it used).

With --baseline REV the frame engine of git revision REV (e.g. main) runs too, its modules
loaded from git under a private package name, the two interleaved call by call: its CPU median,
the ratio, and whether its answer is identical (JSON of every critical point, stable state
and path sample).

Run:  .venv/bin/pip install -e ".[bench]"  (OpenSeesPy needs libblas3/liblapack3 from apt)
      .venv/bin/python benchmarks/bench_frame.py [--repeat 7] [--baseline main] [--no-opensees]
Prints CPU-time medians (seconds) and the ratio; machine noise is large on 2 shared cores, so the
ratio of medians measured back to back is the number to read, not the absolute times.
The first call of a process (imports, and numba's kernels: compiled once per install, ~2 s, then
loaded from the on-disk cache) is reported separately and not part of the medians.
"""

from __future__ import annotations

import argparse
import importlib
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gsgcad.mechanics import analyze_frame
from gsgcad.mechanics.examples import cosine_beam

SEED = 1e-4  # imperfection amplitude / h for OpenSeesPy
ARC_LENGTHS = (0.05, 0.03, 0.02, 0.01)  # tried in order, the first that traces the path is used
ROOT = Path(__file__).resolve().parents[1]
ENGINE = ("frame", "case", "continuation", "arclength", "critical", "kernels", "linalg", "corotational",
          "symmetry")  # the frame engine's modules (gsgcad/mechanics)


def baseline_frame(rev: str):
    """analyze_frame of git revision rev, its engine modules imported as package _baseline_frame.
    The package lives in a fixed directory per revision and a file is rewritten only if it
    changed, so numba's on-disk cache of its kernels survives between runs."""
    sha = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", rev], capture_output=True, text=True,
                         check=True).stdout.strip()
    pkg = Path(tempfile.gettempdir()) / f"gsgcad_bench_frame_{sha}" / "_baseline_frame"
    pkg.mkdir(parents=True, exist_ok=True)
    files = {"__init__.py": ""}
    for name in ENGINE:
        src = subprocess.run(["git", "-C", str(ROOT), "show", f"{sha}:gsgcad/mechanics/{name}.py"],
                             capture_output=True, text=True, check=True).stdout
        for other in ENGINE:
            src = src.replace(f"gsgcad.mechanics.{other} import", f"_baseline_frame.{other} import")
        files[f"{name}.py"] = src
    for name, src in files.items():
        if not (pkg / name).exists() or (pkg / name).read_text() != src:
            (pkg / name).write_text(src)
    sys.path.insert(0, str(pkg.parent))
    return importlib.import_module("_baseline_frame.frame").analyze_frame


def _answer(ans: dict) -> str:
    """The answer without its wall time, for an exact comparison."""
    return json.dumps({**ans, "model": {k: v for k, v in ans["model"].items() if k != "wall_time_s"}})


def _interleaved(funs, repeat: int) -> list[float]:
    """CPU-time medians of the calls in funs, run in turn `repeat` times (each round in a rotated
    order, so that neither always runs first)."""
    times = [[] for _ in funs]
    for r in range(repeat):
        for k in range(len(funs)):
            i = (k + r) % len(funs)
            t = time.process_time()
            funs[i]()
            times[i].append(time.process_time() - t)
    return [statistics.median(t) for t in times]


def _opensees(case: dict, ds: float):
    """OpenSeesPy path of the seeded case: (load factors, control displacements) or None."""
    import openseespy.opensees as ops

    nodes = np.array(case["nodes"])
    n = len(nodes) - 1
    mid = n // 2
    span, rise = nodes[-1, 0], nodes[:, 1].max()
    ops.wipe()
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    for i, (x, y) in enumerate(nodes):
        ops.node(i, float(x), float(y + SEED * rise * np.sin(2 * np.pi * x / span)))
    ops.fix(0, 1, 1, 1)
    ops.fix(n, 1, 1, 1)
    ops.geomTransf("Corotational", 1)
    el = case["elements"][0]
    for i in range(n):
        ops.element("elasticBeamColumn", i, i, i + 1, el["A"], el["E"], el["I"], 1)
    ops.timeSeries("Linear", 1)
    ops.pattern("Plain", 1, 1)
    ops.load(mid, 0.0, -1.0, 0.0)
    ops.system("BandGeneral")
    ops.numberer("RCM")
    ops.constraints("Plain")
    ops.test("NormDispIncr", 1e-10, 50, 0)
    ops.algorithm("Newton")
    ops.integrator("ArcLength", ds, 1.0)
    ops.analysis("Static")
    lam, d = [0.0], [0.0]
    target = case["control"]["max_abs"]
    for _ in range(20000):
        if ops.analyze(1) != 0:
            return None
        lam.append(ops.getLoadFactor(1))
        d.append(ops.nodeDisp(mid, 2))
        if abs(d[-1]) >= target:
            return (np.array(lam), np.array(d)) if d[-1] < 0 else None  # reached the far end
    return None


def _median(fun, repeat: int) -> tuple[float, object]:
    """Median CPU time of `repeat` calls (process time: steadier than wall time on shared cores)
    and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t = time.process_time()
        out = fun()
        times.append(time.process_time() - t)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--sizes", type=int, nargs="*", default=[32, 128, 500, 2000])
    ap.add_argument("--baseline", default="", help="git revision of a frame engine to compare with (e.g. main)")
    ap.add_argument("--no-opensees", action="store_true", help="skip OpenSeesPy")
    args = ap.parse_args()
    old = baseline_frame(args.baseline) if args.baseline else None
    against = []

    print(f"{'elements':>8} {'gsgcad cpu':>10} {'opensees cpu':>12} {'ratio':>7} {'ds':>5}"
          f" {'gsgcad F_c':>11} {'ops F_top':>10} {'gsgcad F_min':>12} {'ops F_min':>10} {'steps':>6} {'factor':>6}")
    for i, n in enumerate(args.sizes):
        case = cosine_beam(n)
        t = time.perf_counter()
        ans = analyze_frame(case)  # warm-up (imports; numba's compiled kernels loaded from its cache, or compiled)
        if i == 0:
            first_call = time.perf_counter() - t
        rep = args.repeat if n <= 128 else 1
        if old is None:
            t_g = _median(lambda: analyze_frame(case), rep)[0]
        else:
            same = _answer(old(case)) == _answer(ans)  # also the baseline's warm-up
            t_g, t_b = _interleaved([lambda: analyze_frame(case), lambda: old(case)], max(rep, 3))
            against.append(f"{n:>8} {t_b:>12.4f} {t_g:>10.4f} {t_g / t_b:>7.3f} {'yes' if same else 'NO':>10}")
        first = min(ans["limit_points"] + ans["bifurcations"], key=lambda c: abs(c["displacement"]))
        lam = np.array(ans["path"]["load_factor"])
        g_min = lam[np.abs(ans["path"]["displacement"]) > abs(first["displacement"])].min()
        t_o, o_top, o_min, used = float("nan"), float("nan"), float("nan"), "-"
        if n <= 128 and not args.no_opensees:
            try:
                for ds in ARC_LENGTHS:
                    if _opensees(case, ds) is not None:
                        t_o, (ol, od) = _median(lambda: _opensees(case, ds), rep)
                        i_top = int(np.argmax(np.where(np.abs(od) < 2.0, ol, -np.inf)))
                        o_top, o_min, used = ol[i_top], ol[i_top:][od[i_top:] > -6.0].min(), f"{ds:g}"
                        break
            except ImportError:
                used = "n/a"
        print(f"{n:>8} {t_g:>10.4f} {t_o:>12.4f} {t_o / t_g:>7.2f} {used:>5} {first['load_factor']:>11.6f}"
              f" {o_top:>10.6f} {g_min:>12.6f} {o_min:>10.6f} {ans['model']['steps']:>6} {ans['model']['factorizations']:>6}")
    if old is not None:
        print(f"\nagainst the frame engine of {args.baseline} (same process, calls interleaved, CPU medians):")
        print(f"{'elements':>8} {'baseline cpu':>12} {'gsgcad cpu':>10} {'ratio':>7} {'identical':>10}")
        print("\n".join(against))
    print(f"first call (imports, numba kernels from the on-disk cache or compiled if none): {first_call:.2f} s,"
          " excluded from the medians")
    print("factor: gsgcad's factorisations of the tangent (each one an assembly and an LU) for the whole path.")
    print("F_c: gsgcad's refined first critical load of the perfect arch (antisymmetric bifurcation);"
          " ops F_top: OpenSeesPy's largest sampled load of the seeded arch (0.3-0.6 % lower by"
          " the imperfection). Reference (n = 128): 0.10106.")


if __name__ == "__main__":
    main()
