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
* A heading is *open* if D(ψ) >= D_open (``clear_distance``; toward the goal
  point it is enough to reach the goal) and it deviates at most
  ``max_deviation`` from the goal direction ψ_goal. Where nothing is open on
  the side to be taken (e.g. squeezed between an obstacle and a wall) a
  heading with D(ψ) >= ``min_clear`` still counts (a short move out of the
  corner).
* Among the open headings the one with the best score (all terms in [0, 1])

      J(ψ) = s(D_m(ψ)) + w_clear s(D_f(ψ)) - w_goal |ψ - ψ_goal| / π - w_keep |ψ - ψ_prev| / π,
      s(D) = min(D, D_s) / D_s,

  is taken, i.e. toward large obstacle distance (D_m with the side margin, D_f
  with the wider ``follow_margin`` as a small bonus for more room; saturated at
  D_s = ``saturation``: "free enough" is free), but not far from the direction
  of the goal point and from the last choice (ψ_prev, so that the robot does
  not flip between two gaps). Without the saturation a wide open side room
  beats the narrow but sufficient gap next to the obstacle that leads to the
  goal.
* Going around (the edge of) an obstacle: if the goal direction itself is not
  open, the robot must pass the obstacle on one side. The side (left/right of
  ψ_goal) with the open heading closest to ψ_goal is chosen once and then kept
  (the caller passes it back as ``side``); only headings on that side are
  candidates; the side is given up only if nothing on it is open even with
  ``min_clear``. Since the score pulls toward ψ_goal, the chosen heading runs
  along the obstacle's edge (the tangent of its widened outline), and the robot
  follows the edge until the goal direction is open again. Without this
  commitment the best heading can flip between the two sides of a box in front
  of the robot (a local minimum: the robot oscillates in front of it).
