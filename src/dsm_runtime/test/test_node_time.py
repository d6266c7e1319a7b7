"""Time, Duration, clocks, timers in wall and sim time, futures, logging output."""

from __future__ import annotations

import re
import threading
import time
from collections.abc import Callable

import pytest

from dsm_runtime import messages
from dsm_runtime import rclpy_compat as rclpy
from dsm_runtime.rclpy_compat.clock import Clock, ClockType, JumpThreshold, ROSClock
from dsm_runtime.rclpy_compat.duration import Duration
from dsm_runtime.rclpy_compat.executors import SingleThreadedExecutor
from dsm_runtime.rclpy_compat.logging import LoggingSeverity
from dsm_runtime.rclpy_compat.task import Future
from dsm_runtime.rclpy_compat.time import Time

ClockMsg = messages.get_message('rosgraph_msgs/msg/Clock')


def test_time_and_duration_arithmetic():
    t = Time(seconds=1.5, clock_type=ClockType.ROS_TIME)
    assert t.nanoseconds == 1_500_000_000 and t.seconds_nanoseconds() == (1, 500_000_000)
    later = t + Duration(seconds=0.75)
    assert later.nanoseconds == 2_250_000_000 and later.clock_type == ClockType.ROS_TIME
    assert later - t == Duration(nanoseconds=750_000_000)
    assert (later - Duration(seconds=2)).nanoseconds == 250_000_000
    assert Duration(seconds=1) * 2.5 == Duration(seconds=2.5)
    assert Duration(seconds=-1) < Duration() < Duration(nanoseconds=1)
    with pytest.raises(TypeError):
        _ = t < Time(seconds=1)  # different clock types
    with pytest.raises(ValueError):
        Time(seconds=-1)
    with pytest.raises(OverflowError):
        Duration(seconds=1e10)
    msg = later.to_msg()
    assert (msg.sec, msg.nanosec) == (2, 250_000_000)
    assert Time.from_msg(msg) == later
    assert Duration.from_msg(Duration(seconds=-1.25).to_msg()) == Duration(seconds=-1.25)


def test_ros_clock_override_and_jump_callbacks():
    clock = Clock(clock_type=ClockType.ROS_TIME)
    assert isinstance(clock, ROSClock) and not clock.ros_time_is_active
    jumps = []
    clock.create_jump_callback(JumpThreshold(min_forward=Duration(seconds=1), min_backward=None),
                               post_callback=jumps.append)
    clock._set_ros_time_is_active(True)
    assert clock.now().nanoseconds == 0
    clock.set_ros_time_override(Time(seconds=0.5, clock_type=ClockType.ROS_TIME))
    clock.set_ros_time_override(Time(seconds=3, clock_type=ClockType.ROS_TIME))
    assert clock.now() == Time(seconds=3, clock_type=ClockType.ROS_TIME)
    assert len(jumps) == 2  # activation, then the 2.5 s forward jump (0.5 s is below threshold)
    assert jumps[1].delta == Duration(seconds=2.5)


