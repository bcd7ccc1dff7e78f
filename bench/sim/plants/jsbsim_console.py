"""JSBSim's console output, captured instead of printed (jsbsim >= 1.3 logger API).

JSBSim prints its load messages and its trim report even at debug level 0; every
plant that loads or trims a model does it inside :func:`quiet_jsbsim`, and a trim
failure's text (which axes were not trimmable) is read from what it captured.
"""

from __future__ import annotations

import contextlib

import jsbsim


class CapturingLogger(jsbsim.FGLogger):
    """A JSBSim log backend that keeps the messages instead of printing them."""

    def __init__(self):
        super().__init__()
        self.parts: list[str] = []

    def set_level(self, level):  # noqa: D102 - FGLogger interface
        pass

    def file_location(self, filename, line):  # noqa: D102
        pass

    def message(self, message):  # noqa: D102
        self.parts.append(message)

    def format(self, fmt):  # noqa: D102
        pass

    def flush(self):  # noqa: D102
        pass


@contextlib.contextmanager
def quiet_jsbsim(captured: list | None = None):
    """Route JSBSim's console output to a :class:`CapturingLogger` for the block.

    The thread's previous logger is restored afterwards; the text is appended to
    ``captured`` if given.
    """
    previous = jsbsim.get_logger()
    logger = CapturingLogger()
    jsbsim.set_logger(logger)
    try:
        yield logger
    finally:
        jsbsim.set_logger(previous)
        if captured is not None:
            captured.append("".join(logger.parts))
