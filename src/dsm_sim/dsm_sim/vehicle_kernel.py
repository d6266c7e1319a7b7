"""Compiled inner loops of the tracked vehicle's step: the vertical equilibrium (eq. 1,
Newton with backtracking on the convex potential), the shear displacements and forces
(eqs. 2-5) and the compaction resistance, element by element. The numpy code in
``vehicle.py`` and ``sediment.py`` is the reference they are tested against; the formulas
and the order of the steps are the same."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

CONVERGED, NOT_CONVERGED, SINGULAR = 0, 1, 2


@njit(cache=True)
def _pressure(s: float, z_max: float, z_low: float, slope: float, modulus: float,
              n: float) -> float:
    """memory_pressure of one element (eq. 1 with the unloading branch)."""
    if s >= z_max:
        return modulus * max(s, 0.0) ** n
    return max(s - z_low, 0.0) * slope


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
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


@njit(cache=True)
def memory_kernel(z_max: np.ndarray, modulus: float, n: float, fraction: float,
                  z_low: np.ndarray, p_at_max: np.ndarray, unload_slope: np.ndarray) -> None:
    """``sediment.SoilMemory.of``: the unloading branch's constants for the memory z_max."""
    for i in range(z_max.shape[0]):
        p = modulus * max(z_max[i], 0.0) ** n
        z_low[i] = (1.0 - fraction) * z_max[i]
        p_at_max[i] = p
        unload_slope[i] = p / max(fraction * z_max[i], 1e-300)


@njit(cache=True)
def renew_kernel(z_max: np.ndarray, inv_xi_fwd: np.ndarray, inv_xi_rev: np.ndarray,
                 travel_l: float, travel_r: float) -> None:
    """``TrackedVehicle._renew_memory``: z_max *= exp(-|travel| / x_i) per track."""
    n_el = inv_xi_fwd.shape[0]
    for i in range(2 * n_el):
        travel = travel_l if i < n_el else travel_r
        k = i if i < n_el else i - n_el
        z_max[i] *= math.exp((inv_xi_fwd[k] if travel >= 0.0 else inv_xi_rev[k]) * -abs(travel))

