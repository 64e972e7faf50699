"""Compiled (numba) axisymmetric shell element, its assembly into symmetric band storage and the
Newton corrector on it (N, mm, MPa, rad).

Why compiled: the palm's shell paths take ~600 (point load) and ~1900 (pressure) assemblies of
a 30-170 dof tangent; in numpy each cost ~2 ms of call overhead on arrays of a few dozen
entries. Here an element is < 1 µs, and a corrector step (assemblies, L·D·Lᵀ, solves) one call.

The element is `shell_element`'s at wave number n = 0, written out: there every strain is a
function of five quantities at the element's middle that are linear in the six nodal dofs
[u_r1, u_z1, beta1, u_r2, u_z2, beta2],

    a1, a2 = x_s = ((r2 - r1) / L0, (z2 - z1) / L0)   meridian tangent (current positions)
    rho   = R0 + (u_r1 + u_r2) / 2                     hoop radius
    psi   = phi0 + (beta1 + beta2) / 2                 director angle, d = (-sin psi, cos psi)
    kap   = (beta2 - beta1) / L0                       its meridional rate, d_s = -kap t

    eps_s = (a1^2 + a2^2 - 1) / 2,   eps_th = (rho^2 - R0^2) / (2 R0^2),
    kap_s = x_s.d_s = -kap (a1 cos psi + a2 sin psi),
    kap_th = (x_th.d_th - X_th.D_th) / R0^2 = (-rho sin psi + R0 sin phi0) / R0^2,
    gam_s = atan2(x_s.d, x_s.t) = atan2(a2, a1) - psi    (the shear angle, t = (cos psi, sin psi))

(gam_sth, kap_sth and gam_th vanish identically at n = 0). So the element force is
Aᵀ ∇_y W and its tangent Aᵀ ∇²_y W A, y = (a1, a2, rho, psi, kap), A the constant map from
the nodal dofs to y: exact first and second derivatives of the same discrete energy that
`shell_element.energy_terms` expands by director calculus for any n (the tests compare both).
The follower pressure is `shell_element.pressure_terms` at n = 0, integrated in closed form.

Band storage and the L·D·Lᵀ are those of the frame engine (`kernels`: ``ab[i − j, j] = K[i, j]``).
Compiled with the frame kernels' options (``kernels._JIT``: cached, and numpy's error model, so
no zero test guards each division: the palm's assembly 37.5 -> 34.9 us at 16 dome elements and
121 -> 106 at 64 against Python's, medians of 30 x 200 beside the previous module in one process,
session 10; results bitwise the same); numba's on-disk cache is keyed on this file
alone, and `correct_band`'s machine code includes the `kernels` it calls (newton_start, factor_solve, ldl_band, arc_update, ...):
`jit_cache.drop_stale` deletes this file's cache when kernels.py changed since it was made.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gsgcad.mechanics import kernels
from gsgcad.mechanics.jit_cache import drop_stale
from gsgcad.mechanics.kernels import (_JIT, CONVERGED, CONVERGED_UNTRUSTED, FAILED, UNTRUSTED, arc_update, converged,
                                     factor_solve, newton_start)

drop_stale(__file__, [kernels.__file__])

_TWO_PI = 2.0 * math.pi
_AY = np.array([[0, 2], [1, 2], [3, 4]] * 2)  # y entries of each nodal dof: u_r (a1, rho), u_z (a2), beta (psi, kap)


@njit(**_JIT)
def yeoh_membrane(e_s, e_th, gam, t0, law, sig, tan):
    """Yeoh sheet in plane stress (see `shell_element.Mesh.stress`): membrane resultants sig (3,) and
    their tangent tan (3, 3) on (eps_s, eps_th, gam_sth), written in place. law: [C10, C20, C30, K]
    (MPa); K = 0 for the incompressible sheet, else `_compressible_sheet`'s."""
    if law[3] > 0.0:
        _compressible_sheet(e_s, e_th, gam, t0, law, sig, tan)
        return
    c10, c20, c30 = law[0], law[1], law[2]
    c11 = 1.0 + 2.0 * e_s
    c22 = 1.0 + 2.0 * e_th
    d = c11 * c22 - gam * gam
    x = c11 + c22 + 1.0 / d - 3.0
    w1 = c10 + 2.0 * c20 * x + 3.0 * c30 * x * x
    w2 = 2.0 * c20 + 6.0 * c30 * x
    dd0, dd1, dd2 = 2.0 * c22, 2.0 * c11, -2.0 * gam  # dD/de
    d2 = d * d
    di0, di1, di2 = 2.0 - dd0 / d2, 2.0 - dd1 / d2, -dd2 / d2  # dI1/de
    d3 = d2 * d
    dd = (dd0, dd1, dd2)
    di = (di0, di1, di2)
    for i in range(3):
        sig[i] = t0 * w1 * di[i]
        for j in range(3):  # d2 I1/de2 = 2 dD dD^T / D^3 - d2D/de2 / D^2, d2D/de2 = [[0,4,0],[4,0,0],[0,0,-2]]
            dii = 2.0 * dd[i] * dd[j] / d3
            if (i == 0 and j == 1) or (i == 1 and j == 0):
                dii -= 4.0 / d2
            elif i == 2 and j == 2:
                dii += 2.0 / d2
            tan[i, j] = t0 * (w2 * di[i] * di[j] + w1 * dii)


