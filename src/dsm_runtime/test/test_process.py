"""A dsm process's collector: set before the entry point's work, frozen after it."""

from __future__ import annotations

import subprocess
import sys

from dsm_runtime.process import STARTUP_GC_THRESHOLD

PROBE = '''
import gc, sys
from dsm_runtime.process import run_process

def main():
    print(gc.get_threshold()[0], gc.get_freeze_count(), flush=True)
    return 7

status = run_process(main)
print(gc.get_freeze_count() > 0, flush=True)
sys.exit(status)
'''


def test_the_entry_point_runs_under_the_start_up_threshold_and_leaves_its_objects_frozen():
    # in a process of its own: freezing is for a process's exit, never for the test's
    result = subprocess.run([sys.executable, '-c', PROBE], capture_output=True, text=True,
                            timeout=60)
    during, after = result.stdout.splitlines()
    assert result.returncode == 7
    assert during == f'{STARTUP_GC_THRESHOLD} 0'
    assert after == 'True'
