"""Extended Kalman filter fusing odometry, gyro and landmark fixes (Lecture 2.1, 2.2).

Lecture 2.1 (Positionsbestimmung): dead reckoning ("Koppelnavigation") sums its
errors, so the position is re-calibrated ("geeicht") with fixes to landmarks.
Lecture 2.2 (Sensorfusion): the sensors complement each other. This filter
does both with an EKF on the state

    s = [ x, y, θ, b_g, ω ]ᵀ
          │  │  │   │    └─ mean yaw rate over the last odometry interval [rad/s]
          │  │  │   └────── gyro bias [rad/s]
          └──┴──┴────────── pose in the map frame of the current floor [m, m, rad]

(a superset of [x, y, θ, b_g]: ω carries the wheels' yaw rate so that the gyro,
which measures ``ω + b_g``, can correct the heading and the bias).

Prediction with odometry increments u = (Δd, ΔΘ) over dt and their covariance
Q_u (Lecture 2.2, Odometrie, arc approximation):

    x⁺ = x + Δd cos(θ + ΔΘ/2),  y⁺ = y + Δd sin(θ + ΔΘ/2),  θ⁺ = θ + ΔΘ,
    b_g⁺ = b_g + w_b (random walk, var q_b dt),  ω⁺ = ΔΘ / dt,

    P⁺ = F P Fᵀ + G Q_u Gᵀ + diag(0, 0, 0, q_b dt, 0),
    F = I with F[0,2] = −Δd sin φ, F[1,2] = Δd cos φ, F[4,4] = 0   (φ = θ + ΔΘ/2),
    G = [[cos φ, −Δd/2 sin φ], [sin φ, Δd/2 cos φ], [0, 1], [0, 0], [0, 1/dt]].

Measurement updates ``z = h(s) + v``, v ~ N(0, R), with the usual EKF gain

    S = H P Hᵀ + R,   K = P Hᵀ S⁻¹,   s ← s + K r,   P ← (I − K H) P (I − K H)ᵀ + K R Kᵀ

(Joseph form, which keeps P symmetric positive definite):

* gyro: ``z = ω + b_g``, H = [0, 0, 0, 1, 1];
* landmark i at (x_i, y_i) of the current floor: ``z = [ρ, β]`` with
  ``ρ = √(Δx² + Δy²)``, ``β = atan2(Δy, Δx) − θ``, ``Δ = p_i − p``,
  ``H = [[−Δx/ρ, −Δy/ρ, 0, 0, 0], [Δy/ρ², −Δx/ρ², −1, 0, 0]]``;
* a pose fix (e.g. from a line-map matcher) ``z = [x, y, θ]``, H = [I₃ 0];
* a line of the map in Hesse normal form (ρ_m, α_m) measured in the robot
  frame as (ρ, α): ``α = α_m − θ``, ``ρ = ρ_m − (x cos α_m + y sin α_m)``;
* any other model through :meth:`LocalizationEkf.update_custom`.

Outliers are gated: an update whose normalised innovation squared
``NIS = rᵀ S⁻¹ r`` exceeds the chi-square quantile of ``gate_probability`` with
dim(z) degrees of freedom is rejected and counted.

Late and out-of-order inputs: every input is an event ordered by (stamp,
predictions before measurements, input name, arrival). The filter keeps the events of the
last ``history_s`` seconds with the state after each; an input older than the
newest event is inserted at its place, the state before it is restored and all
later events are re-filtered, so the result equals in-order processing. A
measurement is applied to the state at the newest prediction not later than
its stamp (no interpolation inside an odometry interval, i.e. at most one
odometry period of time misalignment). Inputs older than the history are
rejected as ``too_old`` and counted.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from .errors import InvalidInput, NotPositiveDefinite, finite_float, UnknownName
from .geometry2d import Pose2D, wrap_angle

__all__ = ["EkfConfig", "LocalizationEkf", "UpdateResult", "InputStatus", "InputCounters",
           "STATE_NAMES", "chi2_cdf", "chi2_ppf", "nees", "nees_bounds"]

STATE_NAMES: tuple[str, ...] = ("x", "y", "theta", "gyro_bias", "yaw_rate")
"""Names of the state components, in order (units m, m, rad, rad/s, rad/s)."""

_N = 5
_EYE = np.eye(_N)


# ----------------------------------------------------------------------------------------
# Chi-square helpers (no scipy)
# ----------------------------------------------------------------------------------------

def chi2_cdf(x: float, dof: int) -> float:
    """Cumulative distribution of the chi-square distribution.

    Uses the series of the regularised lower incomplete gamma function,
    ``P(a, z) = z^a e^{−z} / Γ(a+1) Σ_n z^n / ((a+1)…(a+n))`` with a = dof/2, z = x/2.

    Args:
        x: Value [-], >= 0.
        dof: Degrees of freedom, >= 1.

    Returns:
        P(X <= x) for X ~ chi2(dof).
    """
    if x <= 0.0:
        return 0.0
    a, z = 0.5 * dof, 0.5 * x
    term = 1.0 / a
    total = term
    n = 1
    while n < 10000:
        term *= z / (a + n)
        total += term
        if term < 1e-17 * total:
            break
        n += 1
    return min(1.0, math.exp(a * math.log(z) - z - math.lgamma(a)) * total)


_PPF_CACHE: dict[tuple[float, int], float] = {}


def chi2_ppf(p: float, dof: int) -> float:
    """Quantile of the chi-square distribution (inverse of :func:`chi2_cdf`) by bisection.

    Args:
        p: Probability, 0 < p < 1.
        dof: Degrees of freedom, >= 1.

    Returns:
        x with chi2_cdf(x, dof) = p (to 1e-10 relative).

    Raises:
        InvalidInput: If p is not in (0, 1) or dof < 1.
    """
    key = (p, dof)
    hit = _PPF_CACHE.get(key)
    if hit is not None:
        return hit
    if not (0.0 < p < 1.0) or not isinstance(dof, int) or dof < 1:
        raise InvalidInput(f"chi2_ppf(p={p!r}, dof={dof!r}); valid: 0 < p < 1, integer dof >= 1")
    lo, hi = 0.0, max(10.0, 10.0 * dof)
    while chi2_cdf(hi, dof) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if chi2_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * hi:
            break
    _PPF_CACHE[key] = 0.5 * (lo + hi)
    return _PPF_CACHE[key]


def nees_bounds(dof: int, probability: float = 0.95, runs: int = 1) -> tuple[float, float]:
    """Two-sided interval of the (run-averaged) NEES of a consistent filter.

    For N runs the sum of N NEES values is chi2(N dof); the averaged NEES lies in
    ``[chi2_ppf((1−p)/2, N dof), chi2_ppf((1+p)/2, N dof)] / N`` with probability p.

    Args:
        dof: Dimension of the error vector (3 for a planar pose).
        probability: Two-sided probability p of the interval (0.95 = 95 %).
        runs: Number N of independent runs averaged.

    Returns:
        (lower, upper) bounds on the NEES [-].
    """
    k = dof * runs
    return (chi2_ppf(0.5 * (1.0 - probability), k) / runs,
            chi2_ppf(0.5 * (1.0 + probability), k) / runs)


def nees(estimate: Sequence[float], covariance: np.ndarray, truth: Sequence[float],
         angle_indices: Sequence[int] = (2,)) -> float:
    """Normalised estimation error squared ``e ᵀ P⁻¹ e``, e = estimate − truth.

    Args:
        estimate: Estimated vector, shape (n,) (e.g. the pose [m, m, rad]).
        covariance: Its covariance, shape (n, n), positive definite.
        truth: True vector, shape (n,).
        angle_indices: Components that are angles; their error is wrapped to [-pi, pi).

    Returns:
        The NEES [-]; chi2(n) distributed for a consistent estimator.

    Raises:
        NotPositiveDefinite: If the covariance is not positive definite.
    """
    e = np.asarray(estimate, dtype=float) - np.asarray(truth, dtype=float)
    for i in angle_indices:
        e[i] = wrap_angle(float(e[i]))
    P = np.asarray(covariance, dtype=float)
    try:
        L = np.linalg.cholesky(P)
    except np.linalg.LinAlgError:
        raise NotPositiveDefinite("covariance", "is not positive definite",
                                  tuple(float(v) for v in np.linalg.eigvalsh(
                                      0.5 * (P + P.T)))) from None
    w = np.linalg.solve(L, e)
    return float(w @ w)


# ----------------------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------------------

def _covariance(name: str, value: object, m: int, definite: bool = True) -> np.ndarray:
    """Validate an m x m covariance: finite, symmetric, positive (semi-)definite.

    Raises:
        NotPositiveDefinite: Naming ``name``, with its eigenvalues.
    """
    M = np.array(value, dtype=float)
    if M.shape == () and m == 1:
        M = M.reshape(1, 1)
    if M.shape != (m, m):
        raise NotPositiveDefinite(name, f"must have shape ({m}, {m}), got {M.shape}")
    if not np.all(np.isfinite(M)):
        raise NotPositiveDefinite(name, "contains non-finite values")
    scale = max(1.0, float(np.max(np.abs(M))))
    if np.max(np.abs(M - M.T)) > 1e-9 * scale:
        raise NotPositiveDefinite(name, "is not symmetric")
    if m == 1:
        ok = M[0, 0] > 0.0 if definite else M[0, 0] >= 0.0
    elif m == 2:
        a, b, c = M[0, 0], M[0, 1], M[1, 1]
        det = a * c - b * b
        ok = (a > 0.0 and det > 0.0) if definite else \
            (a >= 0.0 and c >= 0.0 and det >= -1e-15 * max(a * c, 1e-300))
    else:
        ok = bool(np.linalg.eigvalsh(M)[0] > (0.0 if definite else -1e-15 * scale))
    if not ok:
        raise NotPositiveDefinite(name, "is not positive " + ("definite" if definite else
                                                              "semi-definite"),
                                  tuple(float(e) for e in np.linalg.eigvalsh(M)))
    return M


# ----------------------------------------------------------------------------------------
# Configuration and results
# ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class EkfConfig:
    """Noise model, gating, history and liveness of :class:`LocalizationEkf`.

    Attributes:
        gyro_noise_std: White noise of one gyro reading [rad/s], > 0 (from the gyro's
            data sheet or a standstill recording).
        gyro_timing_std: Extra gyro measurement noise for the difference between the
            rate sampled at the stamp and the mean rate over the odometry interval the
            state carries [rad/s], >= 0 (about a_max dt / (2 √3) for angular
            acceleration a_max and odometry period dt).
        gyro_bias_walk: Random-walk intensity of the gyro bias [rad/s/√s], >= 0; too
            small and the filter stops tracking a drifting bias.
        landmark_range_std: Range noise of a landmark fix [m], > 0.
        landmark_bearing_std: Bearing noise of a landmark fix [rad], > 0.
        gate_probability: Probability mass of the chi-square gate, 0 < p <= 1; an update
            with NIS beyond the quantile is rejected (1 disables gating).
        history_s: Time span of inputs kept for re-filtering late ones [s], >= 0.
        odometry_timeout: Odometry older than this (relative to "now") is not live [s].
        gyro_timeout: The same for the gyro [s].
        landmarks_timeout: The same for landmark samples [s] (a sample with no landmark
            in view still counts as alive).
        fix_timeout: The same for pose fixes, lines and custom inputs [s].
    """

    gyro_noise_std: float = 0.002
    gyro_timing_std: float = 0.0
    gyro_bias_walk: float = 1e-4
    landmark_range_std: float = 0.02
    landmark_bearing_std: float = math.radians(1.0)
    gate_probability: float = 0.999
    history_s: float = 1.0
    odometry_timeout: float = 0.5
    gyro_timeout: float = 0.5
    landmarks_timeout: float = 2.0
    fix_timeout: float = 5.0

    def __post_init__(self) -> None:
        for name in ("gyro_noise_std", "landmark_range_std", "landmark_bearing_std",
                     "odometry_timeout", "gyro_timeout", "landmarks_timeout", "fix_timeout"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0.0):
                raise InvalidInput(f"EkfConfig.{name}={v!r} is invalid; valid: finite and > 0")
        for name in ("gyro_timing_std", "gyro_bias_walk", "history_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0):
                raise InvalidInput(f"EkfConfig.{name}={v!r} is invalid; valid: finite and >= 0")
        p = self.gate_probability
        if not (isinstance(p, (int, float)) and 0.0 < p <= 1.0):
            raise InvalidInput(f"EkfConfig.gate_probability={p!r} is invalid; valid: 0 < p <= 1")

    def timeout(self, name: str) -> float:
        """Liveness timeout of an input by name [s]."""
        return {"odometry": self.odometry_timeout, "gyro": self.gyro_timeout,
                "landmarks": self.landmarks_timeout}.get(name, self.fix_timeout)


@dataclass(frozen=True)
class UpdateResult:
    """Outcome of one measurement (or one landmark of a sample).

    Attributes:
        name: Input name ("gyro", "landmark", "pose_fix", "line", or a custom name).
        stamp: Measurement stamp [s].
        status: "accepted", "gated" (NIS beyond the gate) or "too_old" (before the history).
        nis: Normalised innovation squared rᵀ S⁻¹ r [-] (nan if not evaluated).
        dof: Dimension of the measurement.
        replayed: Number of later events re-filtered because this one came late.
    """

    name: str
    stamp: float
    status: str
    nis: float
    dof: int
    replayed: int = 0

    @property
    def accepted(self) -> bool:
        """True if the measurement corrected the state."""
        return self.status == "accepted"


@dataclass
class InputCounters:
    """How many measurements of one input were accepted, gated or too old."""

    accepted: int = 0
    gated: int = 0
    too_old: int = 0


@dataclass(frozen=True)
class InputStatus:
    """Liveness of one input.

    Attributes:
        name: Input name.
        last_stamp: Newest stamp received [s] (None if never).
        age: now − last_stamp [s] (inf if never).
        timeout: The input's timeout [s].
        live: age <= timeout.
    """

    name: str
    last_stamp: float | None
    age: float
    timeout: float
    live: bool


@dataclass
class _Event:
    key: tuple[float, int, str, int]     # (stamp, 0 prediction / 1 measurement, name, seq)
    name: str
    apply: Callable[[], tuple[UpdateResult, ...]]
    s_after: np.ndarray = field(default_factory=lambda: np.zeros(_N))
    P_after: np.ndarray = field(default_factory=lambda: np.zeros((_N, _N)))
    results: tuple[UpdateResult, ...] = ()


ResidualFn = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
"""``fn(state (5,)) -> (r (m,), H (m, 5))``: residual z − h(s) (angles wrapped) and Jacobian."""


# ----------------------------------------------------------------------------------------
# The filter
# ----------------------------------------------------------------------------------------

class LocalizationEkf:
    """EKF localisation with odometry prediction, gyro, landmark and map-fix updates.

    Attributes:
        config: Noise model and limits.
        floor: Floor whose landmark map is used.
        counters: Per input name, the accepted / gated / too-old counts.
        predictions: Number of predictions applied (re-filtered ones not counted twice).
    """

    def __init__(self, config: EkfConfig | None = None,
                 landmarks: Mapping[int, Mapping[int, tuple[float, float]]] | None = None,
                 pose: Pose2D | None = None, pose_covariance: np.ndarray | None = None,
                 stamp: float = 0.0, floor: int = 0, gyro_bias: float = 0.0,
                 gyro_bias_std: float = 0.01) -> None:
        """Create the filter.

        Args:
            config: Noise model (defaults if None).
            landmarks: Known landmark positions, ``{floor: {id: (x, y)}}`` [m] in the map
                frame of each floor.
            pose: Initial pose estimate [m, m, rad] (origin if None).
            pose_covariance: Its covariance, shape (3, 3), positive definite
                (default diag(1 m², 1 m², 0.1 rad²)).
            stamp: Time of the initial estimate [s]; older inputs are too old.
            floor: Initial floor.
            gyro_bias: Initial bias estimate [rad/s].
            gyro_bias_std: Its standard deviation [rad/s], > 0.

        Raises:
            InvalidInput: For non-finite values or an invalid covariance.
        """
        self.config = config or EkfConfig()
        self._maps: dict[int, dict[int, tuple[float, float]]] = {}
        for f, lms in (landmarks or {}).items():
            self._maps[int(f)] = {int(i): (finite_float(f"landmarks[{f}][{i}].x", p[0]),
                                           finite_float(f"landmarks[{f}][{i}].y", p[1]))
                                  for i, p in lms.items()}
        self.counters: dict[str, InputCounters] = {}
        self.predictions = 0
        self._last_stamp: dict[str, float] = {}
        self._seq = 0
        self._s = np.zeros(_N)
        self._P = np.zeros((_N, _N))
        self.floor = 0
        self._events: list[_Event] = []
        self._keys: list[tuple[float, int, str, int]] = []
        self._base_stamp = 0.0
        self._base_s = self._s
        self._base_P = self._P
        c = self.config
        self._r_gyro = c.gyro_noise_std ** 2 + c.gyro_timing_std ** 2
        self._r_lm = np.diag([c.landmark_range_std ** 2, c.landmark_bearing_std ** 2])
        self._gate = {m: (math.inf if c.gate_probability >= 1.0 else
                          chi2_ppf(c.gate_probability, m)) for m in (1, 2, 3)}
        self.reset(pose, pose_covariance, stamp, floor, gyro_bias, gyro_bias_std)

    # ------------------------------------------------------------------ state access
    @property
    def state(self) -> np.ndarray:
        """State [x, y, θ, b_g, ω], shape (5,) [m, m, rad, rad/s, rad/s] (a copy)."""
        return self._s.copy()

    @property
    def covariance(self) -> np.ndarray:
        """State covariance, shape (5, 5) (a copy)."""
        return self._P.copy()

    @property
    def pose(self) -> Pose2D:
        """Pose estimate [m, m, rad], θ wrapped to [-pi, pi)."""
        return Pose2D(float(self._s[0]), float(self._s[1]), wrap_angle(float(self._s[2])))

    @property
    def pose_covariance(self) -> np.ndarray:
        """Covariance of (x, y, θ), shape (3, 3) [m², m rad, rad²] (a copy)."""
        return self._P[:3, :3].copy()

    @property
    def gyro_bias(self) -> tuple[float, float]:
        """Bias estimate and its standard deviation [rad/s]."""
        return float(self._s[3]), math.sqrt(max(float(self._P[3, 3]), 0.0))

    @property
    def stamp(self) -> float:
        """Stamp of the newest event (or of the initial estimate) [s]."""
        return self._keys[-1][0] if self._keys else self._base_stamp

    def landmark_ids(self, floor: int | None = None) -> list[int]:
        """Known landmark ids of a floor (the current one if None)."""
        return sorted(self._maps.get(self.floor if floor is None else floor, {}))

    def reset(self, pose: Pose2D | None = None, pose_covariance: np.ndarray | None = None,
              stamp: float = 0.0, floor: int | None = None, gyro_bias: float | None = None,
              gyro_bias_std: float | None = None) -> None:
        """Re-initialise the estimate (e.g. after an elevator ride); clears the history.

        Args:
            pose: New pose [m, m, rad] (origin if None).
            pose_covariance: Its covariance (3, 3) (default diag(1, 1, 0.1)).
            stamp: Time of the new estimate [s].
            floor: New floor (unchanged if None).
            gyro_bias: Bias estimate [rad/s] (kept if None).
            gyro_bias_std: Its standard deviation [rad/s] (kept if None).

        Raises:
            InvalidInput: For non-finite values or an invalid covariance.
        """
        pose = pose or Pose2D()
        s = np.array([finite_float("pose.x", pose.x), finite_float("pose.y", pose.y),
                      finite_float("pose.theta", pose.theta),
                      self._s[3] if gyro_bias is None else finite_float("gyro_bias", gyro_bias), 0.0])
        Pp = np.diag([1.0, 1.0, 0.1]) if pose_covariance is None else \
            _covariance("pose_covariance", pose_covariance, 3)
        bstd = math.sqrt(self._P[3, 3]) if gyro_bias_std is None else \
            finite_float("gyro_bias_std", gyro_bias_std)
        if not bstd > 0.0:
            raise InvalidInput(f"gyro_bias_std={bstd!r} is invalid; valid: > 0")
        t = finite_float("stamp", stamp)
        P = np.zeros((_N, _N))
        P[:3, :3] = Pp
        P[3, 3] = bstd * bstd
        self._s, self._P = s, P
        if floor is not None:
            self.floor = int(floor)
        self._events.clear()
        self._keys.clear()
        self._base_stamp, self._base_s, self._base_P = t, s.copy(), P.copy()

    # ------------------------------------------------------------------ event machinery
    def _add(self, name: str, stamp: float, prio: int,
             apply: Callable[[], tuple[UpdateResult, ...]], dof: int,
             result_names: tuple[str, ...] | None = None) -> tuple[UpdateResult, ...]:
        """Insert an event at its time, re-filter what follows, trim the history.

        Args:
            name: Input name (liveness).
            stamp: Event time [s].
            prio: 0 for a prediction, 1 for a measurement (same-stamp order).
            apply: Applies the event to the current state and returns its results.
            dof: Measurement dimension (for a too-old result).
            result_names: Names of the results a too-old event reports (default: name).
        """
        self._last_stamp[name] = max(stamp, self._last_stamp.get(name, -math.inf))
        if stamp < self._base_stamp:
            res = tuple(UpdateResult(n, stamp, "too_old", math.nan, dof)
                        for n in (result_names or (name,)))
            self._count(res, +1)
            return res
        self._seq += 1
        key = (stamp, prio, name, self._seq)
        ev = _Event(key, name, apply)
        i = bisect.bisect_right(self._keys, key)
        n_after = len(self._keys) - i
        if n_after:
            prev = self._events[i - 1] if i > 0 else None
            self._s = (prev.s_after if prev else self._base_s).copy()
            self._P = (prev.P_after if prev else self._base_P).copy()
        self._keys.insert(i, key)
        self._events.insert(i, ev)
        for k in range(i, len(self._events)):
            e = self._events[k]
            old = e.results
            new = e.apply()
            if k > i:
                self._count(old, -1)
            self._count(new, +1)
            e.results = new
            e.s_after = self._s.copy()
            e.P_after = self._P.copy()
        if n_after:
            ev.results = tuple(UpdateResult(r.name, r.stamp, r.status, r.nis, r.dof, n_after)
                               for r in ev.results)
        self._trim()
        return ev.results

    def _count(self, results: tuple[UpdateResult, ...], sign: int) -> None:
        for r in results:
            if r.name == "odometry":
                self.predictions += sign
                continue
            c = self.counters.setdefault(r.name, InputCounters())
            if r.status == "accepted":
                c.accepted += sign
            elif r.status == "gated":
                c.gated += sign
            else:
                c.too_old += sign

    def _trim(self) -> None:
        horizon = self._keys[-1][0] - self.config.history_s
        n = 0
        while n < len(self._keys) - 1 and self._keys[n][0] < horizon:
            n += 1
        if n:
            last = self._events[n - 1]
            self._base_stamp, self._base_s, self._base_P = last.key[0], last.s_after, \
                last.P_after
            del self._events[:n]
            del self._keys[:n]

    def _kalman(self, name: str, stamp: float, r: np.ndarray, H: np.ndarray,
                R: np.ndarray) -> UpdateResult:
        """Gate and apply one linearised update (Joseph form)."""
        P = self._P
        PHt = P @ H.T
        S = H @ PHt + R
        m = r.shape[0]
        if m == 1:
            Sinv = np.array([[1.0 / S[0, 0]]])
        elif m == 2:
            a, b, c, d = S[0, 0], S[0, 1], S[1, 0], S[1, 1]
            det = a * d - b * c
            Sinv = np.array([[d, -b], [-c, a]]) / det
        else:
            Sinv = np.linalg.inv(S)
        nis = float(r @ Sinv @ r)
        if not nis <= self._gate_for(m):     # also rejects a NaN innovation
            return UpdateResult(name, stamp, "gated", nis, m)
        K = PHt @ Sinv
        self._s = self._s + K @ r
        A = _EYE - K @ H
        P = A @ P @ A.T + K @ R @ K.T
        self._P = 0.5 * (P + P.T)
        return UpdateResult(name, stamp, "accepted", nis, m)

    def _gate_for(self, m: int) -> float:
        if m not in self._gate:
            self._gate[m] = math.inf if self.config.gate_probability >= 1.0 else \
                chi2_ppf(self.config.gate_probability, m)
        return self._gate[m]

    # ------------------------------------------------------------------ prediction
    def predict(self, stamp: float, dt: float, delta_d: float, delta_theta: float,
                cov_u: np.ndarray) -> None:
        """Predict with odometry increments (Lecture 2.2, Odometrie; see module doc).

        Args:
            stamp: End of the odometry interval [s].
            dt: Its length [s], > 0.
            delta_d: Travel Δd of the axle centre [m].
            delta_theta: Heading change ΔΘ [rad].
            cov_u: Covariance of (Δd, ΔΘ), shape (2, 2), positive semi-definite.

        Raises:
            InvalidInput: For non-finite values or dt <= 0 (named); NotPositiveDefinite
                for an invalid cov_u. The state is unchanged.
        """
        t = finite_float("stamp", stamp)
        dt = finite_float("dt", dt)
        if dt <= 0.0:
            raise InvalidInput(f"dt={dt!r} is invalid; valid: > 0 s")
        dd = finite_float("delta_d", delta_d)
        dth = finite_float("delta_theta", delta_theta)
        Q = _covariance("cov_u", cov_u, 2, definite=False)
        self._add("odometry", t, 0, lambda: self._apply_predict(t, dt, dd, dth, Q), 0)

    def predict_odometry(self, step: object) -> bool:
        """Predict with an :class:`~rki_mobile.core.odometry.OdometryStep`.

        Steps without motion interval ("init", "reset") are skipped.

        Args:
            step: An OdometryStep (duck-typed: stamp, dt, delta_d, delta_theta, cov_u).

        Returns:
            True if a prediction was made.
        """
        if step.dt <= 0.0:  # type: ignore[attr-defined]
            return False
        self.predict(step.stamp, step.dt, step.delta_d,  # type: ignore[attr-defined]
                     step.delta_theta, step.cov_u)  # type: ignore[attr-defined]
        return True

    def _apply_predict(self, stamp: float, dt: float, dd: float, dth: float,
                       Q: np.ndarray) -> tuple[UpdateResult, ...]:
        s, P = self._s, self._P
        phi = s[2] + 0.5 * dth
        cp, sp = math.cos(phi), math.sin(phi)
        a, b = -dd * sp, dd * cp
        # F P Fᵀ by row/column operations: rows/cols 0, 1 += (a, b) x row/col 2; 4 dropped.
        P = P.copy()
        P[0, :] += a * P[2, :]
        P[1, :] += b * P[2, :]
        P[:, 0] += a * P[:, 2]
        P[:, 1] += b * P[:, 2]
        P[4, :] = 0.0
        P[:, 4] = 0.0
        G = np.array([[cp, -0.5 * dd * sp], [sp, 0.5 * dd * cp], [0.0, 1.0], [0.0, 0.0],
                      [0.0, 1.0 / dt]])
        P += G @ Q @ G.T
        P[3, 3] += self.config.gyro_bias_walk ** 2 * dt
        self._P = P
        self._s = np.array([s[0] + dd * cp, s[1] + dd * sp, wrap_angle(s[2] + dth), s[3],
                            dth / dt])
        return (UpdateResult("odometry", stamp, "accepted", math.nan, 0),)

    # ------------------------------------------------------------------ updates
    def update_gyro(self, stamp: float, yaw_rate: float) -> UpdateResult:
        """Gyro yaw-rate update z = ω + b_g (Lecture 2.2, Gyroskope, Sensorfusion).

        Args:
            stamp: Time of the reading [s].
            yaw_rate: Measured yaw rate [rad/s].

        Returns:
            Accepted, gated or too old, with the NIS.

        Raises:
            InvalidInput: For a non-finite stamp or yaw_rate (state unchanged).
        """
        t = finite_float("stamp", stamp)
        z = finite_float("yaw_rate", yaw_rate)
        H = np.array([[0.0, 0.0, 0.0, 1.0, 1.0]])
        R = np.array([[self._r_gyro]])

        def apply() -> tuple[UpdateResult, ...]:
            r = np.array([z - self._s[3] - self._s[4]])
            return (self._kalman("gyro", t, r, H, R),)
        return self._add("gyro", t, 1, apply, 1)[0]

    def update_landmarks(self, stamp: float, floor: int, ids: Sequence[int],
                         ranges: Sequence[float], bearings: Sequence[float],
                         range_std: float | None = None, bearing_std: float | None = None
                         ) -> tuple[UpdateResult, ...]:
        """Range/bearing fixes to known landmarks (Lecture 2.1, Positionsbestimmung).

        Each landmark is a separate 2-D update, gated on its own.

        Args:
            stamp: Time of the sample [s].
            floor: Floor the fixes belong to (must be the filter's floor).
            ids: Landmark ids, shape (K,).
            ranges: Measured ranges, shape (K,) [m], > 0.
            bearings: Measured bearings relative to the heading, shape (K,) [rad].
            range_std: Range noise [m] (config value if None).
            bearing_std: Bearing noise [rad] (config value if None).

        Returns:
            One result per landmark (empty for a sample without landmarks).

        Raises:
            InvalidInput: Non-finite values, mismatched lengths or another floor;
                UnknownName for an id not in the floor's map. State unchanged.
        """
        t = finite_float("stamp", stamp)
        if int(floor) != self.floor:
            raise InvalidInput(f"floor={floor!r} is not the filter's floor {self.floor}; "
                               "call reset() with the new floor after an elevator ride")
        ids_l = [int(i) for i in ids]
        rs = [finite_float(f"ranges[{k}]", v) for k, v in enumerate(ranges)]
        bs = [finite_float(f"bearings[{k}]", v) for k, v in enumerate(bearings)]
        if not len(ids_l) == len(rs) == len(bs):
            raise InvalidInput(f"ids, ranges, bearings have lengths {len(ids_l)}, {len(rs)}, "
                               f"{len(bs)}; valid: equal lengths")
        for k, r in enumerate(rs):
            if r <= 0.0:
                raise InvalidInput(f"ranges[{k}]={r!r} is invalid; valid: > 0 m")
        lm_map = self._maps.get(self.floor, {})
        for i in ids_l:
            if i not in lm_map:
                raise UnknownName(f"landmark id on floor {self.floor}", str(i),
                                  [str(k) for k in lm_map])
        R = self._r_lm
        if range_std is not None or bearing_std is not None:
            rstd = self.config.landmark_range_std if range_std is None else \
                finite_float("range_std", range_std)
            bstd = self.config.landmark_bearing_std if bearing_std is None else \
                finite_float("bearing_std", bearing_std)
            R = _covariance("landmark R", np.diag([rstd ** 2, bstd ** 2]), 2)
        pts = [lm_map[i] for i in ids_l]

        def apply() -> tuple[UpdateResult, ...]:
            out = []
            for (lx, ly), zr, zb in zip(pts, rs, bs):
                s = self._s
                dx, dy = lx - s[0], ly - s[1]
                q = dx * dx + dy * dy
                rho = math.sqrt(q)
                r = np.array([zr - rho, wrap_angle(zb - (math.atan2(dy, dx) - s[2]))])
                H = np.array([[-dx / rho, -dy / rho, 0.0, 0.0, 0.0],
                              [dy / q, -dx / q, -1.0, 0.0, 0.0]])
                out.append(self._kalman("landmark", t, r, H, R))
            return tuple(out)
        self._last_stamp["landmarks"] = max(t, self._last_stamp.get("landmarks", -math.inf))
        if not pts:
            return ()
        return self._add("landmarks", t, 1, apply, 2, ("landmark",) * len(pts))

    def update_pose_fix(self, stamp: float, pose: Pose2D, covariance: np.ndarray,
                        name: str = "pose_fix") -> UpdateResult:
        """Absolute pose fix, e.g. from matching a laser scan to the line map.

        Args:
            stamp: Time of the fix [s].
            pose: Measured pose in the map frame [m, m, rad].
            covariance: Its covariance, shape (3, 3), positive definite.
            name: Input name for counters and liveness.

        Returns:
            Accepted, gated or too old.

        Raises:
            InvalidInput / NotPositiveDefinite: For bad values (state unchanged).
        """
        z = (finite_float("pose.x", pose.x), finite_float("pose.y", pose.y),
             finite_float("pose.theta", pose.theta))
        H = np.zeros((3, _N))
        H[0, 0] = H[1, 1] = H[2, 2] = 1.0

        def residual(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            return np.array([z[0] - s[0], z[1] - s[1], wrap_angle(z[2] - s[2])]), H
        return self.update_custom(stamp, name, residual, covariance)

    def update_line(self, stamp: float, rho: float, alpha: float, map_rho: float,
                    map_alpha: float, covariance: np.ndarray, name: str = "line"
                    ) -> UpdateResult:
        """A map line measured in the robot frame (hook for line-map localisation).

        Lines are in Hesse normal form: points p with ``p · (cos α, sin α) = ρ``, ρ >= 0.
        The map line (ρ_m, α_m) seen from pose (x, y, θ) is
        ``α = α_m − θ``, ``ρ = ρ_m − (x cos α_m + y sin α_m)`` (flipped to ρ >= 0 by
        ρ → −ρ, α → α + π).

        Args:
            stamp: Time of the measurement [s].
            rho: Measured distance of the line from the robot [m], >= 0.
            alpha: Measured normal direction in the robot frame [rad].
            map_rho: Map line distance from the map origin [m], >= 0.
            map_alpha: Map line normal direction [rad].
            covariance: Covariance of (ρ, α), shape (2, 2), positive definite.
            name: Input name.

        Returns:
            Accepted, gated or too old.

        Raises:
            InvalidInput / NotPositiveDefinite: For bad values (state unchanged).
        """
        zr, za = finite_float("rho", rho), finite_float("alpha", alpha)
        mr, ma = finite_float("map_rho", map_rho), finite_float("map_alpha", map_alpha)
        if zr < 0.0 or mr < 0.0:
            raise InvalidInput(f"rho={zr!r}, map_rho={mr!r}; valid: >= 0 m (Hesse normal form)")
        cm, sm = math.cos(ma), math.sin(ma)

        def residual(s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            pr = mr - (s[0] * cm + s[1] * sm)
            pa = ma - s[2]
            sign = 1.0
            if pr < 0.0:
                pr, pa, sign = -pr, pa + math.pi, -1.0
            H = np.array([[-sign * cm, -sign * sm, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0, 0.0]])
            return np.array([zr - pr, wrap_angle(za - pa)]), H
        return self.update_custom(stamp, name, residual, covariance)

    def update_custom(self, stamp: float, name: str, residual: ResidualFn,
                      covariance: np.ndarray) -> UpdateResult:
        """Generic EKF update with a user measurement model.

        Args:
            stamp: Time of the measurement [s].
            name: Input name for counters and liveness.
            residual: ``fn(state) -> (z − h(state), H)``, shapes (m,) and (m, 5), angles
                wrapped; called at the state of the measurement's time (again on replay).
            covariance: Measurement covariance R, shape (m, m), positive definite.

        Returns:
            Accepted, gated or too old.

        Raises:
            InvalidInput / NotPositiveDefinite: For bad values (state unchanged).
        """
        t = finite_float("stamp", stamp)
        R0 = np.asarray(covariance, dtype=float)
        m = 1 if R0.ndim == 0 else R0.shape[0]
        R = _covariance("covariance", R0, m)
        r0, H0 = residual(self._s.copy())
        r0, H0 = np.asarray(r0, dtype=float).reshape(-1), np.asarray(H0, dtype=float)
        if r0.shape != (m,) or H0.shape != (m, _N) or not (np.all(np.isfinite(r0)) and
                                                            np.all(np.isfinite(H0))):
            raise InvalidInput(f"residual of {name!r} returned shapes {r0.shape}, {H0.shape}; "
                               f"valid: finite ({m},) and ({m}, {_N})")

        def apply() -> tuple[UpdateResult, ...]:
            r, H = residual(self._s.copy())
            return (self._kalman(name, t, np.asarray(r, dtype=float).reshape(-1),
                                 np.asarray(H, dtype=float), R),)
        return self._add(name, t, 1, apply, m)[0]

    # ------------------------------------------------------------------ liveness
    def input_status(self, now: float, names: Sequence[str] = ("odometry", "gyro", "landmarks")
                     ) -> dict[str, InputStatus]:
        """Liveness of the inputs at time ``now``.

        Args:
            now: Current time [s].
            names: Inputs expected to be present; inputs seen so far are always listed.

        Returns:
            {name: status}; an input never seen has age inf and is not live.
        """
        now = finite_float("now", now)
        out = {}
        for n in dict.fromkeys([*names, *self._last_stamp]):
            last = self._last_stamp.get(n)
            age = math.inf if last is None else now - last
            tmo = self.config.timeout(n)
            out[n] = InputStatus(n, last, age, tmo, age <= tmo)
        return out

    def silent_inputs(self, now: float, names: Sequence[str] = ("odometry", "gyro", "landmarks")
                      ) -> list[str]:
        """Names of expected inputs that are not live at ``now``."""
        return [n for n, st in self.input_status(now, names).items() if not st.live]
