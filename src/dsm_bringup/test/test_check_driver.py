"""`dsm check-driver`: conforming drivers pass, a driver breaking one rule fails that rule."""

from __future__ import annotations

import dataclasses
import os
import random
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from dsm_bringup.check_driver import (
    CheckDriverError,
    CheckOptions,
    DriverCheckerNode,
    RuleResult,
    TopicLog,
    rate_rule,
    report,
    run_checks,
    stamps_rule,
)
from dsm_runtime.rclpy_compat import Context, SingleThreadedExecutor
from dsm_runtime.rclpy_compat.parameter import Parameter
from dsm_runtime.rclpy_compat.time import Time
from dsm_runtime.ros import msgs
from dsm_sim.driver_contract import DriverContract
from dsm_sim.nodes.driver_template import VehicleDriverNode
from dsm_sim.nodes.reference_driver import ReferenceDriverNode

RATE = 20.0      # Hz: the drivers under test publish faster than the contract's 10 Hz
TIMEOUT = 0.3    # s: and run a short watchdog, to keep the checks short
FAST = [Parameter('odom_rate', value=RATE), Parameter('command_timeout', value=TIMEOUT)]
# The drivers run on this test's executor, with the checker: on a loaded machine their timers
# skip periods, so these checks take the rate within 50 % (test_rate_rule_uses_the_tolerance
# holds the rule itself to the contract's tolerance).
LOADED = 0.5
ACTIVE = CheckOptions(duration=0.5, timeout=TIMEOUT, odom_rate=RATE, rate_tolerance=LOADED)
PASSIVE = CheckOptions(duration=0.5, timeout=TIMEOUT, odom_rate=RATE, passive=True,
                       rate_tolerance=LOADED)
ACTIVE_RULES = ('command response', 'command hold', 'watchdog stop')


# -- drivers that break one rule each -----------------------------------------------------
class WrongTypeDriver(VehicleDriverNode):
    """Publishes vehicle/odom as geometry_msgs/PoseStamped."""

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.destroy_publisher(self.odom_pub)
        self.odom_pub = self.create_publisher(msgs.geometry_msgs.PoseStamped, 'vehicle/odom',
                                              10)

    def odometry(self, state, stamp):
        pose = msgs.geometry_msgs.PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, 'map'
        pose.pose.position.x = state.x
        return pose


class WrongFrameDriver(VehicleDriverNode):
    """Odometry in 'odom' instead of 'map'."""

    def odometry(self, state, stamp):
        odom = super().odometry(state, stamp)
        odom.header.frame_id = 'odom'
        return odom


class StampsBackDriver(VehicleDriverNode):
    """Every fourth state is stamped half a second in the past."""

    ticks = 0

    def publish_state(self, state, now) -> None:
        self.ticks += 1
        if self.ticks % 4 == 0:
            now = Time(nanoseconds=now.nanoseconds - 500_000_000, clock_type=now.clock_type)
        super().publish_state(state, now)


class DeafDriver(VehicleDriverNode):
    """Subscribes the commands but ignores them."""

    def on_command(self, msg) -> None:
        del msg


@pytest.fixture
def context(monkeypatch):
    monkeypatch.setenv('DSM_TRANSPORT', 'inprocess')
    ctx = Context()
    ctx.init(args=[])
    yield ctx
    ctx.try_shutdown()


