"""The cap: the silicone flange that closes the chamber, with the air port through its centre and
the seat of the reinforcing ring (the ring's own shape, so the silicone fills its holes, but for
the pockets its mold's locating pins leave in them). Lengths mm."""

from __future__ import annotations

import numpy as np
from manifold3d import Manifold

from gsgcad.geometry.palm import segments
from gsgcad.geometry.primitives import revolve
from gsgcad.geometry.profile import palm_meridian
from gsgcad.geometry.ring import ring_seat
from gsgcad.spec import GripperSpec


def cap_flange(spec: GripperSpec, r_out: float | None = None) -> Manifold:
    """The cap without its ring seat: a disc of the palm's diameter (or out to `r_out`, mm) with the
    port through it."""
    c = palm_meridian(spec, 2).cap
    rp, ro = spec.cap.port_diameter / 2, (c.r_out if r_out is None else r_out)
    return revolve(np.array([[rp, c.z_bottom], [ro, c.z_bottom], [ro, c.z_top], [rp, c.z_top]]), segments(spec))


def port_plug(spec: GripperSpec) -> Manifold:
    """The air port's volume (what a core pin fills in the mold), mm."""
    c = palm_meridian(spec, 2).cap
    rp = spec.cap.port_diameter / 2
    return revolve(np.array([[0.0, c.z_bottom], [rp, c.z_bottom], [rp, c.z_top], [0.0, c.z_top]]),
                   segments(spec))


def cap(spec: GripperSpec) -> Manifold:
    return cap_flange(spec) - ring_seat(spec)
