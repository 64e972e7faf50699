"""The reference level's pieces against numbers that do not come from gsgcad: the palm section's
area (the solid's own outline), the Yeoh law's derivatives (finite differences) and the linear apex
stiffness of a thin shallow clamped spherical cap (Reissner 1946)."""

import felupe as fem
import numpy as np
import pytest
import yaml

from gsgcad.analysis.reference_material import Hyperelastic, YeohIsochoric
from gsgcad.analysis.reference_mesh import AXIAL, RADIAL, palm_mesh
from gsgcad.analysis.reference_model import palm_model
from gsgcad.analysis.reference_solver import newton
from gsgcad.geometry.palm import palm_outline
from gsgcad.spec import GripperSpec

from tests.conftest import ROOT


def _polygon_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))


@pytest.mark.parametrize("resolution, grading", [(1, 1.0), (3, 1.0), (2, 2.0)])
def test_mesh_fills_the_palm_outline(templates, resolution, grading):
    spec = templates["gsg_paper"]
    pm = palm_mesh(spec, resolution, grading=grading)
    region = fem.RegionBiQuadraticQuad(pm.mesh)
    assert np.all(region.dV > 0)
    # The outline's chords leave at most sagitta x chord per segment between them and the skins'
    # arcs (which quad9 edges follow to O(h^3)).
    outline = palm_outline(spec)
    chords = np.linalg.norm(np.diff(outline, axis=0), axis=1).sum()
    gap = abs(region.dV.sum() - _polygon_area(outline))
    assert gap <= spec.mesh.chord_tolerance * chords
    assert pm.mesh.points[pm.axis, RADIAL] == pytest.approx(0.0)


def _corner_element(spec, resolution, grading):
    """The size (mm, square root of its area) of the element at the re-entrant corner."""
    from gsgcad.geometry.profile import palm_meridian

    pm = palm_mesh(spec, resolution, grading=grading)
    corner = np.flatnonzero(np.all(np.isclose(pm.mesh.points, pm.mesh.points[pm.upper[-1]]), axis=1))
    area = fem.RegionBiQuadraticQuad(pm.mesh).dV.sum(axis=0)
    cells = np.flatnonzero(np.isin(pm.mesh.cells, corner).any(axis=1))
    assert pm.mesh.points[pm.upper[-1], RADIAL] == pytest.approx(palm_meridian(spec, 2).base_radius)
    return float(np.sqrt(area[cells].min()))


def test_a_graded_mesh_refines_the_corner_as_size_to_the_grading(templates):
    """Radical grading 2: the corner's elements shrink as h^2 when the mesh is refined; uniform ones as h."""
    spec = templates["gsg_paper"]
    uniform = [_corner_element(spec, n, 1.0) for n in (2, 4)]
    graded = [_corner_element(spec, n, 2.0) for n in (2, 4)]
    assert uniform[0] / uniform[1] == pytest.approx(2.0, rel=0.05)
    assert graded[0] / graded[1] == pytest.approx(4.0, rel=0.15)
    assert graded[1] < uniform[1] / 4


def test_a_graded_mesh_is_graded_near_the_corner_only(templates):
    """Away from the corner the grading's extra layers are equal (no slivers under the skins):
    through the thickness on the axis, and across the wall at the cap."""
    spec = templates["gsg_paper"]
    pm = palm_mesh(spec, 2, grading=3.0)
    on_axis = np.diff(np.sort(pm.mesh.points[pm.axis, AXIAL]))
    at_cap = np.diff(np.sort(pm.mesh.points[pm.clamped, RADIAL]))
    assert len(on_axis) > 4 and np.allclose(on_axis, on_axis[0])
    assert np.allclose(at_cap, at_cap[0])
    assert _corner_element(spec, 2, 3.0) < 0.1 * _corner_element(spec, 2, 1.0)


def test_yeoh_derivatives_match_finite_differences():
    law = Hyperelastic(0.1536, 0.0016, 0.0007, 15.0)
    umat = YeohIsochoric(law)
    F = np.eye(3)[:, :, None, None] + 0.2 * np.random.default_rng(0).standard_normal((3, 3, 2, 2))

    def energy(F):
        I = np.linalg.det(F.transpose(2, 3, 0, 1)) ** (-2 / 3) * np.einsum("ij...,ij...->...", F, F) - 3
        return law.C10 * I + law.C20 * I**2 + law.C30 * I**3

    P = umat.gradient([F, np.zeros(0)])[0]
    A = umat.hessian([F, np.zeros(0)])[0]
    h = 1e-6
    for i in range(3):
        for j in range(3):
            dF = np.zeros_like(F)
            dF[i, j] = h
            assert np.allclose((energy(F + dF) - energy(F - dF)) / (2 * h), P[i, j], atol=1e-8)
            dP = (umat.gradient([F + dF, np.zeros(0)])[0] - umat.gradient([F - dF, np.zeros(0)])[0]) / (2 * h)
            assert np.allclose(dP, A[:, :, i, j], atol=1e-7)


def _palm(**palm) -> GripperSpec:
    """The paper template with these palm dimensions (mm) and fingers long enough to close."""
    raw = yaml.safe_load((ROOT / "templates" / "gsg_paper.yaml").read_text())
    raw["palm"].update(palm)
    raw["fingers"]["length"] = max(raw["fingers"]["length"], 2 * palm["outer_diameter"])
    return GripperSpec.model_validate(raw)


