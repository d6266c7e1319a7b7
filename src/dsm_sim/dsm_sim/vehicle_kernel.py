"""The tracked vehicle's step, compiled: ``step_kernel`` runs the whole step of
``TrackedVehicle`` in one call, with the element loops of the vertical equilibrium (eq. 1,
Newton with backtracking on the convex potential), the soil memory and its renewal, the
shear displacements and forces (eqs. 2-5) and the compaction resistance. The numpy code
in ``vehicle.py``, ``sediment.py``, ``track.py`` and ``hydrodynamics.py`` is the reference
they are tested against; the formulas and the order of the steps are the same. Only
``step_kernel`` and ``advance_kernel`` are called from Python; the helpers are compiled
without a CPython wrapper (``no_cpython_wrapper``), which shortens the first compile."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

CONVERGED, NOT_CONVERGED, SINGULAR = 0, 1, 2


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _pressure(s: float, z_max: float, z_low: float, slope: float, modulus: float,
              n: float) -> float:
    """memory_pressure of one element (eq. 1 with the unloading branch)."""
    if s >= z_max:
        return modulus * max(s, 0.0) ** n
    return max(s - z_low, 0.0) * slope


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _residual(q: np.ndarray, z_max: np.ndarray, z_low: np.ndarray, slope: np.ndarray,
              modulus: float, n: float, sink_map: np.ndarray, area: float,
              target: np.ndarray, sinkage: np.ndarray, pressure: np.ndarray
              ) -> tuple[float, float, float]:
    """Force / moment residual at q; leaves the elements' sinkage and pressure."""
    f0 = f1 = f2 = 0.0
    for i in range(sinkage.shape[0]):
        s = sink_map[i, 0] * q[0] + sink_map[i, 1] * q[1] + sink_map[i, 2] * q[2]
        p = _pressure(s, z_max[i], z_low[i], slope[i], modulus, n)
        sinkage[i] = s
        pressure[i] = p
        f0 += p
        f1 += p * -sink_map[i, 2]  # y_i
        f2 += p * sink_map[i, 1]   # x_i
    return area * f0 - target[0], area * f1 - target[1], area * f2 - target[2]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _potential(q: np.ndarray, z_max: np.ndarray, z_low: np.ndarray, slope: np.ndarray,
               p_at_max: np.ndarray, fraction: float, modulus: float, n: float,
               sink_map: np.ndarray, area: float, target: np.ndarray) -> float:
    """The convex potential whose gradient is the (signed, permuted) residual."""
    energy = 0.0
    for i in range(z_max.shape[0]):
        s = sink_map[i, 0] * q[0] + sink_map[i, 1] * q[1] + sink_map[i, 2] * q[2]
        if s >= z_max[i]:
            offset = (0.5 * fraction - 1.0 / (n + 1.0)) * p_at_max[i] * z_max[i]
            energy += modulus * max(s, 0.0) ** (n + 1.0) / (n + 1.0) + offset
        else:
            above = max(s - z_low[i], 0.0)
            energy += 0.5 * slope[i] * above * above
    return area * energy + target[0] * q[0] - target[2] * q[1] + target[1] * q[2]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def vertical_kernel(
    q: np.ndarray, q_last: np.ndarray, z_max: np.ndarray, z_low: np.ndarray,
    slope: np.ndarray, p_at_max: np.ndarray, fraction: float, modulus: float, n: float,
    tangent_floor: float, sink_map: np.ndarray, area: float, target: np.ndarray,
    unloading: np.ndarray, tol: float, tol_m: float, iterations: int,
    sinkage: np.ndarray, pressure: np.ndarray, residual: np.ndarray,
) -> int:
    """``TrackedVehicle._solve_vertical``'s Newton iteration: q (in: the last solution, out:
    the new one), q_last the one before; leaves sinkage, pressure, the final residual and
    the unloading flags (in: those of the last step, the warm start). Returns CONVERGED,
    NOT_CONVERGED or SINGULAR."""
    z1, a1, b1 = q[0], q[1], q[2]
    q[0] = 1.8 * z1 - 0.8 * q_last[0]
    q[1] = 1.8 * a1 - 0.8 * q_last[1]
    q[2] = 1.8 * b1 - 0.8 * q_last[2]
    res = _residual(q, z_max, z_low, slope, modulus, n, sink_map, area, target, sinkage,
                    pressure)
    if abs(res[0]) / tol + (abs(res[1]) + abs(res[2])) / tol_m > 1e3:
        q[0], q[1], q[2] = z1, a1, b1
        res = _residual(q, z_max, z_low, slope, modulus, n, sink_map, area, target, sinkage,
                        pressure)
    warm = False
    for i in range(unloading.shape[0]):
        warm = warm or unloading[i]
    phi = math.nan
    status = NOT_CONVERGED
    floor = max(tangent_floor, 1e-300)
    q_try = np.empty(3)
    for _ in range(iterations):
        r0, r1, r2 = res[0], res[1], res[2]
        if abs(r0) < tol and abs(r1) < tol_m and abs(r2) < tol_m:
            status = CONVERGED
            break
        d0 = d1 = d2 = dxy = dxx = dyy = 0.0
        for i in range(sinkage.shape[0]):
            s = sinkage[i]
            if warm and unloading[i]:
                k = slope[i]
            elif s >= z_max[i]:
                k = n * modulus * max(s, floor) ** (n - 1.0)
            elif s > z_low[i]:
                k = slope[i]
            else:
                k = 0.0
            x, y = sink_map[i, 1], -sink_map[i, 2]
            d0 += k
            d1 += k * y
            d2 += k * x
            dxy += k * x * y
            dxx += k * x * x
            dyy += k * y * y
        warm = False
        d0, d1, d2, dxy, dxx, dyy = (area * d0, area * d1, area * d2, area * dxy,
                                     area * dxx, area * dyy)
        a, b, c = -d0, d2, -d1
        dd, e, f = -d1, dxy, -dyy
        g, h, ii = -d2, dxx, -dxy
        co0, co1, co2 = e * ii - f * h, f * g - dd * ii, dd * h - e * g
        det = a * co0 + b * co1 + c * co2
        if det == 0.0 or not math.isfinite(det):
            return SINGULAR
        s0, s1, s2 = -r0, -r1, -r2
        x0 = (s0 * co0 + b * (f * s2 - s1 * ii) + c * (s1 * h - e * s2)) / det
        x1 = (a * (s1 * ii - f * s2) + s0 * co1 + c * (dd * s2 - s1 * g)) / det
        x2 = (a * (e * s2 - s1 * h) + b * (s1 * g - dd * s2) + s0 * co2) / det
        if math.isnan(phi):
            phi = _potential(q, z_max, z_low, slope, p_at_max, fraction, modulus, n,
                             sink_map, area, target)
        descent = -r0 * x0 + r2 * x1 - r1 * x2
        step = 1.0
        while True:
            q_try[0] = q[0] + step * x0
            q_try[1] = q[1] + step * x1
            q_try[2] = q[2] + step * x2
            phi_try = _potential(q_try, z_max, z_low, slope, p_at_max, fraction, modulus, n,
                                 sink_map, area, target)
            if phi_try <= phi + 1e-4 * step * descent + 1e-13 * abs(phi) or step < 1e-3:
                break
            step *= 0.5
        q[0], q[1], q[2] = q_try[0], q_try[1], q_try[2]
        phi = phi_try
        res = _residual(q, z_max, z_low, slope, modulus, n, sink_map, area, target, sinkage,
                        pressure)
    residual[0], residual[1], residual[2] = res
    if status == CONVERGED:
        for i in range(sinkage.shape[0]):
            unloading[i] = z_low[i] < sinkage[i] < z_max[i]
    return status


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def shear_kernel(
    j: np.ndarray, inv_xi_fwd: np.ndarray, inv_xi_rev: np.ndarray, track_speed_l: float,
    track_speed_r: float, dt: float, u: float, v: float, r: float, x: np.ndarray,
    y: np.ndarray, pressure: np.ndarray, p_at_max: np.ndarray, full_contact_pressure: float,
    c: float, tan_phi: float, area: float, k_omega: float, k_r: float, damping: float,
    shear: np.ndarray,
) -> tuple[float, float, float]:
    """Shear displacements of eqs. (3), (5) over the step (exact for constant rates; j is
    updated in place) and the shear forces of eqs. (2), (4) with the Kelvin-Voigt term into
    ``shear`` (2, 2N); returns their sums (F_x, F_y, yaw moment)."""
    n_el = inv_xi_fwd.shape[0]
    hump_e = (1.0 / (k_r * (1.0 - math.exp(-1.0))) - 1.0) * math.e
    sum_x = sum_y = moment_x = moment_y = 0.0
    for i in range(2 * n_el):
        left = i < n_el
        vt = track_speed_l if left else track_speed_r
        k = i if left else i - n_el
        rate = (inv_xi_fwd[k] if vt >= 0.0 else inv_xi_rev[k]) * (abs(vt) * dt)
        rate = max(rate, 1e-300)
        relax = math.expm1(-rate)
        weight = -(relax / rate)
        contact = min(pressure[i] / max(p_at_max[i], full_contact_pressure), 1.0)
        tau_area = (c * contact + tan_phi * pressure[i]) * area
        b_long = (y[i] * (r * dt) + (vt - u) * dt) * weight + j[0, i] * relax
        b_lat = (x[i] * (r * dt) + v * dt) * weight + j[1, i] * relax
        for row, change in ((0, b_long), (1, b_lat)):
            jj = j[row, i] + change
            j[row, i] = jj
            decay = math.exp(abs(jj) * (-1.0 / k_omega))
            ratio = k_r * ((decay * -hump_e + (hump_e - 1.0)) * decay + 1.0)
            sign = 1.0 if jj > 0.0 else (-1.0 if jj < 0.0 else 0.0)
            value = (ratio * sign + change * (damping / dt)) * tau_area
            if row == 1:
                value = -value
            shear[row, i] = value
        sum_x += shear[0, i]
        sum_y += shear[1, i]
        moment_y += shear[0, i] * y[i]
        moment_x += shear[1, i] * x[i]
    return sum_x, sum_y, moment_x - moment_y


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def compaction_kernel(pressure: np.ndarray, p_at_max: np.ndarray, z_max: np.ndarray,
                      scale: float) -> tuple[float, float]:
    """Per-track compaction resistance: ``scale`` times the summed rises along each track of
    max(p, p(z_max)) z_max (``TrackedVehicle._compaction_resistance``)."""
    n_el = pressure.shape[0] // 2
    totals = [0.0, 0.0]
    for t in range(2):
        last = 0.0
        for k in range(n_el):
            i = t * n_el + k
            row = max(pressure[i], p_at_max[i]) * z_max[i]
            totals[t] += max(row - last, 0.0)
            last = row
    return scale * totals[0], scale * totals[1]


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def memory_kernel(z_max: np.ndarray, modulus: float, n: float, fraction: float,
                  z_low: np.ndarray, p_at_max: np.ndarray, unload_slope: np.ndarray) -> None:
    """``sediment.SoilMemory.of``: the unloading branch's constants for the memory z_max."""
    for i in range(z_max.shape[0]):
        p = modulus * max(z_max[i], 0.0) ** n
        z_low[i] = (1.0 - fraction) * z_max[i]
        p_at_max[i] = p
        unload_slope[i] = p / max(fraction * z_max[i], 1e-300)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def renew_kernel(z_max: np.ndarray, inv_xi_fwd: np.ndarray, inv_xi_rev: np.ndarray,
                 travel_l: float, travel_r: float) -> None:
    """``TrackedVehicle._renew_memory``: z_max *= exp(-|travel| / x_i) per track."""
    n_el = inv_xi_fwd.shape[0]
    for i in range(2 * n_el):
        travel = travel_l if i < n_el else travel_r
        k = i if i < n_el else i - n_el
        z_max[i] *= math.exp((inv_xi_fwd[k] if travel >= 0.0 else inv_xi_rev[k]) * -abs(travel))


