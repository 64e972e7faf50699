"""Compiled (numba) inner loops of the frame engine: element evaluation and assembly straight
into symmetric band storage (dead loads) or general band storage (follower loads and
pressures, a non-symmetric tangent for LAPACK's banded LU), the banded L·D·Lᵀ factorisation
with its inertia and solves, the Newton corrector and the critical-point refinement loop.

Why compiled: a 32-element arch's whole path takes a few hundred assemblies and
factorisations of a 93-dof tangent; in numpy each costs ~0.2 ms of call overhead for
~10 µs of arithmetic. Here each is one call of a few µs, linear in the element count.
``cache=True`` keeps the machine code on disk beside this file, so only a fresh install's
first run pays the compile (~2 s, once).

Symmetric band storage (LAPACK's lower form): ``ab[i − j, j] = K[i, j]`` for
0 <= i − j <= kl. The factorisation works in place: ``ab[0, j] = d_j``,
``ab[i − j, j] = L[i, j]`` (unit lower triangular L, K = L·D·Lᵀ, no pivoting). By
Sylvester's law of inertia the number of negative d_j is the number of negative eigenvalues
of K, which is what critical-point detection needs. Without pivoting a tiny pivot that is
not an eigenvalue's can inflate L; the factorisation reports its largest |L| entry so the
caller can fall back to a pivoted factorisation (it never happened on the test cases).

Units: those of the case (forces, lengths; rotations in rad).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_TWO_PI = 2.0 * math.pi
# error_model "numpy": a float division by zero gives IEEE inf/nan instead of raising, so no
# zero test guards each division (the element's ten made assembly ~1/3 slower); every result
# with a non-zero divisor is bitwise the same, and the non-finite ones are refused as before
# (the correctors' finiteness tests, the factorisation's zero-pivot test).
_JIT = dict(cache=True, error_model="numpy")


@njit(**_JIT, inline='always')
def _beam(e, d0, L0, EA, EI, edofs, u, folded, pe, fe, ke):
    """Element e's end forces into fe (6,) and its tangent into ke (6, 6), from the free-dof
    vector u (its dofs gathered into pe). Same element as ``corotational.beam`` (see there
    for the formulas). False if its local rotation exceeds `folded` rad (outside the beam
    theory)."""
    for i in range(6):
        g = edofs[e, i]
        pe[i] = u[g] if g >= 0 else 0.0
    du = pe[3] - pe[0]
    dw = pe[4] - pe[1]
    dx0, dy0 = d0[e, 0], d0[e, 1]
    dX = dx0 + du
    dY = dy0 + dw
    L = math.hypot(dX, dY)
    l0 = L0[e]
    ul = (2.0 * (dx0 * du + dy0 * dw) + du * du + dw * dw) / (L + l0)
    c = dX / L
    s = dY / L
    alpha = math.atan2(dx0 * dY - dy0 * dX, dx0 * dX + dy0 * dY)
    mean = 0.5 * (pe[2] + pe[5])
    # the chord rotation nearest the mean nodal rotation: elements may turn past ±180°
    alpha += _TWO_PI * float(round((mean - alpha) / _TWO_PI))
    t1 = pe[2] - alpha
    t2 = pe[5] - alpha
    ea = EA[e] / l0
    N = ea * ul
    k = 2.0 * EI[e] / l0
    M1 = k * (2.0 * t1 + t2)
    M2 = k * (t1 + 2.0 * t2)
    k3 = 3.0 * k  # = 6 EI / L0: local rotations θ1 = (2M1 − M2)/k3, θ2 = (2M2 − M1)/k3
    if abs(2.0 * M1 - M2) > folded * k3 or abs(2.0 * M2 - M1) > folded * k3:
        return False
    zl = (M1 + M2) / L
    fe[0] = -N * c - zl * s
    fe[1] = -N * s + zl * c
    fe[2] = M1
    fe[3] = N * c + zl * s
    fe[4] = N * s - zl * c
    fe[5] = M2
    # K = EA/L0 r⊗r + (6k/L² + N/L) z⊗z + (M1+M2)/L² (r⊗z + z⊗r) − 3k/L (e36⊗z + z⊗e36) + k C,
    # C = 2(e3e3 + e6e6) + e3e6 + e6e3, r = (−c, −s, 0, c, s, 0), z = (s, −c, 0, −s, c, 0):
    # a 2 × 2 block A on each end's translations (−A between the ends: r and z change sign
    # from one end to the other), −3k/L z on each translation–rotation pair, k C on the
    # rotations. Each entry is evaluated as the full sum would be, term by term (the same
    # rounding as a loop over all 36).
    b = 6.0 * k / (L * L) + N / L
    gm = (M1 + M2) / (L * L)
    kb = 3.0 * k / L
    a00 = ea * -c * -c + b * s * s + gm * (-c * s + s * -c)
    a01 = ea * -c * -s + b * s * -c + gm * (-c * -c + s * -s)
    a10 = ea * -s * -c + b * -c * s + gm * (-s * s + -c * -c)
    a11 = ea * -s * -s + b * -c * -c + gm * (-s * -c + -c * -s)
    zx, zy = -(kb * s), -(kb * -c)  # −3k/L z at the first end's x, y (negated at the second's)
    for i0 in (0, 3):
        sg = 1.0 if i0 == 0 else -1.0
        for j0 in (0, 3):
            sa = 1.0 if i0 == j0 else -1.0
            ke[i0, j0] = sa * a00
            ke[i0, j0 + 1] = sa * a01
            ke[i0 + 1, j0] = sa * a10
            ke[i0 + 1, j0 + 1] = sa * a11
        for j in (2, 5):
            ke[i0, j] = ke[j, i0] = sg * zx
            ke[i0 + 1, j] = ke[j, i0 + 1] = sg * zy
    ke[2, 2] = ke[5, 5] = 2.0 * k
    ke[2, 5] = ke[5, 2] = k
    return True


@njit(**_JIT)
def assemble_band(d0, L0, EA, EI, edofs, u, kl, spring_dof, spring_k, folded, r, ab):
    """Internal forces (plus springs) into r (n,) and the symmetric tangent into the lower
    band ab (kl + 1, n); both must be zero on entry. Returns False, leaving r and ab partly
    filled, if some element's local rotation exceeds `folded` rad (outside the beam
    theory): the caller reports no equilibrium there."""
    fe = np.empty(6)
    pe = np.empty(6)
    ke = np.empty((6, 6))
    for e in range(L0.shape[0]):
        if not _beam(e, d0, L0, EA, EI, edofs, u, folded, pe, fe, ke):
            return False
        for i in range(6):
            gi = edofs[e, i]
            if gi < 0:
                continue
            r[gi] += fe[i]
            for j in range(6):
                gj = edofs[e, j]
                if gj >= 0 and gj <= gi:
                    ab[gi - gj, gj] += ke[i, j]
    for a in range(spring_dof.shape[0]):
        d = spring_dof[a]
        if d >= 0:
            r[d] += spring_k[a] * u[d]
            ab[0, d] += spring_k[a]
    return True


@njit(**_JIT)
def assemble_follower(d0, L0, EA, EI, edofs, u, lam, kl, spring_dof, spring_k, folded, f_dead, q, fol_dofs, fol_f,
                      want_k, r, abT, f):
    """A frame with follower loads: r = f_int(u) − λ f_ext(u) into r (n,), f_ext(u) into f
    (n,) and, if want_k, the (non-symmetric) tangent ∂r/∂u into abT (n, 3·kl + 1), the
    transpose of LAPACK's general band storage for dgbtrf (``abT[j, 2·kl + i − j] = K[i, j]``,
    the first kl of each row left for its fill-in); r, f and abT zero on entry.
    f_ext: dead loads f_dead, element pressures q (force/length, positive to the left of the
    element's node order; ``corotational.pressure``: resultant q·L on the deformed chord's
    normal, half to each node, end moments ±q L²/12) and nodal follower loads fol_f (fx, fy,
    m in the node's rotated frame: R(θ)·(fx, fy), θ its rotation) at the free dofs fol_dofs
    (k, 3: x, y, r; −1 fixed). The load stiffness −λ ∂f_ext/∂u is part of K. Returns False
    as ``assemble_band`` does."""
    n = u.shape[0]
    fe = np.empty(6)
    pe = np.empty(6)
    ke = np.empty((6, 6))
    d = 2 * kl
    for e in range(L0.shape[0]):
        if not _beam(e, d0, L0, EA, EI, edofs, u, folded, pe, fe, ke):
            return False
        qe = q[e]
        if qe != 0.0:
            dX = d0[e, 0] + pe[3] - pe[0]
            dY = d0[e, 1] + pe[4] - pe[1]
            h = 0.5 * qe
            mom = qe * (dX * dX + dY * dY) / 12.0
            fq = (-h * dY, h * dX, mom, -h * dY, h * dX, -mom)
            for i in range(6):
                gi = edofs[e, i]
                if gi >= 0:
                    f[gi] += fq[i]
            if want_k:
                # ∂fq/∂p: dX, dY change with the end translations (∂dX/∂p = gx, ∂dY/∂p = gy)
                gx = (-1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
                gy = (0.0, -1.0, 0.0, 0.0, 1.0, 0.0)
                for j in range(6):
                    dmom = qe / 6.0 * (dX * gx[j] + dY * gy[j])
                    col = (-h * gy[j], h * gx[j], dmom, -h * gy[j], h * gx[j], -dmom)
                    for i in range(6):
                        ke[i, j] -= lam * col[i]
        for i in range(6):
            gi = edofs[e, i]
            if gi < 0:
                continue
            r[gi] += fe[i]
            if want_k:
                for j in range(6):
                    gj = edofs[e, j]
                    if gj >= 0:
                        abT[gj, d + gi - gj] += ke[i, j]
    for a in range(spring_dof.shape[0]):
        g = spring_dof[a]
        if g >= 0:
            r[g] += spring_k[a] * u[g]
            if want_k:
                abT[g, d] += spring_k[a]
    for a in range(fol_dofs.shape[0]):
        gx_, gy_, gr = fol_dofs[a, 0], fol_dofs[a, 1], fol_dofs[a, 2]
        th = u[gr] if gr >= 0 else 0.0
        c, s = math.cos(th), math.sin(th)
        fx = c * fol_f[a, 0] - s * fol_f[a, 1]
        fy = s * fol_f[a, 0] + c * fol_f[a, 1]
        for g, v in ((gx_, fx), (gy_, fy), (gr, fol_f[a, 2])):
            if g >= 0:
                f[g] += v
        if want_k and gr >= 0:  # ∂(fx, fy)/∂θ = (−fy, fx)
            if gx_ >= 0:
                abT[gr, d + gx_ - gr] -= lam * (-fy)
            if gy_ >= 0:
                abT[gr, d + gy_ - gr] -= lam * fx
    for i in range(n):
        f[i] += f_dead[i]
        r[i] -= lam * f[i]
    return True


@njit(**_JIT)
def ldl_band(ab, kl):
    """In-place L·D·Lᵀ of the symmetric band ab (lower form, see the module docstring).
    Returns (negative pivots, log|det|, sign of det, an exactly zero pivot met,
    largest |L| entry)."""
    n = ab.shape[1]
    neg = 0
    logdet = 0.0
    sign = 1.0
    zero = False
    big = 0.0
    prod = 1.0
    w = np.empty(kl + 1)  # w[j − k] = L[j, k] d_k for the k in row j's band
    for j in range(n):
        lo = max(0, j - kl)
        dj = ab[0, j]
        for k in range(lo, j):
            ljk = ab[j - k, k]
            w[j - k] = ljk * ab[0, k]
            dj -= ljk * w[j - k]
        ab[0, j] = dj
        if dj == 0.0:
            zero = True
            continue
        if dj < 0.0:
            neg += 1
            sign = -sign
        # log|det| as a running product, its logarithm taken only before it could overflow
        # or underflow (a log per pivot costs as much as the factorisation of a narrow band)
        prod *= abs(dj)
        if not 1e-150 < prod < 1e150:
            logdet += math.log(prod)
            prod = 1.0
        # column j of L: L[i, j] = (K[i, j] − Σ_k L[i, k] d_k L[j, k]) / d_j, i = j+1 .. j+kl
        for i in range(j + 1, min(n, j + kl + 1)):
            v = ab[i - j, j]
            for k in range(max(lo, i - kl), j):
                v -= ab[i - k, k] * w[j - k]
            v /= dj
            ab[i - j, j] = v
            if abs(v) > big:
                big = abs(v)
    logdet += math.log(prod)
    if zero:
        logdet = -np.inf
    return neg, logdet, sign, zero, big


@njit(**_JIT)
def ldl_solve(ab, kl, b):
    """x = K⁻¹ b from ``ldl_band``'s factors; b is (n,) or (n, m), left unchanged.
    L y = b row by row, then D z = y and Lᵀ x = z from the last row up, each row's sum
    accumulated in registers (the correctors' two right-hand sides together)."""
    x = b.copy()
    n = ab.shape[1]
    x2 = x.reshape(n, -1)
    if x2.shape[1] == 2:
        for i in range(n):
            v0, v1 = x2[i, 0], x2[i, 1]
            for k in range(max(0, i - kl), i):
                l = ab[i - k, k]  # noqa: E741
                v0 -= l * x2[k, 0]
                v1 -= l * x2[k, 1]
            x2[i, 0], x2[i, 1] = v0, v1
        for j in range(n - 1, -1, -1):
            dj = ab[0, j]
            v0, v1 = x2[j, 0] / dj, x2[j, 1] / dj
            for i in range(j + 1, min(n, j + kl + 1)):
                l = ab[i - j, j]  # noqa: E741
                v0 -= l * x2[i, 0]
                v1 -= l * x2[i, 1]
            x2[j, 0], x2[j, 1] = v0, v1
        return x
    for c in range(x2.shape[1]):
        for i in range(n):
            v = x2[i, c]
            for k in range(max(0, i - kl), i):
                v -= ab[i - k, k] * x2[k, c]
            x2[i, c] = v
        for j in range(n - 1, -1, -1):
            v = x2[j, c] / ab[0, j]
            for i in range(j + 1, min(n, j + kl + 1)):
                v -= ab[i - j, j] * x2[i, c]
            x2[j, c] = v
    return x


@njit(**_JIT)
def _pairwise_block(a, lo, n):
    """Σ a[lo : lo + n], n <= 128, as numpy's pairwise sum adds a block: below 8 in order, else by
    8 accumulators, combined as a tree, and the rest in order."""
    if n < 8:
        s = 0.0
        for i in range(lo, lo + n):
            s += a[i]
        return s
    r = a[lo: lo + 8].copy()
    m = n - n % 8
    for i in range(8, m, 8):
        for k in range(8):
            r[k] += a[lo + i + k]
    s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    for i in range(lo + m, lo + n):
        s += a[i]
    return s


@njit(**_JIT)
def pairwise_sum(a):
    """np.sum of a contiguous 1-D float array, bitwise: numpy's pairwise summation, which halves a
    range longer than 128 at a multiple of 8 and adds the two halves' sums (``_pairwise_block``
    for the rest); the recursion walked with an explicit stack (numba's cache cannot keep a
    recursive function)."""
    lo = np.zeros(64, dtype=np.int64)  # the ranges from the root to the current one
    size = np.zeros(64, dtype=np.int64)
    left = np.zeros(64)  # a range's left half's sum, once known
    right = np.zeros(64, dtype=np.bool_)  # its right half is being summed
    top = 0
    size[0] = a.shape[0]
    while True:
        m = size[top]
        if m > 128:  # descend into the left half
            h = m // 2
            h -= h % 8
            lo[top + 1], size[top + 1], right[top + 1] = lo[top], h, False
            top += 1
            continue
        v = _pairwise_block(a, lo[top], m)
        while top > 0 and right[top]:  # a right half done: its parent's sum is complete
            top -= 1
            v = left[top] + v
        if top == 0:
            return v
        # a left half done: keep its sum, go on with its sibling
        par = top - 1
        h = size[par] // 2
        h -= h % 8
        left[par] = v
        lo[top], size[top], right[top] = lo[par] + h, size[par] - h, True


@njit(**_JIT)
def null_vector(lu, kl, x0):
    """``critical.null_space`` of one vector with an L·D·Lᵀ factor (``ldl_band``'s lu, kl), operation
    for operation: three inverse iterations from x0 (n, 1), each normalised to unit length (the
    squares summed as numpy sums them), then signed so that its largest entry is positive.
    Returns (n, 1)."""
    n = x0.shape[0]
    x = x0
    for _ in range(3):
        x = ldl_solve(lu, kl, x)
        x /= math.sqrt(pairwise_sum((x * x).reshape(n)))
    big = 0
    for i in range(n):
        if abs(x[i, 0]) > abs(x[big, 0]):
            big = i
    return x * np.sign(x[big, 0])


@njit(**_JIT)
def _unit(w2, c2, du, dlam):
    """``arclength.Arc.unit``: the same operations (numba's np.dot is the BLAS ddot numpy's is)."""
    n = math.sqrt(np.dot(w2 * du, du) + c2 * dlam * dlam)
    return du / n, dlam / n


@njit(**_JIT)
def _arc_dot(w2, c2, au, alam, bu, blam):
    """``arclength.Arc.dot`` of (au, alam) and (bu, blam)."""
    return np.dot(w2 * au, bu) + c2 * alam * blam


@njit(**_JIT)
def next_tangent(w2, c2, pu, plam, qu, qlam, v, cos_slack):
    """``continuation._next_tangent`` in one call, operation for operation: the unit tangent
    (v, 1) at q, v = K⁻¹f, signed along the secant p -> q, or that secant if the two are more
    than acos(cos_slack) apart. Returns its (u, λ) parts."""
    su, sl = _unit(w2, c2, qu - pu, qlam - plam)
    tu, tl = _unit(w2, c2, v, 1.0)
    if _arc_dot(w2, c2, tu, tl, su, sl) < 0.0:
        tu, tl = -tu, -tl
    if _arc_dot(w2, c2, tu, tl, su, sl) >= cos_slack:
        return tu, tl
    return su, sl


CONVERGED, FAILED, UNTRUSTED, CONVERGED_UNTRUSTED = 0, 1, 2, 3


@njit(**_JIT)
def arc_update(x, u, lam, base_u, base_lam, wt, tw, ctl, sc, h):
    """One Newton update on the arc-length hyperplane from the two solves x[:, 0] = K⁻¹(−r) and
    x[:, 1] = K⁻¹f: u is updated in place; returns (λ, the update's weighted size)."""
    n = u.shape[0]
    g = ctl * (lam - base_lam) - h
    wa = 0.0
    wb = 0.0
    for i in range(n):
        g += wt[i] * (u[i] - base_u[i])
        wa += wt[i] * x[i, 0]
        wb += wt[i] * x[i, 1]
    dlam = -(g + wa) / (wb + ctl)
    err = sc * abs(dlam)
    for i in range(n):
        du = x[i, 0] + dlam * x[i, 1]
        u[i] += du
        e = abs(tw[i] * du)
        err = e if not e <= err else err  # NaN propagates, as np.max would
    return lam + dlam, err


@njit(**_JIT)
def newton_start(u0, w2, tu, c2, tlam, kl):
    """The compiled correctors' start (``correct_band`` here and in shell_kernels): the iterate u
    (a copy of the guess u0), the hyperplane's weights w²·t_u and c²·t_λ, √c², and the work
    arrays: residual r (n,), factor ab and tangent K (kl + 1, n), right-hand sides (n, 2)."""
    n = u0.shape[0]
    return (u0.copy(), w2 * tu, c2 * tlam, math.sqrt(c2), np.empty(n), np.empty((kl + 1, n)),
            np.empty((kl + 1, n)), np.empty((n, 2)))


@njit(**_JIT)
def factor_solve(ab, K, kl, r, f, rhs):
    """A compiled corrector's linear algebra for one Newton iteration: the tangent band ab kept
    in K, factorised in place (``ldl_band``), and x = K⁻¹[−r, f] (n, 2) solved with rhs as
    work array. Returns ``ldl_band``'s result and x (rhs itself, unsolved, if a pivot is zero)."""
    K[:, :] = ab
    neg, logdet, sign, zero, big = ldl_band(ab, kl)
    if zero:
        return neg, logdet, sign, zero, big, rhs
    for i in range(r.shape[0]):
        rhs[i, 0] = -r[i]
        rhs[i, 1] = f[i]
    return neg, logdet, sign, zero, big, ldl_solve(ab, kl, rhs)


@njit(**_JIT)
def converged(err, prev, it, tol, floor):
    """Newton's stop: the update is below tol, or the contraction says what is left is (the error
    left is at most err·ρ/(1 − ρ), arclength._remaining), or it stalls at round-off."""
    rho = err / prev if it > 1 else np.inf
    return err <= tol or (rho <= 0.5 and err * rho / (1.0 - rho) <= tol) or (err <= floor * tol and err > 0.25 * prev)


@njit(**_JIT)
def correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth,
                 base_u, base_lam, tu, tlam, h, u0, lam0, w2, c2, tw, tol, max_iter, floor, perm, sgn):
    """``arclength.Arc.correct`` for a frame with dead loads only, every Newton iteration
    (assembly, L·D·Lᵀ, the two bordered solves) compiled: the equilibrium on the hyperplane
    ⟨t, x − base⟩ = h from the guess (u0, lam0). Same iteration and the same acceptance
    rules as the Python corrector (see there). Returns (status, u, λ, factor ab, negative
    pivots, log|det|, sign det, iterations, first correction, K of the last iterate, x): x the
    last iterate's solves [K⁻¹(−r), K⁻¹f] (n, 2), made mirror-symmetric if perm is not empty
    (unprojected, its column K⁻¹f is what the path tangent at the converged point solves for).
    A pivot-free factor with a large |L| (next to a singular K) solves less precisely; Newton
    corrects its own solve errors, so the iteration goes on: if it converges with such a last
    factor the status is CONVERGED_UNTRUSTED (the caller factorises the returned K with
    pivoting for later solves; the inertia stays the L·D·Lᵀ's), if it fails after one it is
    UNTRUSTED (the caller redoes the step with pivoted solves throughout).
    perm, sgn: if perm is not empty, every correction is replaced by its mirror-symmetric part
    ½(v + mirror(v)), mirror(v)[i] = sgn[i]·v[perm[i]] (symmetry.mirror_map)."""
    n = base_u.shape[0]
    u, wt, ctl, sc, r, ab, K, rhs = newton_start(u0, w2, tu, c2, tlam, kl)
    lam = lam0
    prev = np.inf
    first = np.inf
    bad = FAILED
    for it in range(1, max_iter + 1):
        r[:] = 0.0
        ab[:] = 0.0
        if not assemble_band(d0, L0, EA, EI, edofs, u, kl, spring_dof, spring_k, folded, r, ab):
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, rhs
        for i in range(n):
            r[i] -= lam * f_dead[i]
            if not math.isfinite(r[i]):
                return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, rhs
        neg, logdet, sign, zero, big, x = factor_solve(ab, K, kl, r, f_dead, rhs)
        if zero:
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, rhs
        untrusted = big > growth
        if untrusted:
            bad = UNTRUSTED
        if perm.shape[0]:
            y = x.copy()
            for i in range(n):
                x[i, 0] = 0.5 * (y[i, 0] + sgn[i] * y[perm[i], 0])
                x[i, 1] = 0.5 * (y[i, 1] + sgn[i] * y[perm[i], 1])
        lam, err = arc_update(x, u, lam, base_u, base_lam, wt, tw, ctl, sc, h)
        if not math.isfinite(err):
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, rhs
        if it == 1:
            first = err
        if converged(err, prev, it, tol, floor):
            return (CONVERGED_UNTRUSTED if untrusted else CONVERGED), u, lam, ab, neg, logdet, sign, it, first, K, x
        if it > 2 and err > prev:
            return bad, u, lam, ab, -1, -np.inf, 0.0, it, first, K, rhs
        prev = err
    return bad, u, lam, ab, -1, -np.inf, 0.0, max_iter, first, K, rhs


STEP, MERGED, STEP_FAILED, STEP_FALLBACK = 0, 1, 2, 3


@njit(**_JIT)
def _ahead(w2, c2, xu, xlam, pu, plam, tu, tlam, h):
    """``continuation._ahead``: target (xu, xlam) lies on the way of the step (pu, plam) + h·t."""
    du = w2 * (xu - pu)
    along = np.dot(du, tu) + c2 * (xlam - plam) * tlam
    if not 0.0 < along <= h:
        return False
    ou = xu - pu - along * tu
    ol = xlam - plam - along * tlam
    return _arc_dot(w2, c2, ou, ol, ou, ol) <= (0.3 * along) ** 2


@njit(**_JIT)
def _asymmetry(tw, u, perm, sgn):
    """tw·(u − mirror(u)), mirror(u)[i] = sgn[i]·u[perm[i]]."""
    a = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        a[i] = tw[i] * (u[i] - sgn[i] * u[perm[i]])
    return a


@njit(**_JIT)
def mirror_turns(tw, bu, eu, perm, sgn, asymmetric):
    """``critical.mirror_crossing``'s test, operation for operation: the step base bu is not
    symmetric (its asymmetry tw·(u − mirror(u)) above `asymmetric` of |tw·u|) and that
    asymmetry turns over between bu and the step end eu."""
    ab = _asymmetry(tw, bu, perm, sgn)
    ae = _asymmetry(tw, eu, perm, sgn)
    wu = tw * bu
    return not (math.sqrt(np.dot(ab, ab)) <= asymmetric * math.sqrt(np.dot(wu, wu)) or np.dot(ab, ae) >= 0.0)


@njit(**_JIT)
def symmetric_mode(m, perm, sgn):
    """``continuation._symmetry``'s test of a mode m, operation for operation: |mirror(m) − m| <
    |mirror(m) + m| (mirror(m)[i] = sgn[i]·m[perm[i]])."""
    mm = np.empty(m.shape[0])
    for i in range(m.shape[0]):
        mm[i] = sgn[i] * m[perm[i]]
    d = mm - m
    s = mm + m
    return math.sqrt(np.dot(d, d)) < math.sqrt(np.dot(s, s))


@njit(**_JIT)
def symmetric_ends(tw, au, bu, perm, sgn, rel):
    """``critical._symmetric_states``'s test, operation for operation: both states au and bu are
    mirror-symmetric to `rel` of the larger |tw·u|."""
    wa = tw * au
    wb = tw * bu
    size = max(math.sqrt(np.dot(wa, wa)), math.sqrt(np.dot(wb, wb)))
    for u in (au, bu):
        d = _asymmetry(tw, u, perm, sgn)
        if not math.sqrt(np.dot(d, d)) <= rel * size:
            return False
    return True


@njit(**_JIT)
def step_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth,
              pu, plam, pneg, tu, tlam, h, asym, w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn,
              cos_max, cos_slack, min_step, big_first, multiple_h, asymmetric, mirror_test, perm, sgn, target_u,
              target_lam):
    """One accepted step of ``continuation._Tracer.run`` for a frame with dead loads only, in one
    call: from the point (pu, plam, pneg negative pivots) along the tangent (tu, tlam) with step
    h, the merge-target test (``_ahead``), the corrector (``correct_band``), the next tangent
    (``next_tangent``) and the refusals (the tangent's turn beyond acos(cos_max), a jump onto a
    mirror branch if mirror_test (``_jumps_mirror``: perm and sgn the mirror, asymmetric its
    threshold of a symmetric state, asym the largest asymmetry met on the branch), an overshoot:
    a first correction above big_first or more than one pivot changing sign while h >
    multiple_h), halving h until a step is accepted. The same operations, in the same order,
    as the Python loop, which stays the reference (see there). target_u (k, n), target_lam (k,):
    the merge targets. Returns (code, target index, h, asym, factorisations, correct_band's
    result, tangent u, tangent λ): code STEP (accepted), MERGED (a target reached), STEP_FAILED
    (h below min_step; the corrector's status says why) or STEP_FALLBACK (an untrusted factor:
    the Python loop redoes this attempt, whose factorisations are not counted). A target met
    before any attempt returns a corrector result of no iteration (status FAILED, the guess)."""
    n = pu.shape[0]
    facts = 0
    while True:
        for j in range(target_lam.shape[0]):
            if _ahead(w2, c2, target_u[j], target_lam[j], pu, plam, tu, tlam, h):
                out = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth,
                                   pu, plam, tu, tlam, h, pu, plam, w2, c2, tw, tol, 0, floor, no_perm, no_sgn)
                return MERGED, j, h, asym, facts, out, tu, tlam
        out = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth,
                           pu, plam, tu, tlam, h, pu + h * tu, plam + h * tlam, w2, c2, tw, tol, max_iter, floor,
                           no_perm, no_sgn)
        status = out[0]
        if status == UNTRUSTED or status == CONVERGED_UNTRUSTED:
            return STEP_FALLBACK, -1, h, asym, facts, out, tu, tlam
        facts += out[7]
        ok = status == CONVERGED
        qu, qlam = out[1], out[2]
        su, sl = tu, tlam
        if ok:
            v = np.empty(n)
            for i in range(n):
                v[i] = out[10][i, 1]
            su, sl = next_tangent(w2, c2, pu, plam, qu, qlam, v, cos_slack)
            refuse = _arc_dot(w2, c2, tu, tlam, su, sl) < cos_max and h > 4 * min_step
            if not refuse and mirror_test and h > 4 * tol:  # continuation._jumps_mirror
                a_p = _asymmetry(tw, pu, perm, sgn)
                a_q = _asymmetry(tw, qu, perm, sgn)
                n_p = math.sqrt(np.dot(a_p, a_p))
                n_q = math.sqrt(np.dot(a_q, a_q))
                asym = max(asym, n_p)
                wu = tw * pu
                if not n_p <= asymmetric * math.sqrt(np.dot(wu, wu)):
                    flipped = np.dot(a_p, a_q) < 0 and n_q > 0.5 * n_p and n_p > 1e-2 * asym
                    refuse = n_q < 1e-2 * n_p or flipped
            if not refuse and h > 4 * min_step:  # continuation._overshoots
                refuse = out[8] > big_first or (abs(out[4] - pneg) > 1 and h > multiple_h)
            if not refuse:
                return STEP, -1, h, asym, facts, out, su, sl
        else:  # a failed corrector next to a crossing branch: is it a merge target?
            for j in range(target_lam.shape[0]):
                ru = target_u[j] - pu
                rl = target_lam[j] - plam
                if math.sqrt(max(_arc_dot(w2, c2, ru, rl, ru, rl), 0.0)) <= 2.0 * h:
                    return MERGED, j, h, asym, facts, out, tu, tlam
        h *= 0.5
        if h < min_step:
            return STEP_FAILED, -1, h, asym, facts, out, su, sl


