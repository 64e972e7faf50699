"""jit_cache.drop_stale: a module's numba cache goes when a file it calls into changes, and only then."""

from __future__ import annotations

from gsgcad.mechanics.jit_cache import drop_stale


def test_cache_is_dropped_when_a_dependency_changes_and_kept_otherwise(tmp_path):
    module, dep = tmp_path / "shell_k.py", tmp_path / "k.py"
    module.write_text("x = 1\n")
    dep.write_text("def f(): return 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()

    def fill():
        for name in ("shell_k.element-97.py311.nbi", "shell_k.element-97.py311.1.nbc"):
            (cache / name).write_bytes(b"code")

    other = cache / "k.f-1.py311.nbi"  # the dependency's own cache is numba's to keep
    other.write_bytes(b"code")
    fill()
    assert drop_stale(str(module), [str(dep)])  # no record of what the cache was made from
    assert not list(cache.glob("shell_k.*.nb?")) and other.exists()
    fill()
    assert not drop_stale(str(module), [str(dep)])
    assert len(list(cache.glob("shell_k.*.nb?"))) == 2
    dep.write_text("def f(): return 2\n")
    assert drop_stale(str(module), [str(dep)])
    assert not list(cache.glob("shell_k.*.nb?")) and other.exists()
