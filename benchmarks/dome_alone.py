"""Accuracy study (issue 4): the shell level's dome alone against the reference's, apart from the
rim junction. Each bench palm's dome, its rim on a roller (held axially, free to slide and turn)
or clamped, under chamber pressure: the opening pressure of the shell (`palm_shell.dome_case`,
32/64/128 elements, the palm's linear bending; and 128 with the case's "bending": "layered")
against felupe's (`reference.dome_opening_pressure`, quad9 elements 2 and 4 through the wall).
The palm's shell agrees with its reference within 2.4 % with the junction's bending fitted; the
dome alone shows what that fit makes up for.

Run:  .venv/bin/python benchmarks/dome_alone.py [--cases gsg_paper,thick_deep] [--rims roller,clamped]
(about 1-2 min of felupe a dome on one core at 4 elements through the wall).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from gsgcad.analysis.bench import hard_cases
from gsgcad.analysis.metrics import pressure_metrics
from gsgcad.analysis.palm_shell import dome_case
from gsgcad.analysis.reference import dome_opening_pressure
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
SHELL = (32, 64, 128)
REFERENCE = (2, 4)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="gsg_paper,near_border,thin_dome,thick_deep,berry_small,large_50")
    ap.add_argument("--rims", default="roller,clamped")
    args = ap.parse_args()
    cases = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))
    for t in ("berry_small", "large_50"):
        cases[t] = load_spec(ROOT / "templates" / f"{t}.yaml")
    print(f"{'case':<13}{'rim':<9}" + "".join(f"{'shell ' + str(n):>11}" for n in SHELL) + f"{'layered':>10}"
          + "".join(f"{'ref ' + str(n):>10}" for n in REFERENCE) + f"{'linear err':>12}{'layered err':>13}{'ref s':>7}")
    for name in args.cases.split(","):
        spec = cases[name]
        for rim in args.rims.split(","):
            shell = [_opening(dome_case(spec, n, rim)) for n in SHELL]
            layered = _opening(dome_case(spec, SHELL[-1], rim) | {"bending": "layered"})
            t0 = time.perf_counter()
            ref = [dome_opening_pressure(spec, rim, n) for n in REFERENCE]
            print(f"{name:<13}{rim:<9}" + "".join(f"{v:>11.4f}" for v in shell) + f"{layered:>10.4f}"
                  + "".join(f"{v:>10.4f}" for v in ref) + f"{100 * (shell[-1] / ref[-1] - 1):>+11.1f}%"
                  + f"{100 * (layered / ref[-1] - 1):>+12.1f}%{time.perf_counter() - t0:>7.0f}", flush=True)
    print(f"opening pressure, kPa; errors: shell {SHELL[-1]} against the reference at {REFERENCE[-1]}")


def _opening(case: dict) -> float:
    return pressure_metrics(analyze_shell(case))["opening_pressure_kPa"]


if __name__ == "__main__":
    main()