* Command: ω = k_ω ψ*, v = v_max · max(0, cos ψ*), with v additionally limited
  so that the robot can brake before the collision zone straight ahead:
  v <= sqrt(2 a_dec max(0, D(0) - d_stop)). If no heading is open the way is
  blocked: v = 0 and the robot turns toward the freest heading.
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
        max_heading: Largest candidate heading |ψ| in the robot frame [rad] (beyond
            π/2 the robot turns on the spot; π: all around).
        heading_step: Spacing of the candidate headings [rad].
        w_goal: Weight of the deviation from the goal direction [1].
        w_clear: Weight of the free distance with the wider follow_margin [1].
        w_keep: Weight of the deviation from the last choice [1].
        v_max: Largest avoidance speed [m/s].
        omega_max: Largest angular velocity [rad/s].
        k_omega: Heading gain, ω = k_ω ψ* [1/s].
        a_dec: Deceleration for the braking limit [m/s²].
        d_stop: Gap kept in front when braking [m] (the collision zone's border).
        clear_distance: Free distance D_open a heading needs to count as open [m]
            (about the braking distance plus a margin; toward the goal point its
            distance suffices).
        follow_margin: Wider side margin [m] (>= side_margin) whose free distance also
            enters the score: the robot keeps more room where there is room.
        saturation: Free distance D_s above which a heading counts as fully free in
            the score [m].
        max_deviation: Largest deviation of a candidate from the goal direction [rad].
        min_clear: Smaller free distance that still counts where nothing reaches
            clear_distance on the side to be taken [m].
    """

    robot_radius: float = 0.25
    side_margin: float = 0.08
    horizon: float = 2.5
    max_heading: float = math.pi
    heading_step: float = math.radians(5.0)
    w_goal: float = 1.2
    w_clear: float = 0.1
    w_keep: float = 0.15
    v_max: float = 0.35
    omega_max: float = 1.5
    k_omega: float = 2.0
    a_dec: float = 0.8
    d_stop: float = 0.05
    clear_distance: float = 0.6
    follow_margin: float = 0.18
    saturation: float = 0.9
    max_deviation: float = math.radians(120.0)
    min_clear: float = 0.25

    def __post_init__(self) -> None:
        for name in ("robot_radius", "horizon", "max_heading", "heading_step", "v_max",
                     "omega_max", "k_omega", "a_dec", "clear_distance", "saturation", "max_deviation",
                     "min_clear"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"AvoidanceConfig.{name} must be finite and > 0, got {v!r}")
        for name in ("side_margin", "w_goal", "w_clear", "w_keep", "d_stop", "follow_margin"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"AvoidanceConfig.{name} must be finite and >= 0, got {v!r}")
        if self.max_heading > math.pi or self.max_deviation > math.pi:
            raise InvalidInput(f"AvoidanceConfig.max_heading and max_deviation must be <= pi [rad], got "
                               f"{self.max_heading}, {self.max_deviation}")


@dataclass(frozen=True)
class AvoidanceCommand:
    """Output of R_Hind.

    Attributes:
        v: Linear velocity [m/s].
        omega: Angular velocity [rad/s].
        heading: Chosen heading ψ* in the robot frame [rad].
        free_ahead: Free distance D(0) straight ahead [m].
        free_chosen: Free distance D(ψ*) [m].
        side: Side on which the obstacle is passed: +1 left of the goal direction,
            -1 right, 0 none (the goal direction is open). Pass it back as ``side``.
        goal_open: True if the goal direction itself is open.
        blocked: True if no heading is open (v = 0).
    """

    v: float
    omega: float
    heading: float
    free_ahead: float
    free_chosen: float
    side: int = 0
    goal_open: bool = True
    blocked: bool = False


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


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def avoidance_command(points: np.ndarray, goal_bearing: float, cfg: AvoidanceConfig,
                      previous_heading: float | None = None, side: int = 0,
                      goal_distance: float = math.inf) -> AvoidanceCommand:
    """R_Hind: steer toward the largest obstacle distance near the goal direction.

    Args:
        points: All obstacle points in the robot frame (mapped and unmapped), shape (P, 2) [m].
        goal_bearing: Bearing ψ_goal of the goal point in the robot frame [rad]
            (e.g. the path's carrot or the point where the path is clear again).
        cfg: Parameters.
        previous_heading: ψ_prev, the last chosen heading expressed in the current
            robot frame [rad] (None: no hysteresis).
        side: Side committed to earlier (+1 left, -1 right of ψ_goal, 0: free choice).
        goal_distance: Distance of the goal point [m]; the goal direction is open if
            its free distance reaches min(D_open, goal_distance).

    Returns:
        The command and its diagnostics.
    """
    goal = wrap_angle(float(goal_bearing)) if math.isfinite(goal_bearing) else 0.0
    n = int(round(cfg.max_heading / cfg.heading_step))
    psi = cfg.heading_step * np.arange(-n, n + 1)
    if n > 0 and abs(psi[-1] - math.pi) < 1e-9:
        psi = psi[:-1]                      # -pi and pi are the same heading
    psi = np.concatenate(([goal], psi))     # the exact goal direction is candidate 0
    rm = cfg.robot_radius + cfg.side_margin
    rf = cfg.robot_radius + max(cfg.follow_margin, cfg.side_margin)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    d_m = free_distance(pts, psi, rm, cfg.horizon)
    d_f = free_distance(pts, psi, rf, cfg.horizon) if rf > rm else d_m
    ahead = float(free_distance(pts, np.zeros(1), rm, cfg.horizon)[0])
    dev = _wrap(psi - goal)
    dev[0] = 0.0
    need = np.full(len(psi), cfg.clear_distance)
    need[0] = min(cfg.clear_distance, max(float(goal_distance), 0.0))
    reachable = (np.abs(psi) <= cfg.max_heading + 1e-9) & (np.abs(dev) <= cfg.max_deviation + 1e-9)
    strict = reachable & (d_m >= need - 1e-9)
    weak = reachable & (d_m >= np.minimum(need, cfg.min_clear) - 1e-9)
    sat = (np.minimum(d_m, cfg.saturation) + cfg.w_clear * np.minimum(d_f, cfg.saturation)) / cfg.saturation
    score = sat - cfg.w_goal * np.abs(dev) / math.pi
    if previous_heading is not None and math.isfinite(previous_heading):
        score = score - cfg.w_keep * np.abs(_wrap(psi - previous_heading)) / math.pi
    goal_open = bool(strict[0])
    is_goal = np.zeros(len(psi), dtype=bool)
    is_goal[0] = True

    def on_side(sd: int) -> np.ndarray:
        """The candidates of one side: strictly open ones, else the weakly open ones."""
        half = (dev > 1e-9) if sd > 0 else (dev < -1e-9)
        m = strict & half
        return m if np.any(m) else (weak & half)

    side = int(np.sign(side))
    left, right = on_side(1), on_side(-1)
    has_l, has_r = bool(np.any(left)), bool(np.any(right))
    if not goal_open:
        if side > 0 and not has_l:
            side = -1 if has_r else 0          # nothing open on the committed side: switch
        elif side < 0 and not has_r:
            side = 1 if has_l else 0
        elif side == 0 and (has_l or has_r):
            # the side whose open heading is closest to the goal direction (strictly open ones
            # first; ties: the better score)
            sl, sr = bool(np.any(strict & left)), bool(np.any(strict & right))
            if sl != sr:
                side = 1 if sl else -1
            else:
                dl = float(np.min(dev[left])) if has_l else math.inf
                dr = float(np.min(-dev[right])) if has_r else math.inf
                if abs(dl - dr) < 0.5 * cfg.heading_step:
                    side = 1 if np.max(score[left]) >= np.max(score[right]) else -1
                else:
                    side = 1 if dl < dr else -1
        cand = left if side > 0 else (right if side < 0 else np.zeros(len(psi), dtype=bool))
    else:
        # the goal direction is open: head there or to a freer heading on the side kept so far
        cand = strict & ((dev >= -1e-9) if side > 0 else (dev <= 1e-9) if side < 0 else True)
        cand |= is_goal
    if not np.any(cand):
        # blocked: stand and turn toward the freest reachable heading
        k = int(np.argmax(np.where(reachable, d_m, -1.0)))
        best = float(psi[k])
        omega = max(-cfg.omega_max, min(cfg.omega_max, cfg.k_omega * best))
        return AvoidanceCommand(0.0, omega, best, ahead, float(d_m[k]), side, False, True)
    k = int(np.argmax(np.where(cand, score, -np.inf)))
    best = float(psi[k])
    omega = max(-cfg.omega_max, min(cfg.omega_max, cfg.k_omega * best))
    v = cfg.v_max * max(0.0, math.cos(best))
    v = min(v, math.sqrt(2.0 * cfg.a_dec * max(0.0, ahead - cfg.d_stop)))
    return AvoidanceCommand(v, omega, best, ahead, float(d_m[k]), side, goal_open, False)
