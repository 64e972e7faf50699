"""Two-node shell-of-revolution element: strains and their variations (N, mm, MPa).

One kinematics serves both the axisymmetric path and the non-axisymmetric check.
The shell is a director surface (Simo & Fox) with an inextensible director and
Green–Lagrange-type strains, so it takes large rotations at moderate strains;
its transverse shear is a penalty that keeps the director normal (Kirchhoff), or
per element physical (Reissner-Mindlin):

    membrane  E_ab = (x_a.x_b - X_a.X_b) / 2
    bending   K_ab = (x_a.d_b + x_b.d_a) / 2 - (same, reference)
    shear     G_a  = the angle between x_a and the plane normal to d, asin(x_a.d / |x_a|)

in convected coordinates (s, theta); s is the reference arc length along the
meridian.  The shear is an angle, not Green's x_a.d: a linear law on x_a.d = |x_a| sin(angle)
softens (its stiffness falls as cos(2 angle)), so where the shear is physical (`Mesh.shear`) a
wall bent next to a stiff block kinked into a one-element shear hinge at ~30 degrees and the
path folded there (the palm's rim wall at 3-5 times its opening pressure, the dome everted);
the angle's law does not soften.  Under the Kirchhoff penalty both are zero to the penalty's
order (the palm's metrics moved <= 0.09 %, path reading).  The bending measure changes with
stretch too (a uniformly expanded cylinder gets a hoop curvature change -u/R^2, which Reissner's axisymmetric
(sin phi - sin phi0)/r does not have): a difference of relative order t/R, inside
thin-shell theory's own error (0.4 % at the free end of an R/t = 20 tube).  Physical strains divide by the reference metric (1 along s, R0 along
theta).  Each element is a straight frustum with linear interpolation and one
integration point at its middle: five strains against five deformation modes in
the axisymmetric case, so no spurious mechanism and no shear locking; the
error falls as (element length)^2.

About an axisymmetric state (meridian position (r, z) and director angle
phi = phi0 + beta per node), a perturbation of circumferential wave number n

    dx = U cos(n th) e_r + V sin(n th) e_th + W cos(n th) e_z
    dd = a - |a|^2 d / 2,   a = -B cos(n th) t + C sin(n th) e_th

(t = (cos phi, sin phi) in the (r, z) plane, d = (-sin phi, cos phi) the
director) is exact to second order in the rotation, so the energy's second
variation for n is exact; for n = 0 with (U, W, B) it *is* the axisymmetric
tangent, B being the increment of beta.  A second variation's integrand only has
frequencies 0 and 2n in theta, so two samples n*theta = 0 and pi/2 (where
sin 2n*theta = 0 and cos 2n*theta = +-1 cancels) integrate it exactly.

Element dof order for harmonic n >= 1: [U1, V1, W1, B1, C1, U2, V2, W2, B2, C2];
for n = 0 the axisymmetric [U1, W1, B1, U2, W2, B2] (V and C then only twist).

The path itself (n = 0, hundreds of assemblies) runs on `axisymmetric_terms`: the same energy's
derivatives written out for the five n = 0 strains and compiled (`shell_kernels`); the director
calculus here serves the harmonic check, any n.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from gsgcad.materials import small_strain
from gsgcad.mechanics.shell_kernels import element_terms, yeoh_stress

# Kirchhoff constraint: the director stays normal through a shear penalty of
# KIRCHHOFF * (bending stiffness) / (element length)^2.  Physical transverse
# shear (Reissner-Mindlin) would make an apex point load's deflection grow like
# log(1/element length) without bound, so the penalty keeps point loads meaningful;
# with one integration point the constraint does not lock.  Where `Mesh.shear` asks
# for it, the shear is physical instead: SHEAR_CORRECTION * G * t (Reissner's 5/6).
KIRCHHOFF = 1.0e4
SHEAR_CORRECTION = 5.0 / 6.0
N_DOF = 10  # harmonic element dofs
AXI = np.array([0, 2, 3, 5, 7, 8])  # the axisymmetric ones among them
_U, _V, _W = 0, 1, 2  # displacement amplitudes among a node's five


def element_dofs(n: int) -> np.ndarray:
    """Which of the ten element amplitudes wave number n uses."""
    return AXI if n == 0 else np.arange(N_DOF)


def _tmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^T b per element: (ne, k, m) x (ne, k, l) -> (ne, m, l)."""
    return np.matmul(a.transpose(0, 2, 1), b)


