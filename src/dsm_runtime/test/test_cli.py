"""The `dsm` command: verb plugins, one-line errors for bad input, bag info, topic helpers."""

from __future__ import annotations

import itertools
import os
import random
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from rosbags.rosbag2 import Reader as RosbagsReader

from dsm_runtime import messages
from dsm_runtime.bag import BagReader, BagWriter
from dsm_runtime.cli.common import CliError
from dsm_runtime.cli.topic import csv_line, parse_values, rate_statistics, select_field


def dsm(*args: str, env: dict[str, str] | None = None, timeout: float = 60
        ) -> subprocess.CompletedProcess:
    full_env = {**os.environ, 'DSM_RUNTIME': 'builtin', 'DSM_TRANSPORT': 'inprocess',
                **(env or {})}
    return subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.command', *args], env=full_env,
                          capture_output=True, text=True, timeout=timeout)


def one_line_error(result: subprocess.CompletedProcess) -> str:
    """The error line; fails unless the command failed with exactly one line, no traceback."""
    assert result.returncode != 0
    assert 'Traceback' not in result.stderr
    lines = [line for line in result.stderr.splitlines() if not line.startswith('[dsm]')]
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith('dsm: error: ')
    return lines[0]


@pytest.fixture
def plugins(tmp_path: Path) -> dict[str, str]:
    """PYTHONPATH holding a distribution that registers a working and a broken verb."""
    info = tmp_path / 'dsmverbs-0.1.dist-info'
    info.mkdir()
    (info / 'METADATA').write_text('Metadata-Version: 2.1\nName: dsmverbs\nVersion: 0.1\n')
    (info / 'entry_points.txt').write_text(
        '[dsm.verbs]\nhello = dsmverbs_mod:HelloVerb\nbroken = no_such_module_x:Verb\n')
    (tmp_path / 'dsmverbs_mod.py').write_text(
        'class HelloVerb:\n'
        '    """Say hello."""\n'
        '    def add_arguments(self, parser):\n'
        '        parser.add_argument("who")\n'
        '    def main(self, args):\n'
        '        print("hello", args.who)\n'
        '        return 5\n')
    return {'PYTHONPATH': os.pathsep.join(filter(None, [str(tmp_path),
                                                        os.environ.get('PYTHONPATH')]))}


def test_verbs_are_plugins(plugins: dict[str, str]) -> None:
    result = dsm('hello', 'world', env=plugins)
    assert (result.returncode, result.stdout) == (5, 'hello world\n')
    listing = dsm('--help', env=plugins).stdout
    for verb in ('topic', 'bag', 'exec', 'launch', 'hello'):
        assert f'\n  {verb} ' in listing
    assert 'Say hello.' in listing


def test_broken_and_unknown_verbs_list_the_verbs(plugins: dict[str, str]) -> None:
    result = dsm('broken', env=plugins)
    assert result.returncode == 2
    first, *rest = result.stderr.splitlines()
    assert first.startswith("dsm: error: verb 'broken' cannot be loaded: ModuleNotFoundError")
    assert any(line.startswith('  topic ') for line in rest)
    result = dsm('frobnicate')
    assert result.returncode == 2
    assert result.stderr.splitlines()[0] == "dsm: error: unknown verb 'frobnicate'"
    assert any(line.startswith('  bag ') for line in result.stderr.splitlines())


@pytest.mark.parametrize(('args', 'message'), [
    (['topic', 'pub', '--once', '/chatter', 'std_msgs/msg/Strin', '{data: hi}'],
     'std_msgs/msg/Strin'),
    (['topic', 'pub', '--once', '/chatter', 'std_msgs/msg/String', '{data: hi'],
     'malformed YAML for std_msgs/msg/String values'),
    (['topic', 'pub', '--once', '/chatter', 'std_msgs/msg/String', '{foo: 1}'], "'foo'"),
    (['topic', 'pub', '--once', '/odom', 'nav_msgs/msg/Odometry',
      '{header: {stamp: {sec: x}}}'], 'header.stamp.sec'),
    (['topic', 'pub', '--once', '/chatter', 'std_msgs/msg/String', '[1, 2]'],
     'must be a YAML mapping'),
    (['topic', 'echo', '/chatter', 'nope_msgs/msg/Nothing', '--once'], 'nope_msgs'),
    (['topic', 'echo', '/chatter', 'std_msgs/msg/String', '--field', 'dta'], "field 'dta'"),
    (['bag', 'info', '/no/such/bag'], "bag '/no/such/bag' does not exist"),
    (['bag', 'record', '-o', '/tmp/x'], 'give the topics to record'),
    (['bag', 'record', '-p', '0', '/chatter'], '--polling-interval must be > 0 ms, got 0'),
    (['launch', '/no/such/file.py'], "launch file '/no/such/file.py' does not exist"),
])
def test_bad_input_is_one_line(args: list[str], message: str) -> None:
    assert message in one_line_error(dsm(*args))


