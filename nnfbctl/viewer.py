"""Open a recording in the Rerun viewer: native with a display, else the web viewer on
127.0.0.1 only."""

import os
import shutil
import sys


def rerun_executable():
    """The viewer binary itself (not its Python wrapper), so that it can replace this process
    and a signal to nnfb reaches it."""
    try:
        import rerun_cli

        binary = os.path.join(os.path.dirname(rerun_cli.__file__), "rerun")
        if os.access(binary, os.X_OK):
            return binary
    except ImportError:
        pass
    here = os.path.join(os.path.dirname(sys.executable), "rerun")
    return here if os.path.exists(here) else shutil.which("rerun")


def has_display():
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def web_command(exe, rrd, port):
    return [exe, "--serve-web", "--bind", "127.0.0.1", "--web-viewer-port", str(port),
            "--port", str(port + 1), str(rrd)]


def view(rrd, web=False, port=9090):
    exe = rerun_executable()
    if exe is None:
        print("nnfb: error: the rerun executable is not installed (pip install rerun-sdk)",
              file=sys.stderr)
        return 2
    if web or not has_display():
        url = f"http://127.0.0.1:{port}/?url=rerun%2Bhttp://127.0.0.1:{port + 1}/proxy"
        print(f"serving {rrd} to the web viewer at {url}  (Ctrl-C to stop)", flush=True)
        cmd = web_command(exe, rrd, port)
    else:
        cmd = [exe, str(rrd)]
    sys.stdout.flush()
    os.execv(cmd[0], cmd)
