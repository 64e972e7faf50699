"""The frame case JSON (DESIGN.md §5) parsed and checked into arrays.

Every refusal is an InputError of one line naming the field and the reason. Beyond the
DESIGN.md keys, a case may carry ``"solver": {...}`` with options of
``continuation.trace`` (tol, step, max_step, max_steps, max_angle, switch, max_switches), and a load may carry a moment ``"m"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gsgcad.errors import InputError

DOFS = {"x": 0, "y": 1, "r": 2}
_KEYS = {"nodes", "elements", "supports", "springs", "load", "pressure", "control", "solver", "record"}
_ELEMENT_KEYS = frozenset({"nodes", "E", "A", "I"})
_SOLVER = {"tol": float, "step": float, "max_step": float, "max_steps": int, "max_angle": float,
           "switch": bool, "max_switches": int, "until_limit": bool,
           "until_open": bool, "decreasing": bool}


@dataclass(frozen=True)
class FrameCase:
    nodes: np.ndarray  # (nn, 2) coordinates
    conn: np.ndarray  # (m, 2) node indices of each element
    E: np.ndarray  # (m,)
    A: np.ndarray
    I: np.ndarray  # noqa: E741 - the second moment of area
    fixed: np.ndarray  # (nn, 3) bool: x, y, r fixed
    spring_node: np.ndarray
    spring_dof: np.ndarray  # 0 x, 1 y, 2 r
    spring_k: np.ndarray
    load_node: np.ndarray
    load_f: np.ndarray  # (k, 3): fx, fy, m
    load_follower: np.ndarray  # (k,) bool
    q: np.ndarray  # (m,) follower pressure per element (sum of the pressure entries)
    control_node: int
    control_dof: int
    max_abs: float
    solver: dict = field(default_factory=dict)
    record: tuple[tuple[int, int], ...] = ()  # (node, dof) pairs whose history the answer reports


def _num(v, where: str, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{where}: must be a finite number, got {v!r}")
    if positive and v <= 0:
        raise InputError(f"{where}: must be > 0, got {v!r}")
    if nonneg and v < 0:
        raise InputError(f"{where}: must be >= 0, got {v!r}")
    return float(v)


def _node(v, where: str, nn: int) -> int:
    if isinstance(v, str) and v.lstrip("-").isdigit():
        v = int(v)
    if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < nn:
        raise InputError(f"{where}: no node {v!r} (nodes are 0..{nn - 1})")
    return v


def _dict(v, where: str, allowed: set[str], required: set[str] = frozenset()) -> dict:
    if not isinstance(v, dict):
        raise InputError(f"{where}: must be an object")
    extra = set(v) - allowed
    if extra:
        raise InputError(f"{where}: unknown key {sorted(extra)[0]!r}")
    missing = set(required) - set(v)
    if missing:
        raise InputError(f"{where}: missing {sorted(missing)[0]!r}")
    return v


def _list(v, where: str) -> list:
    if not isinstance(v, list):
        raise InputError(f"{where}: must be a list")
    return v


def _dof(v, where: str) -> int:
    if v not in DOFS:
        raise InputError(f"{where}: must be one of x, y, r, got {v!r}")
    return DOFS[v]


def _elements(case: dict, nn: int, nodes: np.ndarray):
    els = _list(case.get("elements"), "elements")
    if not els:
        raise InputError("elements: at least one element is needed")
    plain = _plain_elements(els, nn)
    if plain is not None:
        conn, props = plain
    else:  # element by element, naming the first bad field
        conn, props = [], []
        for i, e in enumerate(els):
            w = f"elements[{i}]"
            _dict(e, w, _ELEMENT_KEYS, _ELEMENT_KEYS)
            ns = _list(e["nodes"], f"{w}.nodes")
            if len(ns) != 2:
                raise InputError(f"{w}.nodes: must be two node indices")
            conn.append([_node(n, f"{w}.nodes", nn) for n in ns])
            props.append([_num(e[k], f"{w}.{k}", positive=True) for k in ("E", "A", "I")])
        conn, props = np.array(conn, dtype=int), np.array(props)
    # lengths of all elements at once (per element, numpy's indexing cost more than the checks)
    d = nodes[conn[:, 1]] - nodes[conn[:, 0]]
    short = np.hypot(d[:, 0], d[:, 1]) <= 1e-12 * max(float(np.ptp(nodes, axis=0).max()), 1e-300)
    if short.any():
        i = int(np.argmax(short))
        raise InputError(f"elements[{i}]: zero length (nodes {conn[i, 0]} and {conn[i, 1]} coincide)")
    return conn, props


_PLAIN = (int, float)


def _plain_elements(els: list, nn: int):
    """(conn, props) of elements all given plainly ({"nodes": [i, j], "E", "A", "I"}, node
    indices ints in range, E, A, I positive finite ints or floats), checked all at once; None
    if any is not (the caller then checks element by element, for the message)."""
    if not all(type(e) is dict and e.keys() == _ELEMENT_KEYS for e in els):
        return None
    ends = [e["nodes"] for e in els]
    vals = [(e["E"], e["A"], e["I"]) for e in els]
    if not all(type(c) is list and len(c) == 2 and type(c[0]) is int and type(c[1]) is int for c in ends):
        return None
    if not all(type(a) in _PLAIN and type(b) in _PLAIN and type(c) in _PLAIN for a, b, c in vals):
        return None
    conn, props = np.array(ends, dtype=int), np.array(vals, dtype=float)
    if conn.min() < 0 or conn.max() >= nn or not np.all(np.isfinite(props) & (props > 0)):
        return None
    return conn, props


def _supports(case: dict, nn: int) -> np.ndarray:
    fixed = np.zeros((nn, 3), dtype=bool)
    for k, v in _dict(case.get("supports", {}), "supports", set(case.get("supports", {}))).items():
        n = _node(k, "supports", nn)
        if not isinstance(v, str) or not set(v) <= set(DOFS):
            raise InputError(f"supports.{k}: must be a string of x, y, r, got {v!r}")
        for c in v:
            fixed[n, DOFS[c]] = True
    return fixed


def _springs(case: dict, nn: int, fixed: np.ndarray):
    node, dof, k = [], [], []
    for i, s in enumerate(_list(case.get("springs", []), "springs")):
        w = f"springs[{i}]"
        _dict(s, w, {"node", "dof", "k"}, {"node", "dof", "k"})
        n, d = _node(s["node"], f"{w}.node", nn), _dof(s["dof"], f"{w}.dof")
        if fixed[n, d]:
            raise InputError(f"{w}: dof {s['dof']} of node {n} is fixed by a support")
        node.append(n), dof.append(d), k.append(_num(s["k"], f"{w}.k", nonneg=True))
    return np.array(node, dtype=int), np.array(dof, dtype=int), np.array(k, dtype=float)


def _loads(case: dict, nn: int, fixed: np.ndarray):
    node, f, fol = [], [], []
    for i, ld in enumerate(_list(case.get("load", []), "load")):
        w = f"load[{i}]"
        _dict(ld, w, {"node", "fx", "fy", "m", "follower"}, {"node"})
        n = _node(ld["node"], f"{w}.node", nn)
        comps = [_num(ld.get(k, 0.0), f"{w}.{k}") for k in ("fx", "fy", "m")]
        for d, v in zip("xyr", comps):
            if v != 0.0 and fixed[n, DOFS[d]]:
                raise InputError(f"{w}: loads dof {d} of node {n}, which a support fixes")
        follower = ld.get("follower", False)
        if not isinstance(follower, bool):
            raise InputError(f"{w}.follower: must be true or false")
        node.append(n), f.append(comps), fol.append(follower)
    return np.array(node, dtype=int), np.array(f, dtype=float).reshape(-1, 3), np.array(fol, dtype=bool)


def _pressure(case: dict, m: int) -> np.ndarray:
    q = np.zeros(m)
    for i, pr in enumerate(_list(case.get("pressure", []), "pressure")):
        w = f"pressure[{i}]"
        _dict(pr, w, {"elements", "q"}, {"elements", "q"})
        val = _num(pr["q"], f"{w}.q")
        for e in _list(pr["elements"], f"{w}.elements"):
            if isinstance(e, bool) or not isinstance(e, int) or not 0 <= e < m:
                raise InputError(f"{w}.elements: no element {e!r} (elements are 0..{m - 1})")
            q[e] += val
    return q


def _solver(case: dict) -> dict:
    s = _dict(case.get("solver", {}), "solver", set(_SOLVER))
    out = {}
    for k, v in s.items():
        t = _SOLVER[k]
        if t is bool:
            if not isinstance(v, bool):
                raise InputError(f"solver.{k}: must be true or false")
            out[k] = v
        elif t is int:
            if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
                raise InputError(f"solver.{k}: must be a positive integer")
            out[k] = v
        else:
            out[k] = _num(v, f"solver.{k}", positive=True)
    return out


def parse_case(case: dict) -> FrameCase:
    """Check a frame case dict and turn it into arrays (InputError naming the bad field)."""
    if not isinstance(case, dict):
        raise InputError("case: must be a JSON object")
    extra = set(case) - _KEYS
    if extra:
        raise InputError(f"case: unknown key {sorted(extra)[0]!r}")
    raw = _list(case.get("nodes"), "nodes")
    if len(raw) < 2:
        raise InputError("nodes: at least two nodes are needed")
    plain = all(type(xy) is list and len(xy) == 2 and type(xy[0]) in _PLAIN and type(xy[1]) in _PLAIN for xy in raw)
    nodes = np.array(raw, dtype=float) if plain else None
    if nodes is None or not np.all(np.isfinite(nodes)):  # node by node, for the message
        for i, xy in enumerate(raw):
            if not isinstance(xy, list) or len(xy) != 2:
                raise InputError(f"nodes[{i}]: must be [x, y]")
            for v in xy:
                _num(v, f"nodes[{i}]")
        nodes = np.array(raw, dtype=float)
    nn = len(nodes)
    conn, props = _elements(case, nn, nodes)
    fixed = _supports(case, nn)
    spring_node, spring_dof, spring_k = _springs(case, nn, fixed)
    load_node, load_f, load_follower = _loads(case, nn, fixed)
    q = _pressure(case, len(conn))
    if not np.any(load_f) and not np.any(q):
        raise InputError("load: the reference load is zero (give a nodal load or a pressure)")
    ctl = _dict(case.get("control"), "control", {"node", "dof", "max_abs"}, {"node", "dof", "max_abs"})
    cn, cd = _node(ctl["node"], "control.node", nn), _dof(ctl["dof"], "control.dof")
    if fixed[cn, cd]:
        raise InputError(f"control: dof {ctl['dof']} of node {cn} is fixed by a support")
    return FrameCase(
        nodes=nodes, conn=conn, E=props[:, 0], A=props[:, 1], I=props[:, 2], fixed=fixed,
        spring_node=spring_node, spring_dof=spring_dof, spring_k=spring_k,
        load_node=load_node, load_f=load_f, load_follower=load_follower, q=q,
        control_node=cn, control_dof=cd, max_abs=_num(ctl["max_abs"], "control.max_abs", positive=True),
        solver=_solver(case),
        record=_record(case, nn, fixed),
    )


def _record(case: dict, nn: int, fixed: np.ndarray) -> tuple[tuple[int, int], ...]:
    """`record`: [{"node": i, "dof": "x"|"y"|"r"}, ...], free dofs to report along the path."""
    out = []
    for k, r in enumerate(_list(case.get("record", []), "record")):
        r = _dict(r, f"record[{k}]", {"node", "dof"}, {"node", "dof"})
        n, d = _node(r["node"], f"record[{k}].node", nn), _dof(r["dof"], f"record[{k}].dof")
        if fixed[n, d]:
            raise InputError(f"record[{k}]: dof {r['dof']} of node {n} is fixed by a support")
        out.append((n, d))
    return tuple(out)
