"""The buoyancy modules' drag: handbook or CFD table, and the table's errors."""

import math

import pytest

from dsm_sim.riser import RiserParams
from dsm_sim.riser.module_drag import (
    ModuleDragTableError,
    default_module_table_path,
    module_drag_coefficients,
    read_module_table,
)
from dsm_sim.riser.params import ModuleDragParams
from dsm_sim.riser.system import RiserSystem
from dsm_sim.validation import ParameterError


def table(tmp_path, rows, name="modules.csv"):
    path = tmp_path / name
    path.write_text("# dsm cfd module ...\nmodule,diameter,length,c_d_normal,c_d_axial,cells\n"
                    + "\n".join(rows) + "\n")
    return path


def test_handbook_takes_each_modules_own_coefficients():
    modules = RiserParams().modules
    assert module_drag_coefficients(modules, ModuleDragParams("handbook")) == [(1.2, 1.2),
                                                                               (1.2, 1.2)]


def test_the_default_is_the_shipped_cfd_table():
    rows = {(d, length): (c_n, c_a)
            for d, length, c_n, c_a in read_module_table(default_module_table_path())}
    modules = RiserParams().modules
    assert RiserParams().module_drag == ModuleDragParams("cfd", "")
    assert module_drag_coefficients(modules, RiserParams().module_drag) == [
        rows[(m.diameter, m.length)] for m in modules]


def test_cfd_takes_the_row_of_each_modules_size(tmp_path):
    path = table(tmp_path, ["1,1.63,4.0,0.71,0.93,5000", "0,1.33,3.0,0.68,0.88,5000"])
    modules = RiserParams().modules
    assert module_drag_coefficients(modules, ModuleDragParams("cfd", str(path))) == [
        (0.68, 0.88), (0.71, 0.93)]


def test_a_module_without_a_row_is_named(tmp_path):
    path = table(tmp_path, ["0,1.33,3.0,0.68,0.88,5000"])
    with pytest.raises(ModuleDragTableError, match=r"no row for riser\.modules\[1\] \(diameter "
                       r"1\.63 m, length 4\.0 m\): run dsm cfd module"):
        module_drag_coefficients(RiserParams().modules, ModuleDragParams("cfd", str(path)))


@pytest.mark.parametrize(("rows", "message"), [
    (["0,1.33,3.0,-0.1,0.88,1"], r"data row 1 has a non-positive size, a negative coefficient"),
    (["0,1.33,3.0,nan,0.88,1"], r"data row 1 has .* a non-finite value"),
    ([], r"no data rows"),
])
def test_bad_module_tables_are_refused_naming_the_file(tmp_path, rows, message):
    path = table(tmp_path, rows)
    with pytest.raises(ModuleDragTableError, match=r"module drag table '.*modules\.csv': "
                       + message):
        module_drag_coefficients(RiserParams().modules, ModuleDragParams("cfd", str(path)))


def test_the_source_is_validated_by_name():
    with pytest.raises(ParameterError, match=r"riser\.module_drag\.source' must be one of "
                       r"handbook, cfd"):
        RiserParams.from_dict({"module_drag": {"source": "wind tunnel"}})


def test_the_host_bodies_carry_the_tables_drag(tmp_path):
    """The modules' drag lumped on their host bodies: 1/2 rho C_d A, broadside and end-on."""
    path = table(tmp_path, ["0,1.33,3.0,0.68,0.88,1", "1,1.63,4.0,0.71,0.93,1"])
    handbook = RiserSystem(RiserParams.from_dict({"module_drag": {"source": "handbook"}}))
    cfd = RiserSystem(RiserParams.from_dict({"module_drag": {"source": "cfd",
                                                              "table": str(path)}}))
    rho = RiserParams().ocean.water_density
    offset = len(handbook.lengths) - RiserParams().flexible.n_elements
    for module, host, (c_n, c_a) in zip(RiserParams().modules, handbook.module_hosts,
                                        ((0.68, 0.88), (0.71, 0.93)), strict=True):
        k = offset + host
        d, length = module.diameter, module.length
        assert (cfd.model.bodies.drag_normal[k] - handbook.model.bodies.drag_normal[k]
                == pytest.approx(0.5 * rho * (c_n - 1.2) * d * length))
        assert (cfd.model.bodies.drag_axial[k] - handbook.model.bodies.drag_axial[k]
                == pytest.approx(0.5 * rho * (c_a - 1.2) * math.pi * d**2 / 4))
