"""The dashboard's web server (standard library only): page, static files, data, controls.

Routes::

    GET  /                          the page (static/index.html)
    GET  /static/<file>             scripts and styles, all from the package
    GET  /api/simulators            attached namespaces
    GET  /api/controls?ns=NS        one entry per live parameter (range, unit, value)
    GET  /api/frame?ns=NS&channel=C&window=S    the current page data, once
    GET  /api/stream?ns=NS&channel=C&window=S   the same as server-sent events, per chunk
    POST /api/set        {"ns", "values": {name: value, ...}}   atomically
    POST /api/scenario   {"ns", "yaml"} or {"ns", "path"}
    POST /api/record     {"ns", "action": "start"|"stop", "directory"}
    POST /api/reset      {"ns"}

Control requests (POST) must carry the header ``X-Gearbox-Dashboard`` (a page
of another origin cannot send a custom header without a CORS preflight, which
this server never grants), and, when the server was started with a token
(any address other than loopback), ``X-Gearbox-Token: <token>``.
"""

from __future__ import annotations

import ipaddress
import json
import math
import mimetypes
import threading
import time
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any
from urllib.parse import parse_qs, urlsplit

import numpy as np

from ..ros.client import ClientError
from .attachment import Attachment

STATIC_PACKAGE = "gearbox_sim_ros.dashboard"
STREAM_KEEPALIVE = 5.0  # s: a comment line keeps an idle event stream open
MAX_BODY = 1 << 20


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or ``localhost``) is a loopback address."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def static_file(name: str) -> bytes | None:
    """A file of ``dashboard/static`` (package data), or None."""
    if "/" in name or name.startswith(".") or not name:
        return None
    path = resources.files(STATIC_PACKAGE).joinpath("static", name)
    return path.read_bytes() if path.is_file() else None


class DashboardServer(ThreadingHTTPServer):
    """Serves the page for the attachments; see the module docstring."""

    daemon_threads = True

    def __init__(
        self, address: tuple[str, int], attachments: dict[str, Attachment], token: str | None
    ) -> None:
        self.attachments = attachments
        self.token = token
        self.stopping = threading.Event()
        self.frames_served = 0
        super().__init__(address, Handler)

    def attachment(self, ns: str | None) -> Attachment | None:
        if not ns:
            return next(iter(self.attachments.values()), None)
        ns = "/" + ns.strip("/")
        return self.attachments.get(ns)