@njit(**_JIT)
def _thickness_stretch(c11, c22, d, law):
    """(C33, (D C33)^(-1/3)) at u = C33^(1/3) where the energy of `_compressible_sheet` is
    stationary in C33 (plane stress): Newton on W_u (u rather than C33, so Ī1 = T / (D^(1/3) u) costs no power) from the
    incompressible D^(-1/3). Convergence is quadratic: a step below 1e-8 u leaves ~1e-16."""
    c10, c20, c30, K = law[0], law[1], law[2], law[3]
    d3 = d ** (-1.0 / 3.0)
    sd = math.sqrt(d)
    u = d3
    for _ in range(30):
        x = u * u * u
        T = c11 + c22 + x
        J = sd * u * math.sqrt(u)
        ea = d3 / u
        I = ea * T - 3.0
        f1 = c10 + 2.0 * c20 * I + 3.0 * c30 * I * I
        f2 = 2.0 * c20 + 6.0 * c30 * I
        # Ī1 = D^(-1/3) (c11 + c22 + u^3) / u, J = sqrt(D) u^(3/2)
        iu = ea * (3.0 * u * u - T / u)
        iuu = 2.0 * ea * T / (u * u)
        ju = 1.5 * J / u
        juu = 0.75 * J / (u * u)
        wu = f1 * iu + K * (J - 1.0) * ju
        wuu = f2 * iu * iu + f1 * iuu + K * ju * ju + K * (J - 1.0) * juu
        step = wu / wuu
        u -= step
        if abs(step) <= 1e-8 * u:
            break
    return u * u * u, d3 / u