# ------------------------------------------------------------------ the fused step
# Slots of the step kernel's scalar array: the state, the vertical unknowns q and their
# last two values (the Newton start), the load targets and residual, and the last step's
# results that ``TrackedVehicle.outputs`` reports.
X, Y, Z, ROLL, PITCH, YAW, U, V, R, TRACK_L, TRACK_R, TIME = range(12)
Q, Q_LAST, Q_PREV, TARGET, RESIDUAL = 12, 15, 18, 21, 24  # 3 slots each
AREA = 27
FORCES = 28      # 11 slots: soil x, y, n; compaction n; fluid x, y, n; tow x, y, z, n
COMPACTION = 39  # 4 slots: resistance left, right; its force left, right
SCALARS = 43

# Slots of the step kernel's constants.
(HALF_GAUGE, DRIVE_TIME, MAX_TRACK_SPEED, MAX_TRACK_ACCEL, LINK_AREA, MODULUS, SOIL_N,
 FRACTION, TANGENT_FLOOR, FULL_CONTACT, COHESION, TAN_PHI, K_OMEGA, K_R, DAMPING,
 COMPACTION_SCALE, RESISTANCE_EPS, M11, M22, M33, WET_WEIGHT, CG_HEIGHT, HEIGHT,
 TOW_X, TOW_Y, TOW_Z, DRAG_Q, LENGTH, WIDTH, TOL, TOL_M, ITERATIONS, MAX_SPEED,
 MAX_YAW_RATE, MAX_TILT, DRAG_MODEL) = range(36)
