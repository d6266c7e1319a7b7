"""rclpy.node: Node with publishers, subscriptions, timers, parameters, clock and logger."""

from __future__ import annotations

import functools
import time
import warnings
from collections.abc import Callable, Iterator
from typing import Any

from dsm_runtime import messages
from dsm_runtime.arguments import (
    expand_topic_name,
    normalize_namespace,
    parse_ros_args,
    remap_topic,
    resolve_node_identity,
    validate_node_name,
)
from dsm_runtime.params_file import parameter_overrides as overrides_for_node

from .clock import Clock, ROSClock
from .clock_type import ClockType
from .context import Context, get_default_context
from .exceptions import (
    InvalidParameterException,
    InvalidParameterTypeException,
    InvalidParameterValueException,
    NotInitializedException,
    ParameterAlreadyDeclaredException,
    ParameterImmutableException,
    ParameterNotDeclaredException,
    ParameterOverrideTypeError,
    ParameterUninitializedException,
)
from .logging import RcutilsLogger, get_logger
from .parameter import PARAMETER_SEPARATOR_STRING, Parameter
from .publisher import Publisher
from .qos import QoSProfile, ReliabilityPolicy, qos_from_depth_or_profile
from .subscription import Subscription
from .time import Time
from .timer import Rate, Timer, period_ns

__all__ = ['Node']

CLOCK_TOPIC = '/clock'
USE_SIM_TIME = 'use_sim_time'


def _descriptor_class() -> type:
    return messages.get_message('rcl_interfaces/msg/ParameterDescriptor')


def _result(successful: bool, reason: str = '') -> object:
    return messages.get_message('rcl_interfaces/msg/SetParametersResult')(
        successful=successful, reason=reason)


