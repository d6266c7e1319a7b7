"""Work shared with a forked child on a second core: the child inherits what this process
holds (the bag's index, the series, matplotlib imported before the fork) rather than having
it pickled, and sends its result back through a pipe."""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import TypeVar

Here = TypeVar('Here')
There = TypeVar('There')


def _cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def can_fork() -> bool:
    """Whether a forked child can work beside this process: fork exists, a second core is
    there, no other thread runs (whose locks the child would inherit held) and this process
    may have children (a daemonic one may not)."""
    return ('fork' in multiprocessing.get_all_start_methods() and _cores() > 1
            and threading.active_count() == 1 and not multiprocessing.current_process().daemon)


def _child(work: Callable[[], There], sender: Connection) -> None:
    """The child's part: ``work()`` sent back; on an error nothing is sent (the parent does
    the work again and reports the error once, as its own)."""
    try:
        result = work()
    except BaseException:
        os._exit(1)
    sender.send(result)
    sender.close()


def split(here: Callable[[], Here], there: Callable[[], There]) -> tuple[Here, There]:
    """(``here()``, ``there()``): ``there`` in a forked child while this process computes
    ``here`` where ``can_fork()``, else both here. If the child dies or fails, ``there()`` is
    computed here (an error it meets is raised here); an error of ``here()`` is raised with
    the child ended."""
    if not can_fork():
        return here(), there()
    context = multiprocessing.get_context('fork')
    receiver, sender = context.Pipe(duplex=False)
    child = context.Process(target=_child, args=(there, sender), daemon=True)
    child.start()
    sender.close()
    try:
        mine = here()
        try:
            theirs = receiver.recv()
        except EOFError:  # the child died: its share done here
            theirs = there()
    except BaseException:
        child.terminate()
        raise
    finally:
        receiver.close()
        child.join()
    return mine, theirs