CONSTANTS = 36
HANDBOOK, DIRECTIONAL = 0.0, 1.0  # DRAG_MODEL: the kind of fluid-resistance table

# Rows of the step kernel's per-element array (2N columns; the inverse station distances
# fill the first N): geometry, soil memory, shear displacements, the step's results.
(EX, EY, INV_XI_FWD, INV_XI_REV, Z_MAX, J_LONG, J_LAT, SINKAGE, PRESSURE, SHEAR_LONG,
 SHEAR_LAT, Z_LOW, P_AT_MAX, UNLOAD_SLOPE) = range(14)
ELEMENT_ROWS = 14

# step_kernel's status beyond vertical_kernel's: the lift-off of _load_targets, and a
# state that fails TrackedVehicle.check_finite
LIFT_OFF, DIVERGED = 3, 4


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _drive(speed: float, command: float, dt: float, time_constant: float, max_speed: float,
           max_accel: float) -> float:
    """``track.drive_step``: first-order lag towards the clamped command, rate limited."""
    target = min(max(command, -max_speed), max_speed)
    lagged = target + (speed - target) * math.exp(-dt / time_constant)
    limit = max_accel * dt
    return speed + min(max(lagged - speed, -limit), limit)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _tilt(pitch: float, roll: float, a: float, b: float, c: float
          ) -> tuple[float, float, float]:
    """``vehicle._tilt``: body point (a, b, c) in the heading frame, Ry(pitch) Rx(roll)."""
    cp, sp, cr, sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    up = b * sr + c * cr
    return (a * cp + up * sp, b * cr - c * sr, -a * sp + up * cp)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _bracket(grid: np.ndarray, value: float) -> tuple[int, float]:
    """``hydrodynamics._bracket``: lower grid index and fraction, clamped to the grid."""
    m = grid.shape[0]
    if m == 1 or value <= grid[0]:
        return 0, 0.0
    if value >= grid[m - 1]:
        return m - 2, 1.0
    low, high = 0, m - 1  # grid[low] <= value < grid[high]
    while high - low > 1:
        mid = (low + high) // 2
        if grid[mid] <= value:
            low = mid
        else:
            high = mid
    return low, (value - grid[low]) / (grid[low + 1] - grid[low])


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def _bilinear(values: np.ndarray, i: int, k: int, fs: float, fr: float) -> float:
    """``hydrodynamics._bilinear``."""
    i1 = min(i + 1, values.shape[0] - 1)
    k1 = min(k + 1, values.shape[1] - 1)
    low = values[i, k] + fr * (values[i, k1] - values[i, k])
    high = values[i1, k] + fr * (values[i1, k1] - values[i1, k])
    return low + fs * (high - low)


@njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
def fluid_kernel(u_rel: float, v_rel: float, yaw_rate: float, model: float,
                 speeds: np.ndarray, axis: np.ndarray, coefficients: np.ndarray,
                 turn_rates: np.ndarray, turn_coefficients: np.ndarray, q: float,
                 length: float, width: float) -> tuple[float, float, float]:
    """``FluidResistance.forces`` (the fluid resistance of section II-B) in the heading
    frame, q = rho H / 2. HANDBOOK ``model``: ``DragTable.forces``, the coefficients
    ``coefficients[:, speed, turn rate]`` (``axis``: the turn rates) interpolated
    bilinearly; DIRECTIONAL: ``DirectionalDragTable.forces``, ``coefficients[:, speed,
    direction]`` (``axis``: the directions, deg) and c_t over ``turn_rates``."""
    speed = math.hypot(u_rel, v_rel)
    end_speed = 0.5 * yaw_rate * length
    i, fs = _bracket(speeds, speed)
    if model == HANDBOOK:
        k, fr = _bracket(axis, abs(yaw_rate))
        c_x = _bilinear(coefficients[0], i, k, fs, fr)
        c_y = _bilinear(coefficients[1], i, k, fs, fr)
        c_n = _bilinear(coefficients[2], i, k, fs, fr)
        return (-q * width * c_x * u_rel * abs(u_rel), -q * length * c_y * v_rel * abs(v_rel),
                -q * length * length * c_n * end_speed * abs(end_speed))
    direction = math.degrees(math.atan2(v_rel, u_rel))
    side = -1.0 if direction < 0.0 else 1.0
    k, fb = _bracket(axis, abs(direction))
    pressure = q * speed * speed
    m, fr = _bracket(turn_rates, abs(yaw_rate))
    m1 = min(m + 1, turn_rates.shape[0] - 1)
    c_t = turn_coefficients[m] + fr * (turn_coefficients[m1] - turn_coefficients[m])
    return (pressure * width * _bilinear(coefficients[0], i, k, fs, fb),
            pressure * length * (side * _bilinear(coefficients[1], i, k, fs, fb)),
            pressure * length * length * (side * _bilinear(coefficients[2], i, k, fs, fb))
            - q * length * length * c_t * end_speed * abs(end_speed))


