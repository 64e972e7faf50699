"""The arch level (`analysis.palm_arch`) as casadi expressions, so that an NLP solver gets exact
derivatives of the equilibrium and critical-point conditions with respect to the state, the load
factor and the palm's dimensions.

Same model as `palm_arch.arch_case` + `mechanics.frame.FrameModel`: the dome's meridian (apex to
rim, equal arc-length stations, `geometry.profile.palm_meridian`) mirrored into an arch of
co-rotational Euler–Bernoulli beams (`mechanics.corotational.beam`, the GSG paper's Eqs. 1–7),
pinned rims with rotational springs, and either 1 N at the apex (load factors in N) or 1 kPa of
chamber pressure as a follower load (load factors in kPa). Only the internal-force vector is
written here; its tangent K = ∂r/∂u and every higher derivative come from casadi's algorithmic
differentiation, so they are exact. Units mm, N, MPa.

The free-dof numbering, the supports and the mirror map are taken from the `FrameModel` of the
same case, so states move between the two without translation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from gsgcad.analysis.palm_arch import KPA, arch_case
from gsgcad.materials import material
from gsgcad.mechanics.case import parse_case
from gsgcad.mechanics.frame import FrameModel
from gsgcad.spec import GripperSpec

# the palm fields that shape the arch, in the order of the parameter vector
PALM_FIELDS = ("outer_diameter", "wall_thickness", "dome_rise", "chamber_height", "rim_thickness")


@dataclass(frozen=True)
class ArchLayout:
    """Topology of an arch of `elements` beams: free-dof numbering (FrameModel's), the control
    dof (apex y), the rim rotation dofs, and orthonormal bases of the mirror-symmetric (S) and
    antisymmetric (T) free-dof subspaces (u = S v is a symmetric state)."""

    elements: int
    n: int
    dof: np.ndarray        # (nodes, 3) free index of x, y, r, −1 where fixed
    control: int
    rim_rotations: tuple[int, int]
    S: np.ndarray
    T: np.ndarray
    E: float               # plane-strain modulus E / (1 − ν²) of the palm's silicone, MPa


def layout(spec: GripperSpec, elements: int) -> ArchLayout:
    model = FrameModel(parse_case(arch_case(spec, elements, "point")))
    mirror = model.problem().mirror
    M = np.column_stack([mirror(e) for e in np.eye(model.n)])
    sym, anti = [], []
    for j in range(model.n):
        jj = int(np.argmax(np.abs(M[:, j])))
        s = M[jj, j]
        if jj == j:
            (sym if s > 0 else anti).append(np.eye(model.n)[j])
        elif j < jj:
            e, f = np.eye(model.n)[j], np.eye(model.n)[jj]
            sym.append((e + s * f) / math.sqrt(2))
            anti.append((e - s * f) / math.sqrt(2))
    mat = material(spec.palm.material)
    return ArchLayout(
        elements=elements, n=model.n, dof=model.dof,
        control=int(model.dof[elements // 2, 1]),
        rim_rotations=(int(model.dof[0, 2]), int(model.dof[elements, 2])),
        S=np.array(sym).T, T=np.array(anti).T, E=mat.E / (1 - mat.nu**2),
    )


def palm_vector(spec: GripperSpec) -> np.ndarray:
    """The spec's values of PALM_FIELDS, mm."""
    return np.array([float(getattr(spec.palm, f)) for f in PALM_FIELDS])


def geometry(palm):
    """Node coordinates and section numbers of the arch from PALM_FIELDS values (floats or casadi
    expressions), following `palm_meridian` and `arch_section`: returns (x, y, per-element
    stations count, width b, wall t, rim spring k without the modulus)."""
    D, t, H, hc, tr = (palm[i] for i in range(5))
    a = D / 2 - tr                      # base radius: the rim wall's inner face
    R = (a * a + H * H) / (2 * H)       # mid-surface sphere radius
    zc = H - R
    phi_rim = ca.asin(a / R)
    z_wall_bottom = zc + ca.sqrt((R - t / 2) ** 2 - a * a)
    b = math.pi * a / 2                 # strip width with the dome's area over the diameter
    k_over_E = 4 * (b * tr**3 / 12) / (hc - z_wall_bottom)
    return a, R, zc, phi_rim, b, k_over_E


def residual(lay: ArchLayout, palm, u, lam, load: str, E_factor=1.0):
    """r(u, λ) = f_int(u) + springs − λ f_ext(u) on the free dofs (FrameModel's order), as a casadi
    expression of the state u (n), load factor λ, the PALM_FIELDS vector and a modulus factor."""
    m = lay.elements
    half = m // 2 + 1
    a, R, zc, phi_rim, b, k_over_E = geometry(palm)
    t = palm[1]
    E = lay.E * E_factor
    frac = np.linspace(0.0, 1.0, half)
    phi = phi_rim * ca.DM(frac)
    r = ca.vertcat(R * ca.sin(phi[:-1]), a)       # exact rim, as palm_meridian
    z = ca.vertcat(zc + R * ca.cos(phi[:-1]), 0)
    X = ca.vertcat(-r[::-1], r[1:])
    Y = ca.vertcat(z[::-1], z[1:])
    d0x, d0y = X[1:] - X[:-1], Y[1:] - Y[:-1]
    L0 = ca.sqrt(d0x**2 + d0y**2)
    EA, EI = E * b * t, E * b * t**3 / 12

    full = ca.vertcat(u, 0)                        # index n reads zero: a fixed dof
    idx = np.where(lay.dof >= 0, lay.dof, lay.n)
    node = [full[idx[:m, k]] for k in range(3)] + [full[idx[1:, k]] for k in range(3)]
    du, dw = node[3] - node[0], node[4] - node[1]
    dX, dY = d0x + du, d0y + dw
    L = ca.sqrt(dX**2 + dY**2)
    ul = (2 * (d0x * du + d0y * dw) + du**2 + dw**2) / (L + L0)
    c, s = dX / L, dY / L
    alpha = ca.atan2(d0x * dY - d0y * dX, d0x * dX + d0y * dY)  # chord rotation, |α| < π here
    t1, t2 = node[2] - alpha, node[5] - alpha
    N = EA * ul / L0
    kb = 2 * EI / L0
    M1, M2 = kb * (2 * t1 + t2), kb * (t1 + 2 * t2)
    # f = N r + M1 (e3 − z/L) + M2 (e6 − z/L), r = (−c, −s, 0, c, s, 0), z = (s, −c, 0, −s, c, 0)
    g = (M1 + M2) / L
    fe = [-N * c - g * s, -N * s + g * c, M1, N * c + g * s, N * s - g * c, M2]
    if load == "pressure":
        q = -KPA * b                              # 1 kPa on the strip, pushing from the chamber
        h = q / 2
        mom = q * (dX**2 + dY**2) / 12
        fq = [-h * dY, h * dX, mom, -h * dY, h * dX, -mom]
        fe = [fe[i] - lam * fq[i] for i in range(6)]
    out = ca.SX.zeros(lay.n + 1) if isinstance(u, ca.SX) else ca.MX.zeros(lay.n + 1)
    for k in range(6):
        rows = idx[:m, k] if k < 3 else idx[1:, k - 3]
        for e in range(m):
            out[int(rows[e])] += fe[k][e]
    res = out[:lay.n]
    k_rim = E * k_over_E
    for d in lay.rim_rotations:
        res[d] += k_rim * u[d]
    if load == "point":
        res[lay.control] += lam                   # 1 N down at the apex: f_ext = −e_y
    elif load != "pressure":
        raise ValueError(f"unknown load {load!r}")
    return res


def functions(lay: ArchLayout, load: str) -> tuple[ca.Function, ca.Function]:
    """casadi Functions r(u, λ, palm, E_factor) and K(u, λ, palm, E_factor) = ∂r/∂u."""
    u, lam, p, ef = ca.SX.sym("u", lay.n), ca.SX.sym("lam"), ca.SX.sym("palm", len(PALM_FIELDS)), ca.SX.sym("ef")
    r = residual(lay, p, u, lam, load, ef)
    return (ca.Function("r", [u, lam, p, ef], [r]),
            ca.Function("K", [u, lam, p, ef], [ca.jacobian(r, u)]))


_TANGENTS: dict = {}  # (elements, E) -> casadi K Function: building one costs about a second


def linear_state(lay: ArchLayout, palm: np.ndarray) -> np.ndarray:
    """The closed (stress-free) state's linear response to 1 N at the apex (mm per N, free dofs):
    u = K(0)⁻¹ f_ext with this model's own tangent, so it is the state the SAND model's `linear`
    block solves for. The palm centre's initial stiffness is 1 / its travel."""
    key = (lay.elements, lay.E)
    if key not in _TANGENTS:
        _TANGENTS[key] = functions(lay, "point")[1]
    K = np.array(_TANGENTS[key](np.zeros(lay.n), 0.0, palm, 1.0))
    f = np.zeros(lay.n)
    f[lay.control] = -1.0   # r = K u + λ e_control: 1 N down at the apex
    return np.linalg.solve(K, f)
