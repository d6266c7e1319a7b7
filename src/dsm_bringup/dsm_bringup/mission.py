"""`dsm run`: the coordinated mining mission, simulated, recorded and analysed.

Every node of :mod:`dsm_bringup.graph` runs in its own process over DDS (``--inprocess``: all
in this process on one executor), the recorder writes every topic to a new rosbag2 directory,
a progress line shows simulated time and the real-time factor, and at the end the bag is
analysed (metrics JSON, Figs. 15-18) and summarised.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import importlib
import os
import shutil
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from dsm_bringup.config_files import (
    CONFIG_FILES,
    MissionError,
    layered_config_files,
)
from dsm_bringup.graph import (
    CONTROLLERS,
    LATCHED_TOPICS,
    RECORDED_TOPICS,
    RECORDER,
    RISER_SIM,
    SIM,
    TOPIC_TYPES,
    GraphNode,
    lockstep_start,
    recorder_qos,
)
from dsm_runtime.params_file import file_parameter

if TYPE_CHECKING:
    from collections.abc import Iterator

    from dsm_bringup.foxglove_bridge import FoxgloveBridge, LiveView

VEHICLES = ('sim', 'external', 'hil')
MIN_FREE_BYTES = 200 * 1024 * 1024
EXIT_SIGNAL_BASE = 128  # a run stopped by SIGINT / SIGTERM ends with 128 + the signal number
FOXGLOVE_PORT = 8765
PROGRESS_POLL_PERIOD = 0.2  # s between looks at /clock of a run in processes, without a live view


def add_mission_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--config', action='append', type=Path, default=None, metavar='FILE',
                        help='ROS 2 parameter file over the shipped '
                             + ', '.join(f'config/{n}' for n in CONFIG_FILES)
                             + ' (repeatable; a later file overrides an earlier one, e.g. '
                               'config/scenarios/moderate.yaml)')
    parser.add_argument('--duration', type=float, default=None,
                        help='simulated mission time, s (default: the config, 1100 s)')
    parser.add_argument('--out', type=Path, default=None,
                        help='bag directory to create (default: bags/<date>_mission)')
    parser.add_argument('--inprocess', action='store_true',
                        help='all nodes in this process on one executor (default: one '
                             'process per node over DDS)')
    parser.add_argument('--realtime', action='store_true',
                        help='free-run on the wall clock with zero-order hold (default: '
                             'lockstep)')
    parser.add_argument('--vehicle', choices=VEHICLES, default='sim',
                        help='sim: the simulated vehicle (default); external: no simulator, a '
                             'vehicle driver elsewhere closes the loop; hil: the simulated '
                             'riser and vessel towed by an external driver (both free-run, '
                             '--duration is then wall time)')
    parser.add_argument('--without', action='append', default=[], metavar='NODE',
                        help='leave this node of the graph out (repeatable): a node of the same '
                             'name started elsewhere takes its place (docs/user_nodes.md)')
    parser.add_argument('--node', action='append', default=[], metavar='MODULE:CLASS',
                        help='with --inprocess: build this rclpy Node class into the run, e.g. '
                             'a node of your own in place of one left out (repeatable)')
    parser.add_argument('-p', '--param', action='append', default=[],
                        metavar='NODE.PARAM:=VALUE', help='override one parameter of a node')
    parser.add_argument('-r', '--remap', action='append', default=[],
                        metavar='NODE:FROM:=TO', help='remap a topic of one node')
    parser.add_argument('--no-analysis', action='store_true', help='skip the bag analysis')
    parser.add_argument('--quiet', action='store_true', help='no progress line')
    parser.add_argument('--foxglove', nargs='?', type=int, const=FOXGLOVE_PORT, default=None,
                        metavar='PORT', help='stream the run live to Foxglove over WebSocket '
                        f'on 127.0.0.1 (default port {FOXGLOVE_PORT}; 0: any free port)')


@dataclass
class MissionPlan:
    """Everything the run needs, validated before any node starts."""

    config_files: list[Path]
    overrides: dict[str, dict[str, Any]]
    out: Path
    inprocess: bool
    realtime: bool
    duration: float
    nodes: tuple[GraphNode, ...] = (SIM, *CONTROLLERS)
    vehicle: str = 'sim'
    remaps: dict[str, list[tuple[str, str]]] = field(default_factory=dict)
    assigned: frozenset[str] = frozenset()  # the nodes the command line gives -p
    custom_data: dict[str, str] = field(default_factory=dict)
    user_nodes: tuple[type, ...] = ()  # --node classes built into an in-process run


def _parse_override(text: str, known: set[str]) -> tuple[str, str, Any]:
    from dsm_runtime.arguments import ros_yaml_load

    target, sep, raw = text.partition(':=')
    node, dot, name = target.partition('.')
    if not sep or not dot or not name:
        raise MissionError(f"-p '{text}': expected NODE.PARAM:=VALUE")
    if node not in known:
        raise MissionError(f"-p '{text}': unknown node '{node}' (nodes: "
                           f"{', '.join(sorted(known))})")
    try:
        value = ros_yaml_load(raw)
    except yaml.YAMLError:
        raise MissionError(f"-p '{text}': value is not valid YAML") from None
    return node, name, value


def _check_config(path: Path) -> None:
    from dsm_runtime.params_file import load_params_file

    if not path.is_file():
        raise MissionError(f"config file '{path}' does not exist")
    load_params_file(path)  # malformed YAML: a RuntimeConfigError naming file and line


def _check_output(out: Path) -> None:
    try:
        exists = out.exists()
    except OSError as exc:
        raise MissionError(f"output '{out}' cannot be checked: {exc.strerror}") from None
    if exists:
        raise MissionError(f"output '{out}' already exists: choose another --out")
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MissionError(f"output directory '{parent}' cannot be created: "
                           f'{exc.strerror}') from None
    if not os.access(parent, os.W_OK | os.X_OK):
        raise MissionError(f"output directory '{parent}' is not writable")
    free = shutil.disk_usage(parent).free
    if free < MIN_FREE_BYTES:
        raise MissionError(f"output directory '{parent}' has only {free // 2**20} MiB free "
                           f'(a full mission needs about {MIN_FREE_BYTES // 2**20} MiB)')


def plan_mission(args: argparse.Namespace) -> MissionPlan:
    """Validate the command line and files; nothing is started."""
    files = layered_config_files(args.config or [])
    for path in files:
        _check_config(path)
    graph = {'sim': (SIM, *CONTROLLERS), 'external': CONTROLLERS,
             'hil': (RISER_SIM, *CONTROLLERS)}[args.vehicle]
    nodes = _leave_out(graph, args.without)
    user_nodes = _user_nodes(args.node, args.inprocess)
    overrides: dict[str, dict[str, Any]] = {n.name: {} for n in nodes}
    overrides.setdefault('sim', {})  # --duration and the config's duration live there
    assigned = set()
    for text in args.param:
        if text.partition('.')[0] in args.without:
            raise MissionError(f"-p '{text}': node '{text.partition('.')[0]}' is left out "
                               '(--without); give your node its parameters yourself')
        node, name, value = _parse_override(text, set(overrides))
        overrides[node][name] = value
        assigned.add(node)
    realtime = _realtime(args, overrides['sim'].get('mode'))
    remaps: dict[str, list[tuple[str, str]]] = {}
    for text in args.remap:
        node, _, rule = text.partition(':')
        source, sep, target = rule.partition(':=')
        if not sep or not source or not target:
            raise MissionError(f"-r '{text}': expected NODE:FROM:=TO")
        if node not in overrides:
            raise MissionError(f"-r '{text}': unknown node '{node}'")
        remaps.setdefault(node, []).append((source, target))
    if args.duration is not None:
        if not args.duration > 0:
            raise MissionError(f'--duration must be > 0, got {args.duration}')
        overrides['sim']['duration'] = float(args.duration)
    duration = float(overrides['sim'].get('duration',
                                          file_parameter(files, 'sim', 'duration', 1100.0)))
    out = args.out or Path('bags') / datetime.datetime.now().strftime('%Y%m%d-%H%M%S_mission')
    _check_output(out)
    if args.vehicle != 'sim':  # the driver's and riser_sim's stamps come from two clocks
        overrides['vessel_planner'].setdefault('pair_by_stamp', False)
    if args.vehicle == 'sim':
        sim = overrides['sim']
        sim['mode'] = 'realtime' if realtime else 'lockstep'
        if not realtime:
            def flag(node: str, name: str) -> bool:
                return node in overrides and bool(overrides[node].get(
                    name, file_parameter(files, node, name, False)))

            start = lockstep_start(flag, 1 if args.foxglove is None else 2)
            for node, values in overrides.items():
                values.update(start.get(node, {}))
            if args.inprocess:  # every endpoint is matched when it is created
                sim.setdefault('lockstep.settle_time', 0.0)
    return MissionPlan(files, overrides, out, args.inprocess, realtime, duration, nodes,
                       args.vehicle, remaps, frozenset(assigned), user_nodes=user_nodes)


def _leave_out(graph: tuple[GraphNode, ...], without: list[str]) -> tuple[GraphNode, ...]:
    """The graph less the --without nodes (each must be one of it)."""
    names = [n.name for n in graph]
    for name in without:
        if name == 'sim':
            raise MissionError("--without 'sim': a vehicle of your own runs with --vehicle "
                               'external (docs/vehicle_interface.md)')
        if name not in names:
            raise MissionError(f"--without '{name}': no such node in this mission (nodes: "
                               f"{', '.join(names)})")
    return tuple(n for n in graph if n.name not in without)


def _user_nodes(specs: list[str], inprocess: bool) -> tuple[type, ...]:
    """The --node MODULE:CLASS classes (imported here, before anything starts; code written
    against plain rclpy imports on the built-in runtime too)."""
    if specs and not inprocess:
        raise MissionError('--node needs --inprocess; over DDS, start your node in its own '
                           'process (ros2 run / dsm exec) with the name of the one left out')
    from dsm_runtime.ros import RUNTIME

    if specs and RUNTIME == 'builtin':
        from dsm_runtime import rclpy_alias

        rclpy_alias.install()
    classes = []
    for spec in specs:
        module, sep, name = spec.partition(':')
        if not sep or not module or not name.isidentifier():
            raise MissionError(f"--node '{spec}': expected MODULE:CLASS")
        try:
            classes.append(getattr(importlib.import_module(module), name))
        except (ImportError, AttributeError) as exc:
            raise MissionError(f"--node '{spec}': cannot import: {exc}") from None
    return tuple(classes)


def _realtime(args: argparse.Namespace, mode: Any) -> bool:
    """Free-run or lockstep, from --realtime, --vehicle and a `-p sim.mode:=...`."""
    if mode is None or args.vehicle != 'sim':  # riser_sim has no mode: refused as unknown
        return args.realtime or args.vehicle != 'sim'
    if mode not in ('lockstep', 'realtime'):
        raise MissionError(f"-p 'sim.mode:={mode}': mode must be 'lockstep' or 'realtime'")
    if args.realtime and mode == 'lockstep':
        raise MissionError("-p 'sim.mode:=lockstep' contradicts --realtime")
    return mode == 'realtime'


def overrides_file(plan: MissionPlan, directory: Path) -> Path:
    """The -p overrides of ``plan`` as a parameter file in ``directory``."""
    path = directory / 'overrides.yaml'
    data = {node: {'ros__parameters': values} for node, values in plan.overrides.items()
            if values}
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _parameters_text(files: list[Path]) -> str:
    return '\n'.join(f'# {path}\n{path.read_text()}' for path in files)


# -- progress ------------------------------------------------------------------------------
class Progress:
    """A one-line progress display of simulated time and real-time factor."""

    def __init__(self, duration: float, quiet: bool) -> None:
        self.duration = duration
        self.quiet = quiet
        self.tty = sys.stderr.isatty()
        self.start = time.monotonic()
        self.sim_time = 0.0
        self._last_print = -1.0
        self._next_decile = 0.1

    def update(self, sim_time: float) -> None:
        self.sim_time = sim_time
        if self.quiet:
            return
        wall = time.monotonic() - self.start
        fraction = min(sim_time / self.duration, 1.0)
        if self.tty:
            if wall - self._last_print < 0.2 and fraction < 1.0:
                return
            self._last_print = wall
            bar = '#' * int(30 * fraction)
            print(f'\r[{bar:30s}] {sim_time:7.1f} / {self.duration:.0f} s sim  '
                  f'{wall:6.1f} s wall  RTF {sim_time / max(wall, 1e-9):5.1f}', end='',
                  file=sys.stderr, flush=True)
        elif fraction >= self._next_decile:
            self._next_decile += 0.1
            print(f'progress: {sim_time:.1f} / {self.duration:.0f} s sim, {wall:.1f} s wall, '
                  f'RTF {sim_time / max(wall, 1e-9):.1f}', file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.tty and not self.quiet:
            print(file=sys.stderr)


def _clock_subscription(node: Any, progress: Progress, depth: int = 10) -> None:
    from dsm_runtime.ros import msgs

    node.create_subscription(
        msgs.rosgraph_msgs.Clock, '/clock',
        lambda m: progress.update(m.clock.sec + 1e-9 * m.clock.nanosec), depth)


# -- the two ways of running ---------------------------------------------------------------
def _node_class(graph_node: GraphNode) -> type:
    module, _, name = graph_node.node_class.partition(':')
    return getattr(importlib.import_module(module), name)


def run_inprocess(plan: MissionPlan, params: list[Path], progress: Progress,
                  live: LiveView | None = None) -> int:
    """All nodes and the recorder on one executor in this process (and the Foxglove bridge
    to ``live``, a LiveView); the sim's exit status. The transport is chosen for this
    context alone: the environment (which child processes inherit) is left as it was."""
    from dsm_runtime.bag.recorder import Recorder
    from dsm_runtime.bag.writer_process import BagWriterProcess
    from dsm_runtime.cli.bag import qos_overrides
    from dsm_runtime.ros import rclpy

    with _inprocess_transport():
        rclpy.init(args=_ros_cli(plan, params))
    nodes: list[Any] = []
    writer = None
    try:
        _build_nodes(plan.nodes, nodes)
        _check_declared(plan, nodes)
        _build_user_nodes(plan.user_nodes, nodes)
        # the MCAP encoding, compression and file I/O on another core
        writer = BagWriterProcess(plan.out, custom_data=plan.custom_data)
        # the simulator publishes /clock; with an external vehicle the wall clock rules
        sim_time = rclpy.parameter.Parameter('use_sim_time', value=plan.vehicle == 'sim')
        nodes.append(Recorder(writer, RECORDED_TOPICS, node_name=RECORDER,
                              qos_overrides=qos_overrides(recorder_qos(), 'recorder_qos()'),
                              parameter_overrides=[sim_time]))
        if live is not None:
            nodes.append(_foxglove_bridge(live, sim_time))
        monitor = rclpy.create_node('mission_monitor')
        _clock_subscription(monitor, progress)
        nodes.append(monitor)
        executor = rclpy.executors.SingleThreadedExecutor()
        for node in nodes:
            executor.add_node(node)
        limit = plan.duration if plan.vehicle == 'external' else None
        stop = _spin_until_signal(executor, rclpy, limit)
        return EXIT_SIGNAL_BASE + stop if stop else getattr(nodes[0], 'exit_status', 0)
    finally:
        if writer is not None:
            writer.close()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()


@contextlib.contextmanager
def _inprocess_transport() -> Iterator[None]:
    """DSM_TRANSPORT=inprocess while a context is made (it takes its transport from the
    environment then), and the environment as it was after."""
    previous = os.environ.get('DSM_TRANSPORT')
    os.environ['DSM_TRANSPORT'] = 'inprocess'
    try:
        yield
    finally:
        if previous is None:
            del os.environ['DSM_TRANSPORT']
        else:
            os.environ['DSM_TRANSPORT'] = previous


def _foxglove_bridge(live: LiveView, sim_time: Any) -> FoxgloveBridge:
    from dsm_bringup.foxglove_bridge import FoxgloveBridge

    return FoxgloveBridge(live, parameter_overrides=[sim_time])


def _ros_cli(plan: MissionPlan, params: list[Path]) -> list[str]:
    """The ROS arguments of the nodes built in this process: parameter files and remaps."""
    cli = ['--ros-args'] + [arg for path in params for arg in ('--params-file', str(path))]
    return cli + [arg for node, rules in plan.remaps.items() for source, target in rules
                  for arg in ('-r', f'{node}:{source}:={target}')]


def check_overrides(plan: MissionPlan, params: list[Path]) -> None:
    """Before a multi-process run: build the nodes the command line gives -p in a private
    in-process context, and refuse an undeclared name or a bad value here, before anything
    starts (in its own process a node would ignore a name it does not declare)."""
    from dsm_runtime.ros import rclpy

    nodes: list[Any] = []
    with _inprocess_transport():
        context = rclpy.context.Context()
        try:
            rclpy.init(args=_ros_cli(plan, params), context=context)
            _build_nodes([n for n in plan.nodes if n.name in plan.assigned], nodes,
                         context=context)
            _check_declared(plan, nodes)
        finally:
            for node in nodes:
                node.destroy_node()
            rclpy.try_shutdown(context=context)


def _build_nodes(graph_nodes: Any, nodes: list[Any], **kwargs: Any) -> None:
    """Build the graph's nodes into ``nodes`` (so the caller destroys what was built when
    one fails); a node's configuration error is the mission's."""
    from dsm_runtime.node_support import NodeConfigError

    try:
        for graph_node in graph_nodes:
            nodes.append(_node_class(graph_node)(**kwargs))
    except NodeConfigError as exc:
        raise MissionError(str(exc)) from None


def _build_user_nodes(classes: tuple[type, ...], nodes: list[Any]) -> None:
    """Build each --node class into ``nodes``; a construction failure is one line."""
    for cls in classes:
        try:
            nodes.append(cls())
        except Exception as exc:
            raise MissionError(f'--node {cls.__module__}:{cls.__qualname__}: '
                               f'{type(exc).__name__}: {exc}') from None


def _check_declared(plan: MissionPlan, nodes: list[Any]) -> None:
    """A -p override of a parameter its node does not declare (a typo) is refused."""
    for node in nodes:
        for name in plan.overrides.get(node.get_name(), {}):
            if not node.has_parameter(name):
                raise MissionError(f"-p '{node.get_name()}.{name}': node '{node.get_name()}' "
                                   f"has no parameter '{name}'")


def _spin_until_signal(executor: Any, rclpy: Any, time_limit: float | None) -> int | None:
    """Spin until the simulator shuts the run down or ``time_limit`` s have passed (None), or
    SIGINT / SIGTERM stops it (the signal number). A signal only sets a flag, looked at
    between callbacks: an interrupt raised inside the recorder's write could leave the chunk
    being written half-done."""
    deadline = None if time_limit is None else time.monotonic() + time_limit
    stop: list[int] = []
    # off the main thread (a case of `dsm sweep` on a Dask worker) signals are the host's
    on_main = threading.current_thread() is threading.main_thread()
    previous = {signum: signal.signal(signum, lambda s, _frame: stop.append(s))
                for signum in (signal.SIGINT, signal.SIGTERM) if on_main}
    try:
        while rclpy.ok() and not stop and (deadline is None or time.monotonic() < deadline):
            executor.spin_once(timeout_sec=0.1)
    except rclpy.executors.ExternalShutdownException:
        pass
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
    return stop[0] if stop else None


def recorder_spec(plan: MissionPlan, qos_file: Path) -> Any:
    """The recorder process: `dsm bag record`, or on a ROS 2 machine `ros2 bag record -s mcap`
    with the same topics (the custom data is written into the bag after the run).

    Both stamp what they receive with /clock time when the simulator publishes it, so that a
    bag's log times are the mission's. `ros2 bag record --use-sim-time` subscribes only once
    /clock is non-zero: the lockstep simulator publishes /clock at 1 ns while it waits for the
    start (``lockstep.start_clock``, see :func:`run_processes`)."""
    from dsm_runtime.launch import NodeSpec

    sim_time = ['--use-sim-time'] if plan.vehicle == 'sim' else []
    common = ['-o', str(plan.out), '--qos-profile-overrides-path', str(qos_file)]
    custom = [f'{key}={value}' for key, value in plan.custom_data.items()]
    return NodeSpec('dsm_runtime', 'dsm', label_name=RECORDER,
                    arguments=['bag', 'record', *common, *sim_time, *RECORDED_TOPICS,
                               '--custom-data', *custom],
                    ros_command=['ros2', 'bag', 'record', '-s', 'mcap', '--node-name', RECORDER,
                                 *common, *sim_time, *RECORDED_TOPICS])


def run_processes(plan: MissionPlan, params: list[Path], workdir: Path,
                  progress: Progress, live: LiveView | None = None) -> int:
    """One process per node over DDS (the Foxglove bridge to ``live`` in this one); the
    launcher's exit status (128 + the signal number when a signal stopped it)."""
    from dsm_runtime.launch import Launcher, NodeSpec, ros_available
    from dsm_runtime.ros import rclpy

    qos_file = workdir / 'recorder_qos.yaml'
    qos_file.write_text(yaml.safe_dump(recorder_qos()))
    recorder = recorder_spec(plan, qos_file)
    use_ros = ros_available()
    # ros2 bag record on sim time waits for a non-zero /clock before it subscribes
    start_clock = [{'lockstep.start_clock': True}] if use_ros and not plan.realtime else []
    # In free-run the controllers are respawned when they die (the vehicle's watchdog holds
    # the tracks meanwhile); in lockstep a silent controller is an error the simulator names.
    specs = [recorder] + [NodeSpec(n.package, n.executable, name=n.name,
                                   parameters=[*params, *(start_clock if n is SIM else [])],
                                   remappings=plan.remaps.get(n.name, []),
                                   respawn=plan.realtime and n in CONTROLLERS)
                          for n in plan.nodes]
    rclpy.init(args=[], signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    monitor = rclpy.create_node('mission_monitor')
    # Without a live view this process only shows the progress: it takes the latest /clock a
    # few times a second (a keep-last-1 reader holds it) rather than each of the mission's
    # 10 a simulated second, which on two cores is CPU the nodes lack.
    _clock_subscription(monitor, progress, depth=1 if live is None else 10)
    executor = rclpy.executors.SingleThreadedExecutor()
    executor.add_node(monitor)
    bridge = None
    if live is not None:
        bridge = _foxglove_bridge(live, rclpy.parameter.Parameter(
            'use_sim_time', value=plan.vehicle == 'sim'))
        executor.add_node(bridge)
    stop = threading.Event()
    spinner = threading.Thread(target=_spin_quietly, daemon=True, args=(
        executor, rclpy, stop, None if live is not None else PROGRESS_POLL_PERIOD))
    spinner.start()
    launcher = Launcher(specs, prefer_ros=use_ros)
    try:
        status = launcher.run(time_limit=plan.duration if plan.vehicle == 'external' else None)
        if status == 0 and launcher.stop_signal is not None:
            return EXIT_SIGNAL_BASE + launcher.stop_signal
        return status
    finally:
        stop.set()
        spinner.join(timeout=2.0)
        if live is None and not spinner.is_alive():
            _spin_quietly(executor, rclpy, stop, 0.0)  # the last /clock, for the run's figures
        rclpy.try_shutdown()
        monitor.destroy_node()
        if bridge is not None:
            bridge.destroy_node()


def _spin_quietly(executor: Any, rclpy: Any, stop: threading.Event,
                  period: float | None) -> None:
    """Run the executor's callbacks until ``stop`` (or the context's end): as they come
    (``period`` None), or what is there every ``period`` s (0: once)."""
    with contextlib.suppress(rclpy.executors.ExternalShutdownException):
        if period is None:
            while not stop.is_set() and rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
            return
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.0)
            if stop.wait(period) or not period:
                return


