"""Imported first by the fork server of :mod:`bench.parallel.workers` (its preload): the
server is SIGKILLed when the command that started it exits.

The standard library's server leaves once every process that may ask it for a worker is
gone, and its own workers count among those: after a SIGKILL of the command, the server
would wait for the workers and they, dying with their parent, for the server.  So the
server dies with the command (SIGKILL: it holds SIGTERM blocked, as it was started; it
has nothing to clean up), and then each worker with the server.  It also puts back the
command's ``PYTHONSAFEPATH`` and ``PYTHONPATH`` (set only for the server's own imports), so
that a worker's environment is the command's.  Imported anywhere else
(where :data:`~bench.parallel.workers.COMMAND_PID_ENV` does not name this process's
parent), it does nothing.
"""

from __future__ import annotations

import json
import os
import signal

from bench.parallel.workers import COMMAND_PID_ENV, parent_death_signal


def _die_with_command() -> None:
    told = os.environ.pop(COMMAND_PID_ENV, None)      # not passed on to the workers
    if told is None:
        return
    command, *paths = json.loads(told)
    for key, value in zip(("PYTHONSAFEPATH", "PYTHONPATH"), paths):   # the workers' environment
        if value is None:                                              # is the command's
            os.environ.pop(key, None)
        else:
            os.environ[key] = value
    if command != os.getppid():
        return
    if parent_death_signal(signal.SIGKILL) and os.getppid() != command:
        os._exit(0)                     # the command exited before the request was made


_die_with_command()
