"""The compiled frame kernels (kernels.py) against independent computations: the numpy
element (corotational.beam) with its own scatter, and numpy's dense eigenvalues and solves."""

import numpy as np

from gsgcad.mechanics.case import parse_case
from gsgcad.mechanics.examples import cosine_beam, lee_frame
from gsgcad.mechanics.frame import FrameModel
from gsgcad.mechanics.linalg import SymBand, factor


def _models():
    for case in (cosine_beam(32), lee_frame(10)):
        case["springs"] = [{"node": 3, "dof": "r", "k": 7.0}, {"node": 5, "dof": "x", "k": 0.3}]
        yield FrameModel(parse_case(case))


def test_compiled_assembly_equals_the_numpy_element():
    rng = np.random.default_rng(3)
    for model in _models():
        assert model.sym_kl is not None  # dead loads only: the compiled path is the one used
        for _ in range(5):
            u = 0.02 * rng.standard_normal(model.n)
            r1, K1 = model.assemble(u, 0.37)
            kl, model.sym_kl = model.sym_kl, None  # the numpy path of the same model
            r0, K0 = model.assemble(u, 0.37)
            model.sym_kl = kl
            K0 = K0 if isinstance(K0, np.ndarray) else K0.toarray()
            assert isinstance(K1, SymBand)
            assert np.max(np.abs(r1 - r0)) <= 1e-12 * np.max(np.abs(r0))
            assert np.max(np.abs(K1.toarray() - K0)) <= 1e-12 * np.max(np.abs(K0))


def test_band_ldlt_inertia_det_and_solves_match_dense_linear_algebra():
    rng = np.random.default_rng(4)
    seen = set()
    for model in _models():
        # states far enough along a loaded path that the tangent is indefinite
        for lam in (0.0, 0.05, 2.0, 40.0):
            u = 0.05 * rng.standard_normal(model.n)
            K = model.assemble(u, lam)[1]
            A = K.toarray()
            ev = np.linalg.eigvalsh(A)
            F = factor(K)
            assert F.negative == np.count_nonzero(ev < 0)
            assert F.sign == (-1.0) ** np.count_nonzero(ev < 0)
            assert abs(F.logdet - np.sum(np.log(np.abs(ev)))) < 1e-9 * model.n
            seen.add(F.negative)
            B = rng.standard_normal((model.n, 2))
            X = F.solve(B)
            assert np.allclose(A @ X, B, rtol=0, atol=1e-9 * np.abs(B).max() * np.linalg.cond(A))
    assert len(seen) >= 3  # definite and indefinite tangents were both met


def test_compiled_refinement_finds_the_python_loops_critical_points():
    """kernels.refine_band against critical._refine_secant's Python loop (the model's
    refiner removed) on the cosine beam's whole trace: the primary path's symmetric states
    (solved among symmetric states) and the followed branch's asymmetric ones."""
    import dataclasses

    from gsgcad.mechanics.continuation import trace

    fc = parse_case(cosine_beam(32))
    problem = FrameModel(fc).problem()
    assert problem.refiner is not None
    compiled = trace(problem, max_abs=fc.max_abs)
    python = trace(dataclasses.replace(problem, refiner=None), max_abs=fc.max_abs)
    for a, b, least in ((compiled.primary, python.primary, 6), (compiled.followed, python.followed, 2)):
        assert [c.kind for c in a.critical] == [c.kind for c in b.critical] and len(a.critical) >= least
        peak = np.max(np.abs(b.lam))
        for c, d in zip(a.critical, b.critical):
            assert c.refined and abs(c.lam - d.lam) <= 1e-12 * peak
            assert np.max(np.abs(c.u - d.u)) <= 1e-9 * np.max(np.abs(d.u))