@njit(cache=True, error_model="numpy")
def step_kernel(
    dt: float, command_l: float, command_r: float, tfx: float, tfy: float, tfz: float,
    current_x: float, current_y: float, s: np.ndarray, k: np.ndarray, e: np.ndarray,
    sink_map: np.ndarray, unloading: np.ndarray, speeds: np.ndarray, axis: np.ndarray,
    coefficients: np.ndarray, turn_rates: np.ndarray, turn_coefficients: np.ndarray,
) -> int:
    """``TrackedVehicle.step`` under the world-frame tow force (tfx, tfy, tfz) and current:
    sprocket drives, soil renewal, fluid forces, vertical equilibrium (eq. 1), shear (eqs.
    2-5), compaction resistance and the symplectic-Euler body update
    M nu' + C(nu) nu = tau, in the order of the numpy code. ``s``: scalars (slots X ...),
    updated; ``k``: constants (slots HALF_GAUGE ...); ``e``: per-element rows (EX ...);
    ``unloading``: the links on the unloading branch (warm start of the Newton solve).
    Returns CONVERGED, or the failure: LIFT_OFF, SINGULAR, NOT_CONVERGED (before the
    body moves) or DIVERGED (after it)."""
    n_el = e.shape[1] // 2
    cy, sy = math.cos(s[YAW]), math.sin(s[YAW])
    tow_x, tow_y = cy * tfx + sy * tfy, -sy * tfx + cy * tfy
    u, v, r = s[U], s[V], s[R]

    # sprocket drives (lag and limits); the shear equations use the mid-step speed
    old_l, old_r = s[TRACK_L], s[TRACK_R]
    new_l = _drive(old_l, command_l, dt, k[DRIVE_TIME], k[MAX_TRACK_SPEED], k[MAX_TRACK_ACCEL])
    new_r = _drive(old_r, command_r, dt, k[DRIVE_TIME], k[MAX_TRACK_SPEED], k[MAX_TRACK_ACCEL])
    s[TRACK_L], s[TRACK_R] = new_l, new_r
    vt_l, vt_r = 0.5 * (old_l + new_l), 0.5 * (old_r + new_r)
    half_gauge = k[HALF_GAUGE]
    ground_l = u - r * half_gauge
    ground_r = u + r * half_gauge

    # soil renewal under the tracks, then sinkage / pitch / roll (eq. 1)
    inv_fwd, inv_rev = e[INV_XI_FWD, :n_el], e[INV_XI_REV, :n_el]
    z_max = e[Z_MAX]
    travel_l, travel_r = ground_l * dt, ground_r * dt
    if travel_l != 0.0 or travel_r != 0.0:
        renew_kernel(z_max, inv_fwd, inv_rev, travel_l, travel_r)
    fluid_x, fluid_y, fluid_n = fluid_kernel(
        u - (cy * current_x + sy * current_y), v - (cy * current_y - sy * current_x), r,
        k[DRAG_MODEL], speeds, axis, coefficients, turn_rates, turn_coefficients, k[DRAG_Q],
        k[LENGTH], k[WIDTH])
    pitch, roll = s[PITCH], s[ROLL]
    area = k[LINK_AREA] * abs(math.cos(pitch) * math.cos(roll))
    s[AREA] = area

    # load targets (sum F_n, sum F_n y_i, sum F_n x_i), TrackedVehicle._load_targets
    arm_x, arm_y, arm_z = _tilt(pitch, roll, k[TOW_X], k[TOW_Y], k[TOW_Z])
    axis_x, axis_y, axis_z = _tilt(pitch, roll, 0.0, 0.0, 1.0)
    weight = k[WET_WEIGHT]
    mid = 0.5 * k[HEIGHT]
    mx = (-weight * k[CG_HEIGHT] * axis_y + arm_y * tfz - arm_z * tow_y
          - mid * axis_z * fluid_y)
    my = (weight * k[CG_HEIGHT] * axis_x + arm_z * tow_x - arm_x * tfz
          + mid * axis_z * fluid_x)
    if weight - tfz <= 0.0:
        return LIFT_OFF
    target = s[TARGET:TARGET + 3]
    target[0], target[1], target[2] = weight - tfz, -mx, my

    # vertical equilibrium from the last two solutions, TrackedVehicle._solve_vertical
    modulus, n, fraction = k[MODULUS], k[SOIL_N], k[FRACTION]
    z_low, p_at_max, slope = e[Z_LOW], e[P_AT_MAX], e[UNLOAD_SLOPE]
    memory_kernel(z_max, modulus, n, fraction, z_low, p_at_max, slope)
    q, q_prev = s[Q:Q + 3], s[Q_PREV:Q_PREV + 3]
    for i in range(3):
        q_prev[i] = s[Q_LAST + i]
        s[Q_LAST + i] = q[i]
    sinkage, pressure = e[SINKAGE], e[PRESSURE]
    status = vertical_kernel(
        q, q_prev, z_max, z_low, slope, p_at_max, fraction, modulus, n, k[TANGENT_FLOOR],
        sink_map, area, target, unloading, k[TOL], k[TOL_M], int(k[ITERATIONS]), sinkage,
        pressure, s[RESIDUAL:RESIDUAL + 3])
    if status != CONVERGED:
        return status
    for i in range(2 * n_el):
        z_max[i] = max(z_max[i], sinkage[i])
    s[Z] = q[0]
    s[PITCH] = math.asin(min(max(q[1], -1.0), 1.0))
    s[ROLL] = math.asin(min(max(q[2] / math.cos(s[PITCH]), -1.0), 1.0))

    soil_x, soil_y, soil_n = shear_kernel(
        e[J_LONG:J_LAT + 1], inv_fwd, inv_rev, vt_l, vt_r, dt, u, v, r, e[EX], e[EY],
        pressure, p_at_max, k[FULL_CONTACT], k[COHESION], k[TAN_PHI], area, k[K_OMEGA],
        k[K_R], k[DAMPING], e[SHEAR_LONG:SHEAR_LAT + 1])
    res_l, res_r = compaction_kernel(pressure, p_at_max, z_max, k[COMPACTION_SCALE])
    eps = k[RESISTANCE_EPS]
    comp_l = -res_l * min(max(ground_l / eps, -1.0), 1.0)
    comp_r = -res_r * min(max(ground_r / eps, -1.0), 1.0)
    comp_n = half_gauge * (comp_r - comp_l)
    tow_n = arm_x * tow_y - arm_y * tow_x
    force_x = soil_x + comp_l + comp_r + fluid_x + tow_x
    force_y = soil_y + fluid_y + tow_y
    moment = soil_n + comp_n + fluid_n + tow_n
    results = (soil_x, soil_y, soil_n, comp_n, fluid_x, fluid_y, fluid_n, tow_x, tow_y, tfz,
               tow_n, res_l, res_r, comp_l, comp_r)
    for i in range(15):
        s[FORCES + i] = results[i]

    # rigid body in the plane, M nu' + C(nu) nu = tau, symplectic Euler
    m11, m22, m33 = k[M11], k[M22], k[M33]
    u_new = u + dt * (force_x + m22 * v * r) / m11
    v_new = v + dt * (force_y - m11 * u * r) / m22
    r_new = r + dt * (moment - (m22 - m11) * u * v) / m33
    yaw_mid = s[YAW] + 0.5 * dt * r_new
    cm, sm = math.cos(yaw_mid), math.sin(yaw_mid)
    s[X] += dt * (cm * u_new - sm * v_new)
    s[Y] += dt * (sm * u_new + cm * v_new)
    s[YAW] += dt * r_new
    s[U], s[V], s[R] = u_new, v_new, r_new
    s[TIME] += dt

    # TrackedVehicle.check_finite's conditions
    if not (math.isfinite(s[X] + s[Y] + s[Z] + s[ROLL] + s[PITCH] + s[YAW] + u_new + v_new
                          + r_new)
            and math.hypot(u_new, v_new) <= k[MAX_SPEED] and abs(r_new) <= k[MAX_YAW_RATE]
            and max(abs(s[PITCH]), abs(s[ROLL])) <= k[MAX_TILT] and -s[Z] <= k[HEIGHT]):
        return DIVERGED
    return CONVERGED


@njit(cache=True, error_model="numpy")
def advance_kernel(
    steps: int, dt: float, command_l: float, command_r: float, tow: np.ndarray,
    tow_target: np.ndarray, relax: float, current_x: float, current_y: float, s: np.ndarray,
    k: np.ndarray, e: np.ndarray, sink_map: np.ndarray, unloading: np.ndarray,
    speeds: np.ndarray, axis: np.ndarray, coefficients: np.ndarray, turn_rates: np.ndarray,
    turn_coefficients: np.ndarray,
) -> int:
    """``steps`` calls of ``step_kernel``, each under the world-frame tow force ``tow``
    moved first by ``relax`` of its gap to ``tow_target`` (updated in place: the lag
    ``TrackedVehicle.advance`` describes). Returns CONVERGED, or the first failure."""
    for _ in range(steps):
        for j in range(3):
            tow[j] += relax * (tow_target[j] - tow[j])
        status = step_kernel(dt, command_l, command_r, tow[0], tow[1], tow[2], current_x,
                             current_y, s, k, e, sink_map, unloading, speeds, axis,
                             coefficients, turn_rates, turn_coefficients)
        if status != CONVERGED:
            return status
    return CONVERGED
