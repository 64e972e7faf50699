"""Stored reference results (DESIGN.md §4, level 3): a felupe run takes minutes, so `gsgcad bench`
reuses one when everything it depends on is unchanged.

The results of a case are stored in `<dir>/<case>.json`, a list of entries: `key` (the spec's palm
numbers, the material law, the resolution, the indenter radius in mm, the rim, the mesh grading,
the felupe version and how the closing pressure is read) and `result` (what `reference_palm` returns, arrays as lists). `load_reference`
answers only for an equal key, so a changed palm, law, mesh or library reruns felupe instead of
reusing a stale answer.
"""

from __future__ import annotations

import json
from pathlib import Path

import felupe as fem
import numpy as np

from gsgcad.analysis.reference_material import Hyperelastic, hyperelastic
from gsgcad.materials import material
from gsgcad.spec import GripperSpec, spec_to_dict


def reference_key(spec: GripperSpec, radius: float, resolution: int, law: Hyperelastic | None = None,
                  rim: str = "wall", grading: float = 1.0) -> dict:
    """Everything a reference result depends on, as plain JSON values."""
    law = hyperelastic(material(spec.palm.material)) if law is None else law
    return {"palm": spec_to_dict(spec)["palm"], "law": {"C10_MPa": law.C10, "C20_MPa": law.C20,
                                                         "C30_MPa": law.C30, "bulk_MPa": law.bulk},
            "resolution": int(resolution), "indenter_radius_mm": float(radius), "rim": rim,
            "grading": float(grading), "felupe": fem.__version__,
            # what the results mean where that changed: the closing pressure since session 7 is read
            # from the open state (`reference.closing_path`), before from the pressure path's first lobe
            "closing_pressure": "from the open state"}


def _plain(x):
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return [None if not np.isfinite(v) else float(v) for v in x.ravel()]
    if isinstance(x, np.generic):
        return x.item()
    return x


def _entries(path: Path) -> list[dict]:
    return json.loads(path.read_text()) if path.is_file() else []


def save_reference(directory: str | Path, case: str, key: dict, result: dict) -> Path:
    """Store `result` under `key` in `<directory>/<case>.json` (replacing one under an equal key)."""
    path = Path(directory) / f"{case}.json"
    key = json.loads(json.dumps(key))
    entries = [e for e in _entries(path) if e["key"] != key] + [{"key": key, "result": _plain(result)}]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(entries, indent=1) + "\n")
    return path


def load_reference(directory: str | Path, case: str, key: dict) -> dict | None:
    """The stored result of `case` computed under an equal `key`, else None."""
    key = json.loads(json.dumps(key))
    return next((e["result"] for e in _entries(Path(directory) / f"{case}.json") if e["key"] == key), None)