@njit(**_JIT)
def _compressible_sheet(e_s, e_th, gam, t0, law, sig, tan):
    """Plane stress of the nearly incompressible Yeoh law (felupe's SolidBodyNearlyIncompressible):
    W = f(Ī1 − 3) + K (J − 1)² / 2, Ī1 = J^(−2/3) tr C, with the thickness stretch squared x = C33
    where W is stationary (`_thickness_stretch`), so the sheet's energy per reference area is
    t0 W(e, x(e)): resultants t0 ∂W/∂e, tangent t0 (W_ee − W_ex W_xe / W_xx). The derivatives in
    q = (e_s, e_th, gam, x) go through a = ln(D x) = ln J² (D the in-plane C's determinant) and
    T = tr C."""
    c11 = 1.0 + 2.0 * e_s
    c22 = 1.0 + 2.0 * e_th
    d = c11 * c22 - gam * gam
    x, ea = _thickness_stretch(c11, c22, d, law)
    T = c11 + c22 + x
    aq = (2.0 * c22 / d, 2.0 * c11 / d, -2.0 * gam / d, 1.0 / x)
    tq = (2.0, 2.0, 0.0, 1.0)
    J = math.sqrt(d * x)
    I = ea * T - 3.0
    c10, c20, c30, K = law[0], law[1], law[2], law[3]
    f1 = c10 + 2.0 * c20 * I + 3.0 * c30 * I * I
    f2 = 2.0 * c20 + 6.0 * c30 * I
    Iq = (ea * (tq[0] - T * aq[0] / 3.0), ea * (tq[1] - T * aq[1] / 3.0),
          ea * (tq[2] - T * aq[2] / 3.0), ea * (tq[3] - T * aq[3] / 3.0))
    Jq = (0.5 * J * aq[0], 0.5 * J * aq[1], 0.5 * J * aq[2], 0.5 * J * aq[3])

    def hess(i, j):
        aij = -aq[i] * aq[j]  # d2a/dq2: d2D/de2 / D - dD dD^T / D^2 in e, 0 across, -1/x^2 in x
        if i == 3 and j == 3:
            aij = -1.0 / (x * x)
        elif i == 3 or j == 3:
            aij = 0.0
        elif (i == 0 and j == 1) or (i == 1 and j == 0):
            aij += 4.0 / d
        elif i == 2 and j == 2:
            aij -= 2.0 / d
        Iij = ea * (-(tq[i] * aq[j] + aq[i] * tq[j]) / 3.0 + T * aq[i] * aq[j] / 9.0 - T * aij / 3.0)
        Jij = J * (0.5 * aij + 0.25 * aq[i] * aq[j])
        return f2 * Iq[i] * Iq[j] + f1 * Iij + K * Jq[i] * Jq[j] + K * (J - 1.0) * Jij

    hxx = hess(3, 3)
    hx = (hess(0, 3), hess(1, 3), hess(2, 3))
    for i in range(3):
        sig[i] = t0 * (f1 * Iq[i] + K * (J - 1.0) * Jq[i])
        for j in range(i, 3):
            tan[i, j] = tan[j, i] = t0 * (hess(i, j) - hx[i] * hx[j] / hxx)


# Three Gauss layers through the thickness (positions on [-1, 1], weights): exact for a sheet
# energy quadratic in the bending strain, so at small strain the layered sheet bends as the linear
# one does (D = E t^3 / 12 (1 - nu^2)).
_LAYERS = ((-math.sqrt(0.6), 5.0 / 9.0), (0.0, 8.0 / 9.0), (math.sqrt(0.6), 5.0 / 9.0))


@njit(**_JIT)
def yeoh_sheet(e, lever2, t0, law, sig, tan, s3, k3):
    """The Yeoh sheet through its thickness: resultants sig (6,) and tangent tan (6, 6) on
    e = (eps_s, eps_th, gam_sth, kap_s, kap_th, kap_sth), written in place; s3 (3,), k3 (3, 3) work.
    Each layer, a distance zeta from the mid-surface, is `yeoh_membrane` at the Green strains
    eps + zeta kap, so the bending is the rubber's at the membrane's stretch (a dome compressed by
    its chamber's pressure thickens and stiffens in bending as the solid does), not the small-strain
    modulus's. lever2 (mm^2): the mean of zeta^2 over the thickness, t_b^3 / (12 t0) for a bending
    thickness t_b (t0^2 / 12 for a plain shell)."""
    h = math.sqrt(3.0 * lever2)
    sig[:] = 0.0
    tan[:, :] = 0.0
    for xi, w in _LAYERS:
        z = xi * h
        yeoh_membrane(e[0] + z * e[3], e[1] + z * e[4], e[2] + z * e[5], 0.5 * w * t0, law, s3, k3)
        for i in range(3):
            sig[i] += s3[i]
            sig[i + 3] += z * s3[i]
            for j in range(3):
                tan[i, j] += k3[i, j]
                tan[i, j + 3] += z * k3[i, j]
                tan[i + 3, j] += z * k3[i, j]
                tan[i + 3, j + 3] += z * z * k3[i, j]