def test_echo_without_type_waits_then_reports_no_publisher() -> None:
    line = one_line_error(dsm('topic', 'echo', '/nobody', '--spin-time', '0.3'))
    assert "no publisher found on topic '/nobody' within 0.3 s" in line


def test_bag_info_prints_topics_counts_and_custom_data(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    data = messages.serialize(messages.get_message('std_msgs/msg/String')(data='x'))
    with BagWriter(bag, custom_data={'mission': 'zigzag'}) as writer:
        handle = writer.add_topic('/chatter', 'std_msgs/msg/String')
        for i in range(12):
            writer.write(handle, 1_700_000_000_000_000_000 + i * 250_000_000, data)
    result = dsm('bag', 'info', str(bag))
    assert result.returncode == 0, result.stderr
    assert 'Messages:          12' in result.stdout
    assert 'Duration:          2.750000000s' in result.stdout
    assert ('Topic: /chatter | Type: std_msgs/msg/String | Count: 12 | '
            'Serialization Format: cdr') in result.stdout
    assert 'mission: zigzag' in result.stdout
    (bag / 'metadata.yaml').unlink()
    result = dsm('bag', 'info', str(bag))
    assert result.returncode == 0
    assert 'no metadata.yaml' in result.stderr and 'Messages:          12' in result.stdout


def test_rate_statistics_against_numpy_style_reference() -> None:
    rng = random.Random(3)
    times = [0.0]
    for _ in range(200):
        times.append(times[-1] + rng.uniform(0.09, 0.11))
    stats = rate_statistics(times)
    deltas = [b - a for a, b in itertools.pairwise(times)]
    assert stats is not None
    assert stats.rate == pytest.approx(len(deltas) / (times[-1] - times[0]))
    assert stats.std_s == pytest.approx(statistics.pstdev(deltas))
    assert (stats.min_s, stats.max_s, stats.window) == (min(deltas), max(deltas), len(times))
    assert rate_statistics([1.0]) is None


def test_topic_helpers() -> None:
    assert parse_values('{data: hi}', 'std_msgs/msg/String') == {'data': 'hi'}
    assert parse_values('', 'std_msgs/msg/String') == {}
    with pytest.raises(CliError, match='malformed YAML'):
        parse_values('{a: [', 'x')
    value = {'header': {'stamp': {'sec': 1, 'nanosec': 2}, 'frame_id': 'map'}, 'v': [1.5, 2]}
    assert select_field(value, 'header.stamp', 'T') == {'sec': 1, 'nanosec': 2}
    with pytest.raises(CliError, match=r"T has no field 'header\.nope'"):
        select_field(value, 'header.nope', 'T')
    assert csv_line(value) == '1,2,map,1.5,2'


class Started:
    """A running `dsm` process whose stdout and stderr lines are collected by threads."""

    def __init__(self, *args: str, env: dict[str, str]) -> None:
        full_env = {**os.environ, 'DSM_RUNTIME': 'builtin', **env}
        self.process = subprocess.Popen(
            [sys.executable, '-m', 'dsm_runtime.cli.command', *args], env=full_env,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.stdout_lines: list[str] = []
        self.stderr_lines: list[str] = []
        self._readers = [threading.Thread(target=self._collect, args=(stream, lines),
                                          daemon=True)
                         for stream, lines in ((self.process.stdout, self.stdout_lines),
                                               (self.process.stderr, self.stderr_lines))]
        for reader in self._readers:
            reader.start()

    @staticmethod
    def _collect(stream, lines: list[str]) -> None:
        for line in stream:
            lines.append(line)

    @staticmethod
    def _wait(lines: list[str], seen, what: str, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if seen(lines):
                return
            time.sleep(0.02)
        raise AssertionError(f'{what} not seen: {lines!r}')

    def wait_for_stderr(self, text: str, timeout: float = 20) -> None:
        self._wait(self.stderr_lines, lambda lines: any(text in line for line in lines),
                   f'{text!r} in stderr', timeout)

    def wait_for_stdout_lines(self, count: int, timeout: float = 60) -> None:
        self._wait(self.stdout_lines, lambda lines: len(lines) >= count,
                   f'{count} lines of stdout', timeout)

    def finish(self, timeout: float = 20) -> tuple[str, str]:
        """Wait for the exit; (stdout, stderr)."""
        self.process.wait(timeout=timeout)
        for reader in self._readers:
            reader.join(timeout=5)
        return ''.join(self.stdout_lines), ''.join(self.stderr_lines)

    def kill(self) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


@pytest.mark.parametrize('signum', [signal.SIGTERM, signal.SIGINT])
def test_interrupted_recording_is_finalised(tmp_path: Path, signum: int) -> None:
    bag = tmp_path / 'bag'
    recorder = Started('bag', 'record', '-a', '-o', str(bag), env={'DSM_TRANSPORT': 'inprocess'})
    try:
        recorder.wait_for_stderr('Recording to')
        recorder.process.send_signal(signum)
        _, stderr = recorder.finish()
    finally:
        recorder.kill()
    assert recorder.process.returncode == 0, stderr
    reader = BagReader(bag)
    assert reader.finalised and reader.warnings == []
    assert reader.custom_data['dsm.transport'] == 'inprocess'
    assert (bag / 'metadata.yaml').is_file()


@pytest.fixture
def dds_env() -> dict[str, str]:
    """A random domain 100..200 on the default (loopback) Cyclone configuration."""
    return {'DSM_TRANSPORT': 'dds', 'ROS_DOMAIN_ID': str(random.randint(100, 200))}


@pytest.mark.dds
def test_pub_once_reaches_echo_in_another_process(dds_env: dict[str, str]) -> None:
    echo = Started('topic', 'echo', '/chatter', 'std_msgs/msg/String', '--once', env=dds_env)
    try:
        echo.wait_for_stderr('[dsm] runtime')
        pub = dsm('topic', 'pub', '--once', '/chatter', 'std_msgs/msg/String', '{data: hi}',
                  env=dds_env, timeout=30)
        assert pub.returncode == 0, pub.stderr
        stdout, _ = echo.finish()
    finally:
        echo.kill()
    assert echo.process.returncode == 0
    assert stdout == 'data: hi\n---\n'


@pytest.mark.dds
def test_record_then_play_over_dds(tmp_path: Path, dds_env: dict[str, str]) -> None:
    bag = tmp_path / 'bag'
    recorder = Started('bag', 'record', '-o', str(bag), '/chatter', env=dds_env)
    try:
        recorder.wait_for_stderr('Recording to')
        pub = dsm('topic', 'pub', '-r', '50', '-t', '25', '-p', '0', '-w', '1', '/chatter',
                  'std_msgs/msg/String', '{data: recorded}', env=dds_env, timeout=30)
        assert pub.returncode == 0, pub.stderr
        # the publisher's writer lingers until the recorder has acknowledged every message,
        # and the recorder writes what has arrived before it stops
        recorder.process.send_signal(signal.SIGTERM)
        recorder.finish()
    finally:
        recorder.kill()
    assert recorder.process.returncode == 0
    with RosbagsReader(bag) as reader:
        payloads = [bytes(raw) for _, _, raw in reader.messages()]
    assert len(payloads) == 25
    assert {messages.deserialize(p, 'std_msgs/msg/String').data for p in payloads} == {
        'recorded'}
    assert 'Count: 25' in dsm('bag', 'info', str(bag)).stdout

    echo = Started('topic', 'echo', '/chatter', 'std_msgs/msg/String', '--csv', env=dds_env)
    clock = Started('topic', 'echo', '/clock', 'rosgraph_msgs/msg/Clock', '--once',
                    '--field', 'clock', env=dds_env)
    play = None
    try:
        echo.wait_for_stderr('[dsm] runtime')
        clock.wait_for_stderr('[dsm] runtime')
        # in a loop: the player's writer may match the echo's reader before the echo has
        # matched the writer (volatile: what it sends meanwhile is not the echo's), which a
        # loaded machine stretches; what is played from then on reaches the echo
        play = Started('bag', 'play', str(bag), '--rate', '4', '--loop',
                       '--wait-for-subscribers', '120', env=dds_env)
        clock_out, _ = clock.finish(timeout=120)
        echo.wait_for_stdout_lines(50)
        play.process.send_signal(signal.SIGINT)
        play.finish()
        echo.process.send_signal(signal.SIGINT)
        echo_out, _ = echo.finish()
    finally:
        echo.kill()
        clock.kill()
        if play is not None:
            play.kill()
    assert play.process.returncode == 0, ''.join(play.stderr_lines)
    assert set(echo_out.splitlines()) == {'recorded'} and len(echo_out.splitlines()) >= 50
    reader = BagReader(bag)
    sec = yaml.safe_load(clock_out.split('---')[0])['sec']
    assert reader.start // 1_000_000_000 <= sec <= reader.end // 1_000_000_000


@pytest.mark.dds
def test_wrong_type_on_an_existing_topic_is_refused(dds_env: dict[str, str]) -> None:
    talker = Started('topic', 'pub', '-r', '10', '/chatter', 'std_msgs/msg/String',
                     '{data: a}', env=dds_env)
    try:
        talker.wait_for_stderr('[dsm] runtime')
        line = one_line_error(dsm('topic', 'pub', '--once', '/chatter', 'std_msgs/msg/Int32',
                                  '{data: 1}', env=dds_env, timeout=30))
    finally:
        talker.kill()
    assert line == ("dsm: error: topic '/chatter' has type std_msgs/msg/String, not "
                    'std_msgs/msg/Int32')
