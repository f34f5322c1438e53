"""Child processes that a test interrupts with Ctrl-C (SIGINT).

A shell that starts a job in the background without job control (``make test &``, ``nohup ... &``,
some CI runners) sets SIGINT to "ignore" for it, and every child inherits that: Python then never
installs its KeyboardInterrupt handler, so a test's SIGINT would be silently ignored and the
command would run to its end. ``interruptible`` (a ``preexec_fn``) restores the default, so the
child gets SIGINT as a terminal's Ctrl-C delivers it, whatever the test runner's own disposition.
"""

from __future__ import annotations

import signal


def interruptible() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)
