"""Fluid resistance: the coefficient table (default, user files, bad files) and the forces."""

import math

import numpy as np
import pytest

from dsm_sim.hydrodynamics import (
    DirectionalDragTable,
    DragTable,
    DragTableError,
    FluidResistance,
    default_cfd_paths,
    default_table_path,
)
from dsm_sim.validation import ParameterError


def write(tmp_path, text, name="drag.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_default_table_holds_the_documented_coefficients():
    table = DragTable.from_csv(default_table_path())
    assert table.speeds[0] == 0.0 and table.turn_rates[0] == 0.0
    for speed in (0.0, 0.3, 0.5, 5.0):
        for rate in (0.0, 0.02, 1.0):
            c_x, c_y, c_n = table.coefficients(speed, rate)
            assert (c_x, c_y) == pytest.approx((1.00, 1.05))
            # strip theory over the four faces in pure yaw (see the file's provenance)
            assert c_n == pytest.approx((1.05 + 1.00 * (5.2 / 9.3) ** 4) / 8, abs=5e-4)
    assert "Hoerner" in default_table_path().read_text()


def test_bilinear_interpolation_is_exact_for_bilinear_data(tmp_path):
    speeds, rates = (0.0, 0.4, 1.0, 3.0), (0.0, 0.1, 0.3)

    def f(s, r):
        return 0.5 + 0.2 * s + 3.0 * r + 1.5 * s * r

    # columns in another order than the default file's, rows in any order
    rows = [f"{r},{s},{3 * f(s, r)},{f(s, r)},{2 * f(s, r)}" for r in rates for s in speeds]
    path = write(tmp_path, "# a test table\nturn_rate,speed,c_n,c_x,c_y\n" + "\n".join(rows))
    table = DragTable.from_csv(path)
    rng = np.random.default_rng(1)
    for s, r in zip(rng.uniform(0, 3, 50), rng.uniform(-0.3, 0.3, 50), strict=True):
        c_x, c_y, c_n = table.coefficients(float(s), float(r))
        expected = f(s, abs(r))
        assert (c_x, c_y, c_n) == pytest.approx((expected, 2 * expected, 3 * expected))
    # held constant beyond the grid
    assert table.coefficients(10.0, 2.0)[0] == pytest.approx(f(3.0, 0.3))


def test_forces_follow_the_quadratic_law():
    table = DragTable.from_csv(default_table_path())
    fluid = FluidResistance(table, length=9.3, width=5.2, height=3.0, water_density=1025.0)
    f_x, f_y, n = fluid.forces(0.5, -0.2, 0.03)
    q = 0.5 * 1025.0
    assert f_x == pytest.approx(-q * 5.2 * 3.0 * 1.00 * 0.25)
    assert f_y == pytest.approx(q * 9.3 * 3.0 * 1.05 * 0.04)
    c_n = table.coefficients(math.hypot(0.5, 0.2), 0.03)[2]
    assert n == pytest.approx(-q * 9.3 * 3.0 * 9.3 * c_n * (0.03 * 4.65) ** 2)
    # odd in each velocity: the resistance opposes the motion
    assert fluid.forces(-0.5, 0.2, -0.03) == pytest.approx((-f_x, -f_y, -n))


@pytest.mark.parametrize(("text", "message"), [
    ("", "no header"),
    ("speed,turn_rate,c_x,c_y\n0,0,1,1\n", "missing column"),
    ("speed,turn_rate,c_x,c_y,c_n\n", "no data rows"),
    ("speed,turn_rate,c_x,c_y,c_n\n0,0,1,1\n", "fields"),
    ("speed,turn_rate,c_x,c_y,c_n\n0,0,1,one,1\n", "row 1"),
    ("speed,turn_rate,c_x,c_y,c_n\n0,0,1,-1,1\n", "negative"),
    ("speed,turn_rate,c_x,c_y,c_n\n0,0,1,1,1\n0,0,2,2,2\n", "twice"),
    ("speed,turn_rate,c_x,c_y,c_n\n0,0,1,1,1\n1,0,1,1,1\n0,1,1,1,1\n", "full grid"),
])
def test_bad_table_is_rejected_naming_the_file(tmp_path, text, message):
    path = write(tmp_path, text, "bad_table.csv")
    with pytest.raises(DragTableError, match=message) as err:
        DragTable.from_csv(path)
    assert "bad_table.csv" in str(err.value)
    assert isinstance(err.value, ParameterError)


def test_missing_table_file_is_named(tmp_path):
    with pytest.raises(DragTableError, match=r"nowhere\.csv"):
        DragTable.from_csv(tmp_path / "nowhere.csv")


def directional_files(tmp_path, f, speeds=(0.25, 1.0), directions=range(0, 181, 15),
                      rates=(0.0, 0.05, 0.2), turning=lambda r: 0.1 + r):
    """A translation and a turning table of the kind ``dsm cfd`` writes, with provenance
    columns the simulator ignores; ``f(speed, beta)`` -> (c_x, c_y, c_n)."""
    rows = [f"{v},{3e6 * v},{b}," + ",".join(str(c) for c in f(v, b)) + ",1000,30,12.5"
            for v in speeds for b in directions]
    drag = write(tmp_path, "# dsm cfd vehicle ...\nspeed,reynolds,direction_deg,c_x,c_y,c_n,"
                 "cells,yplus_mean,spread\n" + "\n".join(rows), "cfd.csv")
    turning = write(tmp_path, "turn_rate,c_n,cells\n"
                    + "\n".join(f"{r},{turning(r)},1000" for r in rates), "turn.csv")
    return drag, turning


def smooth(v, b):
    """Coefficients bilinear in speed and direction between the grid's points (so
    interpolation is exact), c_y and c_n 0 at 0 and 180 deg as for a symmetric body."""
    side = min(b, 180.0 - b)  # piecewise linear, its knee at 90 deg
    return (-1.0 + 0.01 * b + 0.2 * v, 0.004 * side * (1 + v), 0.001 * side * (1 - 0.1 * v))


def test_side_force_and_yaw_moment_vanish_ahead_and_astern(tmp_path):
    """A table's c_y and c_n at 0 and 180 deg (a mesh's asymmetry) are taken as 0, the
    other directions as tabulated: a symmetric vehicle running straight does not yaw."""

    def asymmetric(v, b):
        c_x, c_y, c_n = smooth(v, b)
        return c_x, c_y + 0.01, c_n - 0.002

    table = DirectionalDragTable.from_csv(*directional_files(tmp_path, asymmetric))
    for v in (0.25, 0.5, 1.0):
        for b in (0.0, 180.0, -180.0):
            c_x, c_y, c_n = table.coefficients(v, b)
            assert (c_x, c_y, c_n) == (pytest.approx(smooth(v, abs(b))[0]), 0.0, 0.0)
        assert table.coefficients(v, 1e-9) == pytest.approx(table.coefficients(v, -1e-9),
                                                            abs=1e-9)
        for b in (15.0, 90.0, 165.0):
            assert table.coefficients(v, b) == pytest.approx(asymmetric(v, b))


def test_directional_table_interpolates_and_mirrors_the_other_side(tmp_path):
    table = DirectionalDragTable.from_csv(*directional_files(tmp_path, smooth))
    assert table.directions == tuple(float(b) for b in range(0, 181, 15))
    rng = np.random.default_rng(3)
    for v, b in zip(rng.uniform(0.25, 1.0, 40), rng.uniform(0.0, 180.0, 40), strict=True):
        assert table.coefficients(v, b) == pytest.approx(smooth(v, b))
        c_x, c_y, c_n = smooth(v, b)
        assert table.coefficients(v, -b) == pytest.approx((c_x, -c_y, -c_n))
    assert table.coefficients(5.0, 30.0) == pytest.approx(smooth(1.0, 30.0))  # held beyond
    assert table.turning(0.1) == pytest.approx(0.2)
    assert table.turning(-1.0) == table.turning(0.2)  # |r|, held beyond the last rate


def test_directional_forces_are_the_tabulated_coefficients_times_the_dynamic_pressure(
        tmp_path):
    table = DirectionalDragTable.from_csv(*directional_files(tmp_path, smooth))
    fluid = FluidResistance(table, length=9.3, width=5.2, height=3.0, water_density=1025.0)
    q = 0.5 * 1025.0 * 3.0
    for speed, beta in ((0.5, 0.0), (0.8, 40.0), (0.3, -120.0), (1.0, 180.0)):
        u, v = speed * math.cos(math.radians(beta)), speed * math.sin(math.radians(beta))
        c_x, c_y, c_n = table.coefficients(speed, beta)
        f_x, f_y, n = fluid.forces(u, v, 0.0)
        assert (f_x, f_y, n) == pytest.approx(
            (q * speed**2 * 5.2 * c_x, q * speed**2 * 9.3 * c_y, q * speed**2 * 9.3**2 * c_n))
    assert fluid.forces(0.5, 0.0, 0.0)[0] < 0.0  # c_x < 0 ahead: drag against the motion
    # pure turning: the handbook's yaw law with c_t, against the turn
    end = 0.5 * 0.12 * 9.3
    assert fluid.forces(0.0, 0.0, 0.12)[2] == pytest.approx(
        -q * 9.3**2 * table.turning(0.12) * end * abs(end))
    assert fluid.forces(0.0, 0.0, -0.12)[2] == pytest.approx(-fluid.forces(0.0, 0.0, 0.12)[2])


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace(",180,", ",170,"),
     r"directions must run from 0 to 180 deg"),
    (lambda t: t.replace("\n1.0,3000000.0,90,", "\n1.0,3000000.0,91,"),
     r"not a full grid, no row for speed=0\.25, direction_deg=91"),
    (lambda t: t.replace("\n0.25,750000.0,15,", "\n0.25,750000.0,195,"),
     r"direction_deg 195\.0 is not in 0\.\.180"),
    (lambda t: t.replace("\n0.25,750000.0,30,", "\n0.25,750000.0,15,"),
     r"speed=0\.25, direction_deg=15\.0 twice"),
    (lambda t: t.replace("direction_deg,", "beta,"), r"missing column\(s\) direction_deg"),
])
def test_bad_directional_tables_are_refused_naming_the_file(tmp_path, edit, message):
    drag, turning = directional_files(tmp_path, smooth)
    drag.write_text(edit(drag.read_text()))
    with pytest.raises(DragTableError, match=message) as err:
        DirectionalDragTable.from_csv(drag, turning)
    assert "cfd.csv" in str(err.value)