@njit(**_JIT)
def cuthill_mckee(ind, ptr, degree, inds):
    """scipy.sparse.csgraph.reverse_cuthill_mckee(g, symmetric_mode=True) of the graph g with CSR
    pattern (ind, ptr), step for step, without building g: from each component's node first in
    `inds` (numpy's argsort of `degree`, as scipy takes it; degree: row lengths, a diagonal
    entry counted twice) a breadth-first search whose every node's new neighbours are
    insertion-sorted by degree; the order reversed. Returns it (int32, as scipy's)."""
    n = ptr.shape[0] - 1
    order = np.zeros(n, dtype=np.int32)
    where = np.empty(n, dtype=np.int64)  # position of each node in inds
    for k in range(n):
        where[inds[k]] = k
    temp = np.zeros(max(degree.max(), 1), dtype=np.int32)
    count = 0
    for z in range(n):
        if inds[z] != -1:
            seed = inds[z]
            order[count] = seed
            count += 1
            inds[where[seed]] = -1
            start, end = count - 1, count
            while start < end:
                for ii in range(start, end):
                    i = order[ii]
                    old = count
                    for jj in range(ptr[i], ptr[i + 1]):
                        j = ind[jj]
                        if inds[where[j]] != -1:
                            inds[where[j]] = -1
                            order[count] = j
                            count += 1
                    m = 0
                    for kk in range(old, count):
                        temp[m] = degree[order[kk]]
                        m += 1
                    for kk in range(1, m):  # insertion sort by degree
                        d, node = temp[kk], order[old + kk]
                        ll = kk
                        while ll > 0 and d < temp[ll - 1]:
                            temp[ll] = temp[ll - 1]
                            order[old + ll] = order[old + ll - 1]
                            ll -= 1
                        temp[ll] = d
                        order[old + ll] = node
                start, end = end, count
        if count == n:
            break
    return order[::-1].copy()


