"""Mold-set speed: median wall time per stage of building the pieces, checking them, laying them
out for printing and making the STL bytes, for the default template (goal: all three stages <= 3 s
on this machine) and, with --all, every template; with --checks, the median time of each check.

The machine is shared: the load average is printed with the table, since other jobs on its two
cores stretch every time (gsg_paper: 2.0 s idle, 2.3-3.1 s at a load of 5-9).

    .venv/bin/python benchmarks/bench_molds.py [--repeat 5] [--all] [--checks]
"""

import argparse
import os
import statistics
import time
from pathlib import Path

from gsgcad.io.stl import stl_bytes
import gsgcad.molds.checks as checks
from gsgcad.molds.checks import check_stage
from gsgcad.molds.printable import print_ready
from gsgcad.molds.stage1 import stage1
from gsgcad.molds.stage2 import stage2
from gsgcad.molds.stage3 import stage3
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
CHECKS = ("_check_overlaps", "_check_cavity", "_check_air", "_check_demolding", "_check_wall", "_check_held")
SPENT: dict[str, float] = {}


def _timed(name):
    """Wrap checks.<name> so each call's wall time adds to SPENT[name]."""
    f = getattr(checks, name)

    def g(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            SPENT[name] = SPENT.get(name, 0.0) + time.perf_counter() - t
    setattr(checks, name, g)


def _run(spec, make):
    """One stage: (build, check, print, stl) seconds. Building forces manifold's lazy booleans."""
    t0 = time.perf_counter()
    st = make(spec)
    for p in st.pieces:
        p.solid.num_tri()
    st.cast.num_tri()
    t1 = time.perf_counter()
    facts = check_stage(spec, st)
    t2 = time.perf_counter()
    prints = [print_ready(p.solid) for p in st.pieces]
    for m in prints:
        m.num_tri()
    t3 = time.perf_counter()
    for m in [st.cast, *(p.solid for p in st.pieces), *prints, *(s for _, s in st.inserts)]:
        stl_bytes(m)
    t4 = time.perf_counter()
    return (t1 - t0, t2 - t1, t3 - t2, t4 - t3), st, facts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--all", action="store_true", help="every template, not just gsg_paper")
    ap.add_argument("--checks", action="store_true", help="median time of each check per stage")
    args = ap.parse_args()
    if args.checks:
        for name in CHECKS:
            _timed(name)
    print(f"load average (1 min) at start: {os.getloadavg()[0]:.2f}")
    paths = sorted((ROOT / "templates").glob("*.yaml")) if args.all else [ROOT / "templates" / "gsg_paper.yaml"]
    print(f"{'template':<13}{'stage':>6}{'build s':>9}{'check s':>9}{'print s':>9}{'stl s':>8}{'total s':>9}"
          f"{'pieces':>8}{'triangles':>11}{'cavity err':>12}{'min wall':>10}")
    for path in paths:
        spec = load_spec(path)
        grand = []
        for make in (stage1, stage2, stage3):
            runs, per_check = [], []
            for _ in range(args.repeat):
                SPENT.clear()
                runs.append(_run(spec, make))
                per_check.append(dict(SPENT))
            med = [statistics.median(r[0][k] for r in runs) for k in range(4)]
            _, st, facts = runs[0]
            tris = sum(p.solid.num_tri() for p in st.pieces)
            grand.append(sum(med))
            print(f"{path.stem:<13}{st.number:>6}{med[0]:>9.3f}{med[1]:>9.3f}{med[2]:>9.3f}{med[3]:>8.3f}"
                  f"{sum(med):>9.3f}{len(st.pieces):>8}{tris:>11}{facts['cavity']['volume_error']:>12.1e}"
                  f"{facts['min_wall_mm']:>10.3f}")
            if args.checks:
                print(" " * 19 + "  ".join(f"{n[7:]} {statistics.median(c.get(n, 0.0) for c in per_check):.3f}"
                                           for n in CHECKS))
        print(f"{path.stem:<13}{'all':>6}{'':>35}{sum(grand):>9.3f}")
    print(f"load average (1 min) at end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
