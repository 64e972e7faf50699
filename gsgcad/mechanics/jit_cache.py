"""numba's on-disk cache of a module is keyed on that module's own file (numba issue #1833): the
machine code of a jitted function that calls jitted functions of another file (and inlines them)
is loaded unchanged after that other file changes, e.g. after a `git pull` that touched only it.
`drop_stale` keeps a digest of those other files beside the cache and deletes the module's cache
when it no longer matches, so numba compiles afresh."""

from __future__ import annotations

import hashlib
from pathlib import Path


def drop_stale(module_file: str, dependencies: list[str]) -> bool:
    """Delete `module_file`'s numba cache files if `dependencies` (source files whose jitted
    functions it calls) changed since the cache was made; True if it deleted them. A cache folder
    that cannot be written is left alone (numba then caches elsewhere or not at all)."""
    module = Path(module_file)
    cache = module.parent / "__pycache__"
    digest = hashlib.sha256(b"".join(Path(d).read_bytes() for d in dependencies)).hexdigest()
    stamp = cache / f"{module.stem}.deps"
    try:
        if stamp.read_text() == digest:
            return False
    except OSError:
        pass  # no stamp yet: the cache, if any, was made by an unknown version of the dependencies
    stale = sorted(cache.glob(f"{module.stem}.*.nbi")) + sorted(cache.glob(f"{module.stem}.*.nbc"))
    try:
        for f in stale:
            f.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        return False
    return bool(stale)