@dataclass(frozen=True)
class Mesh:
    """Reference frustum elements along the meridian (arrays over elements)."""

    r0: np.ndarray  # node radii (mm), shape (nn,)
    z0: np.ndarray  # node heights (mm), shape (nn,)
    t: np.ndarray  # element thickness (mm), shape (ne,)
    E: float  # Young's modulus (MPa)
    nu: float
    # Yeoh membrane C10, C20, C30 (MPa), incompressible, or with a fourth entry, the bulk modulus K (MPa)
    yeoh: tuple[float, ...] | None = None
    t_bend: np.ndarray | None = None  # bending thickness (mm) where it is not t, shape (ne,)
    shear: np.ndarray | None = None  # True where the transverse shear is physical, not Kirchhoff's, shape (ne,)
    layered: bool = False  # the Yeoh sheet bends layer by layer (shell_kernels.yeoh_sheet), not linearly

    @property
    def length(self) -> np.ndarray:
        return np.hypot(np.diff(self.r0), np.diff(self.z0))

    @property
    def phi0(self) -> np.ndarray:
        """Reference angle of each element's tangent from the r axis (rad)."""
        return np.arctan2(np.diff(self.z0), np.diff(self.r0))

    @property
    def rmid(self) -> np.ndarray:
        return 0.5 * (self.r0[:-1] + self.r0[1:])

    def material(self) -> np.ndarray:
        """Small-strain constitutive matrix per element, (ne, 8, 8), on the strain order of `strains`.
        With a Yeoh law, its small-strain limit (mu = 2 C10; E = 3 mu, nu = 1/2 when incompressible).
        Transverse shear: the Kirchhoff penalty, or where `shear`, SHEAR_CORRECTION G t."""
        ne = self.t.size
        E, nu = self.small_strain()
        iso = np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, 0.5 * (1.0 - nu)]])
        a = E * self.t / (1.0 - nu**2)
        tb = self.t if self.t_bend is None else self.t_bend
        dmat = E * tb**3 / (12.0 * (1.0 - nu**2))
        g = KIRCHHOFF * dmat / self.length**2
        if self.shear is not None:
            g = np.where(self.shear, SHEAR_CORRECTION * E / (2.0 * (1.0 + nu)) * self.t, g)
        c = np.zeros((ne, 8, 8))
        c[:, 0:3, 0:3] = a[:, None, None] * iso
        c[:, 3:6, 3:6] = dmat[:, None, None] * iso
        c[:, 6, 6] = g
        c[:, 7, 7] = g
        return c

    def small_strain(self) -> tuple[float, float]:
        """Young's modulus (MPa) and Poisson's ratio the bending and shear use: E and nu, or the Yeoh
        law's at small strain (materials.small_strain of mu = 2 C10 and K)."""
        if not self.yeoh:
            return self.E, self.nu
        mu = 2.0 * self.yeoh[0]
        if len(self.yeoh) == 3:
            return 3.0 * mu, 0.5
        return small_strain(mu, self.yeoh[3])

    @property
    def law(self) -> np.ndarray:
        """The sheet's law as shell_kernels takes it: [C10, C20, C30, K, layered], K = 0 if
        incompressible, layered 1 where it bends layer by layer (all zero for the linear sheet)."""
        law = [*self.yeoh, 0.0][:4] if self.yeoh else [0.0] * 4
        return np.array(law + [1.0 if self.layered else 0.0], dtype=float)

    @cached_property
    def kernel_args(self) -> tuple:
        """The mesh as shell_kernels' element arguments: r0, z0, length, rmid, phi0, material(),
        t and `law`."""
        return tuple(np.ascontiguousarray(a, dtype=float) for a in
                     (self.r0, self.z0, self.length, self.rmid, self.phi0, self.material(), self.t, self.law))

    def stress(self, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Stress resultants (ne, 8) and their tangent (ne, 8, 8) at strains e (ne, 8).

        Linear (Saint Venant-Kirchhoff) unless `yeoh` is set. Then the membrane is a Yeoh sheet
        in plane stress: silicone domes that evert pass through hoop strains of 10-25 %, where
        Saint Venant-Kirchhoff softens in compression and a rubber stiffens. Incompressible: with
        C = I + 2E, det C = D and thickness stretch 1/sqrt(D), I1 = tr C + 1/D and the energy per
        reference area is t0 W(I1 - 3). With a bulk modulus K, the nearly incompressible law of
        the reference level (W(Ī1 - 3) + K (J - 1)^2 / 2), the thickness stretch free and found
        where the energy is stationary (plane stress): at nu = 0.49 the sheet is 2-2.6 % softer
        in biaxial stretch than the incompressible one. Bending stays linear at the small-strain
        modulus (`small_strain`; bending strains are t/R, small), unless `layered`: then each of
        three layers through the thickness is the Yeoh sheet at its own Green strains E + zeta K
        (`shell_kernels.yeoh_sheet`), so the rubber bends at the stretch the membrane is at (the
        palm's dome alone under chamber pressure against felupe's: 1.1-20 % high clamped, 2.7-8.0 %
        on a roller, where the linear bending is 2.0-6.6 % low and 0.9-3.2 % high;
        `benchmarks/dome_alone.py`)."""
        cmat = self.material()
        sig = np.matmul(cmat, e[:, :, None])[:, :, 0]
        if self.yeoh:
            yeoh_stress(np.ascontiguousarray(e), self.t, self.law, sig, cmat)  # the membrane blocks, in place
        return sig, cmat


@dataclass(frozen=True)
class _Vec:
    """A perturbed 3-vector per element: v0 + P q + sum_i (q.Q_i.q / 2) w_i.

    Components on the local cylindrical basis (e_r, e_th, e_z) at one theta.
    """

    v0: np.ndarray  # (ne, 3)
    p: np.ndarray  # (ne, 3, nd)
    quad: tuple[tuple[np.ndarray, np.ndarray], ...] = ()  # ((ne, nd, nd), (ne, 3))


def _dot(f: _Vec, g: _Vec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, gradient and Hessian in q of f.g at q = 0, to second order."""
    val = np.sum(f.v0 * g.v0, axis=1)
    lin = _tmul(f.p, g.v0[:, :, None])[:, :, 0] + _tmul(g.p, f.v0[:, :, None])[:, :, 0]
    hes = _sym(f.p, g.p)
    for q, w in f.quad:
        hes = hes + q * np.sum(w * g.v0, axis=1)[:, None, None]
    for q, w in g.quad:
        hes = hes + q * np.sum(w * f.v0, axis=1)[:, None, None]
    return val, lin, hes


def _sym(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^T b + b^T a for (ne, 3, nd) maps."""
    ab = _tmul(a, b)
    return ab + ab.transpose(0, 2, 1)


def _angle(g: tuple, ss: tuple, turn: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, gradient and Hessian of the angle atan2(g, turn sqrt(ss - g^2)) between x and the plane
    normal to d, from those of g = x.d and ss = x.x (`_dot`'s); turn = +-1, the sign of x's component
    along the director's tangent (-1: past 90 degrees, where the angle runs on to 180)."""
    (g0, g1, g2), (s0, s1, s2) = g, ss
    root = np.sqrt(np.maximum(s0 - g0**2, 0.0))  # |x| |cos(angle)|
    f_g, f_s = 1.0 / root, -0.5 * g0 / (s0 * root)  # d angle / dg, d angle / dss
    f_gg, f_gs, f_ss = g0 / root**3, -0.5 / root**3, 0.25 * g0 * (3.0 * s0 - 2.0 * g0**2) / (s0**2 * root**3)
    val = np.arctan2(g0, turn * root)
    f_g, f_s, f_gg, f_gs, f_ss = (turn * f for f in (f_g, f_s, f_gg, f_gs, f_ss))  # atan2 = +-pi - asin there
    lin = f_g[:, None] * g1 + f_s[:, None] * s1
    outer = lambda a, b: a[:, :, None] * b[:, None, :]  # noqa: E731
    hes = (f_g[:, None, None] * g2 + f_s[:, None, None] * s2 + f_gg[:, None, None] * outer(g1, g1)
           + f_gs[:, None, None] * (outer(g1, s1) + outer(s1, g1)) + f_ss[:, None, None] * outer(s1, s1))
    return val, lin, hes


def strains(mesh: Mesh, state: np.ndarray, n: int, c: float, s: float):
    """Strains at one theta sample and their first and second variations.

    state: (nn, 3) nodal [u_r, u_z, beta] of the axisymmetric state (mm, rad).
    n: wave number; c, s: cos(n theta), sin(n theta) of the sample.
    Returns e (ne, 8), G (ne, 8, nd) and H (ne, 8, nd, nd) with
    e(q) = e + G q + q.H.q / 2 for the element amplitudes q (`element_dofs(n)`).
    Strain order: eps_s, eps_th, gam_sth, kap_s, kap_th, kap_sth, gam_s, gam_th.
    """
    ne = mesh.t.size
    L0, R0 = mesh.length, mesh.rmid
    dr = np.diff(mesh.r0 + state[:, 0]) / L0
    dz = np.diff(mesh.z0 + state[:, 1]) / L0
    rm = R0 + 0.5 * (state[:-1, 0] + state[1:, 0])
    beta_m = 0.5 * (state[:-1, 2] + state[1:, 2])
    dbeta = np.diff(state[:, 2]) / L0
    phi = mesh.phi0 + beta_m
    cp, sp = np.cos(phi), np.sin(phi)
    zero = np.zeros(ne)
    tvec = np.stack([cp, zero, sp], 1)
    dvec = np.stack([-sp, zero, cp], 1)
    eth = np.tile([0.0, 1.0, 0.0], (ne, 1))

    # interpolation at the element middle: value and s-derivative maps per field
    def field(k: int, deriv: bool) -> np.ndarray:
        m = np.zeros((ne, N_DOF))
        if deriv:
            m[:, k], m[:, 5 + k] = -1.0 / L0, 1.0 / L0
        else:
            m[:, k], m[:, 5 + k] = 0.5, 0.5
        return m

    U, V, W, B, C = (field(k, False) for k in range(5))
    Us, Vs, Ws, Bs, Cs = (field(k, True) for k in range(5))

    def vec(r=None, th=None, z=None) -> np.ndarray:
        out = np.zeros((ne, 3, N_DOF))
        for i, comp in enumerate((r, th, z)):
            if comp is not None:
                out[:, i] = comp
        return out

    def along(v: np.ndarray, m: np.ndarray) -> np.ndarray:
        """(ne,3) direction times (ne,10) scalar map."""
        return v[:, :, None] * m[:, None, :]

    # first-order maps (ne, 3, nd) of dx_s, dx_th and of the director tilt a, a_s, a_th
    # (t_s = beta' d, t_th = cos(phi) e_th, d(e_r)/dth = e_th, d(e_th)/dth = -e_r)
    sel = element_dofs(n)
    pxs = vec(c * Us, s * Vs, c * Ws)[..., sel]
    pxt = vec(-s * (n * U + V), c * (U + n * V), -s * n * W)[..., sel]
    pa = (along(tvec, -c * B) + along(eth, s * C))[..., sel]
    pas = (along(tvec, -c * Bs) + along(dvec, -c * dbeta[:, None] * B) + along(eth, s * Cs))[..., sel]
    pat = (along(tvec, n * s * B) + along(eth, -c * cp[:, None] * B + n * c * C) + vec(r=-s * C))[..., sel]

    # the director's second-order part -|a|^2 d / 2 and its derivatives
    aa = -_tmul(pa, pa)
    d0s = -dbeta[:, None] * tvec
    d0t = np.stack([zero, -sp, zero], 1)
    xs = _Vec(np.stack([dr, zero, dz], 1), pxs)
    xt = _Vec(np.stack([zero, rm, zero], 1), pxt)
    d = _Vec(dvec, pa, ((aa, dvec),))
    ds = _Vec(d0s, pas, ((-_sym(pa, pas), dvec), (aa, d0s)))
    dt = _Vec(d0t, pat, ((-_sym(pa, pat), dvec), (aa, d0t)))

    ss, st, tt = _dot(xs, xs), _dot(xs, xt), _dot(xt, xt)
    ks, kt = _dot(xs, ds), _dot(xt, dt)
    kst, kts = _dot(xs, dt), _dot(xt, ds)
    gs, gt = _angle(_dot(xs, d), ss, np.sign(dr * cp + dz * sp)), _angle(_dot(xt, d), tt, 1.0)
    ref_kt = -R0 * np.sin(mesh.phi0)
    parts = [  # (dot product's value/gradient/Hessian, its reference value, metric scale)
        (ss, 1.0, 0.5),
        (tt, R0**2, 0.5 / R0**2),
        (st, 0.0, 1.0 / R0),
        (ks, 0.0, 1.0),
        (kt, ref_kt, 1.0 / R0**2),
        (tuple(a + b for a, b in zip(kst, kts)), 0.0, 1.0 / R0),
        (gs, 0.0, 1.0),
        (gt, 0.0, 1.0),
    ]
    e = np.stack([sc * (p[0] - ref) for p, ref, sc in parts], 1)
    g = np.stack([np.asarray(sc)[..., None] * p[1] for p, _, sc in parts], 1)
    h = np.stack([np.asarray(sc)[..., None, None] * p[2] for p, _, sc in parts], 1)
    return e, g, h


def axisymmetric_terms(mesh: Mesh, state: np.ndarray, p: np.ndarray, skin: np.ndarray):
    """`energy_terms` and `pressure_terms` at n = 0, compiled (shell_kernels.element_terms: the same
    energy's derivatives written out for the axisymmetric dofs): fe (ne, 6), ke (ne, 6, 6) and the
    pressure load fp (ne, 6) with its derivative kp (ne, 6, 6); state (nn, 3), p per element (MPa),
    skin: the wetted face's offset per element (mm, see `pressure_terms`)."""
    return element_terms(*mesh.kernel_args, *(np.ascontiguousarray(a, dtype=float) for a in (p, skin, state)))


def samples(n: int) -> list[tuple[float, float, float]]:
    """(cos n th, sin n th, weight) whose weighted sum is the exact theta integral."""
    if n == 0:
        return [(1.0, 0.0, 2.0 * np.pi)]
    return [(1.0, 0.0, np.pi), (0.0, 1.0, np.pi)]


def energy_terms(mesh: Mesh, state: np.ndarray, n: int):
    """Element internal force (n = 0 only meaningful) and stiffness for wave number n.

    Returns f (ne, nd) and k (ne, nd, nd): the theta- and s-integrated first and
    second variations of the strain energy (N, N/mm) on the element amplitudes.
    """
    area = mesh.rmid * mesh.length  # reference area per radian of theta
    ne, nd = mesh.t.size, element_dofs(n).size
    f = np.zeros((ne, nd))
    k = np.zeros((ne, nd, nd))
    for c, s, w in samples(n):
        e, g, h = strains(mesh, state, n, c, s)
        sig, cmat = mesh.stress(e)
        sig = sig[:, :, None]  # (ne, 8, 1)
        f += w * area[:, None] * _tmul(g, sig)[:, :, 0]
        geo = _tmul(sig, h.reshape(ne, 8, nd * nd)).reshape(ne, nd, nd)
        k += w * area[:, None, None] * (_tmul(g, np.matmul(cmat, g)) + geo)
    return f, k


_GAUSS2 = (0.5 - 0.5 / np.sqrt(3.0), 0.5 + 0.5 / np.sqrt(3.0))


def _amplitude_maps(n: int, c: float, s: float, xi: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Displacement dx, d(dx)/dxi and d(dx)/dth at element parameter xi and one theta.

    Each (3, 10): components (r, th, z) per element amplitude; xi in [0, 1] runs
    from node 1 to node 2 (d/dxi = L0 d/ds).
    """
    dx, dxs, dxt = np.zeros((3, N_DOF)), np.zeros((3, N_DOF)), np.zeros((3, N_DOF))
    for node, (shape, slope) in enumerate(((1.0 - xi, -1.0), (xi, 1.0))):
        u, v, w = 5 * node + _U, 5 * node + _V, 5 * node + _W
        dx[0, u], dx[1, v], dx[2, w] = c * shape, s * shape, c * shape
        dxs[0, u], dxs[1, v], dxs[2, w] = c * slope, s * slope, c * slope
        dxt[0, u], dxt[0, v] = -n * s * shape, -s * shape
        dxt[1, u], dxt[1, v] = c * shape, n * c * shape
        dxt[2, w] = -n * s * shape
    return dx, dxs, dxt


def pressure_terms(mesh: Mesh, state: np.ndarray, p: np.ndarray, n: int, skin: np.ndarray | None = None):
    """Follower pressure on the current surface: load and its stiffness.

    p: pressure per element (MPa), acting along x_s x x_th, i.e. towards the
    left of the meridian's direction in the (r, z) plane.  Returns the
    consistent nodal load f (ne, nd) (n = 0) and dF/dq (ne, nd, nd) for wave
    number n: d(f_ext)/d(amplitudes), integrated exactly (two Gauss points, the
    integrand is quadratic along the element).

    skin (mm per element, default 0): the pressure acts on the face that far from the mid-surface
    on the side it comes from (a chamber wall's wetted skin). The fluid's volume is then the
    mid-surface's less skin * area to first order (Steiner), so the load gains -|p| skin dA/dq
    with the area's second variation as its stiffness: exact at n = 0 with two Gauss points
    (the integrand is linear there), O(L^2) for n >= 1.
    """
    ne, sel = mesh.t.size, element_dofs(n)
    f = np.zeros((ne, sel.size))
    k = np.zeros((ne, sel.size, sel.size))
    if not np.any(p):
        return f, k
    r = mesh.r0 + state[:, 0]
    dr, dz = np.diff(r), np.diff(mesh.z0 + state[:, 1])  # x_xi = L0 x_s = (dr, 0, dz)
    for xi in _GAUSS2:
        rg = ((1 - xi) * r[:-1] + xi * r[1:])[:, None]  # x_th = (0, rg, 0)
        for c, s, w in samples(n):
            dx, dxs, dxt = _amplitude_maps(n, c, s, xi)
            dx, dxs, dxt = dx[:, sel], dxs[:, sel], dxt[:, sel]
            wgt = (0.5 * w * p)[:, None]  # Gauss weight 1/2 on the unit parameter
            # load p (x_xi x x_th) = p rg (-dz, 0, dr)
            f += wgt * rg * (-dz[:, None] * dx[0] + dr[:, None] * dx[2])
            # its linearisation dx_xi x x_th + x_xi x dx_th, per amplitude (ne, 3, nd)
            dforce = np.stack([
                -dxs[2] * rg - dz[:, None] * dxt[1],
                dz[:, None] * dxt[0] - dr[:, None] * dxt[2],
                dxs[0] * rg + dr[:, None] * dxt[1],
            ], 1)
            k += wgt[:, :, None] * np.matmul(dx.T[None], dforce)
            if skin is not None and np.any(skin):
                f_a, k_a = _area_terms(rg * np.stack([-dz, 0 * dz, dr], 1), dforce, dxs, dxt)
                tension = (-0.5 * w * np.abs(p) * skin)[:, None]
                f += tension * f_a
                k += tension[:, :, None] * k_a
    return f, k


def _area_terms(N: np.ndarray, dN: np.ndarray, dxs: np.ndarray, dxt: np.ndarray):
    """First and second variation of the area density |x_xi x x_th| on the amplitudes at one point.

    N (ne, 3) = x_xi x x_th, dN (ne, 3, nd) its first variation, dxs and dxt (3, nd) the
    amplitudes' d(dx)/dxi and d(dx)/dth (the second variation of N is dxs q x dxt q)."""
    norm = np.linalg.norm(N, axis=1)
    m = N / norm[:, None]
    m_dN = np.einsum("ei,eia->ea", m, dN)
    m_cross = np.einsum("ei,abi->eab", m, np.cross(dxs.T[:, None, :], dxt.T[None, :, :]))
    hess = (np.einsum("eia,eib->eab", dN, dN) - m_dN[:, :, None] * m_dN[:, None, :]) / norm[:, None, None]
    return m_dN, hess + m_cross + m_cross.transpose(0, 2, 1)