@njit(**_JIT)
def yeoh_stress(e, t, law, sig, cmat):
    """The rubber's resultants per element: `yeoh_membrane` into rows/blocks 0:3 of sig (ne, 8) and
    cmat (ne, 8, 8), or, for the layered sheet (law[4] > 0), `yeoh_sheet` into 0:6 (the bending
    lever from cmat's small-strain bending and membrane stiffnesses, whose ratio is t_b^3 / (12 t));
    overwritten."""
    s6, k6 = np.empty(6), np.empty((6, 6))
    s3, k3 = np.empty(3), np.empty((3, 3))
    m = 6 if law[4] > 0.0 else 3
    for el in range(e.shape[0]):
        if m == 6:
            yeoh_sheet(e[el, 0:6], cmat[el, 3, 3] / cmat[el, 0, 0], t[el], law, s6, k6, s3, k3)
        else:
            yeoh_membrane(e[el, 0], e[el, 1], e[el, 2], t[el], law, s3, k3)
            s6[:3] = s3
            k6[:3, :3] = k3
        for i in range(m):
            sig[el, i] = s6[i]
            for j in range(m):
                cmat[el, i, j] = k6[i, j]


@njit(**_JIT)
def scratch():
    """Work arrays of `element`, made once per assembly: H (5, 5), the y-coefficients AC (6, 2),
    H A (5, 6), the layered sheet's strains (6,), resultants (6,) and tangent (6, 6), a layer's
    resultants (3,) and tangent (3, 3)."""
    return (np.empty((5, 5)), np.empty((6, 2)), np.empty((5, 6)), np.zeros(6), np.empty(6), np.empty((6, 6)),
            np.empty(3), np.empty((3, 3)))


@njit(**_JIT)
def _pull_back(gy, H, AC, HA, w, f, k):
    """Add w Aᵀ gy to f (6,) and w Aᵀ H A to k (6, 6): a gradient gy (5,) and Hessian H (5, 5) in
    y = A q (A's two nonzeros per nodal dof at y entries _AY, coefficients AC) onto the nodal dofs."""
    for b in range(6):
        j0, j1 = _AY[b, 0], _AY[b, 1]
        f[b] += w * (gy[j0] * AC[b, 0] + gy[j1] * AC[b, 1])
        for m in range(5):
            HA[m, b] = H[m, j0] * AC[b, 0] + H[m, j1] * AC[b, 1]
    for a in range(6):
        j0, j1 = _AY[a, 0], _AY[a, 1]
        for b in range(a + 1):
            v = w * (AC[a, 0] * HA[j0, b] + AC[a, 1] * HA[j1, b])
            k[a, b] += v
            if b != a:
                k[b, a] += v


