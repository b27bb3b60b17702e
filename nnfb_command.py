"""The ``nnfb`` command's entry point, outside the ``nnfbctl`` package on purpose: importing
``nnfbctl`` starts JAX (over a second), and Ctrl-C at any moment, that import included, must
end the command with one line and exit status 130, not a traceback.

While the package and the modules of the command are imported nothing has been written, so
Ctrl-C then exits at once (raised as ``KeyboardInterrupt``, an extension module being set up
turns it into an ``ImportError``). Afterwards it is a ``KeyboardInterrupt``, which the commands
handle (an interrupted run keeps what it computed); one arriving inside a garbage-collector
callback (JAX registers one), where Python would print and ignore it, is delivered again just
after.
"""

import gc
import importlib
import os
import signal
import sys
import threading

LIGHT_COMMANDS = ("list", "ls", "show", "--help", "-h", "help")  # no JAX: they read and print
HELP_FLAGS = ("--help", "-h", "--hydra-help")  # nnfb run --help, nnfb design -h: no JAX either
COMMAND_MODULES = {"run": ("nnfbctl.commands.app",), "design": ("nnfbctl.design.app",),
                   "tune": ("nnfbctl.commands.tune", "nnfbctl.config.compose"),
                   "analyze": ("nnfbctl.commands.analyze", "nnfbctl.config.compose")}


def interrupted():
    print("nnfb: interrupted", file=sys.stderr, flush=True)
    return 130


def exit_interrupted(_signum, _frame):
    os._exit(interrupted())


def in_gc_callback(frame):
    callbacks = {getattr(c, "__code__", None) for c in gc.callbacks}
    while frame is not None:
        if frame.f_code in callbacks:
            return True
        frame = frame.f_back
    return False


def raise_interrupt(signum, frame):
    if in_gc_callback(frame):
        threading.Timer(0.01, os.kill, (os.getpid(), signum)).start()
        return
    raise KeyboardInterrupt


def main():
    ours = signal.getsignal(signal.SIGINT) is signal.default_int_handler  # else ignored or
    if ours:                                                              # the caller's
        signal.signal(signal.SIGINT, exit_interrupted)
    command = load_command()
    if ours:
        signal.signal(signal.SIGINT, raise_interrupt)
    try:
        code = command()
    except KeyboardInterrupt:
        code = interrupted()
    except SystemExit as ex:
        code = ex.code
    return finish(code)


def exit_status(code):
    """``sys.exit``'s reading of ``code``: ``None`` is 0, a number itself, anything else is
    printed and 1."""
    if code is None or isinstance(code, int):
        return code or 0
    print(code, file=sys.stderr)
    return 1


def finish(code):
    """Exit with ``code`` once the command is done. When JAX was started and no thread is
    left to wait for, the exit handlers run (JAX's, Rerun's, logging's, temporary folders'),
    the standard streams are flushed and the process ends without the interpreter's teardown
    of JAX, XLA and Rerun, which took 0.4-1 s of every ``nnfb run`` after its last file was
    written. Otherwise, or if a stream cannot be flushed, the usual exit."""
    status = exit_status(code)
    waiting = [t for t in threading.enumerate()
               if not t.daemon and t is not threading.main_thread()]
    if "jax" not in sys.modules or waiting:
        return status
    import atexit

    atexit._run_exitfuncs()
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):  # a closed pipe: Python's own exit reports it
        return status
    os._exit(status)


def load_command():
    """Import the package and the modules of the command named in ``sys.argv``; return the
    command line's ``main``."""
    first = sys.argv[1] if len(sys.argv) > 1 else "--help"
    light = first in LIGHT_COMMANDS or (first in ("run", "design")
                                        and any(a in HELP_FLAGS for a in sys.argv[2:]))
    if light:
        os.environ["_NNFB_WITHOUT_ENGINE"] = "1"
    try:
        from nnfbctl.commands.cli import main as nnfb
    finally:
        os.environ.pop("_NNFB_WITHOUT_ENGINE", None)
    for module in () if light else COMMAND_MODULES.get(first, ()):
        importlib.import_module(module)
    return nnfb


if __name__ == "__main__":
    sys.exit(main())
