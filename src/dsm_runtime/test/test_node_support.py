"""declare_dataclass and ExactTimeSync on the built-in runtime."""

from __future__ import annotations

import dataclasses

import pytest

from dsm_runtime.node_support import ExactTimeSync, NodeConfigError, declare_dataclass
from dsm_runtime.rclpy_compat import Context
from dsm_runtime.rclpy_compat.node import Node
from dsm_runtime.ros import msgs


@dataclasses.dataclass(frozen=True)
class Module:
    buoyancy: float
    position: float = 0.0


@dataclasses.dataclass(frozen=True)
class Inner:
    mass: float = 1.0
    count: int = 2

    def __post_init__(self) -> None:
        if self.mass <= 0:
            raise ValueError(f"parameter 'inner.mass' must be > 0, got {self.mass}")


@dataclasses.dataclass(frozen=True)
class Outer:
    gain: float = 0.5
    name: str = 'a'
    point: tuple[float, float] = (1.0, 2.0)
    table: str | None = None
    inner: Inner = dataclasses.field(default_factory=Inner)
    modules: tuple[Module, ...] = (Module(1.0, 10.0), Module(2.0, 20.0))


def make_node(*cli: str) -> Node:
    context = Context()
    context.init(args=['--ros-args', *cli] if cli else None)
    return Node('n', context=context)


def test_defaults_round_trip() -> None:
    assert declare_dataclass(make_node(), 'x', Outer) == Outer()


def test_overrides_reach_nested_fields_records_and_optionals() -> None:
    node = make_node('-p', 'x.gain:=2.0', '-p', 'x.inner.mass:=3.5', '-p', 'x.table:=t.csv',
                     '-p', 'x.modules.buoyancy:=[5.0, 6.0, 7.0]',
                     '-p', 'x.modules.position:=[1.0, 2.0, 3.0]', '-p', 'x.point:=[3.0, 4.0]')
    value = declare_dataclass(node, 'x', Outer)
    assert value.gain == 2.0
    assert value.inner == Inner(mass=3.5)
    assert value.table == 't.csv'
    assert value.point == (3.0, 4.0)
    assert value.modules == (Module(5.0, 1.0), Module(6.0, 2.0), Module(7.0, 3.0))


def test_validation_error_names_the_parameter() -> None:
    with pytest.raises(NodeConfigError, match=r"'inner\.mass' must be > 0"):
        declare_dataclass(make_node('-p', 'x.inner.mass:=-1.0'), 'x', Outer)


def test_record_columns_of_different_lengths_are_rejected() -> None:
    node = make_node('-p', 'x.modules.buoyancy:=[5.0]')
    with pytest.raises(NodeConfigError, match=r"'x\.modules\.\*' must be lists of one length"):
        declare_dataclass(node, 'x', Outer)


def test_wrong_type_names_the_parameter() -> None:
    with pytest.raises(NodeConfigError, match=r"parameter 'x\.name'"):
        declare_dataclass(make_node('-p', 'x.name:=3'), 'x', Outer)


def header(sec: int):
    msg = msgs.std_msgs.Header()
    msg.stamp.sec = sec
    return msgs.geometry_msgs.PoseStamped(header=msg)


def test_exact_time_sync_pairs_by_stamp_in_any_order() -> None:
    pairs = []
    sync = ExactTimeSync(2, lambda a, b: pairs.append((a.header.stamp.sec, b.header.stamp.sec)))
    sync.add(1, header(1))
    sync.add(0, header(2))
    sync.add(0, header(1))
    sync.add(1, header(2))
    assert pairs == [(1, 1), (2, 2)]


def test_exact_time_sync_drops_what_is_overtaken() -> None:
    pairs = []
    sync = ExactTimeSync(2, lambda a, b: pairs.append(a.header.stamp.sec))
    sync.add(0, header(1))
    sync.add(0, header(2))
    sync.add(1, header(2))
    sync.add(1, header(1))  # too late: stamp 1 was overtaken by 2
    assert pairs == [2]
    assert sync.dropped == 1


def test_a_stop_while_the_node_is_built_is_not_a_failure(monkeypatch) -> None:
    """Ctrl-C during a node's construction shuts the context down, and rclpy then refuses
    the rest of it (RCLError: context is invalid): run_node ends quietly, status 0."""
    from dsm_runtime.node_support import run_node
    from dsm_runtime.ros import rclpy

    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')

    def stopped_while_building() -> Node:
        rclpy.shutdown()  # what rclpy's signal handler does
        raise RuntimeError("Failed to create publisher: rcl node's context is invalid")

    assert run_node(stopped_while_building, []) == 0

    def broken() -> Node:
        raise RuntimeError('a real failure')

    with pytest.raises(RuntimeError, match='a real failure'):
        run_node(broken, [])


def test_a_stop_while_the_executor_waits_is_not_a_failure(monkeypatch) -> None:
    """Ctrl-C between two waits of rclpy's executor: its next wait set fails on the
    shut-down context (RCLError: the given context is not valid); run_node ends with the
    node's status, and a failure in spin on a live context is still raised."""
    from dsm_runtime import node_support
    from dsm_runtime.ros import rclpy

    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')

    class Probe:
        exit_status = 0

        def destroy_node(self) -> None:
            pass

    def stopped_while_waiting(node) -> None:
        rclpy.shutdown()  # what rclpy's signal handler does
        raise RuntimeError('failed to initialize wait set: the given context is not valid')

    monkeypatch.setattr(node_support, 'check_command_line_parameters', lambda node, argv: None)
    monkeypatch.setattr(node_support.rclpy, 'spin', stopped_while_waiting)
    assert node_support.run_node(Probe, []) == 0

    def failing(node) -> None:
        raise RuntimeError('a real failure in a callback')

    monkeypatch.setattr(node_support.rclpy, 'spin', failing)
    with pytest.raises(RuntimeError, match='a real failure in a callback'):
        node_support.run_node(Probe, [])