def test_compiled_follower_assembly_equals_the_numpy_path():
    """kernels.assemble_follower (element pressures, nodal follower loads, their load
    stiffness; general band storage) against the numpy element, pressure and scatter."""
    from gsgcad.mechanics.linalg import Band

    rng = np.random.default_rng(5)
    case = cosine_beam(16)
    case["load"] = [{"node": 8, "fy": -1.0, "follower": True}, {"node": 4, "fx": 0.3, "fy": -0.2, "m": 0.1,
                                                               "follower": True}]
    case["pressure"] = [{"elements": [2, 3, 11], "q": 0.4}]
    case["springs"] = [{"node": 5, "dof": "r", "k": 7.0}]
    model = FrameModel(parse_case(case))
    assert model.sym_kl is None and model.band_kl is not None  # follower loads: the compiled general band
    for _ in range(4):
        u = 0.3 * rng.standard_normal(model.n)
        r1, K1 = model.assemble(u, 0.37)
        f1 = model.load(u)
        kl, model.band_kl = model.band_kl, None  # the numpy path of the same model
        r0, K0 = model.assemble(u, 0.37)
        f0 = model.load(u)
        model.band_kl = kl
        K0 = K0 if isinstance(K0, np.ndarray) else K0.toarray()
        assert isinstance(K1, Band) and not np.allclose(K0, K0.T)  # the load stiffness is there
        assert np.max(np.abs(r1 - r0)) <= 1e-12 * np.max(np.abs(r0))
        assert np.max(np.abs(f1 - f0)) <= 1e-12 * np.max(np.abs(f0))
        assert np.max(np.abs(K1.toarray() - K0)) <= 1e-12 * np.max(np.abs(K0))


def test_compiled_band_index_equals_superlus_pivot_free_count():
    """kernels.band_negative_pivots (the index of a non-symmetric Band tangent) against
    SuperLU's pivot-free LU in the same order, on states along a follower-pressure path
    whose index runs up through several crossings."""
    from pathlib import Path

    from gsgcad.analysis.palm_arch import arch_case
    from gsgcad.mechanics.continuation import trace
    from gsgcad.mechanics.kernels import band_negative_pivots
    from gsgcad.mechanics.linalg import _negative_pivots
    from gsgcad.spec import load_spec

    spec = load_spec(Path(__file__).resolve().parents[2] / "templates" / "gsg_paper.yaml")
    fc = parse_case(arch_case(spec, 8, "pressure"))
    model = FrameModel(fc)
    path = trace(model.problem(), max_abs=fc.max_abs, switch=False).primary
    seen = set()
    for u, lam in zip(path.states, path.lam):
        K = model.assemble(u, lam)[1]
        count = band_negative_pivots(K.ab, K.kl)
        assert count == _negative_pivots(K.tocsc())
        seen.add(count)
    assert len(seen) >= 3


def test_compiled_next_tangent_is_the_numpy_arithmetic_bit_for_bit():
    """kernels.next_tangent against Arc.unit / Arc.dot (numpy) composed as _next_tangent did:
    equal to the last bit (the path is round-off sensitive), on both of its outcomes (the
    tangent, signed along the secant, and the secant where the two are too far apart)."""
    from gsgcad.mechanics.arclength import Arc
    from gsgcad.mechanics.kernels import next_tangent

    rng = np.random.default_rng(5)
    for model in _models():
        arc = Arc(model.problem(), 1e-10, 12)
        arc.c2 = 0.731
        for cos_slack in (-2.0, 0.999999, 0.5):
            pu, qu, v = (rng.standard_normal(model.n) for _ in range(3))
            plam, qlam = float(rng.standard_normal()), float(rng.standard_normal())
            sec = arc.unit(qu - pu, qlam - plam)
            t = arc.unit(v, 1.0)
            t = -t if arc.dot(t, sec) < 0.0 else t
            want = t if arc.dot(t, sec) >= cos_slack else sec
            got_u, got_lam = next_tangent(arc.w2, arc.c2, pu, plam, qu, qlam, v, cos_slack)
            assert np.array_equal(got_u, want.u) and got_lam == want.lam
            if cos_slack == 0.999999:
                assert want is sec  # random directions: the secant fallback was exercised


