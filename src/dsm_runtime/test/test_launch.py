"""Launcher, launch files and `dsm exec`, with a throw-away installed package as the node."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml

from dsm_runtime.launch import Launcher, LaunchError, NodeSpec, load_launch_file
from dsm_runtime.launch.exec import resolve_executable
from dsm_runtime.launch.file import parse_launch_arguments

NODE_MODULE = textwrap.dedent('''
    import json, os, signal, subprocess, sys, time

    def main():
        print('argv ' + json.dumps(sys.argv[1:]), flush=True)
        print('to stderr', file=sys.stderr, flush=True)
        pid_dir = os.environ.get('PID_DIR')
        if pid_dir:
            open(os.path.join(pid_dir, str(os.getpid())), 'w').close()
        # WAIT_FOR_PIDS=n: act only once n nodes have started (at most 60 s)
        deadline = time.monotonic() + 60.0
        while (pid_dir and len(os.listdir(pid_dir)) < int(os.environ.get('WAIT_FOR_PIDS', 0))
               and time.monotonic() < deadline):
            time.sleep(0.01)
        mode = os.environ.get('NODE_MODE', 'sleep')
        if mode.startswith('exit'):
            return int(mode[4:])
        if mode == 'stubborn':
            signal.signal(signal.SIGINT, signal.SIG_IGN)
            signal.signal(signal.SIGTERM, signal.SIG_IGN)
        if mode == 'grandchild':
            child = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'])
            open(os.path.join(pid_dir, str(child.pid)), 'w').close()
        try:
            while True:
                time.sleep(0.05)
        except KeyboardInterrupt:
            return 0
''')


@pytest.fixture
def package(tmp_path: Path) -> Path:
    """An installed distribution 'dsmtestpkg' with console script 'talker' (on PYTHONPATH)."""
    site = tmp_path / 'site'
    info = site / 'dsmtestpkg-0.1.dist-info'
    info.mkdir(parents=True)
    (info / 'METADATA').write_text('Metadata-Version: 2.1\nName: dsmtestpkg\nVersion: 0.1\n')
    (info / 'entry_points.txt').write_text('[console_scripts]\ntalker = dsmtest_node:main\n')
    (site / 'dsmtest_node.py').write_text(NODE_MODULE)
    return site


def environment(site: Path, **extra: str) -> dict[str, str]:
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(filter(None, [str(site), env.get('PYTHONPATH')]))
    env['DSM_RUNTIME'] = 'builtin'
    env.update(extra)
    return env


def dsm(*args: str, env: dict[str, str], timeout: float = 30) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.main', *args], env=env,
                          capture_output=True, text=True, timeout=timeout)


def alive(pid: int) -> bool:
    """Running (not gone, not a zombie)."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return False
    return state != 'Z'


