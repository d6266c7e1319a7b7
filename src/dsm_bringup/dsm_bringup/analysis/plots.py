"""Reproductions of the paper's Figs. 15-18 and the riser's stresses as PNG files."""

from __future__ import annotations

import io
from collections.abc import Callable, Iterable
from pathlib import Path

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt

from dsm_bringup.analysis.metrics import MissionSeries


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buffer, dpi=120, format='png')
    plt.close(fig)
    return buffer.getvalue()


def fig15_trajectory(s: MissionSeries) -> bytes:
    """Fig. 15: actual and predetermined trajectories, and the deviation over time."""
    fig, (ax_a, ax_b) = plt.subplots(1, 2, figsize=(12, 5))
    if s.path_xy.size:
        ax_a.plot(s.path_xy[:, 0], s.path_xy[:, 1], 'k--', lw=1, label='predetermined')
    ax_a.plot(s.vehicle_xy[:, 0], s.vehicle_xy[:, 1], 'r', lw=1, label='actual')
    ax_a.set(xlabel='x (m)', ylabel='y (m)', title='(a) trajectories', aspect='equal')
    ax_a.legend()
    ax_b.plot(s.t_tracking, s.e, 'b', lw=0.8)
    ax_b.axhline(0.0, color='k', lw=0.5)
    ax_b.set(xlabel='time (s)', ylabel='trajectory deviation e (m)', title='(b) deviation')
    return _png(fig)


def fig16_slip(s: MissionSeries) -> bytes:
    """Fig. 16: slip of the left and right tracks."""
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(s.t_slip, 100 * s.slip[:, 0], lw=0.8, label='left track')
    ax.plot(s.t_slip, 100 * s.slip[:, 1], lw=0.8, label='right track')
    ax.set(xlabel='time (s)', ylabel='slip (%)', title='Track slip')
    ax.legend()
    return _png(fig)


def fig17_buffer_modules(s: MissionSeries) -> bytes:
    """Fig. 17: plan and elevation paths of the buffer and the buoyancy modules."""
    fig, (ax_p, ax_e) = plt.subplots(1, 2, figsize=(12, 5))
    ax_p.plot(s.buffer_xyz[:, 0], s.buffer_xyz[:, 1], label='buffer')
    ax_e.plot(s.buffer_xyz[:, 0], s.buffer_xyz[:, 2], label='buffer')
    for k in range(s.modules_xyz.shape[1] if s.modules_xyz.ndim == 3 else 0):
        m = s.modules_xyz[:, k, :]
        ax_p.plot(m[:, 0], m[:, 1], label=f'buoyancy module {k + 1}')
        ax_e.plot(m[:, 0], m[:, 2], label=f'buoyancy module {k + 1}')
    ax_p.set(xlabel='x (m)', ylabel='y (m)', title='(a) plan', aspect='equal')
    ax_e.set(xlabel='x (m)', ylabel='z (m)', title='(b) elevation')
    ax_p.legend()
    ax_e.legend()
    return _png(fig)


def fig18_forces(s: MissionSeries) -> bytes:
    """Fig. 18: the three components of the riser force on the vehicle (vehicle frame)."""
    fig, ax = plt.subplots(figsize=(10, 4))
    for k, label in enumerate(('F_x longitudinal', 'F_y lateral', 'F_z vertical')):
        ax.plot(s.t_wrench, s.force_body[:, k] / 1e3, lw=0.8, label=label)
    ax.set(xlabel='time (s)', ylabel='force (kN)', title='Riser force on the vehicle')
    ax.legend()
    return _png(fig)


def riser_envelopes(s: MissionSeries) -> bytes:
    """Along the arc length, over the run: effective tension min / max, largest bending
    moment, the steel pipe's largest von Mises utilisation (what the bag holds)."""
    fig, (ax_t, ax_m, ax_u) = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    arc, tension = s.riser_arc, s.effective_tension
    if tension.size:
        ax_t.fill_between(arc, tension.min(axis=0) / 1e3, tension.max(axis=0) / 1e3,
                          alpha=0.4, label='min - max')
        ax_t.plot(arc, tension[0] / 1e3, 'k', lw=0.8, label='static (t = 0)')
        ax_t.axhline(0.0, color='r', lw=0.5)
        ax_t.legend()
    if s.bending_moment.size:
        ax_m.plot(arc, s.bending_moment.max(axis=0) / 1e3, lw=0.8)
    if s.utilisation.size:
        ax_u.plot(arc[:s.utilisation.shape[1]], s.utilisation.max(axis=0), lw=0.8)
        ax_u.axhline(1.0, color='r', lw=0.5, label='allowable')
        ax_u.legend()
    ax_t.set(ylabel='effective tension (kN)', title='Riser envelopes along the arc length')
    ax_m.set(ylabel='max bending moment (kN m)')
    ax_u.set(xlabel='arc length from the hang-off (m)', ylabel='max von Mises utilisation')
    return _png(fig)


def riser_time_series(s: MissionSeries) -> bytes:
    """Effective tension and bending moment at the hang-off, the pump (the steel pipe's
    lower end) and the buffer (the hose's upper end)."""
    fig, (ax_t, ax_m) = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    joints = s.effective_tension.shape[1] if s.effective_tension.size else 0
    places = {'top': 0}
    if s.utilisation.size:
        places['pump'] = s.utilisation.shape[1] - 1
    if s.hose_bend_radius.size:
        places['buffer'] = joints - s.hose_bend_radius.shape[1]
    t = s.t_riser[:s.effective_tension.shape[0]]
    for label, j in places.items() if joints else ():
        ax_t.plot(t, s.effective_tension[:, j] / 1e3, lw=0.8, label=label)
        if s.bending_moment.size:
            ax_m.plot(t, s.bending_moment[:, j] / 1e3, lw=0.8, label=label)
    ax_t.set(ylabel='effective tension (kN)', title='Riser at the top, the pump and the buffer')
    ax_m.set(xlabel='time (s)', ylabel='bending moment (kN m)')
    for ax in (ax_t, ax_m):
        if ax.lines:
            ax.legend()
    return _png(fig)


FIGURES: dict[str, Callable[[MissionSeries], bytes]] = {
    'fig15_trajectory': fig15_trajectory,
    'fig16_slip': fig16_slip,
    'fig17_buffer_modules': fig17_buffer_modules,
    'fig18_forces': fig18_forces,
    'riser_envelopes': riser_envelopes,
    'riser_time_series': riser_time_series,
}


def render_plots(s: MissionSeries, names: Iterable[str] | None = None) -> dict[str, bytes]:
    """Figs. 15-18 and the riser figures (or those of ``names``) as PNG bytes, by file stem."""
    return {name: FIGURES[name](s) for name in (FIGURES if names is None else names)}


def write_plots(pngs: dict[str, bytes], out: Path) -> list[Path]:
    """Write the rendered figures into ``out`` (created if missing); return their paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f'{name}.png' for name in pngs]
    for path, data in zip(paths, pngs.values(), strict=True):
        path.write_bytes(data)
    return paths
