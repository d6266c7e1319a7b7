"""Run a package's executable, the built-in equivalent of `ros2 run PKG EXE [args]`.

The executable is the console_scripts entry point EXE of the installed distribution PKG
(what colcon installs as lib/PKG/EXE). Usage: python -m dsm_runtime.launch.exec PKG EXE ...
On the built-in runtime, an executable written against plain rclpy runs on it unchanged
(:mod:`dsm_runtime.rclpy_alias`).
"""

from __future__ import annotations

import sys
from importlib import metadata

from .errors import LaunchError


def resolve_executable(package: str, executable: str) -> metadata.EntryPoint:
    """The console_scripts entry point `executable` of distribution `package`."""
    try:
        distribution = metadata.distribution(package)
    except metadata.PackageNotFoundError:
        raise LaunchError(f"package '{package}' not found") from None
    scripts = [ep for ep in distribution.entry_points if ep.group == 'console_scripts']
    for entry_point in scripts:
        if entry_point.name == executable:
            return entry_point
    available = ', '.join(sorted(ep.name for ep in scripts)) or 'none'
    raise LaunchError(f"no executable '{executable}' in package '{package}' "
                      f"(executables: {available})")


def run_executable(package: str, executable: str, args: list[str]) -> int:
    """Call the entry point with sys.argv = [executable, *args]; its exit status."""
    from dsm_runtime.ros import RUNTIME

    if RUNTIME == 'builtin':
        from dsm_runtime import rclpy_alias

        rclpy_alias.install()
    function = resolve_executable(package, executable).load()
    sys.argv = [executable, *args]
    try:
        result = function()
    except SystemExit as exit_:
        result = exit_.code
    except KeyboardInterrupt:
        return 130
    if result is None:
        return 0
    if isinstance(result, int):
        return result
    print(result, file=sys.stderr)
    return 1


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) < 2:
        print('usage: python -m dsm_runtime.launch.exec PACKAGE EXECUTABLE [args ...]',
              file=sys.stderr)
        return 2
    try:
        return run_executable(args[0], args[1], args[2:])
    except LaunchError as err:
        print(f'dsm: error: {err}', file=sys.stderr)
        return 1


if __name__ == '__main__':
    from dsm_runtime.process import run_process

    sys.exit(run_process(main))
