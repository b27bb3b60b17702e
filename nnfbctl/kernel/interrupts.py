"""SIGINT and SIGTERM in nnfb's processes.

Both stop a run or a sweep as Ctrl-C does (a ``KeyboardInterrupt``: what is finished is kept,
the rest is recorded as interrupted), and the exit status tells which came: 130 or 143. While a
run folder's outputs are written, both are held and acted on once the folder is complete; so
they are while JAX traces and compiles a simulation, where an exception raised inside JAX's own
code leaves its tracing state half-changed (what is compiled after it, in the clean-up of an
interrupted sweep, could abort inside LLVM or crash the process at exit). One that comes inside
a garbage-collector or weak-reference callback, where Python would print the exception and drop
it (the run then went on to its end and exited with 0), is sent again just after.
"""

import os
import signal
import sys
import threading
from contextlib import contextmanager

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_received = []  # the stop signals this process got, in order


def _interrupt(signum, _frame):
    _received.append(signum)
    raise KeyboardInterrupt


def _sent_again(unraisable, python_hook):
    """``sys.unraisablehook`` within :func:`handled`: a stop signal raised where Python cannot
    raise it (a garbage-collector or weak-reference callback, a ``__del__``), which Python would
    print and drop, is sent again 10 ms later instead, to be raised where it can be."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt) and _received:
        threading.Timer(0.01, os.kill, (os.getpid(), _received[-1])).start()
        return
    python_hook(unraisable)


@contextmanager
def handled():
    """Within the block SIGTERM stops as Ctrl-C does (a signal ignored on purpose stays
    ignored); the handlers are restored after it, so that a signal while the process exits
    is not an exception in its clean-up, and the signals received are forgotten."""
    _received.clear()
    previous = {signum: signal.getsignal(signum) for signum in STOP_SIGNALS}
    python_hook = sys.unraisablehook
    sys.unraisablehook = lambda unraisable: _sent_again(unraisable, python_hook)
    for signum, handler in previous.items():
        if handler is not signal.SIG_IGN:
            signal.signal(signum, _interrupt)
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        sys.unraisablehook = python_hook
        _received.clear()


def received():
    """Whether a stop signal came (since :func:`handled` began)."""
    return bool(_received)


def raise_if_received():
    """Raise ``KeyboardInterrupt`` if a stop signal came since :func:`handled` began. A long
    loop calls it at each step, so that a signal whose exception a library swallowed (its C
    code clearing errors, say) still stops the work at the next step instead of being lost."""
    if _received:
        raise KeyboardInterrupt


def exit_status():
    """128 + the last stop signal received: 130 for Ctrl-C (also the default), 143 for SIGTERM."""
    return 128 + (_received[-1] if _received else signal.SIGINT)


class HeldInterrupt(KeyboardInterrupt):
    """A stop signal that came while outputs were written (or a simulation was compiled), raised
    once they are complete."""


@contextmanager
def held():
    """Hold SIGINT and SIGTERM while the block runs; if one came, raise :class:`HeldInterrupt`
    after the block completes. Ignored signals stay ignored; outside the main thread (where no
    handler can be set) nothing is held."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    came = []
    previous = {}
    for signum in STOP_SIGNALS:
        handler = signal.getsignal(signum)
        if handler is not None and handler is not signal.SIG_IGN:
            previous[signum] = signal.signal(signum, lambda s, _frame: came.append(s))
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        _received.extend(came)
    if came:
        raise HeldInterrupt
