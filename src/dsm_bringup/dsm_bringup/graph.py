"""The mission's node graph: who runs, what each node subscribes, what is recorded."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class GraphNode:
    """One node of the mission: its ROS package, executable, class and subscriptions."""

    name: str
    package: str
    executable: str
    node_class: str  # 'module:Class', for the in-process run
    subscribes: tuple[str, ...]


SIM = GraphNode('sim', 'dsm_sim', 'sim', 'dsm_sim.nodes.sim:SimNode',
                ('/vehicle/track_cmd', '/vessel/setpoint', '/vehicle/tracking_error',
                 '/vehicle/speed_setpoint'))
RISER_SIM = GraphNode('sim', 'dsm_sim', 'riser_sim', 'dsm_sim.nodes.riser_sim:RiserSimNode',
                      ('/vehicle/odom', '/vessel/setpoint'))
CONTROLLERS = (
    GraphNode('path_tracker', 'dsm_control', 'path_tracker',
              'dsm_control.nodes.path_tracker:PathTrackerNode', ('/vehicle/odom',)),
    GraphNode('speed_controller', 'dsm_control', 'speed_controller',
              'dsm_control.nodes.speed_controller:SpeedControllerNode',
              ('/vehicle/tracking_error',)),
    GraphNode('ratio_controller', 'dsm_control', 'ratio_controller',
              'dsm_control.nodes.ratio_controller:RatioControllerNode',
              ('/vehicle/tracking_error', '/vehicle/speed_setpoint')),
    GraphNode('vessel_planner', 'dsm_control', 'vessel_planner',
              'dsm_control.nodes.vessel_planner:VesselPlannerNode',
              ('/vehicle/odom', '/buffer/pose')),
)

RECORDED_TOPICS = (
    '/clock', '/tf', '/vehicle/odom', '/vehicle/track_slip', '/vehicle/tracking_error',
    '/vehicle/speed_setpoint', '/vehicle/track_cmd', '/riser/state', '/riser/vehicle_wrench',
    '/riser/markers', '/buffer/pose', '/vessel/odom', '/vessel/setpoint', '/mission/path',
    '/sim/events',
)
LATCHED_TOPICS = ('/mission/path',)
RECORDER = 'recorder'


def lockstep_start() -> dict[str, list[str]]:
    """The simulator's lockstep start condition in a mission: every controller by name (a
    node run in place of one left out carries its name) and the recorder are up, and the
    recorder has subscribed."""
    return {'lockstep.wait_for_nodes': [n.name for n in CONTROLLERS] + [RECORDER],
            'lockstep.wait_subscribers': recorder_only_topics((SIM, *CONTROLLERS),
                                                              RECORDED_TOPICS)}


def recorder_only_topics(nodes: tuple[GraphNode, ...], recorded: tuple[str, ...]) -> list[str]:
    """'topic=1' for each recorded topic no node subscribes: once all of them have a
    subscriber, the recorder has subscribed (it takes every wanted topic it sees in one pass,
    and the simulator's topics are the last to appear), so the simulator may start."""
    consumed = {topic for node in nodes for topic in node.subscribes}
    return [f'{topic}=1' for topic in recorded
            if topic not in consumed and topic not in LATCHED_TOPICS]