def test_compiled_steps_and_zero_load_states_equal_the_python_loops_bitwise():
    """kernels.step_band (a step's attempts) and zero_load_band against the Python loops they
    copy (continuation._Tracer._attempts, critical.step_root; the model's hooks removed) on the
    cosine beam's whole trace, primary and followed: the same steps, factorisations, states."""
    import dataclasses

    from gsgcad.mechanics.continuation import trace

    fc = parse_case(cosine_beam(32))
    problem = FrameModel(fc).problem()
    assert problem.stepper is not None and problem.zero_loader is not None
    compiled = trace(problem, max_abs=fc.max_abs)
    python = trace(dataclasses.replace(problem, stepper=None, zero_loader=None), max_abs=fc.max_abs)
    assert (compiled.steps, compiled.factorizations) == (python.steps, python.factorizations)
    assert len(compiled.primary.zero_load) + len(compiled.followed.zero_load) >= 2  # zero-load states were met
    for a, b in ((compiled.primary, python.primary), (compiled.followed, python.followed)):
        assert np.array_equal(a.states, b.states) and np.array_equal(a.lam, b.lam) and np.array_equal(a.s, b.s)
        assert [(c.kind, c.lam) for c in a.critical] == [(c.kind, c.lam) for c in b.critical]
        assert [(e.lam, e.control) for e in a.zero_load] == [(e.lam, e.control) for e in b.zero_load]


def test_pairwise_sum_is_numpys_sum_bitwise():
    """kernels.pairwise_sum (numpy's pairwise summation rewritten) against np.sum itself on
    sums whose rounding depends on the order, across the block (8, 128) and halving sizes."""
    from gsgcad.mechanics.kernels import pairwise_sum

    rng = np.random.default_rng(6)
    for n in [*range(0, 140), 255, 256, 257, 1000, 1031, 6003, 20011]:
        a = rng.standard_normal(n) * 10.0 ** rng.uniform(-6, 6, n)
        assert pairwise_sum(a) == np.sum(a)


def test_compiled_null_vector_equals_the_numpy_inverse_iteration():
    """critical.null_space's compiled one-vector path (kernels.null_vector) against its numpy
    block iteration (the same Factor without its band) at states of an indefinite tangent."""
    from gsgcad.mechanics.arclength import Point
    from gsgcad.mechanics.critical import null_space
    from gsgcad.mechanics.linalg import Factor

    rng = np.random.default_rng(7)
    for model in _models():
        for lam in (0.05, 2.0, 40.0):
            u = 0.05 * rng.standard_normal(model.n)
            F = factor(model.assemble(u, lam)[1])
            assert F.band is not None
            plain = Factor(F.solve, F.logdet, F.singular, F.sign, negative=F.negative)
            a, b = null_space(Point(u, lam, F, model.f_dead), 1), null_space(Point(u, lam, plain, model.f_dead), 1)
            assert np.array_equal(a, b) and np.max(a) > 0


def test_compiled_node_order_is_scipys_reverse_cuthill_mckee():
    """kernels.cuthill_mckee against scipy.sparse.csgraph.reverse_cuthill_mckee on randomly
    numbered chains, random graphs (ties in degree) and graphs of several components."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    from gsgcad.mechanics.kernels import cuthill_mckee

    rng = np.random.default_rng(8)
    for trial in range(120):
        nn = int(rng.integers(3, 300))
        p = rng.permutation(nn)
        if trial % 3 == 0:  # a chain
            a, b = p[:-1], p[1:]
        elif trial % 3 == 1:  # random edges
            a, b = rng.integers(0, nn, 2 * nn), rng.integers(0, nn, 2 * nn)
            a, b = a[a != b], b[a != b]
        else:  # two chains
            cut = nn // 2
            a, b = np.r_[p[:cut - 1], p[cut:-1]], np.r_[p[1:cut], p[cut + 1:]]
        keys = np.unique(np.r_[a * nn + b, b * nn + a])
        ptr = np.searchsorted(keys // nn, np.arange(nn + 1)).astype(np.int32)
        ind = (keys % nn).astype(np.int32)
        g = sp.csr_matrix((np.ones(keys.size), ind, ptr), shape=(nn, nn))
        degree = np.diff(ptr).astype(np.int32)
        assert np.array_equal(cuthill_mckee(ind, ptr, degree, np.argsort(degree).astype(np.int32)),
                              reverse_cuthill_mckee(g, symmetric_mode=True))
