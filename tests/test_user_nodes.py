"""A user's node in place of a built-in one: `dsm run --without NODE`, on every runtime.

The example package's ratio controller (examples/dsm_example_controller, plain rclpy) answers
the lockstep mission in place of ``ratio_controller``: in its own process over the built-in
DDS runtime, built into an in-process run, and on ROS 2 (``ros2 run``).
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from dsm_example_controller.law import speed_ratio, track_speeds

from dsm_runtime.bag import BagReader
from dsm_runtime.messages import deserialize

REPO = Path(__file__).resolve().parents[1]
SHORT = 10.0


def dsm(*args: str, domain: int, timeout: float = 600.0) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, DSM_RUNTIME='builtin', ROS_DOMAIN_ID=str(domain))
    return subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.main', *args], cwd=REPO,
                          capture_output=True, text=True, timeout=timeout, env=env)


def check_user_commands(bag: Path, duration: float) -> None:
    """Every state answered by the example's law: i = i0 - k_e e - k_alpha alpha (defaults)."""
    messages = {}
    for topic, type_name, _, data in BagReader(bag).messages(['/vehicle/tracking_error',
                                                              '/vehicle/speed_setpoint',
                                                              '/vehicle/track_cmd']):
        msg = deserialize(data, type_name)
        messages.setdefault(topic, {})[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = msg
    commands = messages['/vehicle/track_cmd']
    assert len(commands) == round(duration / 0.1) + 1
    for stamp, cmd in commands.items():
        err = messages['/vehicle/tracking_error'][stamp]
        speed = messages['/vehicle/speed_setpoint'][stamp].speed
        ratio = speed_ratio(err.e, err.alpha, err.nominal_ratio, 0.4, 2.0, 0.5)
        assert cmd.speed_ratio == pytest.approx(ratio, abs=1e-12)
        assert (cmd.left_speed, cmd.right_speed) == pytest.approx(track_speeds(speed, ratio),
                                                                  abs=1e-12)


@pytest.mark.slow
@pytest.mark.dds
def test_users_node_over_dds_takes_the_place_of_ratio_controller(tmp_path: Path) -> None:
    domain = random.randint(100, 200)
    env = dict(os.environ, DSM_RUNTIME='builtin', ROS_DOMAIN_ID=str(domain))
    with (tmp_path / 'user.log').open('w') as log:
        user = subprocess.Popen([sys.executable, '-m', 'dsm_runtime.cli.main', 'exec',
                                 'dsm_example_controller', 'ratio_pd'], env=env, cwd=REPO,
                                stdout=log, stderr=subprocess.STDOUT)
    try:
        result = dsm('run', '--without', 'ratio_controller', '--duration', str(SHORT),
                     '--out', str(tmp_path / 'bag'), '--quiet', '--no-analysis', domain=domain)
    finally:
        user.send_signal(signal.SIGINT)
        user.wait(timeout=30.0)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "started 'ratio_controller'" not in result.stderr
    check_user_commands(tmp_path / 'bag', SHORT)
    assert 'Traceback' not in (tmp_path / 'user.log').read_text()


@pytest.mark.slow
def test_users_node_built_into_an_inprocess_run(tmp_path: Path) -> None:
    result = dsm('run', '--inprocess', '--without', 'ratio_controller', '--node',
                 'dsm_example_controller.ratio_pd:RatioPdController', '--duration', str(SHORT),
                 '--out', str(tmp_path / 'bag'), '--quiet', '--no-analysis',
                 domain=random.randint(100, 200))
    assert result.returncode == 0, result.stderr[-3000:]
    check_user_commands(tmp_path / 'bag', SHORT)
    custom = BagReader(tmp_path / 'bag').custom_data
    assert custom['dsm.run.without'] == 'ratio_controller'


@pytest.mark.parametrize('args, message', [
    (['--without', 'rudder'], "--without 'rudder': no such node in this mission"),
    (['--without', 'sim'], '--vehicle external'),
    (['--without', 'ratio_controller', '-p', 'ratio_controller.kp0:=1.0'],
     "node 'ratio_controller' is left out"),
    (['--node', 'dsm_example_controller.ratio_pd:RatioPdController'], '--node needs --inprocess'),
    (['--inprocess', '--node', 'no_such_module:Node'], "--node 'no_such_module:Node': cannot "
                                                       'import'),
    (['--inprocess', '--node', 'just_a_module'], 'expected MODULE:CLASS'),
])
def test_bad_user_node_arguments_are_one_line(tmp_path: Path, args: list[str],
                                              message: str) -> None:
    result = dsm('run', *args, '--duration', '1', '--out', str(tmp_path / 'bag'),
                 domain=random.randint(100, 200))
    assert result.returncode != 0
    lines = [line for line in result.stderr.splitlines() if not line.startswith('[dsm]')]
    assert len(lines) == 1 and message in lines[0], result.stderr
    assert not (tmp_path / 'bag').exists() or '--node' in args


@pytest.mark.ros
@pytest.mark.slow
@pytest.mark.dds
def test_users_node_on_rclpy_takes_the_place_of_ratio_controller(ros, tmp_path: Path) -> None:
    domain = random.randint(1, 100)
    user = ros.start(['ros2', 'run', 'dsm_example_controller', 'ratio_pd'], domain,
                     tmp_path / 'user.log')
    try:
        result = ros.run(['dsm', 'run', '--without', 'ratio_controller', '--duration',
                          str(SHORT), '--out', str(tmp_path / 'bag'), '--quiet',
                          '--no-analysis'], domain)
    finally:
        ros.stop(user)
    assert result.returncode == 0, result.stderr[-3000:]
    check_user_commands(tmp_path / 'bag', SHORT)