@pytest.mark.parametrize(("text", "message"), [
    ("turn_rate,c_n\n0.0,0.1\n0.1,-0.2\n", r"turning table '.*turn\.csv': data row 2 has a "
     r"negative"),
    ("turn_rate,c_n\n0.1,0.1\n0.1,0.2\n", r"a turn rate appears twice"),
    ("turn_rate,c_n\n", r"no data rows"),
])
def test_bad_turning_tables_are_refused_naming_the_file(tmp_path, text, message):
    drag, turning = directional_files(tmp_path, smooth)
    turning.write_text(text)
    with pytest.raises(DragTableError, match=message):
        DirectionalDragTable.from_csv(drag, turning)


def test_the_shipped_cfd_tables_cover_every_direction_at_two_reynolds_numbers():
    """The issue's grid: 0-180 deg at most 15 deg apart, two speeds; fore-aft symmetric
    within 2 % of the largest coefficient (the runs at beta and 180 - beta are separate
    meshes)."""
    table = DirectionalDragTable.from_csv(*default_cfd_paths())
    assert table.directions[0] == 0.0 and table.directions[-1] == 180.0
    assert max(np.diff(table.directions)) <= 15.0
    assert len(table.speeds) == 2
    c_x, c_y, c_n = (np.array(c) for c in (table.c_x, table.c_y, table.c_n))
    largest = np.abs(np.stack([c_x, c_y])).max()
    assert np.abs(c_x + c_x[:, ::-1]).max() < 0.02 * largest
    assert np.abs(c_y - c_y[:, ::-1]).max() < 0.02 * largest
    assert np.abs(c_n + c_n[:, ::-1]).max() < 0.02 * largest
    assert all(table.turning(r) > 0.0 for r in table.turn_rates)
