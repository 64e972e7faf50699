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