@njit(**_JIT)
def steps_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth,
               pu, plam, pneg, tu, tlam, h, asym, w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn,
               cos_max, cos_slack, min_step, big_first, multiple_h, asymmetric, mirror_test, perm, sgn, target_u,
               target_lam, s, control, max_abs, room, mirror_event, predictor_error, target_iter, max_step):
    """``continuation._Tracer.run``'s loop for a frame with dead loads only, as long as its steps
    hold no event: ``step_band``'s attempts from the cursor (pu, plam, pneg; tu, tlam; h, asym; s
    its arc length), and while an accepted step changes no index, keeps the sign of λ (s > 0)
    and, if mirror_event, does not turn its asymmetry over (``mirror_turns``: what
    ``_Tracer._events`` tests), the step recorded and the next one sized as the Python loop
    sizes it (predictor_error, target_iter, max_step), until |u[control]| reaches max_abs or
    `room` steps are recorded. Returns (step_band's result for the last attempts, the number k
    of steps recorded, their states (k, n), λ, negative pivots, log|det|, sign det and arc
    lengths, the last recorded step's correct_band result, the cursor's tangent and s); the
    last attempts' code STEP means an accepted step with an event, which the caller handles,
    and -1 that the loop stopped before any attempt (room or max_abs)."""
    n = pu.shape[0]
    rows_u = np.empty((room, n))
    rows_lam = np.empty(room)
    rows_neg = np.empty(room, dtype=np.int64)
    rows_logdet = np.empty(room)
    rows_sign = np.empty(room)
    rows_s = np.empty(room)
    last = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, pu, plam, tu,
                        tlam, h, pu, plam, w2, c2, tw, tol, 0, floor, no_perm, no_sgn)  # none yet (no iteration)
    facts = 0
    k = 0
    while True:
        code, j, h, asym, f, out, su, sl = step_band(
            d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, pu, plam, pneg, tu, tlam, h,
            asym, w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn, cos_max, cos_slack, min_step, big_first,
            multiple_h, asymmetric, mirror_test, perm, sgn, target_u, target_lam)
        facts += f
        if code != STEP:
            break
        qu, qlam, qneg = out[1], out[2], out[4]
        if qneg != pneg or (s > 0 and qlam * plam <= 0 and qlam != plam) or \
                (mirror_event and mirror_turns(tw, pu, qu, perm, sgn, asymmetric)):
            break  # an event: the caller's
        rows_u[k] = qu
        rows_lam[k], rows_neg[k], rows_logdet[k], rows_sign[k], rows_s[k] = qlam, qneg, out[5], out[6], s + h
        k += 1
        last = out
        grow = min(max(math.sqrt(predictor_error / max(out[8], 1e-300)), 0.5), 2.0)
        grow = min(grow, 1.0) if out[7] > target_iter else grow
        pu, plam, pneg, tu, tlam, s, h = qu, qlam, qneg, su, sl, s + h, min(h * grow, max_step)
        if abs(pu[control]) >= max_abs or k == room:
            code = -1
            break
    return (code, j, h, asym, facts, out, su, sl, k, rows_u[:k], rows_lam[:k], rows_neg[:k], rows_logdet[:k],
            rows_sign[:k], rows_s[:k], last, tu, tlam, s)