def test_use_sim_time_follows_clock_and_drives_timers(context):
    sim = rclpy.create_node('sim', context=context)
    controller = rclpy.create_node(
        'controller', context=context,
        parameter_overrides=[rclpy.parameter.Parameter('use_sim_time', value=True)])
    assert controller.get_parameter('use_sim_time').value is True
    fired = []
    controller.create_timer(1.0, lambda: fired.append(controller.get_clock().now().nanoseconds))
    clock_pub = sim.create_publisher(ClockMsg, '/clock', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(sim)
    executor.add_node(controller)
    step = 0.25
    for k in range(1, 17):  # sim time 0.25 .. 4.0 s
        clock_pub.publish(ClockMsg(clock=Time(seconds=k * step).to_msg()))
        for _ in range(3):
            executor.spin_once(timeout_sec=0)
        assert controller.get_clock().now().nanoseconds == int(k * step * 1e9)
    # a 1 s timer started at sim time 0 fires at t = 1, 2, 3, 4 s
    assert fired == [int(t * 1e9) for t in (1.0, 2.0, 3.0, 4.0)]
    # a jump of 2.5 periods fires once, then the timer keeps the period grid
    clock_pub.publish(ClockMsg(clock=Time(seconds=6.5).to_msg()))
    for _ in range(3):
        executor.spin_once(timeout_sec=0)
    clock_pub.publish(ClockMsg(clock=Time(seconds=7.0).to_msg()))
    for _ in range(3):
        executor.spin_once(timeout_sec=0)
    assert fired[4:] == [int(6.5e9), int(7.0e9)]
    assert sim.get_clock().now().nanoseconds > int(1e18)  # wall clock for the other node


def test_timers_made_reset_or_moved_back_between_callbacks_fire_on_time(context):
    """The executor skips looking at its timers while no clock has reached the earliest next
    call: a timer made or reset since, and a clock gone back, must still be seen."""
    sim = rclpy.create_node('sim', context=context)
    node = rclpy.create_node(
        'controller', context=context,
        parameter_overrides=[rclpy.parameter.Parameter('use_sim_time', value=True)])
    clock_pub = sim.create_publisher(ClockMsg, '/clock', 10)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(sim)
    executor.add_node(node)
    fired: list[tuple[str, float]] = []

    def now() -> float:
        return node.get_clock().now().nanoseconds / 1e9

    def tick(name: str) -> Callable[[], None]:
        return lambda: fired.append((name, now()))

    slow = node.create_timer(10.0, tick('slow'))

    def advance_to(seconds: float) -> None:
        clock_pub.publish(ClockMsg(clock=Time(seconds=seconds).to_msg()))
        for _ in range(3):
            executor.spin_once(timeout_sec=0)

    advance_to(1.0)
    fast = node.create_timer(0.5, tick('fast'))  # made after the executor's scan, due at 1.5 s
    advance_to(1.5)
    assert fired == [('fast', 1.5)]
    fast.cancel()
    advance_to(2.0)
    slow.reset()  # restarted at 2 s: due at 12 s, not 10 s
    advance_to(10.0)
    fast.reset()  # again every 0.5 s from 10 s
    advance_to(10.5)
    assert fired == [('fast', 1.5), ('fast', 10.5)]
    fast.cancel()
    advance_to(12.0)
    assert fired[-1] == ('slow', 12.0)
    advance_to(3.0)  # the clock goes back (a bag replayed again): the period starts anew
    advance_to(13.0)
    assert fired[-1] == ('slow', 13.0)


def test_a_timer_made_from_another_thread_wakes_a_waiting_spin(context):
    node = rclpy.create_node('ticker', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    node.create_timer(3600.0, lambda: None)
    executor.spin_once(timeout_sec=0)  # the executor has seen its timers
    fired = threading.Event()
    maker = threading.Thread(target=lambda: node.create_timer(0.001, fired.set))
    maker.start()
    deadline = time.monotonic() + 30.0
    while not fired.is_set() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=1.0)
    maker.join()
    assert fired.is_set()


def test_a_timer_made_from_a_callback_fires(context):
    """The executor has scanned a far timer: one made inside a subscription's callback must
    still be seen."""
    node = rclpy.create_node('maker', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    node.create_timer(3600.0, lambda: None)
    executor.spin_once(timeout_sec=0)  # the executor has seen its timers
    fired = []
    String = messages.get_message('std_msgs/msg/String')
    node.create_subscription(
        String, '/make', lambda _m: node.create_timer(0.001, lambda: fired.append(True)), 10)
    node.create_publisher(String, '/make', 10).publish(String())
    executor.spin_once(timeout_sec=0)  # runs the callback
    deadline = time.monotonic() + 30.0
    while not fired and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=1.0)
    assert fired


def test_a_sim_time_timer_fires_when_its_clock_is_set_directly(context):
    """A clock on /clock reads the same until it is set: the executor then looks again,
    whether it is set by a /clock message or by set_ros_time_override, or switched to it."""
    node = rclpy.create_node(
        'controller', context=context,
        parameter_overrides=[rclpy.parameter.Parameter('use_sim_time', value=True)])
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    fired = []
    node.create_timer(1.0, lambda: fired.append(node.get_clock().now().nanoseconds))
    executor.spin_once(timeout_sec=0)  # scanned at sim time 0: due at 1 s
    node.get_clock().set_ros_time_override(Time(seconds=0.5, clock_type=ClockType.ROS_TIME))
    executor.spin_once(timeout_sec=0)
    node.get_clock().set_ros_time_override(Time(seconds=1.0, clock_type=ClockType.ROS_TIME))
    executor.spin_once(timeout_sec=0)
    assert fired == [int(1e9)]
    wall = rclpy.create_node('wall', context=context)
    executor.add_node(wall)
    wall_fired = []
    wall.create_timer(3600.0, lambda: wall_fired.append(True))
    executor.spin_once(timeout_sec=0)  # scanned on the wall clock: due in an hour
    clock = wall.get_clock()
    clock._set_ros_time_is_active(True)  # at once 2 h ahead of the wall clock
    clock.set_ros_time_override(Time(nanoseconds=time.time_ns() + int(7200e9),
                                     clock_type=ClockType.ROS_TIME))
    executor.spin_once(timeout_sec=0)
    assert wall_fired == [True]


def test_use_sim_time_can_be_switched_off(context):
    node = rclpy.create_node('n', context=context)
    node.set_parameters([rclpy.parameter.Parameter('use_sim_time', value=True)])
    assert node.get_clock().ros_time_is_active and node.get_clock().now().nanoseconds == 0
    node.set_parameters([rclpy.parameter.Parameter('use_sim_time', value=False)])
    assert not node.get_clock().ros_time_is_active
    assert node.count_subscribers('/clock') == 0


def test_wall_timer_fires_and_cancels(context):
    node = rclpy.create_node('ticker', context=context)
    count = []
    timer = node.create_timer(0.001, lambda: count.append(1))
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    while len(count) < 3:
        executor.spin_once(timeout_sec=1.0)
    timer.cancel()
    assert timer.is_canceled() and timer.time_until_next_call() is None
    executor.spin_once(timeout_sec=0.01)
    assert len(count) == 3
    timer.reset()
    assert not timer.is_canceled()


def test_spin_until_future_complete(context):
    node = rclpy.create_node('worker', context=context)
    future = Future()
    node.create_timer(0.001, lambda: future.set_result(42))
    rclpy.spin_until_future_complete(node, future, executor=SingleThreadedExecutor(
        context=context), timeout_sec=5.0)
    assert future.done() and future.result() == 42


def test_coroutine_task_waits_for_future(context):
    node = rclpy.create_node('worker', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    gate = Future()

    async def job():
        value = await gate
        return value + 1

    task = executor.create_task(job)
    executor.spin_once(timeout_sec=0)
    assert not task.done()
    node.create_timer(0.001, lambda: gate.set_result(1))
    executor.spin_until_future_complete(task, timeout_sec=5.0)
    assert task.result() == 2


def test_logger_format_levels_and_once(context, capsys):
    node = rclpy.create_node('talker', context=context)
    logger = node.get_logger()
    logger.info('hello world')
    logger.debug('hidden')
    for _ in range(3):
        logger.warning('only once', once=True)
    child = logger.get_child('sub')
    child.set_level(LoggingSeverity.DEBUG)
    child.debug('child debug')
    lines = capsys.readouterr().err.splitlines()
    assert re.fullmatch(r'\[INFO\] \[\d{10}\.\d{9}\] \[talker\]: hello world', lines[0])
    assert [line.split(']: ')[1] for line in lines] == ['hello world', 'only once',
                                                        'child debug']
    assert lines[1].startswith('[WARN]') and '[talker.sub]' in lines[2]
    child.set_level(LoggingSeverity.UNSET)
    assert child.get_effective_level() == LoggingSeverity.INFO


def test_logger_name_of_namespaced_node(context, capsys):
    rclpy.create_node('sim', namespace='/vehicle', context=context).get_logger().error('boom')
    assert capsys.readouterr().err.startswith('[ERROR] [')
    assert rclpy.create_node('sim', namespace='/vehicle',
                             context=context).get_logger().name == 'vehicle.sim'


def test_rate_sleeps_while_another_thread_spins(context):
    import threading
    node = rclpy.create_node('looper', context=context)
    rate = node.create_rate(200.0)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin)
    spinner.start()
    try:
        ticks = []
        for _ in range(3):
            rate.sleep()
            ticks.append(node.get_clock().now())
        assert ticks[0] < ticks[1] < ticks[2]
    finally:
        executor.shutdown()
        spinner.join()
