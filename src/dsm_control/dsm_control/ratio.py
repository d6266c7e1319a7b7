"""Fuzzy-adaptive PID speed-ratio controller (Fig. 13) and the track speeds of eq. 12.

The PID acts on the look-ahead tracking error eps = -(e + L sin(alpha)) (set point 0: the
lateral offset predicted L metres ahead) and outputs the ratio increment
delta_i = G (kp eps + ki int(eps) + kd d(eps)/dt), G = 0.6 (the paper's output gain).
kp = kp0 + dKp, ki = ki0 + dKi, kd = kd0 + dKd, with dK from the textbook fuzzy tuning tables
(reference/PARAMETERS.md) whose inputs (error, error rate) are fed with (-e, -alpha): -e is the
PID error of the lateral offset and d(-e)/dt = -V sin(alpha), so -alpha plays the rate.
i = i0 + delta_i with i0 the segment's nominal ratio (eqs. 14-15).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

from dsm_control import tracking
from dsm_control.fuzzy import (
    ControlSurface,
    FuzzyInferenceSystem,
    Memo,
    RuleBase,
    seven_set_variable,
)
from dsm_control.fuzzy.partition import END_SHAPES, INNER_SHAPES
from dsm_control.validation import (
    above,
    check,
    check_bool,
    check_choice,
    check_int,
    from_mapping,
)

CONTROLLER_MODES = ("paper", "enhanced")

# the rules of the inputs checked at every control step, built once
_POSITIVE = above(0.0)
_ABOVE_MINUS_ONE = above(-1.0)

# Gain-tuning tables (reference/PARAMETERS.md): rows error NB..PB, columns error rate NB..PB.
DELTA_KP_TABLE: tuple[tuple[str, ...], ...] = (
    ("PB", "PB", "PM", "PM", "PS", "ZO", "ZO"),
    ("PB", "PB", "PM", "PS", "PS", "ZO", "NS"),
    ("PM", "PM", "PM", "PS", "ZO", "NS", "NS"),
    ("PM", "PM", "PS", "ZO", "NS", "NM", "NM"),
    ("PS", "PS", "ZO", "NS", "NS", "NM", "NM"),
    ("PS", "ZO", "NS", "NM", "NM", "NM", "NB"),
    ("ZO", "ZO", "NM", "NM", "NM", "NB", "NB"),
)
DELTA_KI_TABLE: tuple[tuple[str, ...], ...] = (
    ("NB", "NB", "NM", "NM", "NS", "ZO", "ZO"),
    ("NB", "NB", "NM", "NS", "NS", "ZO", "ZO"),
    ("NB", "NM", "NS", "NS", "ZO", "PS", "PS"),
    ("NM", "NM", "NS", "ZO", "PS", "PM", "PM"),
    ("NM", "NS", "ZO", "PS", "PS", "PM", "PB"),
    ("ZO", "ZO", "PS", "PS", "PM", "PB", "PB"),
    ("ZO", "ZO", "PS", "PM", "PM", "PB", "PB"),
)
DELTA_KD_TABLE: tuple[tuple[str, ...], ...] = (
    ("PS", "NS", "NB", "NB", "NB", "NM", "PS"),
    ("PS", "NS", "NB", "NM", "NM", "NS", "ZO"),
    ("ZO", "NS", "NM", "NM", "NS", "NS", "ZO"),
    ("ZO", "NS", "NS", "NS", "NS", "NS", "ZO"),
    ("ZO", "ZO", "ZO", "ZO", "ZO", "ZO", "ZO"),
    ("PB", "PS", "PS", "PS", "PS", "PS", "PB"),
    ("PB", "PM", "PM", "PM", "PS", "PS", "PB"),
)


@dataclasses.dataclass(frozen=True)
class RatioControllerParams:
    """Fuzzy-adaptive PID on delta_i (defaults and their reasoning in doc/control.md).

    e_range, alpha_range: fuzzy input universes [-r, r] (m, rad) mapped onto the tables'
    [-3, 3]. end_shape / inner_shape: set shapes of inputs and outputs ('zmf'/'trapmf',
    'trimf'/'gaussmf'). kp0 (1/m), ki0 (1/(m s)), kd0 (s/m): base gains. dkp_range,
    dki_range, dkd_range: half-widths of the dK output universes. output_gain: G.
    lookahead: L in eps, m. derivative_time_constant: first-order filter of d(eps)/dt, s.
    delta_i_limit: |delta_i| bound. min_turn_radius: tightest commanded turn, m; bounds i to
    [1/i_max, i_max], i_max = (Rmin + B/2) / (Rmin - B/2). track_gauge: B, m.
    max_track_speed: eq. 12 saturation, m/s. n_points, use_surface, surface_resolution: as
    for the speed controller. controller_mode: 'paper' (this fuzzy-adaptive PID, the
    reproduction) or 'enhanced' (``CurvatureFeedforwardRatioController``, whose gains are
    enhanced_lateral_gain k_e (1/m^2), enhanced_heading_gain k_a (1/m),
    enhanced_integral_gain k_i (1/(m^2 s)) and enhanced_integral_limit, the bound of
    k_i |int(e) dt| (1/m), enhanced_ratio_limit, the largest i (1/that the smallest):
    at large i the outer track can spin out under the riser's load, vehicle.md), and the
    drift estimate's filter time constant enhanced_drift_filter (s, 0: no drift term) and
    bound enhanced_drift_limit (rad).
    """

    e_range: float = 1.0
    alpha_range: float = 0.5
    end_shape: str = "zmf"
    inner_shape: str = "trimf"
    kp0: float = 0.8
    ki0: float = 0.04
    kd0: float = 0.05
    dkp_range: float = 0.2
    dki_range: float = 0.01
    dkd_range: float = 0.05
    output_gain: float = 0.6
    lookahead: float = 4.25
    derivative_time_constant: float = 1.0
    delta_i_limit: float = 0.5
    min_turn_radius: float = 4.0
    track_gauge: float = 4.0
    max_track_speed: float = 1.0
    n_points: int = 101
    use_surface: bool = True
    surface_resolution: int = 361
    controller_mode: str = "paper"
    enhanced_lateral_gain: float = 0.48
    enhanced_heading_gain: float = 1.2
    enhanced_integral_gain: float = 0.032
    enhanced_integral_limit: float = 0.2
    enhanced_ratio_limit: float = 2.5
    enhanced_drift_filter: float = 0.5
    enhanced_drift_limit: float = 0.07

    def __post_init__(self) -> None:
        check_choice("controller_mode", self.controller_mode, CONTROLLER_MODES)
        for name in ("enhanced_lateral_gain", "enhanced_heading_gain"):
            check(name, getattr(self, name), above(0.0))
        check("enhanced_ratio_limit", self.enhanced_ratio_limit, above(1.0))
        for name in ("enhanced_integral_gain", "enhanced_integral_limit",
                     "enhanced_drift_filter", "enhanced_drift_limit"):
            check(name, getattr(self, name), above(0.0, inclusive=True))
        for name in ("e_range", "alpha_range", "output_gain", "max_track_speed",
                     "delta_i_limit", "track_gauge", "dkp_range", "dki_range", "dkd_range"):
            check(name, getattr(self, name), above(0.0))
        for name in ("kp0", "ki0", "kd0", "lookahead", "derivative_time_constant"):
            check(name, getattr(self, name), above(0.0, inclusive=True))
        check("min_turn_radius", self.min_turn_radius, above(0.5 * self.track_gauge))
        check_choice("end_shape", self.end_shape, END_SHAPES)
        check_choice("inner_shape", self.inner_shape, INNER_SHAPES)
        check_int("n_points", self.n_points, 2)
        check_bool("use_surface", self.use_surface)
        check_int("surface_resolution", self.surface_resolution, 2)

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> RatioControllerParams:
        return from_mapping(cls, values)


def gain_tuning_system(params: RatioControllerParams) -> FuzzyInferenceSystem:
    """Mamdani system (error, error rate) -> (dKp, dKi, dKd) of the three tuning tables."""
    error = seven_set_variable("error", -params.e_range, params.e_range,
                               params.end_shape, params.inner_shape)
    rate = seven_set_variable("error_rate", -params.alpha_range, params.alpha_range,
                              params.end_shape, params.inner_shape)
    outputs = [seven_set_variable(name, -r, r, params.end_shape, params.inner_shape)
               for name, r in (("dKp", params.dkp_range), ("dKi", params.dki_range),
                               ("dKd", params.dkd_range))]
    rules = RuleBase.from_table(error, rate, outputs,
                                [DELTA_KP_TABLE, DELTA_KI_TABLE, DELTA_KD_TABLE])
    return FuzzyInferenceSystem([error, rate], outputs, rules, params.n_points)


def track_speeds(speed: float, ratio: float, max_track_speed: float) -> tuple[float, float]:
    """(V_l, V_r) = (2 V / (i + 1), 2 i V / (i + 1)) (eq. 12), both scaled down by one factor
    when either exceeds ``max_track_speed`` so that V_r / V_l stays i."""
    speed = check("speed", speed)
    ratio = check("ratio", ratio, _ABOVE_MINUS_ONE)
    limit = check("max_track_speed", max_track_speed, _POSITIVE)
    left = 2.0 * speed / (ratio + 1.0)
    right = ratio * left
    largest = max(abs(left), abs(right))
    if largest > limit:
        left, right = left * limit / largest, right * limit / largest
    return left, right


class FuzzyAdaptivePidRatioController:
    """delta_i by a PID whose gains are retuned every step by fuzzy rules on (e, alpha)."""

    def __init__(self, params: RatioControllerParams | None = None,
                 memo: Memo | None = None) -> None:
        """``memo``: a caching decorator for the control surface (ControlSurface)."""
        self.params = params or RatioControllerParams()
        self.system = gain_tuning_system(self.params)
        self.surface = (ControlSurface(self.system, self.params.surface_resolution, memo)
                        if self.params.use_surface else None)
        self.ratio_max = tracking.nominal_ratio(self.params.min_turn_radius,
                                                self.params.track_gauge)
        self.ratio_min = 1.0 / self.ratio_max
        self.reset()

    def reset(self) -> None:
        """Clear the integral, derivative filter and last error."""
        self.integral = 0.0
        self.derivative = 0.0
        self._last_error: float | None = None
        self.gains = (self.params.kp0, self.params.ki0, self.params.kd0)
        self.delta_i = 0.0

    def gain_increments(self, e: float, alpha: float) -> tuple[float, float, float]:
        """(dKp, dKi, dKd) for deviation ``e`` and heading deviation ``alpha``."""
        if self.surface is not None:
            dkp, dki, dkd = self.surface.evaluate(-e, -alpha)
        else:
            dkp, dki, dkd = (float(v) for v in self.system.evaluate((-e, -alpha)))
        return dkp, dki, dkd

    def update(self, e: float, alpha: float, dt: float, nominal_ratio: float = 1.0) -> float:
        """Speed ratio i = i0 + delta_i for the current errors, after a step of ``dt`` s."""
        e, alpha = check("e", e), check("alpha", alpha)
        dt = check("dt", dt, _POSITIVE)
        i0 = check("nominal_ratio", nominal_ratio, _POSITIVE)
        p = self.params
        error = -(e + p.lookahead * math.sin(alpha))
        dkp, dki, dkd = self.gain_increments(e, alpha)
        kp, ki, kd = max(p.kp0 + dkp, 0.0), max(p.ki0 + dki, 0.0), max(p.kd0 + dkd, 0.0)
        self.gains = (kp, ki, kd)
        if self._last_error is not None:
            raw_rate = (error - self._last_error) / dt
            self.derivative += dt / (p.derivative_time_constant + dt) * (raw_rate - self.derivative)
        self._last_error = error
        integral = self.integral + error * dt
        if ki > 0.0:
            bound = p.delta_i_limit / (p.output_gain * ki)
            integral = min(max(integral, -bound), bound)
        unclamped = p.output_gain * (kp * error + ki * integral + kd * self.derivative)
        delta_i = min(max(unclamped, -p.delta_i_limit), p.delta_i_limit)
        ratio = min(max(i0 + delta_i, self.ratio_min), self.ratio_max)
        saturated_high = ratio < i0 + unclamped
        saturated_low = ratio > i0 + unclamped
        if not ((saturated_high and error > 0.0) or (saturated_low and error < 0.0)):
            self.integral = integral
        self.delta_i = ratio - i0
        return ratio

    def track_speeds(self, speed: float, ratio: float) -> tuple[float, float]:
        """(V_l, V_r) of eq. 12 with this controller's track speed limit."""
        return track_speeds(speed, ratio, self.params.max_track_speed)


def ratio_for_yaw_rate(speed: float, yaw_rate: float, track_gauge: float) -> float:
    """Speed ratio i = V_r / V_l that turns at ``yaw_rate`` at ``speed`` without slip: with
    V_r - V_l = omega B and V_r + V_l = 2 V (eqs. 11-12), i = (V + omega B/2) / (V - omega B/2)."""
    half = 0.5 * yaw_rate * track_gauge
    return (speed + half) / (speed - half)


class CurvatureFeedforwardRatioController:
    """Enhanced mode: the path's curvature fed forward as the yaw rate V kappa, and a
    state-feedback correction on (e, alpha) with an integral of e for the yaw bias of
    unequal track slip; the yaw rate becomes the ratio by eqs. 11-12.

    omega = V (kappa - k_e e - k_a sin(alpha) - k_i int(e) dt), kappa = 1/R of the path a
    preview distance ahead (0 on lines), so that the vehicle, whose yaw rate lags its
    tracks, begins a change of curvature before it gets there. Linearised (de/dt = V alpha,
    d(alpha)/dt = omega - V kappa) the error obeys e''' + V k_a e'' + V^2 k_e e' +
    V^2 k_i e = 0: the defaults put its three poles at -0.2 1/s for V = 0.5 m/s, whatever
    the curvature, so a turn is tracked like a lane. The heading term is the course,
    sin(alpha) plus the filtered, bounded drift d = (de/dt)/V - sin(alpha): the skid of a
    tracked vehicle on soft soil (its sideslip beta, de/dt = V sin(alpha + beta)) swings
    with every change of yaw rate, and alpha alone does not see it.
    """

    def __init__(self, params: RatioControllerParams | None = None) -> None:
        self.params = params or RatioControllerParams(controller_mode="enhanced")
        self.ratio_max = min(self.params.enhanced_ratio_limit,
                             tracking.nominal_ratio(self.params.min_turn_radius,
                                                    self.params.track_gauge))
        self.ratio_min = 1.0 / self.ratio_max
        self.reset()

    def reset(self) -> None:
        """Clear the integral of e and the drift estimate."""
        self.integral = 0.0
        self.yaw_rate = 0.0
        self.drift = 0.0
        self._last_e = math.nan

    def update(self, e: float, alpha: float, dt: float, speed: float, radius: float) -> float:
        """Speed ratio for deviation ``e`` (m), heading deviation ``alpha`` (rad), step ``dt``
        (s), speed set point ``speed`` (m/s) and the signed radius (m, 0 on a line) of the
        path ahead (the tracker's ``radius_ahead``)."""
        e, alpha = check("e", e), check("alpha", alpha)
        dt = check("dt", dt, _POSITIVE)
        speed = check("speed", speed)
        radius = check("radius", radius)
        p = self.params
        curvature = 0.0 if radius == 0.0 else 1.0 / radius
        k_i = p.enhanced_integral_gain
        if k_i > 0.0:
            bound = p.enhanced_integral_limit / k_i
            self.integral = min(max(self.integral + e * dt, -bound), bound)
        course = math.sin(alpha) + self._drift_term(e, alpha, dt, speed)
        correction = (p.enhanced_lateral_gain * e + p.enhanced_heading_gain * course
                      + k_i * self.integral)
        self.yaw_rate = speed * (curvature - correction)
        if speed <= 0.0:
            return 1.0
        # the largest yaw rate with both tracks forward at the ratio bounds
        limit = speed * 2.0 / p.track_gauge * (self.ratio_max - 1.0) / (self.ratio_max + 1.0)
        omega = min(max(self.yaw_rate, -limit), limit)
        ratio = ratio_for_yaw_rate(speed, omega, p.track_gauge)
        return min(max(ratio, self.ratio_min), self.ratio_max)

    def _drift_term(self, e: float, alpha: float, dt: float, speed: float) -> float:
        """The skid's share of the course, sin(alpha + beta) - sin(alpha), bounded: the rate
        of e over the speed less sin(alpha) (de/dt = V sin(alpha + beta), beta the
        sideslip), through a first-order filter; 0 with no filter time constant."""
        p = self.params
        if p.enhanced_drift_filter <= 0.0:
            return 0.0
        if speed > 0.0 and not math.isnan(self._last_e):
            measured = (e - self._last_e) / (dt * speed) - math.sin(alpha)
            self.drift += (measured - self.drift) * dt / (p.enhanced_drift_filter + dt)
        self._last_e = e
        return min(max(self.drift, -p.enhanced_drift_limit), p.enhanced_drift_limit)

    def track_speeds(self, speed: float, ratio: float) -> tuple[float, float]:
        """(V_l, V_r) of eq. 12 with this controller's track speed limit."""
        return track_speeds(speed, ratio, self.params.max_track_speed)
