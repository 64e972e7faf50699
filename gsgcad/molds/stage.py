"""What one casting stage is: the silicone it casts, what sits in the mold, the printed pieces with
their pull directions and order, and how it is poured. Every solid is in the gripper frame (the
stage's assembly frame). Lengths mm."""

from __future__ import annotations

from dataclasses import dataclass

from manifold3d import Manifold

from gsgcad.geometry.gripper import WELD
from gsgcad.molds.features import Channel


def welded(solid: Manifold) -> Manifold:
    """A mold piece with its edges shorter than WELD collapsed, as every kernel part is. The cuts
    leave slivers where three surfaces meet almost at one point (a runner's wall, a finger's skin
    and the seam between two fingers): two vertices microns apart, which float32 STL coordinates
    merge (open edges), and which the union of touching pieces in the cavity check resolves into
    zero-volume bodies that can open the closed mold (a 2661 % cavity error on a 5-finger spec)."""
    return solid.simplify(WELD)


@dataclass(frozen=True)
class Piece:
    """A printed mold piece. `pull` is the unit direction it slides off along; pieces come off in
    increasing `order`. `release` is "slide" (it must clear everything still in place and the cast)
    or "flex" (it clears the pieces and inserts, and the cast silicone is bent off it)."""

    name: str
    solid: Manifold
    pull: tuple[int, int, int]
    order: int
    release: str = "slide"


@dataclass(frozen=True)
class Stage:
    """One casting stage.

    `part` is the silicone part this stage makes; `cast` is what the mold is filled with: the part
    plus its sprue and vents. `vents` and `runner` are the vertical channels (the air-trap check
    needs their axes); a stage poured into an open dish has neither. Poured with the world's up along `up` (+1: gripper +z, -1: gripper -z); the
    cavity fills to the plane z = `fill_level`, where the sprue's mouth (and any open surface) is.
    `envelope` is the mold's outer shape (its blocks, nothing cut out) and `through` its through
    holes (the clamp bolts): together they say where the mold's outside is."""

    number: int
    casts: str
    material: str
    part: Manifold
    cast: Manifold
    inserts: tuple[tuple[str, Manifold], ...]
    pieces: tuple[Piece, ...]
    vents: tuple[Channel, ...]
    runner: Channel | None
    up: int
    fill_level: float
    envelope: Manifold
    through: Manifold
    # what no bolt clamps and the mold itself must hold in place while it is poured: (name of a
    # piece or insert, "all" (every way) or "sideways" (across the axis and turning about it; it
    # rests on the mold by its weight))
    held: tuple[tuple[str, str], ...] = ()