class Handler(BaseHTTPRequestHandler):
    server: DashboardServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - stdlib's name
        pass  # a request log line per frame would flood the terminal

    # ------------------------------------------------------------ helpers

    def _send(self, status: int, body: bytes, content_type: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, value: Any) -> None:
        self._send(status, encode(value).encode(), "application/json")

    def _query(self) -> dict[str, str]:
        return {k: v[-1] for k, v in parse_qs(urlsplit(self.path).query).items()}

    def _view(self, query: dict[str, str]) -> tuple[Attachment | None, str, float]:
        att = self.server.attachment(query.get("ns"))
        channel = query.get("channel", "")
        if att is not None and not channel:
            channel = att.channel_names[0] if att.channel_names else "sensor1_x"
        try:
            window = min(1.0, max(0.2, float(query.get("window", "0.5"))))
        except ValueError:
            window = 0.5
        return att, channel, window

    # ------------------------------------------------------------ GET

    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        route = urlsplit(self.path).path
        query = self._query()
        if route == "/favicon.ico":  # none: say so without a 404 in the console
            self.send_response(HTTPStatus.NO_CONTENT)
            self.send_header("Content-Length", "0")
            self.end_headers()
        elif route in ("/", "/index.html"):
            self._send(HTTPStatus.OK, static_file("index.html") or b"", "text/html; charset=utf-8")
        elif route.startswith("/static/"):
            body = static_file(route[len("/static/") :])
            if body is None:
                self._json(HTTPStatus.NOT_FOUND, {"error": f"no such file {route}"})
                return
            kind = mimetypes.guess_type(route)[0] or "application/octet-stream"
            if kind.startswith("text/") or kind.endswith("javascript"):
                kind += "; charset=utf-8"
            self._send(HTTPStatus.OK, body, kind)
        elif route == "/api/simulators":
            self._json(HTTPStatus.OK, {
                "simulators": [
                    {"namespace": a.namespace, "node": a.target}
                    for a in self.server.attachments.values()
                ],
                "token_required": self.server.token is not None,
            })  # fmt: skip
        elif route == "/api/controls":
            att = self.server.attachment(query.get("ns"))
            if att is None:
                self._json(HTTPStatus.NOT_FOUND, {"error": f"not attached to {query.get('ns')}"})
                return
            error = ""
            try:
                att.refresh_parameters()
            except ClientError as e:
                error = str(e)
            self._json(HTTPStatus.OK, {"controls": att.controls(), "error": error})
        elif route == "/api/frame":
            att, channel, window = self._view(query)
            if att is None:
                self._json(HTTPStatus.NOT_FOUND, {"error": f"not attached to {query.get('ns')}"})
                return
            self._json(HTTPStatus.OK, att.frame(channel, window))
        elif route == "/api/stream":
            self._stream(query)
        else:
            self._json(HTTPStatus.NOT_FOUND, {"error": f"no such page {route}"})

    def _stream(self, query: dict[str, str]) -> None:
        att, channel, window = self._view(query)
        if att is None:
            self._json(HTTPStatus.NOT_FOUND, {"error": f"not attached to {query.get('ns')}"})
            return
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        version = -1
        last_write = time.monotonic()
        try:
            while not self.server.stopping.is_set():
                new = att.wait_for_change(version, STREAM_KEEPALIVE)
                if new == version:
                    if time.monotonic() - last_write >= STREAM_KEEPALIVE:
                        self.wfile.write(b": keep-alive\n\n")
                        self.wfile.flush()
                        last_write = time.monotonic()
                    continue
                version = new
                frame = att.frame(channel, window)
                data = encode(frame)
                self.wfile.write(f"event: frame\ndata: {data}\n\n".encode())
                self.wfile.flush()
                self.server.frames_served += 1
                last_write = time.monotonic()
        except (BrokenPipeError, ConnectionResetError, TimeoutError):
            pass  # the tab was closed

    # ------------------------------------------------------------ POST

    def _authorised(self) -> bool:
        if not self.headers.get("X-Gearbox-Dashboard"):
            self._json(HTTPStatus.FORBIDDEN, {
                "ok": False, "reasons": ["control requests need the X-Gearbox-Dashboard header"],
            })  # fmt: skip
            return False
        if (
            self.server.token is not None
            and self.headers.get("X-Gearbox-Token") != self.server.token
        ):
            self._json(HTTPStatus.FORBIDDEN, {
                "ok": False,
                "reasons": ["this dashboard needs the token it printed at start (?token=...)"],
            })  # fmt: skip
            return False
        return True

    def do_POST(self) -> None:  # noqa: N802 - http.server's name
        route = urlsplit(self.path).path
        length = int(self.headers.get("Content-Length") or 0)
        if length > MAX_BODY:
            self._json(HTTPStatus.REQUEST_ENTITY_TOO_LARGE, {"ok": False, "reasons": ["too large"]})
            return
        raw = self.rfile.read(length) if length else b""
        if not self._authorised():
            return
        try:
            body = json.loads(raw or b"{}")
            if not isinstance(body, dict):
                raise ValueError("the request body must be a JSON object")
        except ValueError as e:
            self._json(HTTPStatus.BAD_REQUEST, {"ok": False, "reasons": [f"bad request: {e}"]})
            return
        att = self.server.attachment(body.get("ns"))
        if att is None:
            self._json(HTTPStatus.NOT_FOUND, {
                "ok": False, "reasons": [f"not attached to {body.get('ns')}"],
            })  # fmt: skip
            return
        try:
            result = self._control(route, att, body)
        except ClientError as e:
            result = {"ok": False, "reasons": [str(e)]}
        if result is None:
            self._json(HTTPStatus.NOT_FOUND, {"ok": False, "reasons": [f"no such action {route}"]})
        else:
            self._json(HTTPStatus.OK, result)

    def _control(self, route: str, att: Attachment, body: dict[str, Any]) -> dict[str, Any] | None:
        if route == "/api/set":
            values = body.get("values")
            if not isinstance(values, dict) or not values:
                return {"ok": False, "reasons": ["values: give at least one name: value"]}
            ok, reasons = att.set_parameters(values)
            return {"ok": ok, "reasons": reasons, "values": att.parameters}
        if route == "/api/scenario":
            r = att.client.load_scenario(text=str(body.get("yaml") or ""),
                                         path=str(body.get("path") or ""))  # fmt: skip
            return {"ok": bool(r.success), "reasons": [] if r.success else [r.message],
                    "message": r.message}  # fmt: skip
        if route == "/api/record":
            action = body.get("action")
            if action == "start":
                r = att.client.start_recording(directory=str(body.get("directory") or ""))
                return {"ok": bool(r.success), "reasons": [] if r.success else [r.message],
                        "message": r.message, "path": r.path}  # fmt: skip
            if action == "stop":
                r = att.client.stop_recording()
                return {"ok": bool(r.success), "reasons": [] if r.success else [r.message],
                        "message": r.message}  # fmt: skip
            return {"ok": False, "reasons": [f"action = {action!r}: allowed 'start' or 'stop'"]}
        if route == "/api/reset":
            r = att.client.reset()
            return {"ok": bool(r.success), "reasons": [] if r.success else [r.message],
                    "message": r.message}  # fmt: skip
        return None


def _finite(value: Any) -> Any:
    """``value`` with NaN and infinities replaced by None (JSON has neither)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, np.generic):
        return _finite(value.item())
    return value


def encode(value: Any) -> str:
    """JSON text of page data (non-finite numbers as null)."""
    return json.dumps(_finite(value), allow_nan=False)
