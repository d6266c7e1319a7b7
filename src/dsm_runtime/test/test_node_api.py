"""The built-in runtime's API has rclpy's (Jazzy, rclpy 7.1) names and parameter lists."""

from __future__ import annotations

import inspect

import pytest

from dsm_runtime import rclpy_compat as rclpy
from dsm_runtime.rclpy_compat import clock, duration, event_handler, executors, node, qos, time

# (callable, parameter names in order, keyword-only names) as rclpy 7.1 declares them
SIGNATURES = [
    (rclpy.init, [], ['args', 'context', 'domain_id', 'signal_handler_options']),
    (rclpy.ok, [], ['context']),
    (rclpy.spin, ['node', 'executor'], []),
    (rclpy.spin_once, ['node'], ['executor', 'timeout_sec']),
    (rclpy.spin_until_future_complete, ['node', 'future', 'executor', 'timeout_sec'], []),
    (rclpy.create_node, ['node_name'], [
        'context', 'cli_args', 'namespace', 'use_global_arguments', 'enable_rosout',
        'start_parameter_services', 'parameter_overrides', 'allow_undeclared_parameters',
        'automatically_declare_parameters_from_overrides', 'enable_logger_service']),
    (node.Node.__init__, ['self', 'node_name'], [
        'context', 'cli_args', 'namespace', 'use_global_arguments', 'enable_rosout',
        'start_parameter_services', 'parameter_overrides', 'allow_undeclared_parameters',
        'automatically_declare_parameters_from_overrides', 'enable_logger_service']),
    (node.Node.create_publisher, ['self', 'msg_type', 'topic', 'qos_profile'],
     ['callback_group', 'event_callbacks', 'qos_overriding_options', 'publisher_class']),
    (node.Node.create_subscription, ['self', 'msg_type', 'topic', 'callback', 'qos_profile'],
     ['callback_group', 'event_callbacks', 'qos_overriding_options', 'raw']),
    (node.Node.create_timer, ['self', 'timer_period_sec', 'callback', 'callback_group', 'clock',
                              'autostart'], []),
    (node.Node.create_rate, ['self', 'frequency', 'clock'], []),
    (node.Node.declare_parameter, ['self', 'name', 'value', 'descriptor', 'ignore_override'], []),
    (node.Node.declare_parameters, ['self', 'namespace', 'parameters', 'ignore_override'], []),
    (node.Node.get_parameter, ['self', 'name'], []),
    (node.Node.get_parameter_or, ['self', 'name', 'alternative_value'], []),
    (node.Node.get_parameters, ['self', 'names'], []),
    (node.Node.has_parameter, ['self', 'name'], []),
    (node.Node.set_parameters, ['self', 'parameter_list'], []),
    (node.Node.add_on_set_parameters_callback, ['self', 'callback'], []),
    (node.Node.destroy_publisher, ['self', 'publisher'], []),
    (node.Node.destroy_subscription, ['self', 'subscription'], []),
    (node.Node.destroy_timer, ['self', 'timer'], []),
    (node.Node.count_publishers, ['self', 'topic_name'], []),
    (node.Node.count_subscribers, ['self', 'topic_name'], []),
    (node.Node.get_topic_names_and_types, ['self', 'no_demangle'], []),
    (time.Time.__init__, ['self'], ['seconds', 'nanoseconds', 'clock_type']),
    (duration.Duration.__init__, ['self'], ['seconds', 'nanoseconds']),
    (clock.Clock.create_jump_callback, ['self', 'threshold'], ['pre_callback', 'post_callback']),
    (clock.Clock.sleep_for, ['self', 'rel_time', 'context'], []),
    (clock.Clock.sleep_until, ['self', 'until', 'context'], []),
    (executors.SingleThreadedExecutor.__init__, ['self'], ['context']),
    (executors.MultiThreadedExecutor.__init__, ['self', 'num_threads'], ['context']),
    (executors.Executor.spin_once, ['self', 'timeout_sec'], []),
    (executors.Executor.spin_until_future_complete, ['self', 'future', 'timeout_sec'], []),
    (executors.Executor.shutdown, ['self', 'timeout_sec'], []),
    (event_handler.PublisherEventCallbacks.__init__, ['self'], [
        'deadline', 'liveliness', 'incompatible_qos', 'incompatible_type', 'matched',
        'use_default_callbacks']),
    (event_handler.SubscriptionEventCallbacks.__init__, ['self'], [
        'deadline', 'incompatible_qos', 'liveliness', 'message_lost', 'incompatible_type',
        'matched', 'use_default_callbacks']),
]


@pytest.mark.parametrize(('function', 'positional', 'keyword_only'), SIGNATURES,
                         ids=[s[0].__qualname__ for s in SIGNATURES])
def test_signature_matches_rclpy(function, positional, keyword_only):
    parameters = inspect.signature(function).parameters.values()
    assert [p.name for p in parameters if p.kind == p.POSITIONAL_OR_KEYWORD] == positional
    assert [p.name for p in parameters if p.kind == p.KEYWORD_ONLY] == keyword_only


def test_module_and_member_names():
    for name in ('node', 'qos', 'time', 'duration', 'clock', 'parameter', 'executors',
                 'serialization', 'logging', 'exceptions', 'task', 'event_handler'):
        assert hasattr(rclpy, name)
    for name in ('ReliabilityPolicy', 'DurabilityPolicy', 'HistoryPolicy', 'LivelinessPolicy',
                 'qos_profile_sensor_data', 'qos_profile_default', 'qos_profile_system_default',
                 'qos_profile_services_default', 'qos_profile_parameters',
                 'qos_profile_parameter_events', 'qos_profile_action_status_default',
                 'qos_profile_best_available', 'qos_profile_unknown'):
        assert hasattr(qos, name), name
    assert [p.name for p in qos.ReliabilityPolicy] == [
        'SYSTEM_DEFAULT', 'RELIABLE', 'BEST_EFFORT', 'UNKNOWN', 'BEST_AVAILABLE']
    assert [p.name for p in clock.ClockType] == [
        'UNINITIALIZED', 'ROS_TIME', 'SYSTEM_TIME', 'STEADY_TIME']
    assert [t.name for t in rclpy.parameter.Parameter.Type] == [
        'NOT_SET', 'BOOL', 'INTEGER', 'DOUBLE', 'STRING', 'BYTE_ARRAY', 'BOOL_ARRAY',
        'INTEGER_ARRAY', 'DOUBLE_ARRAY', 'STRING_ARRAY']
    for name in ('InvalidNamespaceException', 'InvalidNodeNameException',
                 'InvalidParameterException', 'InvalidParameterTypeException',
                 'InvalidParameterValueException', 'InvalidServiceNameException',
                 'InvalidTopicNameException', 'NameValidationException',
                 'NoTypeSupportImportedException', 'NotInitializedException',
                 'ParameterAlreadyDeclaredException', 'ParameterException',
                 'ParameterImmutableException', 'ParameterNotDeclaredException',
                 'ParameterUninitializedException', 'ROSInterruptException'):
        assert issubclass(getattr(rclpy.exceptions, name), Exception), name
    for name in ('debug', 'info', 'warn', 'warning', 'error', 'fatal', 'log', 'get_child',
                 'set_level', 'get_effective_level', 'is_enabled_for'):
        assert callable(getattr(rclpy.logging.get_logger('x'), name)), name


def test_node_before_init_is_refused():
    with pytest.raises(rclpy.exceptions.NotInitializedException):
        rclpy.create_node('early', context=rclpy.Context())
