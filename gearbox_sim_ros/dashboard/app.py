"""``gearbox_dashboard``: a browser dashboard for one or more running simulator nodes.

Examples::

    gearbox_dashboard                                  # the node /gearbox_sim, http://127.0.0.1:8080/
    gearbox_dashboard --namespace /rig1 --namespace /rig2 --port 0
    gearbox_dashboard --host 0.0.0.0 --token s3cret    # reachable from other machines

The dashboard is an rclpy node (``gearbox_dashboard_<pid>``, so several run
at once) plus a web server. It binds 127.0.0.1 unless another address is
asked for; then every control action needs the token (``--token``, or one
generated and printed at start), given to the page as ``?token=...``.
"""

from __future__ import annotations

import argparse
import os
import secrets
import signal
import sys
import threading
from collections.abc import Sequence
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from .attachment import Attachment
from .server import DashboardServer, is_loopback


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gearbox_dashboard",
        description="Browser dashboard for running gearbox_sim nodes: live waveform, spectra "
        "with the characteristic frequencies marked, indicator trends, fault timeline, and "
        "controls for every live parameter.",
    )
    parser.add_argument(
        "--namespace", "-n", action="append", default=None,
        help="namespace of a simulator to attach to (repeat for several; default /)",
    )  # fmt: skip
    parser.add_argument("--node-name", default="gearbox_sim", help="the simulator node's name")
    parser.add_argument(
        "--host", default="127.0.0.1",
        help="address to bind (default 127.0.0.1; any other address requires a token "
        "for control actions)",
    )  # fmt: skip
    parser.add_argument("--port", type=int, default=8080, help="TCP port (0 = any free port)")
    parser.add_argument(
        "--nice", type=int, default=5,
        help="raise the dashboard's niceness by this much (default 5): on a shared machine "
        "the simulator, which must keep real time, gets the CPU first; 0 = leave it",
    )  # fmt: skip
    parser.add_argument(
        "--token", default=None,
        help="token the page must send with control actions (default: none on loopback, "
        "a generated one on any other address)",
    )  # fmt: skip
    return parser


def resolve_token(host: str, token: str | None) -> str | None:
    """The token control requests need: the one given, else a new one off loopback."""
    if token is None and not is_loopback(host):
        return secrets.token_urlsafe(16)
    return token


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point ``gearbox_dashboard``: serve until SIGINT or SIGTERM, then exit 0."""
    args_in = list(sys.argv if argv is None else ["gearbox_dashboard", *argv])
    args = build_parser().parse_args(remove_ros_args(args_in)[1:])
    if not 0 <= args.port <= 65535:
        print(f"gearbox_dashboard: error: --port = {args.port}: allowed 0..65535", file=sys.stderr)
        return 2
    token = resolve_token(args.host, args.token)
    namespaces = list(dict.fromkeys(args.namespace or ["/"]))
    if args.nice > 0:
        os.nice(args.nice)  # a viewer: never before the simulator it shows

    rclpy.init(args=args_in, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(f"gearbox_dashboard_{os.getpid()}")
    attachments = {}
    for ns in namespaces:
        att = Attachment(node, ns, args.node_name)
        attachments[att.namespace] = att
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, name="ros", daemon=True)
    spinner.start()
    try:
        server = DashboardServer((args.host, args.port), attachments, token)
    except OSError as error:
        print(f"gearbox_dashboard: error: cannot listen on {args.host}:{args.port}: {error}",
              file=sys.stderr)  # fmt: skip
        executor.shutdown()
        rclpy.try_shutdown()
        return 2
    host, port = server.server_address[:2]
    shown = f"[{host}]" if ":" in str(host) else host
    url = f"http://{shown}:{port}/" + (f"?token={token}" if token else "")
    print(f"gearbox_dashboard: serving {url} for {', '.join(attachments)}", flush=True)

    stop = threading.Event()

    def on_signal(signum: int, frame: Any) -> None:
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    serving = threading.Thread(target=server.serve_forever, name="http", daemon=True)
    serving.start()
    try:
        while not stop.wait(0.2):
            pass
    finally:
        server.stopping.set()
        server.shutdown()
        server.server_close()
        # stop spinning before the node and the context go away (else rclpy aborts)
        executor.shutdown(timeout_sec=5.0)
        spinner.join(timeout=5.0)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
