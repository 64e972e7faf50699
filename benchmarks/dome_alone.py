"""Accuracy study (issue 4): the shell level's dome alone against the reference's, apart from the
rim junction. Each bench palm's dome, ending in the section normal to its mid-surface at the rim
(the shell's edge; `reference_mesh.palm_mesh`), its rim on a roller (held axially, free to slide
and turn) or clamped, under chamber pressure (`--load pressure`: the opening pressure) or pushed
at its centre (`--load point`, roller only: the opening force and the trough, the reference's
sphere 1 mm): the shell (`palm_shell.dome_case`, 32/64/128 elements, the palm's linear bending;
and 128 with the case's "bending": "layered") against felupe's (`reference.dome_opening_pressure`,
`reference.dome_point_path`, quad9 elements 2 and 4 through the wall).

Run:  .venv/bin/python benchmarks/dome_alone.py [--cases gsg_paper,thick_deep] [--rims roller,clamped]
      [--load pressure|point]
(under pressure 15-110 s of felupe a dome on one core; pushed, 1-9 min at 4 elements).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from gsgcad.analysis.bench import REFERENCE_INDENTER_MM, hard_cases
from gsgcad.analysis.metrics import palm_centre_metrics, pressure_metrics, read_path
from gsgcad.analysis.palm_shell import dome_case
from gsgcad.analysis.reference import dome_opening_pressure, dome_point_path
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
SHELL = (32, 64, 128)
REFERENCE = (2, 4)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="gsg_paper,near_border,thin_dome,thick_deep,berry_small,large_50")
    ap.add_argument("--rims", default="roller,clamped")
    ap.add_argument("--load", choices=("pressure", "point"), default="pressure")
    args = ap.parse_args()
    cases = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))
    for t in ("berry_small", "large_50"):
        cases[t] = load_spec(ROOT / "templates" / f"{t}.yaml")
    point = args.load == "point"
    rims = ["roller"] if point else args.rims.split(",")
    print(f"{'case':<13}{'rim':<9}" + "".join(f"{'shell ' + str(n):>11}" for n in SHELL) + f"{'layered':>10}"
          + "".join(f"{'ref ' + str(n):>10}" for n in REFERENCE) + f"{'linear err':>12}{'layered err':>13}"
          + (f"{'trough err':>12}" if point else "") + f"{'ref s':>7}")
    for name in args.cases.split(","):
        spec = cases[name]
        for rim in rims:
            shell = [_shell(dome_case(spec, n, rim, args.load)) for n in SHELL]
            layered = _shell(dome_case(spec, SHELL[-1], rim, args.load) | {"bending": "layered"})
            t0 = time.perf_counter()
            ref = [dome_point_path(spec, n, REFERENCE_INDENTER_MM) if point else
                   {"value": dome_opening_pressure(spec, rim, n)} for n in REFERENCE]
            key = "opening_force_N" if point else "value"
            fine, top = shell[-1], ref[-1][key]
            trough = f"{100 * (fine['F_min_N'] - ref[-1]['F_min_N']) / top:>+11.1f}%" if point else ""
            print(f"{name:<13}{rim:<9}" + "".join(f"{s['value']:>11.4f}" for s in shell) + f"{layered['value']:>10.4f}"
                  + "".join(f"{r[key]:>10.4f}" for r in ref) + f"{100 * (fine['value'] / top - 1):>+11.1f}%"
                  + f"{100 * (layered['value'] / top - 1):>+12.1f}%" + trough + f"{time.perf_counter() - t0:>7.0f}",
                  flush=True)
    what = "opening force, N; trough error of the opening force" if point else "opening pressure, kPa"
    print(f"{what}; errors: shell {SHELL[-1]} against the reference at {REFERENCE[-1]}")


def _shell(case: dict) -> dict:
    """The shell's opening pressure (kPa) or, under the apex load, its opening force (N) as
    "value", and its trough F_min_N."""
    answer = analyze_shell(case)
    if "pressure" in case["loads"]:
        return {"value": pressure_metrics(answer)["opening_pressure_kPa"]}
    return {"value": palm_centre_metrics(answer)["opening_force_N"], "F_min_N": read_path(answer)[2].trough}


if __name__ == "__main__":
    main()