REFINED, SPLIT, FALLBACK = 0, 1, 2


@njit(**_JIT)
def _final_point(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, base_u, base_lam, tu, tlam,
                 h, ha, ua, lama, hb, ub, lamb, w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn, guess):
    """``critical.step_root``'s solve at step parameter h: ``_on_step(final=True)`` (the corrector
    from the chord between the brackets, else from the step's predictor) kept only if the state
    lies ``_on_chord``. Returns (ok, correct_band's result, factorisations, untrusted): an
    untrusted factor met stops at once (the caller hands the search back to Python)."""
    lam0 = _chord(h, ha, ua, lama, hb, ub, lamb, no_perm, no_sgn, guess)
    out = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, base_u, base_lam,
                       tu, tlam, h, guess, lam0, w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn)
    if out[0] == UNTRUSTED:
        return False, out, 0, True
    facts = out[7]
    if out[0] == FAILED:  # from the predictor on the same hyperplane
        out = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, base_u,
                           base_lam, tu, tlam, h, base_u + h * tu, base_lam + h * tlam, w2, c2, tw, tol, max_iter,
                           floor, no_perm, no_sgn)
        if out[0] == UNTRUSTED:
            return False, out, facts, True
        facts += out[7]
        if out[0] == FAILED:
            return False, out, facts, False
    # critical._on_chord: no farther from the chord than the bracket is long
    lc = _chord(h, ha, ua, lama, hb, ub, lamb, no_perm, no_sgn, guess)
    gu = out[1] - guess
    su = ub - ua
    near = _arc_dot(w2, c2, gu, out[2] - lc, gu, out[2] - lc) <= _arc_dot(w2, c2, su, lamb - lama, su, lamb - lama)
    return near, out, facts, False