def _shallow_cap(a: float, rise: float, t: float) -> GripperSpec:
    return _palm(outer_diameter=2 * (a + 2.0), wall_thickness=t, dome_rise=rise,
                 chamber_height=rise + t + 2, rim_thickness=2.0)


@pytest.mark.parametrize("nu", [0.49, 0.499])
def test_apex_stiffness_of_a_thin_clamped_cap_is_reissners(nu):
    """Linear apex stiffness k = 4Et²/(R√(3(1−ν²))) of a shallow spherical shell (Reissner). The
    cap (R = 174.5 mm, t = 1 mm, base radius 90 mm = 8 bending lengths √(Rt)/(3(1−ν²))^¼, so the
    clamped rim is far) is clamped at its rim; the load is a pressure patch of radius t on the apex
    (a point load on a solid is singular); the deflection is the lower skin's apex, away from the
    patch's local compression. Smaller caps (5-6 bending lengths) come out 1-2 % stiffer: the rim."""
    spec = _shallow_cap(a=90.0, rise=25.0, t=1.0)
    R, t = spec.palm.sphere_radius, spec.palm.wall_thickness
    mu = 0.01
    law = Hyperelastic(mu / 2, 0.0, 0.0, 2 * mu * (1 + nu) / (3 * (1 - 2 * nu)))
    pm = palm_mesh(spec, 2, rim="clamped")
    model = palm_model(pm, law, None)
    mask = np.zeros(pm.mesh.npoints, dtype=bool)
    mask[pm.upper[pm.mesh.points[pm.upper, RADIAL] <= t + 1e-9]] = True
    patch = fem.SolidBodyPressure(fem.FieldContainer([fem.FieldAxisymmetric(
        fem.RegionBiQuadraticQuadBoundary(pm.mesh, mask=mask, ensure_3d=True), dim=2)]), pressure=1e-6)
    items = [model.solid, patch]
    newton(items, model.field, model.free(), force_tol=1e-12)
    load = -patch.assemble.vector(field=patch.field).toarray()[:, 0] * patch.assemble.multiplier
    P = -load[AXIAL::2].sum()
    w = -model.field[0].values[pm.lower[0], AXIAL]
    E = law.youngs_modulus
    k_reissner = 4 * E * t**2 / (R * np.sqrt(3 * (1 - nu**2)))
    assert P / w == pytest.approx(k_reissner, rel=0.005)


def test_sampled_path_reads_as_an_answer():
    """F = d(1 − d)(2 − d): limit points ±2/(3√3) at d = 1 ∓ 1/√3, zeros at 1 and 2, negative lobe
    of area 1/4; the refined extremes replace their samples, so the shared metrics read them."""
    from gsgcad.analysis.metrics import palm_centre_metrics
    from gsgcad.analysis.snap_metrics import path_answer

    d = np.linspace(0.0, 2.2, 111)
    F = d * (1 - d) * (2 - d)
    m = palm_centre_metrics(path_answer(d, F))
    peak = 2 / (3 * np.sqrt(3))
    assert m["opening_force_N"] == pytest.approx(peak, rel=1e-5)
    assert m["trigger_force_N"] == pytest.approx(peak, rel=1e-5)
    assert m["bistable"] and m["bistability_margin"] == pytest.approx(1.0, rel=1e-5)
    assert m["open_stroke_mm"] == pytest.approx(2.0, abs=1e-3)
    assert m["energy_barrier_mJ"] == pytest.approx(0.25, rel=1e-3)
    # a ripple smaller than the drop threshold is not a limit point
    assert path_answer(d, d + 0.001 * np.sin(40 * d)) is None
    # a recorded rim rotation (rad) is read at the open state d = 2: the finger opening
    rot = np.radians(10.0) * d
    assert palm_centre_metrics(path_answer(d, F, {"rim_rot": rot}))["finger_opening_deg"] == pytest.approx(20.0, abs=1e-3)


def test_rim_rotation_reads_a_rigid_turn_of_the_rim_block(templates):
    """Turn the whole mesh rigidly by 0.3 rad counter-clockwise in (r, z), as the shell counts its
    rim rotation: the line across the rim block turns by exactly that."""
    from types import SimpleNamespace

    from gsgcad.analysis.reference import _rim_rotation

    palm = palm_mesh(templates["gsg_paper"], 1)
    a = 0.3
    pts = palm.mesh.points  # (z, r)
    r = pts[:, RADIAL] * np.cos(a) - pts[:, AXIAL] * np.sin(a)
    z = pts[:, RADIAL] * np.sin(a) + pts[:, AXIAL] * np.cos(a)
    moved = np.column_stack([z, r]) - pts
    model = SimpleNamespace(palm=palm, field=[SimpleNamespace(values=moved)])
    assert _rim_rotation(model) == pytest.approx(a, abs=1e-12)
    # across the block: from the wall's inner face to its outer face, at the wall's bottom
    ends = pts[palm.rim[[0, -1]]]
    assert ends[1, RADIAL] - ends[0, RADIAL] == pytest.approx(templates["gsg_paper"].palm.rim_thickness)
