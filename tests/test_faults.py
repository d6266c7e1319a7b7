"""Faults survived by `dsm run` and `dsm analyze` / `dsm bag info`.

A controller process killed mid-run over DDS, SIGINT / SIGTERM of the launcher (both ways
of running), the physics diverging, an unusable output directory, and truncated or corrupt
bags. Every mission here is a subprocess of `dsm run` on its own random ROS domain.
"""

from __future__ import annotations

import contextlib
import itertools
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from dsm_runtime.bag import BagError, BagReader
from dsm_runtime.messages import deserialize

REPO = Path(__file__).resolve().parents[1]
PERIOD_NS = 100_000_000
LONG = 600.0  # simulated s: the fault comes at the first progress line (10 %), seconds before
# the end even at the fastest real-time factor (about 180 in process, 80 over DDS)
WAIT_S = 90.0
DIVERGE_AFTER = 15  # control periods before the injected divergence
# a loaded machine may take more than the default 10 s to answer the first state (the
# planner's first plan); a test's own -p after this one wins
LOADED = ('-p', 'sim.lockstep.timeout:=60.0')


def dsm_env() -> dict[str, str]:
    return dict(os.environ, DSM_RUNTIME='builtin', ROS_DOMAIN_ID=str(random.randint(100, 200)),
                PYTHONUNBUFFERED='1')


def dsm(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, '-m', 'dsm_runtime.cli.main', *args],
                          capture_output=True, text=True, timeout=timeout, env=dsm_env(),
                          cwd=REPO)


class Mission:
    """A `dsm run` in the background, its stderr in a file."""

    def __init__(self, tmp: Path, *args: str) -> None:
        self.out = tmp / 'bag'
        self.log = tmp / 'stderr.txt'
        with self.log.open('w') as log:
            self.process = subprocess.Popen(
                [sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--duration', str(LONG),
                 '--out', str(self.out), '--no-analysis', *LOADED, *args],
                stdout=subprocess.DEVNULL, stderr=log, env=dsm_env(), cwd=REPO)

    def stderr(self) -> str:
        return self.log.read_text(errors='replace')

    def wait_for_progress(self) -> None:
        """Until the first progress line (10 % of LONG simulated): the run is under way."""
        deadline = time.monotonic() + WAIT_S
        while 'progress:' not in self.stderr():
            assert self.process.poll() is None, f'ended early:\n{self.stderr()[-3000:]}'
            assert time.monotonic() < deadline, f'no progress:\n{self.stderr()[-3000:]}'
            time.sleep(0.1)

    def wait(self) -> int:
        try:
            return self.process.wait(timeout=WAIT_S)
        except subprocess.TimeoutExpired:
            self.kill_tree()
            raise

    def kill_tree(self) -> None:
        for pid in [*descendants(self.process.pid), self.process.pid]:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)
        self.process.wait()


def _parent_of(pid: int) -> int | None:
    try:
        stat = Path(f'/proc/{pid}/stat').read_text()
    except OSError:
        return None
    return int(stat.rpartition(')')[2].split()[1])


def descendants(root: int) -> list[int]:
    """Every live process below ``root`` (by /proc parent links)."""
    children: dict[int, list[int]] = {}
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            parent = _parent_of(int(entry.name))
            if parent is not None:
                children.setdefault(parent, []).append(int(entry.name))
    found, todo = [], [root]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def command_line(pid: int) -> str:
    return ' '.join(arguments(pid))


def arguments(pid: int) -> list[str]:
    try:
        return Path(f'/proc/{pid}/cmdline').read_bytes().decode().split('\0')
    except OSError:
        return []


def alive(pid: int, cmdline: str) -> bool:
    """The same process still exists (a pid reused by another command does not count)."""
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rpartition(')')[2].split()[0]
    except OSError:
        return False
    return state != 'Z' and command_line(pid) == cmdline


