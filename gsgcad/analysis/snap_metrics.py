"""A sampled equilibrium path read as a frame/shell answer (DESIGN.md §5), so the metrics of
`gsgcad.analysis.metrics` apply to the reference level too.

Sign convention of the palm-centre path: d > 0 is the palm centre moving down (from the closed, as
molded state towards the open, everted one); F > 0 pushes it that way; F < 0 means the palm must be
held back (the object pushing the everted palm up), so the trigger force is -F_min. The answer's
control displacement is -d (downwards). Units: d mm, F N (or any load unit).

Limit points are refined by a parabola through the three samples around the extreme and replace
that sample, so they are path samples as `metrics.read_path` expects, not the nearest sample.
"""

from __future__ import annotations

import numpy as np


def parabola_extreme(d: np.ndarray, y: np.ndarray, i: int) -> tuple[float, float]:
    """Extreme (d, y) of the parabola through samples i-1, i, i+1 (the sample itself at an end)."""
    if i == 0 or i == len(y) - 1:
        return float(d[i]), float(y[i])
    c = np.polyfit(d[i - 1:i + 2], y[i - 1:i + 2], 2)
    if c[0] == 0:
        return float(d[i]), float(y[i])
    x = min(max(-c[1] / (2 * c[0]), d[i - 1]), d[i + 1])
    return float(x), float(np.polyval(c, x))


def linear_zero(x: np.ndarray, f: np.ndarray, k: int) -> float:
    """x, linear between samples k and k + 1, where f (linear there too) is zero."""
    return float(x[k] + f[k] / (f[k] - f[k + 1]) * (x[k + 1] - x[k]))


def first_maximum(d: np.ndarray, y: np.ndarray, drop: float = 0.05) -> tuple[int, float, float] | None:
    """Index and refined (d, y) of the first maximum of y that y then falls from by more than
    `drop` of its value before exceeding it (a limit point, not a ripple of a coarse contact
    patch); None if there is none."""
    for i in range(1, len(y) - 1):
        if not (y[i] >= y[i - 1] and y[i] > y[i + 1]):
            continue
        for j in range(i + 1, len(y)):
            if y[j] > y[i]:
                break
            if y[j] < y[i] - drop * abs(y[i]):
                return (i, *parabola_extreme(d, y, i))
    return None


def path_answer(d: np.ndarray, y: np.ndarray, record: dict[str, np.ndarray] | None = None) -> dict | None:
    """The path as an answer: its first limit point (max), the lowest point after it (min), and the
    open stable state where y comes back up through zero after a negative minimum (linear
    interpolation), with the `record` columns interpolated there as its "record" (as a shell
    answer records the rim's rotation). None if y has no limit point."""
    peak = first_maximum(d, y)
    if peak is None:
        return None
    d, y = np.array(d, float), np.array(y, float)
    i_max = peak[0]
    d[i_max], y[i_max] = peak[1], peak[2]
    i_min = i_max + int(np.argmin(y[i_max:]))
    if i_min > i_max:
        d_min, y_min = parabola_extreme(d, y, i_min)
        if y_min <= y[i_min]:
            d[i_min], y[i_min] = d_min, y_min
    stable = []
    for i in range(i_min, len(y) - 1):
        if y[i] < 0 <= y[i + 1]:
            stable.append({"load_factor": 0.0, "displacement": -linear_zero(d, y, i)})
            if record:
                stable[0]["record"] = {k: linear_zero(v, y, i) for k, v in record.items()}
            break
    critical = [{"kind": "max", "load_factor": float(y[i_max]), "displacement": -float(d[i_max])}]
    if i_min > i_max:
        critical.append({"kind": "min", "load_factor": float(y[i_min]), "displacement": -float(d[i_min])})
    return {"path": {"displacement": -d, "load_factor": y}, "limit_points": critical,
            "bifurcations": [], "stable_states": stable}
