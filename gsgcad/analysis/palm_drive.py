"""The finger drive the grasp model needs (grasp.FingerDrive), from a palm-model run: what the palm's
snap-through gives each finger. Virtual work links the palm centre to the finger roots: n fingers
turning δθ while the palm centre travels δd = lever·δθ, so a force F there is a moment F·lever/n at
each root and an apex stiffness k is a rim stiffness k·lever²/n. Lengths mm, forces N, angles rad."""

from __future__ import annotations

import math

import numpy as np

from gsgcad.analysis.grasp import FingerDrive
from gsgcad.analysis.palm import LevelRun
from gsgcad.analysis.palm_arch import KPA
from gsgcad.spec import GripperSpec


def apex_stiffness(point_answer: dict) -> float:
    """Initial slope dF/dd of the palm-centre path, N/mm (secant over its first step)."""
    d = -np.asarray(point_answer["path"]["displacement"], float)
    F = np.asarray(point_answer["path"]["load_factor"], float)
    i = int(np.argmax(d > 0))
    return float(F[i] / d[i])


def swept_volume(dome_rise, base_radius):
    """Chamber volume gained as the dome everts to its mirror image, mm³ (twice its cap volume),
    from the dome's rise and base radius (mm). Plain arithmetic: floats or casadi expressions."""
    R = (base_radius * base_radius + dome_rise * dome_rise) / (2 * dome_rise)
    return 2 * math.pi * dome_rise * dome_rise * (3 * R - dome_rise) / 3


def drive_terms(k_apex, stroke, theta, f_open, dome_rise, base_radius, count: int):
    """(k, v, snap, lever): each finger's rim stiffness N·mm/rad, vacuum moment N·mm/kPa, snap
    moment N·mm and escape lever mm/rad, from the palm centre's initial stiffness k_apex (N/mm), the
    open state's stroke (mm) and rim rotation theta (rad > 0), the opening force f_open (N) and the
    dome (mm), by virtual work. Plain arithmetic: the optimiser calls it on casadi expressions."""
    lever = stroke / theta
    return (k_apex * lever * lever / count, KPA * swept_volume(dome_rise, base_radius) / theta / count,
            f_open * lever / count, lever)


def drive_of(spec: GripperSpec, k_apex: float, stroke: float, theta: float, f_open: float) -> FingerDrive:
    """The FingerDrive of these palm quantities (`drive_terms`; units as there)."""
    k, v, _, lever = drive_terms(k_apex, stroke, theta, f_open, spec.palm.dome_rise, spec.palm.base_radius,
                                 spec.fingers.count)
    return FingerDrive(rim_stiffness=k, vacuum_moment=v, escape_force=f_open, escape_lever=lever,
                       opening_deg=math.degrees(theta))


def finger_drive(spec: GripperSpec, run: LevelRun, opening_rad: float) -> FingerDrive:
    """The drive of a palm-model run whose fingers open by `opening_rad`."""
    m = run.metrics
    stroke = m["open_stroke_mm"] if m["open_stroke_mm"] is not None else 2 * spec.palm.dome_rise
    return drive_of(spec, apex_stiffness(run.point), stroke, opening_rad, m["opening_force_N"] or 0.0)
