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

LATCHED_TOPICS = ('/mission/path',)
RECORDER = 'recorder'
TOPIC_TYPES = {  # every recorded topic and its type (the live view advertises them up front)
    '/clock': 'rosgraph_msgs/msg/Clock', '/tf': 'tf2_msgs/msg/TFMessage',
    '/vehicle/odom': 'nav_msgs/msg/Odometry',
    '/vehicle/track_slip': 'dsm_interfaces/msg/TrackSlip',
    '/vehicle/tracking_error': 'dsm_interfaces/msg/TrackingError',
    '/vehicle/speed_setpoint': 'dsm_interfaces/msg/SpeedSetpoint',
    '/vehicle/track_cmd': 'dsm_interfaces/msg/TrackCommand',
    '/riser/state': 'dsm_interfaces/msg/RiserState',
    '/riser/vehicle_wrench': 'geometry_msgs/msg/WrenchStamped',
    '/riser/markers': 'visualization_msgs/msg/MarkerArray',
    '/buffer/pose': 'geometry_msgs/msg/PoseStamped', '/vessel/odom': 'nav_msgs/msg/Odometry',
    '/vessel/setpoint': 'geometry_msgs/msg/PoseStamped', '/mission/path': 'nav_msgs/msg/Path',
    '/sim/events': 'dsm_interfaces/msg/SimEvent',
}
RECORDED_TOPICS = tuple(TOPIC_TYPES)


def lockstep_start(readers: int = 1) -> dict[str, list[str]]:
    """The simulator's lockstep start condition in a mission: every controller by name (a
    node run in place of one left out carries its name) and the recorder are up, and the
    recorder has subscribed (``readers``: 2 when the live view's bridge reads too)."""
    return {'lockstep.wait_for_nodes': [n.name for n in CONTROLLERS] + [RECORDER],
            'lockstep.wait_subscribers': recorder_only_topics((SIM, *CONTROLLERS),
                                                              RECORDED_TOPICS, readers)}


def recorder_only_topics(nodes: tuple[GraphNode, ...], recorded: tuple[str, ...],
                         readers: int = 1) -> list[str]:
    """'topic=N' for each recorded topic no node subscribes: once all of them have a
    subscriber, the recorder has subscribed (it takes every wanted topic it sees in one pass,
    and the simulator's topics are the last to appear), so the simulator may start.
    ``readers`` is 2 when the live view's bridge subscribes to them as well."""
    consumed = {topic for node in nodes for topic in node.subscribes}
    return [f'{topic}={readers}' for topic in recorded
            if topic not in consumed and topic not in LATCHED_TOPICS]
