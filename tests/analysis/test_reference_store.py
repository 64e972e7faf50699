"""Stored reference results are reused only under an equal key, and `bench` reuses them."""

from dataclasses import replace

import numpy as np
import pytest

from gsgcad.analysis import bench as bench_module
from gsgcad.analysis.reference_material import hyperelastic
from gsgcad.analysis.reference_store import load_reference, reference_key, save_reference
from gsgcad.materials import material
from gsgcad.spec import spec_from_dict, spec_to_dict


@pytest.fixture
def spec(templates):
    return templates["gsg_paper"]


def _variant(spec, **palm):
    d = spec_to_dict(spec)
    d["palm"].update(palm)
    return spec_from_dict(d, spec.name)


def test_a_result_is_reused_only_under_the_key_it_was_computed_with(tmp_path, spec):
    key = reference_key(spec, 1.0, 4)
    result = {"opening_force_N": 0.3, "path": {"F_N": np.array([0.0, 0.2, np.nan])}, "model": {"resolution": 4}}
    save_reference(tmp_path, "case", key, result)
    got = load_reference(tmp_path, "case", key)
    assert got["opening_force_N"] == 0.3 and got["path"]["F_N"] == [0.0, 0.2, None]
    law = hyperelastic(material(spec.palm.material))
    for other in (reference_key(spec, 1.0, 8), reference_key(spec, 2.0, 4),
                  reference_key(_variant(spec, wall_thickness=1.1), 1.0, 4),
                  reference_key(spec, 1.0, 4, law=replace(law, C10=1.01 * law.C10)),
                  reference_key(spec, 1.0, 4, rim="roller"),
                  key | {"felupe": "0.0"}):
        assert load_reference(tmp_path, "case", other) is None
    assert load_reference(tmp_path, "other_case", key) is None
    # another resolution of the same case is kept beside it
    save_reference(tmp_path, "case", reference_key(spec, 1.0, 8), result | {"opening_force_N": 0.31})
    assert load_reference(tmp_path, "case", key)["opening_force_N"] == 0.3
    assert load_reference(tmp_path, "case", reference_key(spec, 1.0, 8))["opening_force_N"] == 0.31


def test_bench_reuses_the_finest_stored_reference_and_runs_felupe_for_a_missing_one(tmp_path, spec, monkeypatch):
    fine, coarse = bench_module.REFERENCE_RESOLUTIONS[0], bench_module.REFERENCE_RESOLUTIONS[-1]
    stored = {k: 0.1 for k in ("opening_force_N", "opening_pressure_kPa", "finger_opening_deg")} | {
        "F_min_N": -0.02, "trigger_force_N": 0.02, "bistable": True, "bistability_margin": 0.2,
        "closing_pressure_kPa": -0.01, "open_stroke_mm": 15.0, "energy_barrier_mJ": 0.09,
        "model": {"wall_time_s": 100.0, "resolution": fine}}
    r = bench_module.REFERENCE_INDENTER_MM
    save_reference(tmp_path, spec.name, reference_key(spec, r, coarse), stored | {"opening_force_N": 0.2})
    save_reference(tmp_path, spec.name, reference_key(spec, r, fine), stored)
    ran = []

    def felupe(s, **kw):
        ran.append((s.name, kw["resolution"]))
        return stored

    monkeypatch.setattr(bench_module, "reference_palm", felupe)
    monkeypatch.setattr(bench_module, "BENCH_RESOLUTIONS", {})
    out = bench_module.bench(spec, repeat=1, progress=lambda m: None, store=tmp_path)
    assert out["reference"][spec.name]["reused"] and out["reference"][spec.name]["opening_force_N"] == 0.1
    assert not out["reference"]["thin_dome"]["reused"]
    assert ("thin_dome", coarse) in ran and all(name != spec.name for name, _ in ran)
    thin = bench_module.hard_cases(spec)["thin_dome"]
    assert load_reference(tmp_path, "thin_dome", reference_key(thin, r, coarse)) is not None
