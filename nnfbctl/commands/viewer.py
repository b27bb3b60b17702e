"""Open a recording in the Rerun viewer: native with a display, else the web viewer on
127.0.0.1 only."""

import os
import shutil
import socket
import sys

from nnfbctl.kernel.errors import ConfigError

DEFAULT_PORT = 9090  # the web viewer's; the recording is served on the next port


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


def port_free(port):
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the servers bind
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def any_free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def web_ports(port=None):
    """The web viewer's port and the recording server's: ``port`` and ``port + 1``, refused if
    taken; by default 9090 and 9091, or free ones where those are taken."""
    if port is not None:
        if not 1024 <= port <= 65534:
            raise ConfigError("--port", f"must be from 1024 to 65534 (the recording is served "
                              f"on the next port), got {port}")
        taken = [p for p in (port, port + 1) if not port_free(p)]
        if taken:
            raise ConfigError("--port", f"port {taken[0]} on 127.0.0.1 is in use (the viewer "
                              f"needs {port} and {port + 1}; without --port free ports are "
                              "picked)")
        return port, port + 1
    web = DEFAULT_PORT if port_free(DEFAULT_PORT) else any_free_port()
    grpc = web + 1 if port_free(web + 1) else any_free_port()
    return web, grpc


def web_url(web, grpc):
    return f"http://127.0.0.1:{web}/?url=rerun%2Bhttp://127.0.0.1:{grpc}/proxy"


def web_command(exe, rrd, web, grpc):
    return [exe, "--serve-web", "--bind", "127.0.0.1", "--web-viewer-port", str(web),
            "--port", str(grpc), str(rrd)]


def view(rrd, web=False, port=None):
    exe = rerun_executable()
    if exe is None:
        print("nnfb: error: the rerun executable is not installed (pip install rerun-sdk)",
              file=sys.stderr)
        return 2
    if web or not has_display():
        try:
            web_port, grpc_port = web_ports(port)
        except ConfigError as err:
            print(f"nnfb: error: {err}", file=sys.stderr)
            return 2
        print(f"serving {rrd} to the web viewer at {web_url(web_port, grpc_port)}  "
              "(Ctrl-C to stop)", flush=True)
        cmd = web_command(exe, rrd, web_port, grpc_port)
        os.environ.setdefault("RUST_LOG", "warn")  # its own lines repeat the URL (localhost)
    else:
        cmd = [exe, str(rrd)]
    sys.stdout.flush()
    os.execv(cmd[0], cmd)
