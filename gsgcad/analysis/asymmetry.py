"""Where the palm stops opening axisymmetrically (DESIGN.md §4): the shell level's cos(nθ) check
along the palm-centre and the pressure path, up to each path's first maximum.

A palm whose axisymmetric state loses stability against n waves before the path's maximum
bifurcates there: a real (imperfect) palm starts to open unevenly at that force or pressure, at
or below the axisymmetric opening value the metrics give. The reference level, axisymmetric too,
cannot see this, so it is not in any estimated error. On the bench geometries (shell, 32
elements): every palm bifurcates on its pressure path, at 0.82-1.00 of its axisymmetric opening
pressure (n = 2, 3 or 6); on the palm-centre path only the thin dome does (n = 3 at 0.68 of its
opening force). Resolution: at 16, 32 and 64 elements the loads agree within 0.5 % (the thin dome's
pressure path: n = 5, 6, 5 at 0.502, 0.510, 0.501 kPa, two wave numbers within 2 %). Loads in N
(palm-centre path) and kPa (pressure path)."""

from __future__ import annotations

import time

from gsgcad.analysis.palm_shell import open_state, shell_case
from gsgcad.errors import AnalysisError
from gsgcad.mechanics.shell import harmonic_check, trace_shell
from gsgcad.spec import GripperSpec

WAVES = range(2, 9)  # the bench's palms bifurcate into n = 2, 3 or 6 waves


def asymmetric_onset(spec: GripperSpec, resolution: int, pressure: bool = True, traced: dict | None = None) -> dict:
    """For each path: the first wave number n the palm bifurcates into before the path's first
    limit point, the load there and its fraction of the axisymmetric limit (None where it opens
    axisymmetrically), with the model that found it: the palm-centre and pressure paths' opening,
    and with the pressure, the vacuum path's closing from the open state (None for a palm with no
    open state). `traced`: the shell's paths at this resolution already traced
    (`palm.LevelRun.traced`), by load; a path not there is traced here."""
    t0 = time.perf_counter()
    out, paths = {}, {}
    for load in ("point", "pressure", "vacuum") if pressure else ("point",):
        path = (traced or {}).get(load)
        if path is None and load == "vacuum":
            opened = open_state(paths["point"])
            if opened is None:
                out[load] = None
                continue
            path = trace_shell(shell_case(spec, resolution, load), start=opened.u)
        elif path is None:
            path = trace_shell(shell_case(spec, resolution, load))
        paths[load] = path
        res = path.result
        if res.status != "ok":
            raise AnalysisError(f"shell level, {resolution} elements, {load} path with the cos(n theta) check: "
                                f"{res.message or res.status}")
        found = harmonic_check(path, WAVES, until_first_max=True)
        top = next((c.lam for c in res.followed.limit_points if c.kind in ("max", "min")), None)
        n = found["n"]
        key = "fraction_of_closing" if load == "vacuum" else "fraction_of_opening"
        out[load] = {"n": n, "load": None if n is None else found["load_factor"],
                     key: None if n is None or top is None else found["load_factor"] / top,
                     "refined": found["refined"]}
    out["model"] = {"level": "shell", "resolution": resolution, "checked_n": [WAVES.start, WAVES.stop - 1],
                    "wall_time_s": time.perf_counter() - t0}
    return out