def _live_view(port: int | None) -> LiveView | None:
    """The Foxglove server of ``--foxglove PORT``, bound before anything starts (None
    without the option)."""
    if port is None:
        return None
    from dsm_bringup.foxglove_bridge import LiveView

    live = LiveView(port, {t: TOPIC_TYPES[t] for t in RECORDED_TOPICS}, LATCHED_TOPICS)
    print(f'foxglove: live view on {live.url}', file=sys.stderr, flush=True)
    return live


def run_mission(args: argparse.Namespace) -> int:
    """The `dsm run` verb."""
    from dsm_runtime.bag.metadata import update_custom_data
    from dsm_runtime.ros import RUNTIME

    plan = plan_mission(args)
    transport = 'inprocess' if plan.inprocess else 'dds'
    plan.custom_data.update({
        'dsm.run.runtime': RUNTIME, 'dsm.run.transport': transport,
        'dsm.run.vehicle': plan.vehicle,
        'dsm.run.mode': 'realtime' if plan.realtime else 'lockstep',
        'dsm.run.without': ','.join(args.without),
        'dsm.run.user_nodes': ','.join(args.node),
        'dsm.parameters': _parameters_text(plan.config_files),
        'dsm.overrides': yaml.safe_dump(plan.overrides, sort_keys=False),
    })
    live = _live_view(args.foxglove)
    print(f'mission: {plan.duration:.0f} s, {plan.custom_data["dsm.run.mode"]}, '
          f'{transport}, bag {plan.out}', file=sys.stderr)
    progress = Progress(plan.duration, args.quiet)
    with tempfile.TemporaryDirectory(prefix='dsm_run_') as tmp:
        params = [*plan.config_files, overrides_file(plan, Path(tmp))]
        try:
            if plan.inprocess:
                status = run_inprocess(plan, params, progress, live)
            else:
                check_overrides(plan, params)
                status = run_processes(plan, params, Path(tmp), progress, live)
        finally:
            progress.close()
            if live is not None:
                live.close()
    wall = time.monotonic() - progress.start
    if not (plan.out / 'metadata.yaml').is_file():
        if not plan.out.is_dir() or not any(plan.out.glob('*.mcap')):
            print(f'dsm run: no bag was written to {plan.out}', file=sys.stderr)
            return status or 1
        from dsm_runtime.bag.reindex import reindex

        recovered = reindex(plan.out)  # a recorder that was killed leaves no metadata.yaml
        print(f'dsm run: the recorder left no metadata.yaml; reindexed: '
              f'{recovered.describe()}', file=sys.stderr)
    # a vehicle driver runs on the wall clock and nothing publishes /clock: no simulated
    # time, no real-time factor
    simulated = {'dsm.run.sim_s': f'{progress.sim_time:.3f}',
                 'dsm.run.rtf': f'{progress.sim_time / max(wall, 1e-9):.3f}'
                 } if plan.vehicle == 'sim' else {}
    update_custom_data(plan.out, {
        **plan.custom_data, 'dsm.run.wall_s': f'{wall:.3f}', **simulated,
        'dsm.run.status': str(status)})
    print(f'bag: {plan.out} ({wall:.1f} s wall, exit status {status})', file=sys.stderr)
    if not args.no_analysis:
        from dsm_bringup.analysis import analyze_bag
        from dsm_bringup.analysis.report import format_summary

        metrics = analyze_bag(plan.out, plan.out / 'analysis.json', plan.out / 'plots',
                              plan.out / 'analysis.html')
        print(format_summary(metrics))
        print(f'analysis: {plan.out / "analysis.json"}, {plan.out / "analysis.html"}, plots in '
              f'{plan.out / "plots"}', file=sys.stderr)
    return status