def wait_for(condition, timeout: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return condition()


def launch_file(tmp_path: Path, body: str) -> Path:
    path = tmp_path / 'test_launch.py'
    path.write_text('from dsm_runtime.launch import NodeSpec\n\n' + textwrap.dedent(body))
    return path


def test_commands_builtin_and_ros(tmp_path: Path) -> None:
    params = tmp_path / 'p.yaml'
    params.write_text('sim:\n  ros__parameters:\n    a: 1\n')
    spec = NodeSpec('dsm_sim', 'sim', name='sim', namespace='robot', arguments=['--x'],
                    parameters=[params, {'vehicle': {'mass': 2.5}}],
                    remappings=[('/odom', '/vehicle/odom')])
    launcher = Launcher([spec], prefer_ros=False)
    (command,) = launcher.commands()
    generated = Path(command[command.index('--params-file', command.index(str(params))) + 1])
    assert command == [sys.executable, '-m', 'dsm_runtime.launch.exec', 'dsm_sim', 'sim', '--x',
                       '--ros-args', '-r', '__node:=sim', '-r', '__ns:=/robot',
                       '--params-file', str(params), '--params-file', str(generated),
                       '-r', '/odom:=/vehicle/odom']
    assert yaml.safe_load(generated.read_text()) == {
        '/**': {'ros__parameters': {'vehicle': {'mass': 2.5}}}}
    assert spec.command([], use_ros=True)[:5] == ['ros2', 'run', 'dsm_sim', 'sim', '--x']
    assert NodeSpec('p', 'e').command([], use_ros=True) == ['ros2', 'run', 'p', 'e']


def test_bad_specs_are_refused(tmp_path: Path) -> None:
    with pytest.raises(LaunchError, match=r"parameter file '.*nope\.yaml' does not exist"):
        Launcher([NodeSpec('p', 'e', name='n', parameters=[tmp_path / 'nope.yaml'])])
    with pytest.raises(LaunchError, match='empty'):
        Launcher([])
    with pytest.raises(LaunchError, match='not a NodeSpec'):
        Launcher(['sim'])  # type: ignore[list-item]


def test_children_get_their_arguments_and_prefixed_output(tmp_path: Path, package: Path) -> None:
    params = tmp_path / 'p.yaml'
    params.write_text('/**:\n  ros__parameters:\n    a: 1\n')
    path = launch_file(tmp_path, f'''
        def generate_nodes(mode='exit0'):
            return [NodeSpec('dsmtestpkg', 'talker', name='alpha', namespace='/ns',
                             parameters=[{str(params)!r}], remappings=[('a', 'b')],
                             arguments=['--flag'], env={{'NODE_MODE': mode}})]
    ''')
    result = dsm('launch', str(path), 'mode:=exit0', '--builtin', env=environment(package))
    assert result.returncode == 0, result.stderr
    argv_lines = [line for line in result.stdout.splitlines() if line.startswith('[alpha] argv')]
    assert len(argv_lines) == 1
    assert json.loads(argv_lines[0].removeprefix('[alpha] argv ')) == [
        '--flag', '--ros-args', '-r', '__node:=alpha', '-r', '__ns:=/ns',
        '--params-file', str(params), '-r', 'a:=b']
    assert '[alpha] to stderr' in result.stderr.splitlines()


def test_required_node_failure_names_it_and_stops_the_rest(tmp_path: Path,
                                                           package: Path) -> None:
    pids = tmp_path / 'pids'
    pids.mkdir()
    path = launch_file(tmp_path, '''
        def generate_nodes():
            return [NodeSpec('dsmtestpkg', 'talker', name='sleeper'),
                    NodeSpec('dsmtestpkg', 'talker', name='bad',
                             env={'NODE_MODE': 'exit3', 'WAIT_FOR_PIDS': '2'})]
    ''')
    result = dsm('launch', str(path), '--builtin', '--grace-period', '2',
                 env=environment(package, PID_DIR=str(pids)))
    assert result.returncode == 3
    assert "[launch] required node 'bad' exited with code 3" in result.stderr.splitlines()
    assert len(list(pids.iterdir())) == 2
    assert not any(alive(int(p.name)) for p in pids.iterdir())


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_signal_to_launcher_leaves_no_orphans(tmp_path: Path, package: Path,
                                              signum: int) -> None:
    pids = tmp_path / 'pids'
    pids.mkdir()
    path = launch_file(tmp_path, '''
        def generate_nodes():
            return [NodeSpec('dsmtestpkg', 'talker', name='calm'),
                    NodeSpec('dsmtestpkg', 'talker', name='stubborn',
                             env={'NODE_MODE': 'stubborn'}),
                    NodeSpec('dsmtestpkg', 'talker', name='parent',
                             env={'NODE_MODE': 'grandchild'})]
    ''')
    launcher = subprocess.Popen(
        [sys.executable, '-m', 'dsm_runtime.cli.main', 'launch', str(path), '--builtin',
         '--grace-period', '0.5'], env=environment(package, PID_DIR=str(pids)),
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        assert wait_for(lambda: len(list(pids.iterdir())) == 4), 'nodes did not start'
        launcher.send_signal(signum)
        _, stderr = launcher.communicate(timeout=20)
    finally:
        launcher.kill()
    assert launcher.returncode == 0, stderr
    assert 'sending SIGKILL to stubborn' in stderr
    assert wait_for(lambda: not any(alive(int(p.name)) for p in pids.iterdir()), 5)


def test_sigkilled_launcher_takes_its_children_along(tmp_path: Path, package: Path) -> None:
    pids = tmp_path / 'pids'
    pids.mkdir()
    path = launch_file(tmp_path, '''
        def generate_nodes():
            return [NodeSpec('dsmtestpkg', 'talker', name='one'),
                    NodeSpec('dsmtestpkg', 'talker', name='two')]
    ''')
    launcher = subprocess.Popen(
        [sys.executable, '-m', 'dsm_runtime.cli.main', 'launch', str(path), '--builtin'],
        env=environment(package, PID_DIR=str(pids)), stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL)
    try:
        assert wait_for(lambda: len(list(pids.iterdir())) == 2), 'nodes did not start'
        launcher.send_signal(signal.SIGKILL)
        launcher.wait(timeout=5)
    finally:
        launcher.kill()
    assert wait_for(lambda: not any(alive(int(p.name)) for p in pids.iterdir()), 5)


def test_dsm_exec_runs_the_console_script(package: Path) -> None:
    result = dsm('exec', 'dsmtestpkg', 'talker', '--ros-args', '-p', 'x:=1',
                 env=environment(package, NODE_MODE='exit4'))
    assert result.returncode == 4
    assert result.stdout.strip() == 'argv ' + json.dumps(['--ros-args', '-p', 'x:=1'])


def test_dsm_exec_bad_names_are_one_line_errors(package: Path) -> None:
    env = environment(package)
    result = dsm('exec', 'no_such_pkg', 'x', env=env)
    assert (result.returncode, result.stderr) == (1, "dsm: error: package 'no_such_pkg' "
                                                     'not found\n')
    result = dsm('exec', 'dsmtestpkg', 'nope', env=env)
    assert result.returncode == 1
    assert result.stderr == ("dsm: error: no executable 'nope' in package 'dsmtestpkg' "
                             '(executables: talker)\n')


def test_resolve_executable_of_this_package() -> None:
    assert resolve_executable('dsm_runtime', 'dsm').value == 'dsm_runtime.cli.command:run'


def test_launch_file_errors(tmp_path: Path) -> None:
    with pytest.raises(LaunchError, match=r"launch file '.*missing\.py' does not exist"):
        load_launch_file(tmp_path / 'missing.py')
    empty = tmp_path / 'empty.py'
    empty.write_text('x = 1\n')
    with pytest.raises(LaunchError, match='defines no generate_nodes'):
        load_launch_file(empty)
    broken = tmp_path / 'broken.py'
    broken.write_text('def generate_nodes():\n    return [1 / 0]\n')
    with pytest.raises(LaunchError, match=r'broken.py\' line 2: generate_nodes\(\) raised '
                                          'ZeroDivisionError'):
        load_launch_file(broken)
    wrong = tmp_path / 'wrong.py'
    wrong.write_text('def generate_nodes(speed):\n    return []\n')
    with pytest.raises(LaunchError, match=r"no argument 'mass' \(arguments: speed\)"):
        load_launch_file(wrong, {'mass': '1'})
    with pytest.raises(LaunchError, match="'speed=1' is not of the form name:=value"):
        parse_launch_arguments(['speed=1'])
    assert parse_launch_arguments(['speed:=0.5']) == {'speed': '0.5'}
