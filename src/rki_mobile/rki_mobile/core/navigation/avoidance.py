"""The avoidance controller R_Hind: steer toward the largest obstacle distance (lecture 2.1).

Lecture 2.1 cites von Puttkamer et al. (1993), "Lokale Kollisionsvermeidung
durch Ansteuerung der maximalen Hindernisdistanz", for the avoidance strategy
R_Hind. This module follows that idea in a small, testable form:

* For each candidate heading ψ (robot frame) the *free distance* D(ψ) is the
  distance the robot can drive straight along ψ before its footprint, widened
  by a side margin to R_m = R + m, touches an obstacle point p:

      D(ψ) = min over p with a(p) > 0 and |l(p)| < R_m of  a(p) - sqrt(R_m² - l(p)²),

  where a(p) = p·e_ψ is the distance along ψ and l(p) = p × e_ψ the lateral
  offset (e_ψ = (cos ψ, sin ψ)); D is capped at ``horizon``.
* The heading is chosen by the score (all terms in [0, 1])

      J(ψ) = min(D(ψ), D_h) / D_h - w_goal |ψ - ψ_goal| / π - w_keep |ψ - ψ_prev| / π,

  i.e. toward large obstacle distance, but not too far from the direction of
  the path (ψ_goal: bearing of the path follower's carrot, which keeps the
  forward progress) and not far from the last choice (ψ_prev, so that the robot
  does not flip between two gaps).
* Command: ω = k_ω ψ*, v = v_max · max(0, cos ψ*), with v additionally limited
  so that the robot can brake before the collision zone straight ahead:
  v <= sqrt(2 a_dec max(0, D(0) - d_stop)).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rki_mobile.core.errors import InvalidInput
from rki_mobile.core.geometry2d import wrap_angle

__all__ = ["AvoidanceConfig", "AvoidanceCommand", "free_distance", "avoidance_command"]


@dataclass(frozen=True)
class AvoidanceConfig:
    """Parameters of R_Hind.

    Attributes:
        robot_radius: Footprint radius R [m].
        side_margin: Widening m of the footprint for the free distance [m]; too
            large and no door is passable, too small and the robot grazes obstacles.
        horizon: Cap D_h of the free distance [m].
        max_heading: Largest candidate heading |ψ| [rad] (beyond π/2 the robot turns on the spot).
        heading_step: Spacing of the candidate headings [rad].
        w_goal: Weight of the deviation from the path direction [1].
        w_keep: Weight of the deviation from the last choice [1].
        v_max: Largest avoidance speed [m/s].
        omega_max: Largest angular velocity [rad/s].
        k_omega: Heading gain, ω = k_ω ψ* [1/s].
        a_dec: Deceleration for the braking limit [m/s²].
        d_stop: Gap kept in front when braking [m] (the collision zone's border).
    """

    robot_radius: float = 0.25
    side_margin: float = 0.08
    horizon: float = 2.5
    max_heading: float = math.radians(120.0)
    heading_step: float = math.radians(5.0)
    w_goal: float = 0.6
    w_keep: float = 0.15
    v_max: float = 0.35
    omega_max: float = 1.5
    k_omega: float = 2.0
    a_dec: float = 0.8
    d_stop: float = 0.05

    def __post_init__(self) -> None:
        for name in ("robot_radius", "horizon", "max_heading", "heading_step", "v_max",
                     "omega_max", "k_omega", "a_dec"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"AvoidanceConfig.{name} must be finite and > 0, got {v!r}")
        for name in ("side_margin", "w_goal", "w_keep", "d_stop"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"AvoidanceConfig.{name} must be finite and >= 0, got {v!r}")
        if self.max_heading > math.pi:
            raise InvalidInput(f"AvoidanceConfig.max_heading must be <= pi [rad], got {self.max_heading}")


@dataclass(frozen=True)
class AvoidanceCommand:
    """Output of R_Hind.

    Attributes:
        v: Linear velocity [m/s].
        omega: Angular velocity [rad/s].
        heading: Chosen heading ψ* in the robot frame [rad].
        free_ahead: Free distance D(0) straight ahead [m].
        free_chosen: Free distance D(ψ*) [m].
    """

    v: float
    omega: float
    heading: float
    free_ahead: float
    free_chosen: float


def free_distance(points: np.ndarray, headings: np.ndarray, width_radius: float, horizon: float) -> np.ndarray:
    """Free straight-line travel D(ψ) of a disc of radius R_m among points (see module doc).

    Args:
        points: Obstacle points in the robot frame, shape (P, 2) [m].
        headings: Candidate headings ψ, shape (H,) [rad].
        width_radius: R_m = R + m [m].
        horizon: Cap of the distance [m].

    Returns:
        D(ψ), shape (H,) [m], in [0, horizon].
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    h = np.asarray(headings, dtype=float).reshape(-1)
    if len(p) == 0:
        return np.full(len(h), float(horizon))
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    along = p[None, :, 0] * c + p[None, :, 1] * s
    lat = -p[None, :, 0] * s + p[None, :, 1] * c
    hit = (np.abs(lat) < width_radius) & (along > 0.0)
    contact = along - np.sqrt(np.maximum(width_radius ** 2 - lat ** 2, 0.0))
    contact = np.where(hit, contact, np.inf)
    return np.clip(contact.min(axis=1), 0.0, float(horizon))


def avoidance_command(points: np.ndarray, goal_bearing: float, cfg: AvoidanceConfig,
                      previous_heading: float | None = None) -> AvoidanceCommand:
    """R_Hind: steer toward the largest obstacle distance near the path direction.

    Args:
        points: All obstacle points in the robot frame (mapped and unmapped), shape (P, 2) [m].
        goal_bearing: Bearing ψ_goal of the path's carrot point in the robot frame [rad].
        cfg: Parameters.
        previous_heading: ψ_prev, the last chosen heading expressed in the current
            robot frame [rad] (None: no hysteresis).

    Returns:
        The command and its diagnostics.
    """
    n = int(round(cfg.max_heading / cfg.heading_step))
    psi = cfg.heading_step * np.arange(-n, n + 1)
    rm = cfg.robot_radius + cfg.side_margin
    dfree = free_distance(points, psi, rm, cfg.horizon)
    goal = wrap_angle(float(goal_bearing)) if math.isfinite(goal_bearing) else 0.0
    score = np.minimum(dfree, cfg.horizon) / cfg.horizon
    score = score - cfg.w_goal * np.abs(np.vectorize(wrap_angle)(psi - goal)) / math.pi
    if previous_heading is not None and math.isfinite(previous_heading):
        score = score - cfg.w_keep * np.abs(np.vectorize(wrap_angle)(psi - previous_heading)) / math.pi
    k = int(np.argmax(score))
    best = float(psi[k])
    ahead = float(free_distance(points, np.zeros(1), rm, cfg.horizon)[0])
    omega = max(-cfg.omega_max, min(cfg.omega_max, cfg.k_omega * best))
    v = cfg.v_max * max(0.0, math.cos(best))
    v = min(v, math.sqrt(2.0 * cfg.a_dec * max(0.0, ahead - cfg.d_stop)))
    return AvoidanceCommand(v, omega, best, ahead, float(dfree[k]))