@njit(**_JIT)
def zero_load_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, base_u, base_lam, tu,
                   tlam, h, end_u, end_lam, w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn, max_refine):
    """``critical.zero_load`` for a frame with dead loads only in one call: ``step_root`` on
    √c²·λ (Illinois on the step parameter, ``_near``'s steps back where the corrector fails),
    every point solved as there (``_final_point``), the same operations in the same order.
    Returns (found, h, correct_band's result at h, factorisations); not found (the search left
    its bracket unresolved, or met an untrusted factor) hands the whole search back to the
    Python loop, which reports it, and whose factorisations are then the ones counted."""
    n = base_u.shape[0]
    guess = np.empty(n)
    sc = math.sqrt(c2)
    ha, ua, lama, hb, ub, lamb = 0.0, base_u, base_lam, h, end_u, end_lam
    fa, fb = sc * base_lam, sc * end_lam
    side = 0
    facts = 0
    for _ in range(max_refine):
        width = hb - ha
        hm = min(max((ha * fb - hb * fa) / (fb - fa), ha + 1e-3 * width), hb - 1e-3 * width)
        far = hb if hb - hm > hm - ha else ha
        ok = False
        for k in range(4):
            if k > 0:
                hm = hm + (1e-3, 1e-2, 1e-1)[k - 1] * (far - hm)
            ok, out, f, untrusted = _final_point(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead,
                                                 growth, base_u, base_lam, tu, tlam, hm, ha, ua, lama, hb, ub, lamb,
                                                 w2, c2, tw, tol, max_iter, floor, no_perm, no_sgn, guess)
            facts += f
            if untrusted:
                return False, hm, out, facts
            if ok:
                break
        if not ok:
            break
        fm = sc * out[2]
        if abs(fm) <= tol or width <= tol:
            return True, hm, out, facts
        if fm * fa > 0:  # critical._illinois, the new point replacing end a
            ha, ua, lama, fa = hm, out[1].copy(), out[2], fm
            fb = 0.5 * fb if side == -1 else fb
            side = -1
        else:
            hb, ub, lamb, fb = hm, out[1].copy(), out[2], fm
            fa = 0.5 * fa if side == 1 else fa
            side = 1
    return False, hm, out, facts


