"""Each metric's estimated error in its own units, from the answer's `model`: what a number of
`gsgcad analyze` is good to, as the ± beside it.

The model's one estimate, for the forces and pressures, is relative to the opening force and the
opening pressure: the trough's and the closing pressure's too, as the bench measures them (near
the monostable border both go to zero). The finger opening, the open stroke and the energy barrier
carry their own estimates, relative to themselves (`model_form.OWN_ERRORS`). The bistability
margin m = F_trigger / F_open moves by the trough's error and by m times the opening force's, each
the estimate times F_open: its error is the estimate times (1 + m). None where the model claims no
estimate or the metric is not defined (a monostable palm's trigger force, stroke, finger opening).
"""

from __future__ import annotations

from gsgcad.analysis.model_form import OWN_ERRORS
from gsgcad.analysis.palm import FORCE_KEYS, PRESSURE_KEYS, SCALES


def metric_errors(result: dict) -> dict[str, float | None]:
    """{metric: its estimated error in the metric's own unit, or None}, for each metric `result`
    (an `analyze` answer: the metrics at top level and `model`) gives."""
    model = result["model"]
    est = model.get("estimated_rel_error")

    def scaled(rel, value):
        return None if rel is None or value is None else rel * abs(value)

    # the metrics the tolerance's estimate is about, each relative to the metric the ladder scales it by
    out = {k: scaled(est, result[SCALES.get(k, k)]) if result[k] is not None else None
           for k in FORCE_KEYS + PRESSURE_KEYS if k in result}
    bistable = bool(result.get("bistable"))
    if "bistability_margin" in result:
        out["bistability_margin"] = None if est is None or not bistable else est * (1 + result["bistability_margin"])
    for own in OWN_ERRORS:
        if own.metric in result:
            out[own.metric] = scaled(model.get(own.name), result[own.metric]) if bistable else None
    return out


def margin_within_error(result: dict) -> bool:
    """The answer calls the palm bistable by a margin no larger than the margin's estimated error:
    the palm may be monostable (the thick deep dome: shell margin 0.022 ± 0.037, the reference
    monostable)."""
    bar = result["model"].get("error_by_metric", {}).get("bistability_margin")
    return bool(result.get("bistable")) and bar is not None and result["bistability_margin"] <= bar