def odometry_steps(bag: Path) -> list[int]:
    """Control steps of the recorded /vehicle/odom messages, from their header stamps."""
    steps = []
    for _, type_name, _, data in BagReader(bag).messages(['/vehicle/odom']):
        stamp = deserialize(data, type_name).header.stamp
        steps.append((stamp.sec * 1_000_000_000 + stamp.nanosec) // PERIOD_NS)
    return steps


def events(bag: Path) -> list:
    return [deserialize(d, t) for _, t, _, d in BagReader(bag).messages(['/sim/events'])]


def check_finalised_prefix(bag: Path) -> list[int]:
    """A finalised bag whose odometry is every step from 0 without a gap."""
    assert (bag / 'metadata.yaml').is_file(), 'bag not finalised: no metadata.yaml'
    reader = BagReader(bag)
    assert reader.warnings == [], reader.warnings
    steps = odometry_steps(bag)
    assert len(steps) > 5 and steps == list(range(len(steps))), steps[:20]
    return steps


# -- a controller killed mid-run -------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.dds
def test_killed_controller_ends_the_run_naming_it(tmp_path: Path) -> None:
    mission = Mission(tmp_path, '-p', 'sim.lockstep.timeout:=2.0')
    mission.wait_for_progress()
    victims = [pid for pid in descendants(mission.process.pid)
               if {'dsm_control', 'ratio_controller'} <= set(arguments(pid))
               and _parent_of(pid) == mission.process.pid]
    assert len(victims) == 1, '\n'.join(command_line(p) for p in victims)
    os.kill(victims[0], signal.SIGKILL)
    status = mission.wait()
    text = mission.stderr()
    assert status != 0, text[-3000:]
    named = [line for line in text.splitlines()
             if 'ratio_controller' in line and ('killed' in line or 'lockstep_timeout' in line)]
    assert named, text[-3000:]
    steps = check_finalised_prefix(mission.out)
    assert steps[-1] < round(LONG * 1e9 / PERIOD_NS)
    timeouts = [e for e in events(mission.out) if e.code == 'lockstep_timeout']
    assert all(e.source == 'ratio_controller' for e in timeouts), timeouts
    assert BagReader(mission.out).custom_data['dsm.run.status'] == str(status)


@pytest.mark.slow
@pytest.mark.dds
def test_killed_recorder_leaves_a_reindexed_bag(tmp_path: Path) -> None:
    mission = Mission(tmp_path)
    mission.wait_for_progress()
    deadline = time.monotonic() + WAIT_S
    while len(_flushed_odometry(mission.out)) < 5:  # the recorder has written some states
        assert mission.process.poll() is None and time.monotonic() < deadline, \
            mission.stderr()[-3000:]
        time.sleep(0.2)
    victims = [pid for pid in descendants(mission.process.pid)
               if {'bag', 'record'} <= set(arguments(pid))
               and _parent_of(pid) == mission.process.pid]
    assert len(victims) == 1, [command_line(p) for p in descendants(mission.process.pid)]
    os.kill(victims[0], signal.SIGKILL)
    status = mission.wait()
    text = mission.stderr()
    assert status != 0, text[-3000:]
    assert 'the recorder left no metadata.yaml; reindexed:' in text, text[-3000:]
    assert 'no bag was written' not in text
    assert (mission.out / 'metadata.yaml').is_file()
    steps = odometry_steps(mission.out)  # what the recorder had flushed before it died
    assert steps and steps == list(range(len(steps))), steps[:20]
    assert BagReader(mission.out).custom_data['dsm.run.status'] == str(status)


def _flushed_odometry(bag: Path) -> list[int]:
    """The odometry steps on disk so far (the file is being written: a cut read)."""
    try:
        return odometry_steps(bag)
    except BagError:  # not created yet
        return []


# -- Ctrl-C and SIGTERM of the launcher ----------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
@pytest.mark.parametrize('inprocess', [
    pytest.param(False, marks=pytest.mark.dds, id='dds'), pytest.param(True, id='inprocess')])
def test_signal_stops_every_process_and_finalises_the_bag(tmp_path: Path, signum: int,
                                                          inprocess: bool) -> None:
    mission = Mission(tmp_path, *(['--inprocess'] if inprocess else []))
    mission.wait_for_progress()
    children = {pid: command_line(pid) for pid in descendants(mission.process.pid)}
    if not inprocess:
        assert len(children) >= 6, children  # recorder, sim and four controllers
    mission.process.send_signal(signum)
    status = mission.wait()
    text = mission.stderr()
    assert 'Traceback' not in text, text[-3000:]
    deadline = time.monotonic() + 10.0
    while [p for p, c in children.items() if alive(p, c)] and time.monotonic() < deadline:
        time.sleep(0.1)
    orphans = [c for p, c in children.items() if alive(p, c)]
    assert orphans == [], orphans
    steps = check_finalised_prefix(mission.out)
    assert steps[-1] < round(LONG * 1e9 / PERIOD_NS)
    assert status == 128 + signum, text[-3000:]
    assert BagReader(mission.out).custom_data['dsm.run.status'] == str(status)


# -- physics divergence ----------------------------------------------------------------------
DIVERGING_RUN = f"""
import sys
from dsm_runtime.cli.main import main
from dsm_sim.errors import PhysicsDivergenceError
from dsm_sim.system import MiningSystem

advance = MiningSystem.advance
calls = [0]

def diverging(self, span):
    calls[0] += 1
    if calls[0] > {DIVERGE_AFTER}:
        raise PhysicsDivergenceError('riser', 'non-finite joint positions at body 17')
    advance(self, span)

MiningSystem.advance = diverging
sys.exit(main(sys.argv[1:]))
"""


@pytest.mark.slow
def test_physics_divergence_stops_the_run_naming_the_subsystem(tmp_path: Path) -> None:
    """The riser's divergence is injected into MiningSystem.advance of a real `dsm run`
    (no parameter set passes the start-up checks and then diverges within seconds)."""
    out = tmp_path / 'bag'
    result = subprocess.run(
        [sys.executable, '-c', DIVERGING_RUN, 'run', '--inprocess', '--duration', '10',
         '--out', str(out), '--no-analysis', '--quiet'],
        capture_output=True, text=True, timeout=WAIT_S, env=dsm_env(), cwd=REPO)
    assert result.returncode == 4, result.stderr[-3000:]
    assert 'physics_divergence' in result.stderr and 'riser diverged' in result.stderr
    assert 'Traceback' not in result.stderr
    last = events(out)[-1]
    assert (last.code, last.source) == ('physics_divergence', 'riser'), last
    assert 'body 17' in last.text
    steps = check_finalised_prefix(out)
    assert steps == list(range(DIVERGE_AFTER + 1))


# -- output directory ------------------------------------------------------------------------
def _one_line_error(result: subprocess.CompletedProcess[str], needle: str) -> None:
    lines = result.stderr.strip().splitlines()
    assert result.returncode != 0, result.stderr
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert 'Traceback' not in result.stderr


def test_existing_output_is_refused_before_the_start(tmp_path: Path) -> None:
    existing = tmp_path / 'bag'
    existing.mkdir()
    (existing / 'keep.txt').write_text('not mine')
    result = dsm('run', '--inprocess', '--duration', '1', '--out', str(existing))
    _one_line_error(result, 'already exists')
    assert sorted(p.name for p in existing.iterdir()) == ['keep.txt']


def test_output_under_a_file_is_refused_before_the_start(tmp_path: Path) -> None:
    blocker = tmp_path / 'file'
    blocker.write_text('')
    result = dsm('run', '--inprocess', '--duration', '1', '--out', str(blocker / 'bag'))
    _one_line_error(result, 'cannot be created')


def test_full_disk_is_refused_before_the_start() -> None:
    """/proc reports no free space: the free-space check refuses it as it would a full disk."""
    result = dsm('run', '--inprocess', '--duration', '1', '--out', '/proc/dsm_bag')
    _one_line_error(result, 'MiB free')


def _as_nobody(out: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        ['setpriv', '--reuid=65534', '--regid=65534', '--clear-groups', sys.executable, '-m',
         'dsm_runtime.cli.main', 'run', '--inprocess', '--duration', '1', '--out', str(out)],
        capture_output=True, text=True, timeout=60, env=dsm_env(), cwd=REPO)


@pytest.mark.skipif(os.geteuid() != 0 or not shutil.which('setpriv'),
                    reason='needs root to drop to an unprivileged user')
@pytest.mark.parametrize(('mode', 'needle'), [(0o555, 'is not writable'),
                                              (0o700, 'cannot be checked: Permission denied')],
                         ids=['read-only', 'not-traversable'])
def test_unwritable_output_directory_is_refused_before_the_start(mode: int,
                                                                 needle: str) -> None:
    with tempfile.TemporaryDirectory(prefix='dsm_faults_') as tmp:
        Path(tmp).chmod(0o755)
        locked = Path(tmp) / 'locked'
        locked.mkdir(mode=mode)
        _one_line_error(_as_nobody(locked / 'bag'), needle)


# -- truncated and corrupt bags --------------------------------------------------------------
@pytest.fixture(scope='module')
def short_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A bag of several chunks: the recorder closes one each second of wall time, and a
    free run on the wall clock lasts as long as it simulates."""
    out = tmp_path_factory.mktemp('faults') / 'short'
    result = dsm('run', '--inprocess', '--realtime', '--duration', '6', '--out', str(out),
                 '--quiet', '--no-analysis')
    assert result.returncode == 0, result.stderr[-3000:]
    return out


def _copy(bag: Path, tmp: Path) -> tuple[Path, Path]:
    target = tmp / 'copy'
    shutil.copytree(bag, target)
    return target, next(target.glob('*.mcap'))


@pytest.mark.slow
@pytest.mark.parametrize('verb', [('analyze',), ('bag', 'info')], ids=['analyze', 'bag-info'])
def test_truncated_bag_is_read_up_to_the_cut_with_a_warning(short_bag: Path, tmp_path: Path,
                                                           verb: tuple[str, ...]) -> None:
    bag, mcap = _copy(short_bag, tmp_path)
    full = len(odometry_steps(bag))
    (bag / 'metadata.yaml').unlink()  # the recorder died: no metadata, no MCAP summary
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3])
    result = dsm(*verb, str(bag))
    assert result.returncode == 0, result.stderr
    assert 'Traceback' not in result.stderr
    assert 'warning' in result.stderr.lower(), result.stderr
    steps = odometry_steps(bag)
    assert 0 < len(steps) < full and steps == list(range(steps[0], steps[0] + len(steps)))


@pytest.mark.slow
@pytest.mark.parametrize('verb', [('analyze',), ('bag', 'info')], ids=['analyze', 'bag-info'])
def test_bag_cut_before_its_first_chunk_is_not_a_traceback(short_bag: Path, tmp_path: Path,
                                                          verb: tuple[str, ...]) -> None:
    bag, mcap = _copy(short_bag, tmp_path)
    (bag / 'metadata.yaml').unlink()
    mcap.write_bytes(mcap.read_bytes()[:200])
    result = dsm(*verb, str(bag))
    assert 'Traceback' not in result.stderr, result.stderr
    lines = result.stderr.strip().splitlines()
    if result.returncode == 0:
        assert 'warning' in result.stderr and '0 messages recovered' in result.stderr
    else:
        assert len(lines) == 1 and 'no messages' in lines[0], result.stderr


@pytest.mark.slow
@pytest.mark.parametrize('verb', [('analyze',), ('bag', 'info')], ids=['analyze', 'bag-info'])
@pytest.mark.parametrize('damage', ['garbage_header', 'empty_file', 'bad_metadata',
                                    'no_mcap_file'])
def test_corrupt_bag_is_one_line_error(short_bag: Path, tmp_path: Path, verb: tuple[str, ...],
                                       damage: str) -> None:
    bag, mcap = _copy(short_bag, tmp_path)
    if damage == 'garbage_header':
        data = bytearray(mcap.read_bytes())
        data[:64] = random.Random(8).randbytes(64)
        mcap.write_bytes(bytes(data))
    elif damage == 'empty_file':
        mcap.write_bytes(b'')
    elif damage == 'bad_metadata':
        (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n')
    else:
        mcap.unlink()
    result = dsm(*verb, str(bag))
    assert result.returncode != 0, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and str(bag.name) in lines[0], result.stderr
    assert 'Traceback' not in result.stderr


# -- a node restarted during a free-run mission ----------------------------------------------
@pytest.mark.slow
@pytest.mark.dds
def test_killed_controller_is_respawned_in_free_run_and_the_graph_recovers(
        tmp_path: Path, command_probe) -> None:
    out = tmp_path / 'bag'
    log = tmp_path / 'stderr.txt'
    env = dsm_env()
    probe = command_probe(env)
    with log.open('w') as stream:
        process = subprocess.Popen(
            [sys.executable, '-m', 'dsm_runtime.cli.main', 'run', '--realtime', '--duration',
             '600', '--out', str(out), '--no-analysis', '--quiet'],
            stdout=subprocess.DEVNULL, stderr=stream, env=env, cwd=REPO)
    try:
        probe.wait_for(lambda s: len(s) >= 20, 'no track commands flowing')
        victims = [pid for pid in descendants(process.pid)
                   if {'dsm_control', 'ratio_controller'} <= set(arguments(pid))
                   and _parent_of(pid) == process.pid]
        assert len(victims) == 1, log.read_text()[-3000:]
        os.kill(victims[0], signal.SIGKILL)
        with probe.changed:
            before = len(probe.stamps) - 1  # the last command seen before the kill
        # the respawned controller answers again, for more than 3 s of sim time in the bag:
        # seen live for 4 s, as the recorder may miss what is in flight when it is stopped
        probe.wait_for(lambda s: _recovered(s[before:]) > 4.0,
                       f'the respawned controller did not answer for 4 s: {log.read_text()}')
        process.send_signal(signal.SIGINT)
        status = process.wait(timeout=WAIT_S)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    text = log.read_text()
    assert status == 128 + signal.SIGINT, text[-3000:]
    assert "'ratio_controller' was killed by signal SIGKILL: respawning" in text, text[-3000:]
    reader = BagReader(out)
    commands = [deserialize(d, t) for _, t, _, d in reader.messages(['/vehicle/track_cmd'])]
    # the commands stop while the controller is down, then the respawned one answers again
    stamps = [c.header.stamp.sec + 1e-9 * c.header.stamp.nanosec for c in commands]
    gaps = [b - a for a, b in itertools.pairwise(stamps)]
    outage = max(range(len(gaps)), key=gaps.__getitem__)
    assert gaps[outage] > OUTAGE_S, gaps
    assert stamps[-1] - stamps[outage + 1] > 3.0, (stamps[outage], stamps[-1])


# s of sim time without a command that is the killed controller's outage: three control
# periods (two commands missing); a respawn that reads its control surface from the start-up
# cache is back within a second
OUTAGE_S = 0.25


def _recovered(stamps: list[float]) -> float:
    """Sim time covered by the commands after the largest gap (the outage) of ``stamps``."""
    if len(stamps) < 2:
        return 0.0
    gaps = [b - a for a, b in itertools.pairwise(stamps)]
    outage = max(range(len(gaps)), key=gaps.__getitem__)
    return stamps[-1] - stamps[outage + 1] if gaps[outage] > OUTAGE_S else 0.0