@njit(**_JIT)
def element(el, r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, st, fe, ke, fp, kp, wk):
    """Element el at nodal state st [u_r1, u_z1, beta1, u_r2, u_z2, beta2]: internal force fe (6,),
    stiffness ke (6, 6), follower-pressure load fp (6,) and its derivative kp = dfp/dq (6, 6),
    all totals over the circumference, written in place. yeoh: [C10, C20, C30, K, layered], C10 = 0
    for the linear membrane, layered > 0 for the layered rubber sheet (`yeoh_sheet`); p: pressure
    per element (MPa); skin: the wetted face's distance from the mid-surface per element (mm, 0:
    the pressure acts on the mid-surface); wk: `scratch()`."""
    H, AC, HA, ev, s6, k6, s3, k3 = wk
    L, R = L0[el], R0[el]
    x1, x2 = r0[el] + st[0], r0[el + 1] + st[3]
    h1, h2 = z0[el] + st[1], z0[el + 1] + st[4]
    a1, a2 = (x2 - x1) / L, (h2 - h1) / L
    rho = R + 0.5 * (st[0] + st[3])
    psi = phi0[el] + 0.5 * (st[2] + st[5])
    kap = (st[5] - st[2]) / L
    c, s = math.cos(psi), math.sin(psi)
    R2 = R * R
    ac = a1 * c + a2 * s
    an = a1 * s - a2 * c
    e0 = 0.5 * (a1 * a1 + a2 * a2 - 1.0)  # eps_s
    e1 = 0.5 * (rho * rho - R2) / R2  # eps_th
    e2 = -kap * ac  # kap_s
    e3 = (-rho * s + R * math.sin(phi0[el])) / R2  # kap_th
    aa = a1 * a1 + a2 * a2
    e4 = math.atan2(-an, ac)  # gam_s, the shear angle (all the way round: an inverted element is sheared)
    # d strain / d y, y = (a1, a2, rho, psi, kap): rows eps_s (a1, a2, 0, 0, 0), eps_th (0, 0, rr, 0, 0),
    # kap_s (u0, u1, 0, u3, u4), kap_th (0, 0, v2, v3, 0), gam_s (w0, w1, 0, w3, 0)
    rr = rho / R2
    u0, u1, u3, u4 = -kap * c, -kap * s, kap * an, -ac
    v2, v3 = -s / R2, -rho * c / R2
    w0, w1, w3 = -a2 / aa, a1 / aa, -1.0
    # the material: the rubber's layered sheet couples stretch (0, 1) and bending (3, 4), the linear
    # one is block-diagonal; the transverse shear (6) stands apart in both
    g = cmat[el, 6, 6]
    if yeoh[4] > 0.0:
        ev[0], ev[1], ev[3], ev[4] = e0, e1, e2, e3
        yeoh_sheet(ev, cmat[el, 3, 3] / cmat[el, 0, 0], t[el], yeoh, s6, k6, s3, k3)
        m00, m01, m10, m11 = k6[0, 0], k6[0, 1], k6[1, 0], k6[1, 1]
        b00, b01, b10, b11 = k6[3, 3], k6[3, 4], k6[4, 3], k6[4, 4]
        x00, x01, x10, x11 = k6[0, 3], k6[0, 4], k6[1, 3], k6[1, 4]  # stretch-bending coupling
        n0, n1, q0, q1 = s6[0], s6[1], s6[3], s6[4]
    else:
        m00, m01, m10, m11 = cmat[el, 0, 0], cmat[el, 0, 1], cmat[el, 1, 0], cmat[el, 1, 1]
        b00, b01, b10, b11 = cmat[el, 3, 3], cmat[el, 3, 4], cmat[el, 4, 3], cmat[el, 4, 4]
        x00 = x01 = x10 = x11 = 0.0
        n0, n1 = m00 * e0 + m01 * e1, m10 * e0 + m11 * e1
        if yeoh[0] > 0.0:
            yeoh_membrane(e0, e1, 0.0, t[el], yeoh, s3, k3)
            n0, n1 = s3[0], s3[1]
            m00, m01, m10, m11 = k3[0, 0], k3[0, 1], k3[1, 0], k3[1, 1]
        q0, q1 = b00 * e2 + b01 * e3, b10 * e2 + b11 * e3
    q2 = g * e4
    # W's gradient gy = D^T sig and Hessian H = D^T C D + sum_i sig_i d2(strain_i)/dy2 in y;
    # C D's rows (C symmetric: the coupling x_ij = C[stretch i, bending j] = C[bending j, stretch i]),
    # then D^T (C D) row by row over D's nonzeros
    M0 = (m00 * a1 + x00 * u0, m00 * a2 + x00 * u1, m01 * rr + x01 * v2, x00 * u3 + x01 * v3, x00 * u4)
    M1 = (m10 * a1 + x10 * u0, m10 * a2 + x10 * u1, m11 * rr + x11 * v2, x10 * u3 + x11 * v3, x10 * u4)
    B2 = (x00 * a1 + b00 * u0, x00 * a2 + b00 * u1, x10 * rr + b01 * v2, b00 * u3 + b01 * v3, b00 * u4)
    B3 = (x01 * a1 + b10 * u0, x01 * a2 + b10 * u1, x11 * rr + b11 * v2, b10 * u3 + b11 * v3, b10 * u4)
    G = (g * w0, g * w1, 0.0, g * w3, 0.0)
    for m in range(5):
        H[0, m] = a1 * M0[m] + u0 * B2[m] + w0 * G[m]
        H[1, m] = a2 * M0[m] + u1 * B2[m] + w1 * G[m]
        H[2, m] = rr * M1[m] + v2 * B3[m]
        H[3, m] = u3 * B2[m] + v3 * B3[m] + w3 * G[m]
        H[4, m] = u4 * B2[m]
    # the strains' second derivatives (nonzero ones): eps_s (a1 a1) = (a2 a2) = 1; eps_th (rho rho) = 1/R0^2;
    # kap_s (a1 psi) = kap s, (a1 kap) = -c, (a2 psi) = -kap c, (a2 kap) = -s, (psi psi) = kap ac, (psi kap) = an;
    # kap_th (rho psi) = -c/R0^2, (psi psi) = rho s/R0^2; gam_s = atan2(a2, a1) - psi:
    # (a1 a1) = -(a2 a2) = 2 a1 a2/|a|^4, (a1 a2) = (a2^2 - a1^2)/|a|^4
    qt = q2 / aa**2
    H[0, 0] += n0 + 2.0 * qt * a1 * a2
    H[1, 1] += n0 - 2.0 * qt * a1 * a2
    H[2, 2] += n1 / R2
    H[3, 3] += q0 * kap * ac + q1 * rho * s / R2
    for k, m, v in ((0, 3, q0 * kap * s), (1, 3, -q0 * kap * c), (0, 1, qt * (a2 * a2 - a1 * a1)),
                    (0, 4, -q0 * c), (1, 4, -q0 * s), (2, 3, -q1 * c / R2), (3, 4, q0 * an)):
        H[k, m] += v
        H[m, k] += v
    gy = (n0 * a1 + q0 * u0 + q2 * w0, n0 * a2 + q0 * u1 + q2 * w1, n1 * rr + q1 * v2,
          q0 * u3 + q1 * v3 + q2 * w3, q0 * u4)
    # y = A q (`_pull_back`)
    il = 1.0 / L
    AC[0, 0], AC[0, 1], AC[1, 0], AC[1, 1], AC[2, 0], AC[2, 1] = -il, 0.5, -il, 0.0, 0.5, -il
    AC[3, 0], AC[3, 1], AC[4, 0], AC[4, 1], AC[5, 0], AC[5, 1] = il, 0.5, il, 0.0, 0.5, il
    fe[:] = 0.0
    ke[:, :] = 0.0
    _pull_back(gy, H, AC, HA, _TWO_PI * R * L, fe, ke)
    fp[:] = 0.0
    kp[:, :] = 0.0
    if p[el] == 0.0:
        return
    # load p (x_xi x x_th) = p r(xi) (-dz, 0, dr) on the linear shape functions N1 = 1 - xi,
    # N2 = xi, and its derivative: integrals of quadratics in xi, in closed form
    dr, dz = x2 - x1, h2 - h1
    P = _TWO_PI * p[el]
    i1, i2 = P * (x1 / 3.0 + x2 / 6.0), P * (x1 / 6.0 + x2 / 3.0)  # P int N_a r dxi
    for na in range(2):
        ia = i1 if na == 0 else i2
        fp[3 * na] = -dz * ia
        fp[3 * na + 1] = dr * ia
        for nb in range(2):
            mab = P * (1.0 / 3.0 if na == nb else 1.0 / 6.0)  # P int N_a N_b dxi
            slope = 2.0 * nb - 1.0  # dN_b/dxi
            kp[3 * na, 3 * nb] = -dz * mab
            kp[3 * na, 3 * nb + 1] = -slope * ia
            kp[3 * na + 1, 3 * nb] = slope * ia + dr * mab
    if skin[el] == 0.0:
        return
    # On the wetted skin, a distance h from the mid-surface on the fluid's side, the fluid's volume
    # is the mid-surface's less h A to first order in h / R (Steiner), A the element's area
    # 2 pi L0 |a| rho: the load gains -|p| h dA/dq, a surface tension |p| h (its h^2 term,
    # (h / R)^2 ~ 0.1 % of the pressure load on a palm, is left out).
    la = math.sqrt(aa)  # the meridional stretch |a|
    cA = -abs(p[el]) * skin[el] * _TWO_PI * L
    H[:, :] = 0.0
    H[0, 0] = rho * (1.0 / la - a1 * a1 / la**3)
    H[1, 1] = rho * (1.0 / la - a2 * a2 / la**3)
    H[0, 1] = H[1, 0] = -rho * a1 * a2 / la**3
    H[0, 2] = H[2, 0] = a1 / la
    H[1, 2] = H[2, 1] = a2 / la
    _pull_back((rho * a1 / la, rho * a2 / la, la, 0.0, 0.0), H, AC, HA, cA, fp, kp)


