"""The view's web side: one page, pushed to over a WebSocket, served by aiohttp.

Why aiohttp: the view needs an HTTP server and WebSocket push in one process that also runs an
rclpy node, and nothing more. aiohttp (aio-libs, maintained since 2013, released several times
a year, wheels on PyPI for every CPython) has both in one library on asyncio, with no separate
ASGI server to install, configure and stop (Starlette or FastAPI need uvicorn beside them),
and unlike Flask it pushes without a thread per page. The page itself is static HTML, CSS and
plain JavaScript (src/playmates/view/static/): the machines it runs on reach no CDN, and
drawing bars, a grid and a timeline into SVG needs no framework.

Each page gets everything at once when it connects, then only what changed
(:meth:`playmates.view.state.ViewState.changes`). The ROS thread wakes the pages' senders
through the event loop; a sender sends at most every ``min_interval`` seconds, so a burst of
messages (30 audio chunks a second, a latched history replayed on connect) goes out as one
update instead of as many.
"""

from __future__ import annotations

import asyncio
import json
import resource
import time
from pathlib import Path
from typing import Any

from aiohttp import WSMsgType, web

from playmates.view.state import Cursor, ViewState

__all__ = ["STATIC", "ViewServer"]

STATIC = Path(__file__).with_name("static")


def _cpu_seconds() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


class ViewServer:
    """The aiohttp application of one view; ``wake`` may be called from any thread."""

    def __init__(self, state: ViewState, *, min_interval: float = 0.02, title: str = "playmates view") -> None:
        self.state = state
        self.min_interval = min_interval
        self.title = title
        self.loop: asyncio.AbstractEventLoop | None = None
        self.pages: set[asyncio.Event] = set()
        self.sockets: set[web.WebSocketResponse] = set()
        self.updates_sent = 0
        self.bytes_sent = 0
        self.pages_served = 0
        self.started = time.monotonic()
        self.app = web.Application()
        self.app.router.add_get("/", self._index)
        self.app.router.add_get("/ws", self._websocket)
        self.app.router.add_get("/stats", self._stats)
        self.app.router.add_static("/static/", STATIC)
        self.app.on_shutdown.append(self._close_sockets)
        state.listeners.append(self.wake)

    # ---- waking the pages (any thread) ---------------------------------------------------
    def wake(self) -> None:
        loop = self.loop
        if loop is not None and not loop.is_closed():
            try:
                loop.call_soon_threadsafe(self._wake_all)
            except RuntimeError:
                pass  # the loop closed between the check and the call: the view is stopping

    def _wake_all(self) -> None:
        for event in self.pages:
            event.set()

    # ---- handlers ------------------------------------------------------------------------
    async def _index(self, _request: web.Request) -> web.Response:
        html = (STATIC / "index.html").read_text(encoding="utf-8").replace("{{title}}", self.title)
        return web.Response(text=html, content_type="text/html", headers={"Cache-Control": "no-store"})

    async def _stats(self, _request: web.Request) -> web.Response:
        return web.json_response(self.stats())

    def stats(self) -> dict[str, Any]:
        wall = time.monotonic() - self.started
        cpu = _cpu_seconds()
        return {"robots": list(self.state.robots), "pages_open": len(self.sockets),
                "pages_served": self.pages_served, "messages_in": self.state.received,
                "frames_encoded": self.state.frames_encoded, "updates_sent": self.updates_sent,
                "bytes_sent": self.bytes_sent, "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
                "cpu_share": round(cpu / wall, 4) if wall > 0 else None}

    async def _websocket(self, request: web.Request) -> web.WebSocketResponse:
        # No permessage-deflate: most of what goes out is JPEG (in base64), which zlib cannot
        # shrink by much for the CPU it costs.
        ws = web.WebSocketResponse(heartbeat=20.0, compress=False)
        await ws.prepare(request)
        self.pages_served += 1
        self.sockets.add(ws)
        wake = asyncio.Event()
        wake.set()  # the first update: everything so far
        self.pages.add(wake)
        sender = asyncio.create_task(self._send(ws, wake))
        try:
            async for msg in ws:  # the page says nothing; this notices it going away
                if msg.type == WSMsgType.ERROR:
                    break
        finally:
            self.pages.discard(wake)
            self.sockets.discard(ws)
            sender.cancel()
            try:
                await sender
            except (asyncio.CancelledError, ConnectionError):
                pass
        return ws

    async def _send(self, ws: web.WebSocketResponse, wake: asyncio.Event) -> None:
        cursor = Cursor()
        while not ws.closed:
            await wake.wait()
            wake.clear()
            update = self.state.changes(cursor)
            if update is not None:
                text = json.dumps(update, separators=(",", ":"), allow_nan=False)
                await ws.send_str(text)
                self.updates_sent += 1
                self.bytes_sent += len(text)
            await asyncio.sleep(self.min_interval)

    async def _close_sockets(self, _app: web.Application) -> None:
        for ws in list(self.sockets):
            await ws.close(code=1001, message=b"the view is stopping")

    # ---- running -------------------------------------------------------------------------
    async def start(self, host: str, port: int) -> tuple[web.AppRunner, str]:
        """Bind and serve; return the runner (for ``cleanup``) and the page's URL."""
        self.loop = asyncio.get_running_loop()
        runner = web.AppRunner(self.app, handle_signals=False, access_log=None, shutdown_timeout=2.0)
        await runner.setup()
        site = web.TCPSite(runner, host, port)
        try:
            await site.start()
        except OSError:
            await runner.cleanup()
            raise
        bound_host, bound_port = runner.addresses[0][:2]
        shown = f"[{bound_host}]" if ":" in bound_host else bound_host
        return runner, f"http://{shown}:{bound_port}/"
