"""Plain rclpy code on the built-in runtime: rclpy_alias.install() in a fresh interpreter."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

USER_CODE = textwrap.dedent('''
    from dsm_runtime import rclpy_alias
    rclpy_alias.install()
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from dsm_interfaces.msg import TrackCommand
    from std_msgs.msg import String
    import dsm_runtime.rclpy_compat as compat

    assert rclpy is compat and Node is compat.node.Node
    assert compat.__spec__.name == 'dsm_runtime.rclpy_compat'  # the runtime is not renamed
    rclpy.init(args=[])
    node = Node('user')
    got = []
    node.create_subscription(String, 'chatter', got.append, 10)
    pub = node.create_publisher(String, 'chatter', 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    pub.publish(String(data='hi'))
    executor.spin_once(timeout_sec=1.0)
    assert [m.data for m in got] == ['hi'], got
    assert TrackCommand().speed_ratio == 0.0
    try:
        from nav_msgs.msg import NoSuchMessage  # noqa: F401
    except ImportError as exc:
        print('ImportError:', exc)
    rclpy.shutdown()
    print('ok')
''')


def test_plain_rclpy_code_runs_on_the_builtin_runtime() -> None:
    env = dict(os.environ, DSM_RUNTIME='builtin', DSM_TRANSPORT='inprocess')
    result = subprocess.run([sys.executable, '-c', USER_CODE], capture_output=True, text=True,
                            env=env, timeout=120)
    assert result.returncode == 0, result.stderr
    assert "ImportError: cannot import name 'NoSuchMessage'" in result.stdout
    assert result.stdout.strip().endswith('ok')


@pytest.mark.parametrize('module', ['not_a_message_package.msg', 'dsm_interfaces.srv'])
def test_other_imports_are_left_alone(module: str) -> None:
    code = (f'from dsm_runtime import rclpy_alias\nrclpy_alias.install()\nimport {module}')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode != 0 and 'ModuleNotFoundError' in result.stderr