@njit(**_JIT)
def element_terms(r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, state):
    """`element` for every element at the nodal state (nn, 3): fe, ke, fp, kp stacked over elements."""
    ne = L0.shape[0]
    fe, ke = np.empty((ne, 6)), np.empty((ne, 6, 6))
    fp, kp = np.empty((ne, 6)), np.empty((ne, 6, 6))
    st = np.empty(6)
    wk = scratch()
    for el in range(ne):
        for i in range(6):
            st[i] = state[el + i // 3, i % 3]
        element(el, r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, st, fe[el], ke[el], fp[el], kp[el], wk)
    return fe, ke, fp, kp


@njit(**_JIT)
def assemble_band(r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, edofs, dead, springs, u, lam, kl, r, ab, f):
    """Residual f_int − λ f_ext + springs·u into r (n,), the lower band of its tangent into ab
    (kl + 1, n) and the load f_ext(u) into f (n,); all three zero on entry. edofs (ne, 6): free-dof
    index of each element dof, −1 where held (held dofs are zero); springs: diagonal edge springs
    and dead: dead load, on the free dofs. The lower triangle only: the caller's tangent is
    symmetric (follower pressure with the edges it acts on held in z). False if r is not finite."""
    st = np.empty(6)
    fe, ke = np.empty(6), np.empty((6, 6))
    fp, kp = np.empty(6), np.empty((6, 6))
    wk = scratch()
    for el in range(L0.shape[0]):
        for i in range(6):
            g = edofs[el, i]
            st[i] = u[g] if g >= 0 else 0.0
        element(el, r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, st, fe, ke, fp, kp, wk)
        for i in range(6):
            gi = edofs[el, i]
            if gi < 0:
                continue
            r[gi] += fe[i] - lam * fp[i]
            f[gi] += fp[i]
            for j in range(6):
                gj = edofs[el, j]
                if gj < 0 or gj > gi:
                    continue
                ab[gi - gj, gj] += ke[i, j] - lam * kp[i, j]
    ok = True
    for d in range(u.shape[0]):
        r[d] += springs[d] * u[d] - lam * dead[d]
        f[d] += dead[d]
        ab[0, d] += springs[d]
        ok = ok and math.isfinite(r[d])
    return ok


@njit(**_JIT)
def correct_band(r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, edofs, dead, springs, kl, growth,
                 base_u, base_lam, tu, tlam, h, u0, lam0, w2, c2, tw, tol, max_iter, floor):
    """``arclength.Arc.correct``'s Newton loop on the hyperplane ⟨t, x − base⟩ = h from the guess
    (u0, lam0), every iteration compiled, with the acceptance rules and statuses of the frame's
    ``kernels.correct_band`` (see there; no mirror projection). Returns (status, u, λ, factor ab,
    negative pivots, log|det|, sign det, iterations, first correction, K and f_ext of the last
    iterate)."""
    n = base_u.shape[0]
    u, wt, ctl, sc, r, ab, K, rhs = newton_start(u0, w2, tu, c2, tlam, kl)
    f = np.empty(n)
    lam = lam0
    prev = np.inf
    first = np.inf
    bad = FAILED
    for it in range(1, max_iter + 1):
        r[:] = 0.0
        f[:] = 0.0
        ab[:] = 0.0
        if not assemble_band(r0, z0, L0, R0, phi0, cmat, t, yeoh, p, skin, edofs, dead, springs, u, lam, kl, r, ab, f):
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, f
        neg, logdet, sign, zero, big, x = factor_solve(ab, K, kl, r, f, rhs)
        if zero:
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, f
        untrusted = big > growth
        if untrusted:
            bad = UNTRUSTED
        lam, err = arc_update(x, u, lam, base_u, base_lam, wt, tw, ctl, sc, h)
        if not math.isfinite(err):
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, f
        if it == 1:
            first = err
        if converged(err, prev, it, tol, floor):
            return (CONVERGED_UNTRUSTED if untrusted else CONVERGED), u, lam, ab, neg, logdet, sign, it, first, K, f
        if it > 2 and err > prev:
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, f
        prev = err
    return bad, u, lam, ab, -1, -np.inf, 0.0, max_iter, first, K, f
