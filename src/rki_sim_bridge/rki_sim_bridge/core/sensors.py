"""Sensor models of the mobile robot (Lecture 2.2, Sensoren).

Each model is a small class holding its configuration dataclass and its own
``numpy.random.Generator``; geometry comes in as segment arrays of shape
(S, 4) ``[x0, y0, x1, y1]`` [m]. Range outputs follow REP 117: ``+inf`` no
return within the maximum range, ``-inf`` a return closer than the minimum
range, ``NaN`` an invalid measurement (dropout).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InvalidConfig

__all__ = [
    "EncoderConfig", "GyroConfig", "LaserConfig", "SonarConfig", "BumperConfig",
    "LandmarkConfig", "EncoderModel", "GyroModel", "LaserModel", "SonarModel",
    "LandmarkModel", "cast_rays", "cone_nearest",
]


def _require(cond: bool, owner: str, name: str, value: object, valid: str) -> None:
    if not cond:
        raise InvalidConfig(f"{owner}.{name}={value!r} is invalid; valid: {valid}")


def _finite(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _rate_ok(owner: str, rate: float) -> None:
    _require(_finite(rate) and rate >= 0.0, owner, "rate_hz", rate, "finite and >= 0 (0 = only "
             "on demand)")


# ----------------------------------------------------------------------------------------
# Configurations
# ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class EncoderConfig:
    """Incremental wheel encoders (Lecture 2.2, Odometrie).

    Attributes:
        rate_hz: Sample rate [Hz] (0 = only on demand).
        ticks_per_rev: Counts per wheel revolution after quadrature decoding [-].
    """

    rate_hz: float = 50.0
    ticks_per_rev: int = 4096

    def __post_init__(self) -> None:
        _rate_ok("EncoderConfig", self.rate_hz)
        _require(isinstance(self.ticks_per_rev, int) and self.ticks_per_rev > 0, "EncoderConfig",
                 "ticks_per_rev", self.ticks_per_rev, "integer > 0")


@dataclass(frozen=True)
class GyroConfig:
    """Yaw-rate gyroscope (Lecture 2.2, Gyroskope).

    Measurement model: ``omega_meas = (1 + scale_error) omega + b(t) + n``, with white
    noise ``n ~ N(0, noise_std^2)`` per sample and a bias that starts at
    ``bias + N(0, bias_std^2)`` and performs a random walk,
    ``b(t + dt) = b(t) + bias_walk sqrt(dt) N(0, 1)``.

    Attributes:
        rate_hz: Sample rate [Hz].
        noise_std: White-noise standard deviation per sample [rad/s].
        bias: Mean initial bias [rad/s].
        bias_std: Standard deviation of the random initial bias [rad/s].
        bias_walk: Bias random-walk intensity [rad/s/sqrt(s)].
        scale_error: Relative scale-factor error [-].
    """

    rate_hz: float = 50.0
    noise_std: float = 0.002
    bias: float = 0.0
    bias_std: float = 0.001
    bias_walk: float = 1e-4
    scale_error: float = 0.0

    def __post_init__(self) -> None:
        _rate_ok("GyroConfig", self.rate_hz)
        for name in ("noise_std", "bias_std", "bias_walk"):
            v = getattr(self, name)
            _require(_finite(v) and v >= 0.0, "GyroConfig", name, v, "finite and >= 0")
        for name in ("bias", "scale_error"):
            v = getattr(self, name)
            _require(_finite(v), "GyroConfig", name, v, "finite")


@dataclass(frozen=True)
class LaserConfig:
    """2-D laser scanner (Lecture 2.2, Laser-Scanner: d = t c / 2, sweep 0..180 deg).

    Beam i points at ``angle_min + i (angle_max - angle_min) / (num_beams - 1)`` relative
    to the scanner heading. Glass is invisible to it.

    Attributes:
        rate_hz: Scan rate [Hz].
        angle_min: First beam angle relative to the scanner heading [rad].
        angle_max: Last beam angle [rad].
        num_beams: Number of beams [-].
        range_min: Minimum measurable range [m]; closer returns give -inf.
        range_max: Maximum range [m]; no return within it gives +inf.
        noise_std: Gaussian range noise [m].
        dropout_prob: Probability that a beam is invalid (NaN) [-].
        mount_x: Scanner position ahead of the robot centre [m].
        mount_y: Scanner position left of the robot centre [m].
        mount_yaw: Scanner heading relative to the robot heading [rad].
    """

    rate_hz: float = 10.0
    angle_min: float = -math.pi / 2.0
    angle_max: float = math.pi / 2.0
    num_beams: int = 181
    range_min: float = 0.05
    range_max: float = 20.0
    noise_std: float = 0.01
    dropout_prob: float = 0.0
    mount_x: float = 0.0
    mount_y: float = 0.0
    mount_yaw: float = 0.0

    def __post_init__(self) -> None:
        _rate_ok("LaserConfig", self.rate_hz)
        _require(isinstance(self.num_beams, int) and self.num_beams >= 1, "LaserConfig",
                 "num_beams", self.num_beams, "integer >= 1")
        for name in ("angle_min", "angle_max", "mount_x", "mount_y", "mount_yaw"):
            _require(_finite(getattr(self, name)), "LaserConfig", name, getattr(self, name),
                     "finite")
        _require(self.angle_max >= self.angle_min and self.angle_max - self.angle_min
                 <= 2.0 * math.pi, "LaserConfig", "angle_max", self.angle_max,
                 "angle_min <= angle_max <= angle_min + 2 pi")
        _require(_finite(self.range_min) and self.range_min >= 0.0, "LaserConfig", "range_min",
                 self.range_min, ">= 0")
        _require(_finite(self.range_max) and self.range_max > self.range_min, "LaserConfig",
                 "range_max", self.range_max, "finite and > range_min")
        _require(_finite(self.noise_std) and self.noise_std >= 0.0, "LaserConfig", "noise_std",
                 self.noise_std, ">= 0")
        _require(_finite(self.dropout_prob) and 0.0 <= self.dropout_prob <= 1.0, "LaserConfig",
                 "dropout_prob", self.dropout_prob, "0..1")

    @property
    def angle_increment(self) -> float:
        """Angle between beams [rad]."""
        return 0.0 if self.num_beams == 1 else \
            (self.angle_max - self.angle_min) / (self.num_beams - 1)


@dataclass(frozen=True)
class SonarConfig:
    """Ring of ultrasonic range sensors (Lecture 2.2, Ultraschall: d = v_c t / 2).

    Sensor k sits on a circle of radius ``ring_radius`` at bearing
    ``first_bearing + 2 pi k / num_sensors`` and looks radially outward. Each returns the
    nearest echo inside its cone of full opening ``cone_angle``. With ``specular`` set,
    a surface whose nearest point in the cone is seen at an incidence angle (between
    the ray and the surface normal) above ``max_incidence`` reflects the sound away
    and gives no echo (the lecture's deflection problem). Glass echoes.

    Attributes:
        rate_hz: Ring sample rate [Hz] (all sensors at once).
        num_sensors: Number of sensors [-].
        first_bearing: Bearing of sensor 0 relative to the heading [rad].
        ring_radius: Distance of the transducers from the robot centre [m].
        cone_angle: Full opening angle of the beam cone [rad], < pi.
        range_min: Minimum range [m]; closer echoes give -inf.
        range_max: Maximum range [m]; no echo within it gives +inf.
        noise_std: Gaussian range noise [m].
        dropout_prob: Probability that a reading is invalid (NaN) [-].
        specular: Enable the specular-reflection failure.
        max_incidence: Incidence angle beyond which no echo returns [rad].
    """

    rate_hz: float = 10.0
    num_sensors: int = 16
    first_bearing: float = 0.0
    ring_radius: float = 0.25
    cone_angle: float = math.radians(25.0)
    range_min: float = 0.05
    range_max: float = 5.0
    noise_std: float = 0.01
    dropout_prob: float = 0.0
    specular: bool = False
    max_incidence: float = math.radians(40.0)

    def __post_init__(self) -> None:
        _rate_ok("SonarConfig", self.rate_hz)
        _require(isinstance(self.num_sensors, int) and self.num_sensors >= 1, "SonarConfig",
                 "num_sensors", self.num_sensors, "integer >= 1")
        _require(_finite(self.cone_angle) and 0.0 < self.cone_angle < math.pi, "SonarConfig",
                 "cone_angle", self.cone_angle, "0 < cone_angle < pi")
        _require(_finite(self.ring_radius) and self.ring_radius >= 0.0, "SonarConfig",
                 "ring_radius", self.ring_radius, ">= 0")
        _require(_finite(self.first_bearing), "SonarConfig", "first_bearing",
                 self.first_bearing, "finite")
        _require(_finite(self.range_min) and self.range_min >= 0.0, "SonarConfig", "range_min",
                 self.range_min, ">= 0")
        _require(_finite(self.range_max) and self.range_max > self.range_min, "SonarConfig",
                 "range_max", self.range_max, "finite and > range_min")
        _require(_finite(self.noise_std) and self.noise_std >= 0.0, "SonarConfig", "noise_std",
                 self.noise_std, ">= 0")
        _require(_finite(self.dropout_prob) and 0.0 <= self.dropout_prob <= 1.0, "SonarConfig",
                 "dropout_prob", self.dropout_prob, "0..1")
        _require(_finite(self.max_incidence) and 0.0 <= self.max_incidence <= math.pi / 2,
                 "SonarConfig", "max_incidence", self.max_incidence, "0..pi/2")

    def bearings(self) -> np.ndarray:
        """Sensor bearings relative to the heading, shape (num_sensors,) [rad]."""
        return self.first_bearing + 2.0 * math.pi * np.arange(self.num_sensors) / self.num_sensors


@dataclass(frozen=True)
class BumperConfig:
    """Bumper belt (Lecture 2.2, Kraftsensoren und Taster).

    Attributes:
        rate_hz: Sample rate [Hz]; each sample reports every contact since the last one.
        num_sectors: Number of switch sectors around the belt [-].
        contact_tolerance: Gap below which a segment counts as touching [m].
    """

    rate_hz: float = 50.0
    num_sectors: int = 8
    contact_tolerance: float = 0.002

    def __post_init__(self) -> None:
        _rate_ok("BumperConfig", self.rate_hz)
        _require(isinstance(self.num_sectors, int) and self.num_sectors >= 1, "BumperConfig",
                 "num_sectors", self.num_sectors, "integer >= 1")
        _require(_finite(self.contact_tolerance) and 0.0 <= self.contact_tolerance <= 0.1,
                 "BumperConfig", "contact_tolerance", self.contact_tolerance, "0..0.1 m")


@dataclass(frozen=True)
class LandmarkConfig:
    """Detector of artificial landmarks (Lecture 2.1, Positionsbestimmung).

    Attributes:
        rate_hz: Sample rate [Hz].
        max_range: Landmarks farther than this are not seen [m].
        fov: Full field of view centred on the heading [rad] (2 pi = all around).
        range_std: Gaussian range noise [m].
        bearing_std: Gaussian bearing noise [rad].
        detection_prob: Probability that a visible landmark is reported [-].
        line_of_sight: Require that no opaque segment blocks the view (glass is transparent).
    """

    rate_hz: float = 5.0
    max_range: float = 8.0
    fov: float = 2.0 * math.pi
    range_std: float = 0.02
    bearing_std: float = math.radians(1.0)
    detection_prob: float = 1.0
    line_of_sight: bool = True

    def __post_init__(self) -> None:
        _rate_ok("LandmarkConfig", self.rate_hz)
        _require(_finite(self.max_range) and self.max_range > 0.0, "LandmarkConfig",
                 "max_range", self.max_range, "> 0")
        _require(_finite(self.fov) and 0.0 < self.fov <= 2.0 * math.pi, "LandmarkConfig", "fov",
                 self.fov, "0 < fov <= 2 pi")
        for name in ("range_std", "bearing_std"):
            v = getattr(self, name)
            _require(_finite(v) and v >= 0.0, "LandmarkConfig", name, v, ">= 0")
        _require(_finite(self.detection_prob) and 0.0 <= self.detection_prob <= 1.0,
                 "LandmarkConfig", "detection_prob", self.detection_prob, "0..1")


# ----------------------------------------------------------------------------------------
# Geometry kernels (vectorised)
# ----------------------------------------------------------------------------------------

def cast_rays(ox: float, oy: float, dirs: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance along each ray to the first segment it crosses (all rays x all segments).

    Solves ``o + t d = a + u e`` for every ray/segment pair with 2-D cross products:
    ``t = (w x e) / (d x e)``, ``u = (w x d) / (d x e)`` with ``w = a - o``; a hit needs
    ``t > 0`` and ``0 <= u <= 1``.

    Args:
        ox: Ray origin x [m].
        oy: Ray origin y [m].
        dirs: Ray directions, shape (B, 2); t is measured in units of |d|.
        segments: Segments, shape (S, 4) [m].

    Returns:
        Smallest t per ray, shape (B,); +inf where a ray hits nothing.
    """
    if segments.shape[0] == 0:
        return np.full(dirs.shape[0], np.inf)
    ax = segments[:, 0] - ox
    ay = segments[:, 1] - oy
    ex = segments[:, 2] - segments[:, 0]
    ey = segments[:, 3] - segments[:, 1]
    dx = dirs[:, 0:1]
    dy = dirs[:, 1:2]
    den = dx * ey - dy * ex                      # (B, S)  d x e
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / den
        t = (ax * ey - ay * ex) * inv            # (w x e) / (d x e)
        u = (ax * dy - ay * dx) * inv            # (w x d) / (d x e)
    t[~((t > 0.0) & (u >= 0.0) & (u <= 1.0))] = np.inf
    return t.min(axis=1)


def cone_nearest(ox: np.ndarray, oy: np.ndarray, heading: np.ndarray, half_angle: float,
                 segments: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest point of any segment inside each sensor's cone, in closed form.

    For sensor k with origin o and unit boundary directions r (right, heading - alpha)
    and l (left, heading + alpha), the cone is ``{x : r x (x - o) >= 0, (x - o) x l >= 0}``
    (convex for alpha < 90 deg). On segment ``x(u) = a + u e`` both constraints are linear
    in u, so the part inside the cone is an interval [u0, u1]; the nearest point of that
    interval to o is the orthogonal foot clamped to it. The incidence angle at that point
    is the angle between ``x - o`` and the segment normal; it is the smallest incidence
    over the visible part of the segment.

    Args:
        ox: Sensor origins x, shape (K,) [m].
        oy: Sensor origins y, shape (K,) [m].
        heading: Sensor axis directions, shape (K,) [rad].
        half_angle: Half opening angle alpha of the cone [rad], < pi/2.
        segments: Segments, shape (S, 4) [m].

    Returns:
        (dist, cos_incidence): shape (K, S) each; dist is +inf where the segment does not
        enter the cone; cos_incidence is |cos| of the incidence angle at the nearest point.
    """
    k = ox.shape[0]
    if segments.shape[0] == 0:
        return np.full((k, 0), np.inf), np.ones((k, 0))
    ex = segments[:, 2] - segments[:, 0]
    ey = segments[:, 3] - segments[:, 1]
    wx = segments[None, :, 0] - ox[:, None]      # (K, S) a - o
    wy = segments[None, :, 1] - oy[:, None]
    rx = np.cos(heading - half_angle)[:, None]
    ry = np.sin(heading - half_angle)[:, None]
    lx = np.cos(heading + half_angle)[:, None]
    ly = np.sin(heading + half_angle)[:, None]
    lo = np.zeros(wx.shape)
    hi = np.ones(wx.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        for a, b in ((rx * wy - ry * wx, rx * ey - ry * ex),    # r x (w + u e) >= 0
                     (wx * ly - wy * lx, ex * ly - ey * lx)):   # (w + u e) x l >= 0
            root = -a / b
            lo = np.where(b > 0.0, np.maximum(lo, root), lo)
            hi = np.where(b < 0.0, np.minimum(hi, root), hi)
            hi = np.where((b == 0.0) & (a < 0.0), -1.0, hi)
        len2 = ex * ex + ey * ey
        foot = -(wx * ex + wy * ey) / len2
        u = np.minimum(np.maximum(foot, lo), hi)
        px = wx + u * ex
        py = wy + u * ey
        dist = np.sqrt(px * px + py * py)
        cos_inc = np.abs(px * ey - py * ex) / (dist * np.sqrt(len2))
    dist = np.where(lo <= hi, dist, np.inf)
    return dist, np.where(np.isfinite(cos_inc), cos_inc, 1.0)


def _prune(ox: float, oy: float, reach: float, segments: np.ndarray) -> np.ndarray:
    """Segments whose bounding box comes within ``reach`` of (ox, oy) (cheap broad phase)."""
    if segments.shape[0] == 0:
        return segments
    xmin = np.minimum(segments[:, 0], segments[:, 2])
    xmax = np.maximum(segments[:, 0], segments[:, 2])
    ymin = np.minimum(segments[:, 1], segments[:, 3])
    ymax = np.maximum(segments[:, 1], segments[:, 3])
    keep = (xmin <= ox + reach) & (xmax >= ox - reach) & (ymin <= oy + reach) & \
        (ymax >= oy - reach)
    return segments[keep]


# ----------------------------------------------------------------------------------------
# Models
# ----------------------------------------------------------------------------------------

class EncoderModel:
    """Quantising incremental encoders on both wheels (Lecture 2.2, Odometrie)."""

    def __init__(self, cfg: EncoderConfig) -> None:
        """Create the model.

        Args:
            cfg: Encoder configuration.
        """
        self.cfg = cfg
        self._last: tuple[float, int, int] | None = None

    def ticks(self, angle: float) -> int:
        """Counter value for a wheel angle [rad] (floor to whole ticks)."""
        return int(math.floor(angle * self.cfg.ticks_per_rev / (2.0 * math.pi) + 1e-9))

    def measure(self, t: float, angle_left: float, angle_right: float
                ) -> tuple[int, int, float, float, float, float]:
        """Quantised wheel angles and rates from the tick difference to the last sample.

        Args:
            t: Sample time [s].
            angle_left: True left wheel angle [rad].
            angle_right: True right wheel angle [rad].

        Returns:
            (ticks_left, ticks_right, angle_left, angle_right, rate_left, rate_right)
            with angles quantised to ticks [rad] and rates [rad/s] (0 at the first sample).
        """
        tl, tr = self.ticks(angle_left), self.ticks(angle_right)
        q = 2.0 * math.pi / self.cfg.ticks_per_rev
        rl = rr = 0.0
        if self._last is not None and t > self._last[0]:
            dt = t - self._last[0]
            rl = (tl - self._last[1]) * q / dt
            rr = (tr - self._last[2]) * q / dt
        self._last = (t, tl, tr)
        return tl, tr, tl * q, tr * q, rl, rr


class GyroModel:
    """Yaw-rate gyro with bias, bias random walk and white noise (Lecture 2.2, Gyroskope)."""

    def __init__(self, cfg: GyroConfig, rng: np.random.Generator) -> None:
        """Create the model; draws the initial bias.

        Args:
            cfg: Gyro configuration.
            rng: Random generator owned by this model.
        """
        self.cfg = cfg
        self.rng = rng
        self.bias = cfg.bias + (cfg.bias_std * float(rng.standard_normal())
                                if cfg.bias_std > 0.0 else 0.0)
        self._t_last: float | None = None

    def measure(self, t: float, omega: float) -> float:
        """One yaw-rate reading.

        Args:
            t: Sample time [s]; the bias walks over the time since the previous sample.
            omega: True yaw rate [rad/s].

        Returns:
            Measured yaw rate [rad/s].
        """
        c = self.cfg
        if self._t_last is not None and t > self._t_last and c.bias_walk > 0.0:
            self.bias += c.bias_walk * math.sqrt(t - self._t_last) * float(
                self.rng.standard_normal())
        self._t_last = t
        noise = c.noise_std * float(self.rng.standard_normal()) if c.noise_std > 0.0 else 0.0
        return (1.0 + c.scale_error) * omega + self.bias + noise


class LaserModel:
    """Vectorised 2-D laser scanner (Lecture 2.2, Laser-Scanner)."""

    def __init__(self, cfg: LaserConfig, rng: np.random.Generator) -> None:
        """Create the model.

        Args:
            cfg: Laser configuration.
            rng: Random generator owned by this model.
        """
        self.cfg = cfg
        self.rng = rng
        self.beam_angles = cfg.angle_min + cfg.angle_increment * np.arange(cfg.num_beams)

    def true_ranges(self, x: float, y: float, theta: float, opaque: np.ndarray) -> np.ndarray:
        """Noise-free ranges to the nearest opaque segment per beam.

        Args:
            x: Robot x [m].
            y: Robot y [m].
            theta: Robot heading [rad].
            opaque: Laser-visible segments, shape (S, 4) [m].

        Returns:
            Ranges, shape (num_beams,) [m]; +inf where nothing is hit within range_max.
        """
        c = self.cfg
        ct, st = math.cos(theta), math.sin(theta)
        ox = x + ct * c.mount_x - st * c.mount_y
        oy = y + st * c.mount_x + ct * c.mount_y
        segs = _prune(ox, oy, c.range_max, opaque)
        ang = theta + c.mount_yaw + self.beam_angles
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        r = cast_rays(ox, oy, dirs, segs)
        r[r > c.range_max] = np.inf
        return r

    def measure(self, x: float, y: float, theta: float, opaque: np.ndarray) -> np.ndarray:
        """One scan with noise and dropouts, REP 117 encoded.

        Args:
            x: Robot x [m].
            y: Robot y [m].
            theta: Robot heading [rad].
            opaque: Laser-visible segments, shape (S, 4) [m].

        Returns:
            Ranges, shape (num_beams,) [m]: +inf no return, -inf too close, NaN dropout.
        """
        return _noisy_rep117(self.true_ranges(x, y, theta, opaque), self.cfg, self.rng)


def _noisy_rep117(r: np.ndarray, c: LaserConfig | SonarConfig, rng: np.random.Generator) -> np.ndarray:
    """True ranges plus Gaussian noise, REP 117 encoded (+inf beyond range_max, -inf below range_min),
    then NaN dropouts; the laser and the sonar share this (noise drawn first, then the dropouts)."""
    if c.noise_std > 0.0:
        r = r + c.noise_std * rng.standard_normal(r.shape[0])
    r[r > c.range_max] = np.inf
    r[r < c.range_min] = -np.inf
    if c.dropout_prob > 0.0:
        r[rng.random(r.shape[0]) < c.dropout_prob] = np.nan
    return r


class SonarModel:
    """Sonar ring with the analytic nearest echo per cone (Lecture 2.2, Ultraschall)."""

    def __init__(self, cfg: SonarConfig, rng: np.random.Generator) -> None:
        """Create the model.

        Args:
            cfg: Sonar configuration.
            rng: Random generator owned by this model.
        """
        self.cfg = cfg
        self.rng = rng
        self.bearings = cfg.bearings()
        self._cos_max_inc = math.cos(cfg.max_incidence)

    def true_ranges(self, x: float, y: float, theta: float, segments: np.ndarray) -> np.ndarray:
        """Noise-free nearest echo per sensor.

        Args:
            x: Robot x [m].
            y: Robot y [m].
            theta: Robot heading [rad].
            segments: Sonar-visible segments (glass included), shape (S, 4) [m].

        Returns:
            Ranges from each transducer, shape (num_sensors,) [m]; +inf if no echo
            within range_max.
        """
        c = self.cfg
        segs = _prune(x, y, c.range_max + c.ring_radius, segments)
        head = theta + self.bearings
        ox = x + c.ring_radius * np.cos(head)
        oy = y + c.ring_radius * np.sin(head)
        dist, cos_inc = cone_nearest(ox, oy, head, 0.5 * c.cone_angle, segs)
        if c.specular:
            dist = np.where(cos_inc >= self._cos_max_inc - 1e-12, dist, np.inf)
        r = dist.min(axis=1) if dist.shape[1] else np.full(c.num_sensors, np.inf)
        r[r > c.range_max] = np.inf
        return r

    def measure(self, x: float, y: float, theta: float, segments: np.ndarray) -> np.ndarray:
        """One ring reading with noise and dropouts, REP 117 encoded.

        Args:
            x: Robot x [m].
            y: Robot y [m].
            theta: Robot heading [rad].
            segments: Sonar-visible segments, shape (S, 4) [m].

        Returns:
            Ranges, shape (num_sensors,) [m]: +inf no echo, -inf too close, NaN dropout.
        """
        return _noisy_rep117(self.true_ranges(x, y, theta, segments), self.cfg, self.rng)


class LandmarkModel:
    """Range/bearing fixes to artificial landmarks (Lecture 2.1, Positionsbestimmung)."""

    def __init__(self, cfg: LandmarkConfig, rng: np.random.Generator) -> None:
        """Create the model.

        Args:
            cfg: Landmark detector configuration.
            rng: Random generator owned by this model.
        """
        self.cfg = cfg
        self.rng = rng

    def measure(self, x: float, y: float, theta: float, ids: np.ndarray, positions: np.ndarray,
                opaque: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Landmarks within range, field of view and line of sight, with noise.

        Args:
            x: Robot x [m].
            y: Robot y [m].
            theta: Robot heading [rad].
            ids: Landmark ids of the current floor, shape (L,).
            positions: Their positions, shape (L, 2) [m].
            opaque: Segments that block the view, shape (S, 4) [m].

        Returns:
            (ids, ranges [m], bearings [rad] relative to the heading, in (-pi, pi]), each
            of shape (K,) for the K landmarks reported.
        """
        c = self.cfg
        if ids.shape[0] == 0:
            return ids[:0], np.zeros(0), np.zeros(0)
        dx = positions[:, 0] - x
        dy = positions[:, 1] - y
        rng_true = np.hypot(dx, dy)
        rel = np.arctan2(dy, dx) - theta
        bearing = np.arctan2(np.sin(rel), np.cos(rel))
        vis = (rng_true <= c.max_range) & (rng_true > 1e-9) & (np.abs(bearing) <= 0.5 * c.fov)
        if c.line_of_sight and np.any(vis):
            idx = np.flatnonzero(vis)
            segs = _prune(x, y, c.max_range, opaque)
            t = cast_rays(x, y, np.stack([dx[idx], dy[idx]], axis=1), segs)
            # A landmark mounted on a wall is seen if nothing blocks it more than 2 cm before.
            blocked = t < 1.0 - 0.02 / rng_true[idx]
            vis[idx[blocked]] = False
        if c.detection_prob < 1.0:
            vis &= self.rng.random(vis.shape[0]) < c.detection_prob
        k = np.flatnonzero(vis)
        r = rng_true[k] + (c.range_std * self.rng.standard_normal(k.size)
                           if c.range_std > 0 else 0.0)
        b = bearing[k] + (c.bearing_std * self.rng.standard_normal(k.size)
                          if c.bearing_std > 0 else 0.0)
        b = np.arctan2(np.sin(b), np.cos(b))
        return ids[k], r, b
