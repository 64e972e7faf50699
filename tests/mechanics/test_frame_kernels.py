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