def check(context, driver_class, options: CheckOptions,
          parameters: list[Parameter] | None = None) -> dict[str, RuleResult]:
    driver = driver_class(context=context, parameter_overrides=FAST + (parameters or []))
    checker = DriverCheckerNode(options, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(driver)
    executor.add_node(checker)
    try:
        results = run_checks(checker, lambda t: executor.spin_once(timeout_sec=t))
    finally:
        driver.destroy_node()
        checker.destroy_node()
    return {r.rule: r for r in results}


def failed(results: dict[str, RuleResult]) -> dict[str, str]:
    return {rule: r.measured for rule, r in results.items() if not r.passed}


# -- conforming drivers -------------------------------------------------------------------
@pytest.mark.parametrize('driver_class', [ReferenceDriverNode, VehicleDriverNode])
def test_conforming_drivers_pass_every_rule(context, driver_class, capsys) -> None:
    results = check(context, driver_class, ACTIVE)
    assert failed(results) == {}
    assert len(results) == 14 and set(ACTIVE_RULES) <= set(results)
    assert report(list(results.values())) == 0
    out = capsys.readouterr().out
    assert out.count('PASS') == 14 and '14 passed, 0 failed' in out


def test_passive_check_sends_no_command(context) -> None:
    results = check(context, ReferenceDriverNode, PASSIVE)
    assert failed(results) == {} and not set(ACTIVE_RULES) & set(results)


# -- one broken rule each -----------------------------------------------------------------
def test_wrong_type_fails_the_type_rule(context) -> None:
    options = CheckOptions(duration=0.5, odom_rate=RATE, passive=True, discovery_timeout=0.5,
                           rate_tolerance=LOADED)
    bad = failed(check(context, WrongTypeDriver, options))
    assert bad['type /vehicle/odom'] == ('carries geometry_msgs/msg/PoseStamped, expected '
                                         'nav_msgs/msg/Odometry')
    assert bad['rate /vehicle/odom'].startswith('0 message(s)')  # nothing of the right type
    assert set(bad) <= {'type /vehicle/odom', 'frames /vehicle/odom', 'stamps /vehicle/odom',
                        'rate /vehicle/odom'}


def test_wrong_frame_fails_the_frames_rule(context) -> None:
    bad = failed(check(context, WrongFrameDriver, PASSIVE))
    assert bad == {'frames /vehicle/odom': "header.frame_id 'odom' (expected 'map')"}


def test_stamps_going_back_fail_the_stamps_rules(context) -> None:
    bad = failed(check(context, StampsBackDriver, PASSIVE))
    assert set(bad) == {'stamps /vehicle/odom', 'stamps /vehicle/track_slip'}
    assert bad['stamps /vehicle/odom'].startswith('not strictly increasing')


def test_too_slow_fails_the_rate_rules(context) -> None:
    strict = dataclasses.replace(PASSIVE, rate_tolerance=0.1)  # the contract's tolerance
    bad = failed(check(context, VehicleDriverNode, strict,
                       [Parameter('odom_rate', value=0.5 * RATE)]))
    assert set(bad) == {'rate /vehicle/odom', 'rate /vehicle/track_slip'}
    assert bad['rate /vehicle/odom'].endswith('Hz, expected 20 Hz +- 10%')
    measured = float(bad['rate /vehicle/odom'].split()[0])
    # a timer skips periods under load, it never runs fast
    assert 0.25 * RATE < measured <= 0.5 * RATE * 1.02


def test_ignored_commands_fail_the_response_rule(context) -> None:
    bad = failed(check(context, DeafDriver, ACTIVE))
    assert set(bad) == set(ACTIVE_RULES)
    assert bad['command response'].startswith('50% of a 0.2 m/s step not reached in 2 s')
    assert bad['watchdog stop'] == 'not measured: the step command was not answered'


def test_missing_watchdog_fails_the_watchdog_rule(context) -> None:
    bad = failed(check(context, VehicleDriverNode, ACTIVE,
                       [Parameter('command_timeout', value=1.0e6)]))
    assert set(bad) == {'watchdog stop'}
    assert bad['watchdog stop'].startswith('tracks still at left 0.200, right 0.200 m/s')


def test_no_driver_fails_with_no_publisher(context) -> None:
    checker = DriverCheckerNode(CheckOptions(duration=0.1, discovery_timeout=0.1, passive=True),
                                context=context)
    try:
        results = {r.rule: r for r in run_checks(checker, lambda t: None)}
    finally:
        checker.destroy_node()
    assert results['type /vehicle/odom'].measured == 'no publisher'
    assert results['subscribes /vehicle/track_cmd'].measured == 'no subscription'
    assert not any(r.passed for r in results.values())


# -- the pure rules -----------------------------------------------------------------------
def test_stamps_rule_finds_a_repeated_stamp() -> None:
    log = TopicLog(times=[0.0, 0.1, 0.2], stamps=[1, 2, 2])
    result = stamps_rule('/t', log)
    assert not result.passed and 'message 3 of 3' in result.measured
    assert stamps_rule('/t', TopicLog(times=[0.0, 0.1], stamps=[1, 2])).passed


def test_rate_rule_uses_the_tolerance() -> None:
    options = CheckOptions(odom_rate=10.0, rate_tolerance=0.1)
    times = [0.0 + k / 8.9 for k in range(20)]  # 11 % slow
    assert not rate_rule('/t', TopicLog(times=times, stamps=[0] * 20), options).passed
    times = [0.0 + k / 9.2 for k in range(20)]  # 8 % slow
    assert rate_rule('/t', TopicLog(times=times, stamps=[0] * 20), options).passed


def test_bad_option_is_named() -> None:
    with pytest.raises(CheckDriverError, match='--rate-tolerance'):
        CheckOptions(rate_tolerance=1.5)
    with pytest.raises(CheckDriverError, match='--duration'):
        CheckOptions(duration=0.0)


# -- over DDS: the reference driver and `dsm check-driver` in two processes ---------------
DRIVER = textwrap.dedent('''
    import sys
    from dsm_sim.nodes.reference_driver import main
    sys.exit(main(['reference_driver', '--ros-args', '-p', 'odom_rate:=20.0',
                   '-p', 'command_timeout:=0.5', '-p', 'vehicle.elements_per_track:=10']))
''')


@pytest.mark.dds
def test_reference_driver_passes_dsm_check_driver_over_dds(monkeypatch) -> None:
    monkeypatch.setenv('ROS_DOMAIN_ID', str(random.randint(100, 200)))
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('DSM_TRANSPORT', 'dds')
    monkeypatch.delenv('CYCLONEDDS_URI', raising=False)
    monkeypatch.delenv('ROS_STATIC_PEERS', raising=False)
    env = dict(os.environ)
    driver = subprocess.Popen([sys.executable, '-c', DRIVER], env=env, text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    try:
        checker = subprocess.run(
            [sys.executable, '-m', 'dsm_runtime.cli.main', 'check-driver', '--duration', '1.5',
             '--timeout', '0.5', '--odom-rate', '20', '--rate-tolerance', str(LOADED),
             '--discovery-timeout', '15'],
            env=env, text=True, capture_output=True, timeout=60)
    finally:
        driver.send_signal(signal.SIGINT)
        try:
            driver_out, _ = driver.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            driver.kill()
            driver_out, _ = driver.communicate()
    assert checker.returncode == 0, checker.stdout + checker.stderr + driver_out
    assert checker.stdout.count('PASS') == 14 and 'FAIL' not in checker.stdout
    assert 'no valid track command for 0.5 s: tracks stopped' in driver_out
    assert driver.returncode == 0


# -- the documented numbers are the contract's --------------------------------------------
DOC = Path(__file__).resolve().parents[3] / 'docs' / 'vehicle_interface.md'


def test_documented_numbers_are_the_contract() -> None:
    text = DOC.read_text(encoding='utf-8').split('## The numbers', 1)[1].split('\n## ', 1)[0]
    rows = [line.split('|')[1:3] for line in text.splitlines() if line.startswith('| `')]
    documented = {name.strip().strip('`'): float(value) for name, value in rows}
    contract = DriverContract()
    numbers = {f.name: getattr(contract, f.name) for f in dataclasses.fields(contract)
               if isinstance(getattr(contract, f.name), int | float)}
    assert documented == numbers