class Node:
    """A participant of the ROS graph (rclpy.node.Node API)."""

    PARAM_REL_TOL = 1e-6

    def __init__(self, node_name: str, *, context: Context | None = None,
                 cli_args: list[str] | None = None, namespace: str | None = None,
                 use_global_arguments: bool = True, enable_rosout: bool = True,
                 start_parameter_services: bool = True,
                 parameter_overrides: list[Parameter] | None = None,
                 allow_undeclared_parameters: bool = False,
                 automatically_declare_parameters_from_overrides: bool = False,
                 enable_logger_service: bool = False) -> None:
        self._context = get_default_context() if context is None else context
        if not self._context.ok():
            raise NotInitializedException('cannot create node')
        validate_node_name(node_name)
        local = parse_ros_args(cli_args) if cli_args else None
        argument_sets = ([self._context.arguments] if use_global_arguments else []) + \
            ([local] if local is not None else [])
        # rcl: the node's own rules take precedence over the global ones
        self._rules = [rule for args in reversed(argument_sets)
                       for rule in args.rules_for(node_name)]
        self._name, self._namespace = resolve_node_identity(
            self._rules, node_name, normalize_namespace(namespace))
        self._allow_undeclared_parameters = allow_undeclared_parameters
        self._overrides: dict[str, Parameter] = {
            name: Parameter(name, value=value) for name, value in
            overrides_for_node(argument_sets, self._name, self._namespace).items()}
        for parameter in parameter_overrides or []:
            self._overrides[parameter.name] = parameter
        self._parameters: dict[str, Parameter] = {}
        self._descriptors: dict[str, object] = {}
        self._pre_set_callbacks: list[Callable] = []
        self._on_set_callbacks: list[Callable] = []
        self._post_set_callbacks: list[Callable] = []
        self._publishers: list[Publisher] = []
        self._subscriptions: list[Subscription] = []
        self._timers: list[Timer] = []
        self._clock = ROSClock()
        self._clock_sub: Subscription | None = None
        # rcl's logger name: namespace tokens and node name joined by dots ('vehicle.sim')
        tokens = [t for t in self._namespace.split('/') if t]
        self._logger = get_logger('.'.join([*tokens, self._name]))
        self.executor: object = None
        self._destroyed = False
        self._context.transport.add_node(self._name, self._namespace)
        self._context.nodes.append(self)
        try:
            self.declare_parameter(USE_SIM_TIME, False)
            self._apply_use_sim_time(self.get_parameter(USE_SIM_TIME).value)
            if automatically_declare_parameters_from_overrides:
                for name, parameter in self._overrides.items():
                    if not self.has_parameter(name):
                        self.declare_parameter(name, parameter.value)
        except BaseException:
            self.destroy_node()
            raise

    # --- identity -------------------------------------------------------------------------

    @property
    def context(self) -> Context:
        return self._context

    @property
    def handle(self) -> Node:
        return self

    @property
    def publishers(self) -> Iterator[Publisher]:
        yield from self._publishers

    @property
    def subscriptions(self) -> Iterator[Subscription]:
        yield from self._subscriptions

    @property
    def timers(self) -> list[Timer]:
        return self._timers

    def get_name(self) -> str:
        return self._name

    def get_namespace(self) -> str:
        return self._namespace

    def get_fully_qualified_name(self) -> str:
        return f"{self._namespace.rstrip('/')}/{self._name}"

    def get_logger(self) -> RcutilsLogger:
        return self._logger

    def get_clock(self) -> Clock:
        return self._clock

    def resolve_topic_name(self, topic: str, *, only_expand: bool = False) -> str:
        """Expand a topic name with the node's namespace, then apply remapping rules."""
        expanded = expand_topic_name(topic, self._name, self._namespace)
        if only_expand:
            return expanded
        return remap_topic(self._rules, expanded, self._name, self._namespace)

    # --- publishers and subscriptions -------------------------------------------------------

    def create_publisher(self, msg_type: type, topic: str, qos_profile: QoSProfile | int, *,
                         callback_group: object = None, event_callbacks: object = None,
                         qos_overriding_options: object = None,
                         publisher_class: type = Publisher) -> Publisher:
        """A publisher of ``msg_type`` on ``topic``."""
        qos = qos_from_depth_or_profile(qos_profile)
        type_name = messages.type_name_of(msg_type)
        resolved = self.resolve_topic_name(topic)
        endpoint = self._context.transport.create_publisher(
            (self._name, self._namespace), resolved, type_name, qos)
        publisher = publisher_class(endpoint, msg_type, resolved, qos, self)
        self._publishers.append(publisher)
        return publisher

    def create_subscription(self, msg_type: type, topic: str, callback: Callable[[Any], None],
                            qos_profile: QoSProfile | int, *, callback_group: object = None,
                            event_callbacks: object = None,
                            qos_overriding_options: object = None,
                            raw: bool = False) -> Subscription:
        """A subscription; ``callback(msg)`` runs inside spin (``raw``: CDR bytes)."""
        qos = qos_from_depth_or_profile(qos_profile)
        type_name = messages.type_name_of(msg_type)
        resolved = self.resolve_topic_name(topic)
        subscription = Subscription(msg_type, resolved, callback, qos, raw, self)
        deliver = self._context.deliver

        if subscription.with_info:
            def enqueue(msg: object) -> None:
                deliver(subscription, (msg, time.time_ns()))
        else:
            enqueue = functools.partial(deliver, subscription)  # no Python frame per message

        # registered before the endpoint exists: transient-local history may arrive at once
        self._subscriptions.append(subscription)
        try:
            subscription._attach(self._context.transport.create_subscription(
                (self._name, self._namespace), resolved, type_name, qos, enqueue, raw))
        except BaseException:
            self._subscriptions.remove(subscription)
            raise
        return subscription

    def create_timer(self, timer_period_sec: float, callback: Callable[[], None] | None,
                     callback_group: object = None, clock: Clock | None = None,
                     autostart: bool = True) -> Timer:
        """A timer calling back every ``timer_period_sec`` of the node's clock."""
        timer = Timer(callback, period_ns(timer_period_sec),
                      self._clock if clock is None else clock, autostart=autostart, node=self)
        self._timers.append(timer)
        if self.executor is not None:
            self.executor.wake()
        return timer

    def create_rate(self, frequency: float, clock: Clock | None = None) -> Rate:
        """A Rate whose ``sleep()`` keeps a loop at ``frequency`` (needs spinning)."""
        if frequency <= 0:
            raise ValueError('frequency must be > 0')
        timer = self.create_timer(1.0 / frequency, None, clock=clock)
        return Rate(timer, context=self._context)

    def destroy_publisher(self, publisher: Publisher) -> bool:
        if publisher in self._publishers:
            self._publishers.remove(publisher)
            publisher._destroy_endpoint()
            return True
        return False

    def destroy_subscription(self, subscription: Subscription) -> bool:
        if subscription in self._subscriptions:
            self._subscriptions.remove(subscription)
            subscription._destroy_endpoint()
            return True
        return False

    def destroy_timer(self, timer: Timer) -> bool:
        if timer in self._timers:
            self._timers.remove(timer)
            timer._destroyed = True
            return True
        return False

    def destroy_rate(self, rate: Rate) -> bool:
        rate.destroy()
        return True

    def destroy_node(self) -> None:
        """Destroy every entity of the node and leave the graph."""
        if self._destroyed:
            return
        self._destroyed = True
        for publisher in list(self._publishers):
            self.destroy_publisher(publisher)
        for subscription in list(self._subscriptions):
            self.destroy_subscription(subscription)
        for timer in list(self._timers):
            self.destroy_timer(timer)
        if self.executor is not None:
            self.executor.remove_node(self)
        if self in self._context.nodes:
            self._context.nodes.remove(self)
            self._context.transport.remove_node(self._name, self._namespace)

    # --- graph ----------------------------------------------------------------------------

    def get_topic_names_and_types(self, no_demangle: bool = False) -> list[tuple[str, list[str]]]:
        return self._context.transport.topic_names_and_types()

    def get_node_names(self) -> list[str]:
        return [name for name, _ns in self._context.transport.node_names_and_namespaces()]

    def get_node_names_and_namespaces(self) -> list[tuple[str, str]]:
        return self._context.transport.node_names_and_namespaces()

    def count_publishers(self, topic_name: str) -> int:
        return self._context.transport.count_publishers(self.resolve_topic_name(topic_name))

    def count_subscribers(self, topic_name: str) -> int:
        return self._context.transport.count_subscribers(self.resolve_topic_name(topic_name))

    # --- sim time -------------------------------------------------------------------------

    def _apply_use_sim_time(self, enabled: bool) -> None:
        if enabled and self._clock_sub is None:
            clock_type = messages.get_message('rosgraph_msgs/msg/Clock')
            self._clock_sub = self.create_subscription(
                clock_type, CLOCK_TOPIC, self._on_clock,
                QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        elif not enabled and self._clock_sub is not None:
            self.destroy_subscription(self._clock_sub)
            self._clock_sub = None
        self._clock._set_ros_time_is_active(enabled)

    def _on_clock(self, msg: object) -> None:
        self._clock.set_ros_time_override(Time.from_msg(msg.clock, ClockType.ROS_TIME))

    # --- parameters -----------------------------------------------------------------------

    def declare_parameter(self, name: str, value: Any = None, descriptor: object = None,
                          ignore_override: bool = False) -> Parameter:
        """Declare a parameter; an override from files / -p replaces the default value."""
        if value is None and descriptor is None:
            args: tuple = (name,)
        else:
            args = (name, value, _descriptor_class()() if descriptor is None else descriptor)
        return self.declare_parameters('', [args], ignore_override)[0]

    def declare_parameters(self, namespace: str, parameters: list[tuple],
                           ignore_override: bool = False) -> list[Parameter]:
        """Declare ``namespace.name`` for each (name[, value or Type[, descriptor]])."""
        descriptor_class = _descriptor_class()
        declared: list[tuple[Parameter, object]] = []
        for index, entry in enumerate(parameters):
            if not 1 <= len(entry) <= 3:
                raise TypeError(f'Invalid parameter tuple length at index {index} in '
                                f'parameters list: {entry}; expecting length between 1 and 3')
            name = entry[0]
            if not isinstance(name, str):
                raise TypeError(f'First element {name} at index {index} in parameters list '
                                'is not a str.')
            if namespace:
                name = f'{namespace}.{name}'
            if not name or name.startswith('.') or name.endswith('.') or '..' in name:
                raise InvalidParameterException(name)
            second = entry[1] if len(entry) > 1 else None
            descriptor = entry[2] if len(entry) > 2 else descriptor_class()
            if not isinstance(descriptor, descriptor_class):
                raise TypeError(f'Third element {descriptor} at index {index} in parameters '
                                'list is not a ParameterDescriptor.')
            if len(entry) == 1:
                warnings.warn(f"when declaring parameter named '{name}', declaring a parameter "
                              'only providing its name is deprecated', stacklevel=3)
                descriptor.dynamic_typing = True
            value = None
            if isinstance(second, Parameter.Type):
                if second == Parameter.Type.NOT_SET:
                    raise ValueError(f'Cannot declare parameter {{{name}}} as statically typed '
                                     'of type NOT_SET')
                if descriptor.dynamic_typing:
                    raise ValueError(f'When declaring parameter {{{name}}} passing a descriptor '
                                     'with `dynamic_typing=True` is not allowed when the '
                                     'parameter type is provided')
                descriptor.type = second.value
            else:
                value = second
                if not descriptor.dynamic_typing:
                    descriptor.type = Parameter.Type.from_parameter_value(value).value
                    if descriptor.type == Parameter.Type.NOT_SET.value:
                        raise ValueError('Cannot declare a statically typed parameter with '
                                         'default value of type PARAMETER_NOT_SET')
            parameter = Parameter(name, value=value)
            if not ignore_override and name in self._overrides:
                parameter = self._override_for(name, descriptor)
            declared.append((parameter, descriptor))
        already = [p.name for p, _d in declared if p.name in self._parameters]
        if already:
            raise ParameterAlreadyDeclaredException(already)
        for parameter, descriptor in declared:
            result = self._set_atomically([parameter], {parameter.name: descriptor},
                                          allow_not_set=True)
            if not result.successful:
                if result.reason.startswith('Wrong parameter type'):
                    raise InvalidParameterTypeException(
                        parameter, Parameter.Type(descriptor.type).name)
                raise InvalidParameterValueException(parameter.name, parameter.value,
                                                     result.reason)
        return [self._parameters[p.name] for p, _d in declared]

    def _override_for(self, name: str, descriptor: object) -> Parameter:
        override = self._overrides[name]
        if descriptor.dynamic_typing:
            return Parameter(name, value=override.value)
        expected = Parameter.Type(descriptor.type)
        if override.type_ != expected and not expected.check(override.value):
            raise ParameterOverrideTypeError(
                f"parameter '{name}' of node '{self._name}' expects {expected.label}, got "
                f'{override.type_.label} {override.value!r}', override)
        return Parameter(name, expected, override.value)

    def undeclare_parameter(self, name: str) -> None:
        if not self.has_parameter(name):
            raise ParameterNotDeclaredException(name)
        if self._descriptors[name].read_only:
            raise ParameterImmutableException(name)
        del self._parameters[name]
        del self._descriptors[name]

    def has_parameter(self, name: str) -> bool:
        return name in self._parameters

    def get_parameter(self, name: str) -> Parameter:
        if name in self._parameters:
            parameter = self._parameters[name]
            if parameter.type_ != Parameter.Type.NOT_SET or \
                    self._descriptors[name].dynamic_typing:
                return parameter
            raise ParameterUninitializedException(name)
        if self._allow_undeclared_parameters:
            return Parameter(name, Parameter.Type.NOT_SET, None)
        raise ParameterNotDeclaredException(name)

    def get_parameters(self, names: list[str]) -> list[Parameter]:
        if not all(isinstance(name, str) for name in names):
            raise TypeError('All names must be instances of type str')
        return [self.get_parameter(name) for name in names]

    def get_parameter_or(self, name: str,
                         alternative_value: Parameter | None = None) -> Parameter:
        if alternative_value is None:
            alternative_value = Parameter(name, Parameter.Type.NOT_SET)
        parameter = self._parameters.get(name)
        if parameter is None or parameter.type_ == Parameter.Type.NOT_SET:
            return alternative_value
        return parameter

    def get_parameters_by_prefix(self, prefix: str) -> dict[str, Any]:
        if prefix:
            prefix += PARAMETER_SEPARATOR_STRING
        return {name[len(prefix):]: parameter for name, parameter in self._parameters.items()
                if name.startswith(prefix)}

    def get_parameter_type(self, name: str) -> Parameter.Type:
        if name in self._parameters:
            return self._parameters[name].type_
        if self._allow_undeclared_parameters:
            return Parameter.Type.NOT_SET
        raise ParameterNotDeclaredException(name)

    def describe_parameter(self, name: str) -> object:
        if name in self._descriptors:
            return self._descriptors[name]
        if self._allow_undeclared_parameters:
            return _descriptor_class()()
        raise ParameterNotDeclaredException(name)

    def describe_parameters(self, names: list[str]) -> list[object]:
        return [self.describe_parameter(name) for name in names]

    def set_parameters(self, parameter_list: list[Parameter]) -> list[object]:
        """Set parameters one by one; a result per parameter (undeclared raises)."""
        return [self._set_checked([parameter]) for parameter in parameter_list]

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> object:
        """Set all parameters or none; one aggregate result."""
        return self._set_checked(parameter_list)

    def _set_checked(self, parameter_list: list[Parameter]) -> object:
        for callback in self._pre_set_callbacks:
            parameter_list = callback(parameter_list)
        if not parameter_list:
            return _result(False, 'parameter list cannot be empty, this might be due to '
                           'pre_set_parameters_callback modifying the original parameters list.')
        if not self._allow_undeclared_parameters:
            undeclared = [p.name for p in parameter_list if p.name not in self._parameters]
            if undeclared:
                raise ParameterNotDeclaredException(undeclared)
        return self._set_atomically(parameter_list, None, allow_not_set=False)

    def _check_descriptor(self, parameter: Parameter, descriptor: object,
                          check_read_only: bool) -> str | None:
        if check_read_only and descriptor.read_only:
            return f"Trying to set a read-only parameter: {parameter.name}."
        if not descriptor.dynamic_typing and parameter.type_ != Parameter.Type.NOT_SET \
                and parameter.type_.value != descriptor.type \
                and not Parameter.Type(descriptor.type).check(parameter.value):
            return (f"Wrong parameter type, expected '{Parameter.Type(descriptor.type)}' got "
                    f"'{parameter.type_}'")
        value = parameter.value
        if parameter.type_ == Parameter.Type.DOUBLE and descriptor.floating_point_range:
            bounds = descriptor.floating_point_range[0]
            if not _in_range(value, bounds.from_value, bounds.to_value, bounds.step,
                             self.PARAM_REL_TOL):
                return (f'Parameter {parameter.name} out of range: value {value} not within '
                        f'[{bounds.from_value}, {bounds.to_value}] step {bounds.step}')
        if parameter.type_ == Parameter.Type.INTEGER and descriptor.integer_range:
            bounds = descriptor.integer_range[0]
            if not _in_range(value, bounds.from_value, bounds.to_value, bounds.step, 0.0):
                return (f'Parameter {parameter.name} out of range: value {value} not within '
                        f'[{bounds.from_value}, {bounds.to_value}] step {bounds.step}')
        return None

    def _set_atomically(self, parameter_list: list[Parameter],
                        descriptors: dict[str, object] | None, *,
                        allow_not_set: bool) -> object:
        for parameter in parameter_list:
            if descriptors is not None:
                reason = self._check_descriptor(parameter, descriptors[parameter.name], False)
            elif parameter.name in self._descriptors:
                reason = self._check_descriptor(parameter, self._descriptors[parameter.name],
                                                True)
            else:
                reason = None
            if reason:
                return _result(False, reason)
        for callback in self._on_set_callbacks:
            result = callback(parameter_list)
            if not result.successful:
                return result
        for parameter in parameter_list:
            if not allow_not_set and parameter.type_ == Parameter.Type.NOT_SET:
                self._parameters.pop(parameter.name, None)
                self._descriptors.pop(parameter.name, None)
                continue
            if descriptors is not None:
                self._descriptors[parameter.name] = descriptors[parameter.name]
            elif parameter.name not in self._descriptors:
                self._descriptors[parameter.name] = _descriptor_class()(dynamic_typing=True)
            declared = self._descriptors[parameter.name]
            if not declared.dynamic_typing and parameter.type_.value != declared.type \
                    and parameter.type_ != Parameter.Type.NOT_SET:
                parameter = Parameter(parameter.name, Parameter.Type(declared.type),
                                      parameter.value)
            self._parameters[parameter.name] = parameter
            if parameter.name == USE_SIM_TIME and parameter.type_ == Parameter.Type.BOOL:
                self._apply_use_sim_time(parameter.value)
        for callback in self._post_set_callbacks:
            callback(parameter_list)
        return _result(True)

    def add_pre_set_parameters_callback(self, callback: Callable) -> None:
        self._pre_set_callbacks.insert(0, callback)

    def remove_pre_set_parameters_callback(self, callback: Callable) -> None:
        self._pre_set_callbacks.remove(callback)

    def add_on_set_parameters_callback(self, callback: Callable) -> None:
        """Validate parameter changes: callback(list[Parameter]) -> SetParametersResult."""
        self._on_set_callbacks.insert(0, callback)

    def remove_on_set_parameters_callback(self, callback: Callable) -> None:
        self._on_set_callbacks.remove(callback)

    def add_post_set_parameters_callback(self, callback: Callable) -> None:
        self._post_set_callbacks.insert(0, callback)

    def remove_post_set_parameters_callback(self, callback: Callable) -> None:
        self._post_set_callbacks.remove(callback)


def _in_range(value: float, low: float, high: float, step: float, tolerance: float) -> bool:
    def close(a: float, b: float) -> bool:
        return abs(a - b) <= tolerance * max(abs(a), abs(b)) if tolerance else a == b
    if close(value, low) or close(value, high):
        return True
    if not low <= value <= high:
        return False
    if step == 0:
        return True
    steps = round((value - low) / step)
    return close(low + steps * step, value)
