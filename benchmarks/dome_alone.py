"""Accuracy study (issue 4): the shell level's dome alone against the reference's, apart from the
rim junction. Each bench palm's dome, its rim on a roller (held axially, free to slide and turn)
or clamped, under chamber pressure: the opening pressure of the shell (`palm_shell.dome_case`,
32/64/128 elements) against felupe's (`reference_palm`'s model, rim "roller"/"clamped", quad9
elements 2 and 4 through the wall). The palm's shell agrees with its reference within 2.4 % only
with the junction's bending fitted; the dome alone shows what the fit makes up for.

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
from gsgcad.analysis.reference import pressure_path
from gsgcad.analysis.reference_material import hyperelastic
from gsgcad.analysis.reference_mesh import palm_mesh
from gsgcad.analysis.reference_model import palm_model
from gsgcad.analysis.snap_metrics import path_answer
from gsgcad.materials import material
from gsgcad.mechanics import analyze_shell
from gsgcad.spec import load_spec

ROOT = Path(__file__).resolve().parents[1]
SHELL = (32, 64, 128)
REFERENCE = (2, 4)


def reference_opening(spec, rim: str, resolution: int) -> float:
    """felupe's opening pressure (kPa) of the dome alone, rim `rim`."""
    model = palm_model(palm_mesh(spec, resolution, rim), hyperelastic(material(spec.palm.material)), None)
    path = pressure_path(model, 2.5 * spec.palm.dome_rise)
    return pressure_metrics(path_answer(path["d_mm"], path["p_kPa"]))["opening_pressure_kPa"]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", default="gsg_paper,near_border,thin_dome,thick_deep,berry_small,large_50")
    ap.add_argument("--rims", default="roller,clamped")
    args = ap.parse_args()
    cases = hard_cases(load_spec(ROOT / "templates" / "gsg_paper.yaml"))
    for t in ("berry_small", "large_50"):
        cases[t] = load_spec(ROOT / "templates" / f"{t}.yaml")
    print(f"{'case':<13}{'rim':<9}" + "".join(f"{'shell ' + str(n):>11}" for n in SHELL)
          + "".join(f"{'ref ' + str(n):>10}" for n in REFERENCE) + f"{'shell err':>11}{'ref s':>8}")
    for name in args.cases.split(","):
        spec = cases[name]
        for rim in args.rims.split(","):
            shell = [pressure_metrics(analyze_shell(dome_case(spec, n, rim)))["opening_pressure_kPa"] for n in SHELL]
            t0 = time.perf_counter()
            ref = [reference_opening(spec, rim, n) for n in REFERENCE]
            print(f"{name:<13}{rim:<9}" + "".join(f"{v:>11.4f}" for v in shell) + "".join(f"{v:>10.4f}" for v in ref)
                  + f"{100 * (shell[-1] / ref[-1] - 1):>+10.1f}%{time.perf_counter() - t0:>8.0f}", flush=True)
    print("opening pressure, kPa; shell err: the finest shell against the finest reference")


if __name__ == "__main__":
    main()
