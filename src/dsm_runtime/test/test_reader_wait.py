"""Held publishers: the first messages wait for the readers, in order, then pass straight."""

from __future__ import annotations

import time

import pytest

from dsm_runtime import messages
from dsm_runtime import rclpy_compat as rclpy
from dsm_runtime.node_support import NodeConfigError
from dsm_runtime.rclpy_compat.executors import SingleThreadedExecutor
from dsm_runtime.reader_wait import HeldPublisher, held_publisher, parse_reader_counts

String = messages.get_message('std_msgs/msg/String')


def spin_until(executor, condition, limit: float = 30.0) -> None:
    deadline = time.monotonic() + limit
    while not condition():
        assert time.monotonic() < deadline, 'condition not reached'
        executor.spin_once(timeout_sec=0.05)


def test_counts_parse_and_a_bad_item_names_the_parameter() -> None:
    assert parse_reader_counts(['', '/vehicle/odom=3', '/a/b=0']) == {'/vehicle/odom': 3,
                                                                     '/a/b': 0}
    for bad in ('/vehicle/odom', '/vehicle/odom=x', '=2'):
        with pytest.raises(NodeConfigError, match=r"'lockstep\.wait_subscribers': .* is not"):
            parse_reader_counts([bad])


def test_messages_wait_for_the_readers_then_go_out_in_order(context) -> None:
    talker = rclpy.create_node('talker', context=context)
    held = held_publisher(talker, talker.create_publisher(String, '/held', 10), {'/held': 2})
    for k in range(3):
        held.publish(String(data=str(k)))
    assert held.held == 3
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(talker)
    got: list[str] = []
    first = rclpy.create_node('first', context=context)
    first.create_subscription(String, '/held', lambda m: got.append(m.data), 10)
    executor.add_node(first)
    for _ in range(5):  # one reader of two: still held
        executor.spin_once(timeout_sec=0.05)
    assert held.held == 3 and got == []
    second = rclpy.create_node('second', context=context)
    second.create_subscription(String, '/held', lambda m: None, 10)
    executor.add_node(second)
    spin_until(executor, lambda: len(got) == 3)
    assert got == ['0', '1', '2'] and held.held == 0
    second.destroy_node()  # a reader that goes later holds nothing back
    held.publish(String(data='3'))
    spin_until(executor, lambda: len(got) == 4)
    assert got[-1] == '3'


def test_without_its_readers_it_publishes_after_the_timeout_and_warns(context,
                                                                      monkeypatch) -> None:
    talker = rclpy.create_node('talker', context=context)
    warnings: list[str] = []
    monkeypatch.setattr(talker.get_logger(), 'warning', lambda m, **_: warnings.append(m))
    got: list[str] = []
    listener = rclpy.create_node('listener', context=context)
    listener.create_subscription(String, '/held', lambda m: got.append(m.data), 10)
    held = HeldPublisher(talker, talker.create_publisher(String, '/held', 10), readers=2,
                         timeout=0.2)
    held.publish(String(data='x'))
    executor = SingleThreadedExecutor(context=context)
    for n in (talker, listener):
        executor.add_node(n)
    spin_until(executor, lambda: got == ['x'])
    assert warnings == ['/held: 1 of 2 readers after 0.2 s; publishing anyway']


def test_no_count_for_its_topic_is_the_plain_publisher(context) -> None:
    talker = rclpy.create_node('talker', context=context)
    held = held_publisher(talker, talker.create_publisher(String, '/plain', 10), {'/x': 3})
    held.publish(String(data='x'))
    assert held.held == 0