@njit(**_JIT)
def _det_rel(sign, logdet, ref):
    return sign * math.exp(min(max(logdet - ref, -700.0), 700.0))


@njit(**_JIT)
def _chord(h, ha, ua, lama, hb, ub, lamb, perm, sgn, guess):
    """critical._on_step's start at step parameter h: the chord between the bracket ends
    (ha, ua, lama) and (hb, ub, lamb), made mirror-symmetric if perm is not empty, into
    guess; returns its λ."""
    w = (h - ha) / (hb - ha)
    for i in range(guess.shape[0]):
        guess[i] = (1.0 - w) * ua[i] + w * ub[i]
    if perm.shape[0]:
        g = guess.copy()
        for i in range(guess.shape[0]):
            guess[i] = 0.5 * (g[i] + sgn[i] * g[perm[i]])
    return (1.0 - w) * lama + w * lamb


@njit(**_JIT)
def refine_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth,
                base_u, base_lam, ref, tu, tlam, s0, ha, ua, lama, nega, la, sa, hb, ub, lamb, negb, lb, sb,
                w2, c2, tw, tol, max_iter, floor, perm, sgn, bracket_iter, max_refine, secant_rel):
    """``critical._refine_secant`` for a frame with dead loads only, every point solved by
    ``correct_band`` in this one call (the same iteration, tolerances and bracket updates as
    the Python loop, which stays the reference: see there). Brackets a, b: step parameter
    h, state, λ, negative pivots, log|det K|, sign of det K; ref: the step base's log|det K|.
    Returns (code, h, correct_band's result for the point at h, final bracket indices,
    refined, factorisations). code REFINED: the refined crossing at h; SPLIT: the point at h
    shows another index (a hidden crossing: the caller splits the bracket there); FALLBACK:
    an untrusted factor or a corrector failure at the final point, which the Python loop
    handles (it redoes the refinement)."""
    n = base_u.shape[0]
    guess = np.empty(n)
    fa = abs(_det_rel(sa, la, ref))
    fb = -abs(_det_rel(sb, lb, ref))
    side = 0
    last = np.nan  # the previous secant estimate (NaN: none)
    hc = np.nan
    refined = False
    slow = 0
    moved = np.inf
    facts = 0
    for _ in range(max_refine):
        width = hb - ha
        scale = s0 + 0.5 * (ha + hb)
        secant = math.isfinite(fb - fa) and fb != fa and slow < 2
        h = (ha * fb - hb * fa) / (fb - fa) if secant else 0.5 * (ha + hb)
        h = min(max(h, ha + 1e-3 * width), hb - 1e-3 * width)
        if width <= tol * scale or (secant and not math.isnan(last) and abs(h - last) <= tol * scale):
            hc = h
            refined = True
            break
        spread = width if math.isnan(last) or not secant else min(width, abs(h - last))
        slow = slow + 1 if secant and spread > 0.5 * moved else 0
        moved = spread if secant else np.inf
        last = h if secant else np.nan
        # critical._near: where the corrector fails, step back towards the farther bracket end
        far = hb if hb - h > h - ha else ha
        ok = False
        for k in range(4):
            if k > 0:
                h = h + (1e-3, 1e-2, 1e-1)[k - 1] * (far - h)
            lam = _chord(h, ha, ua, lama, hb, ub, lamb, perm, sgn, guess)
            out = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, base_u,
                               base_lam, tu, tlam, h, guess, lam, w2, c2, tw, max(tol, 1e-3 * spread), bracket_iter,
                               floor, perm, sgn)
            facts += out[7]
            if out[0] == UNTRUSTED:
                return FALLBACK, h, out, nega, negb, False, facts
            if out[0] != FAILED:
                ok = True
                break
        if not ok:
            break
        neg = out[4]
        if neg != nega and neg != negb:
            return SPLIT, h, out, nega, negb, False, facts
        fm = abs(_det_rel(out[6], out[5], ref))
        if neg == nega:  # critical._illinois, the new point replacing end a
            ha, ua, lama, la, sa, fa = h, out[1].copy(), out[2], out[5], out[6], fm
            fb = 0.5 * fb if side == -1 else fb
            side = -1
        else:
            hb, ub, lamb, lb, sb, fb = h, out[1].copy(), out[2], out[5], out[6], -fm
            fa = 0.5 * fa if side == 1 else fa
            side = 1
    if math.isnan(hc):  # the corrector gave up inside the bracket: its secant root
        fa = abs(_det_rel(sa, la, ref))
        fb = -abs(_det_rel(sb, lb, ref))
        hc = (ha * fb - hb * fa) / (fb - fa)
        refined = hb - ha <= secant_rel * (s0 + hc)
    lam = _chord(hc, ha, ua, lama, hb, ub, lamb, perm, sgn, guess)
    out = correct_band(d0, L0, EA, EI, edofs, kl, spring_dof, spring_k, folded, f_dead, growth, base_u, base_lam,
                       tu, tlam, hc, guess, lam, w2, c2, tw, tol, max_iter, floor, perm, sgn)
    facts += out[7]
    if out[0] != CONVERGED and out[0] != CONVERGED_UNTRUSTED:
        return FALLBACK, hc, out, nega, negb, refined, facts  # the Python loop takes the chord point
    return REFINED, hc, out, nega, negb, refined, facts


@njit(**_JIT)
def band_negative_pivots(ab, kl):
    """Negative pivots of the LU of K without pivoting (in the given dof order), K in LAPACK's
    general band storage (``ab[2·kl + i − j, j] = K[i, j]``, left unchanged); −1 if a pivot
    is exactly zero. Without pivoting there is no fill outside the band. For a non-symmetric
    K the count is not an inertia, but it changes by one whenever a real eigenvalue crosses
    zero (see linalg)."""
    n = ab.shape[1]
    d = 2 * kl
    a = np.empty((2 * kl + 1, n))  # a[kl + i − j, j] = K[i, j]
    for j in range(n):
        for r in range(2 * kl + 1):
            a[r, j] = ab[kl + r, j]
    neg = 0
    for j in range(n):
        piv = a[kl, j]
        if piv == 0.0:
            return -1
        if piv < 0.0:
            neg += 1
        last = min(n - 1, j + kl)
        for i in range(j + 1, last + 1):
            l = a[kl + i - j, j] / piv  # noqa: E741
            if l == 0.0:
                continue
            for k in range(j + 1, last + 1):
                a[kl + i - k, k] -= l * a[kl + j - k, k]
    return neg
