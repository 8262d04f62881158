"""The viewer's server: the page's static files over HTTP and one WebSocket per page for frames.

Built on ``websockets``: ``process_request`` answers plain HTTP GETs (only the package's static
files, see ``static_files``) and lets ``/ws`` through to the WebSocket handshake. Each page gets
a ``Session``: its own ``Player`` over the source's timeline, its overlay switches, and an
outbox in which the newest frame and the newest dominant-region map each *replace* the
previous unsent one (latest frame wins), so a slow page skips frames instead of falling behind.
Control messages (timeline state, errors, trial lists) are kept in order.

Security: bound to 127.0.0.1 unless told otherwise; the ``Host`` header must name this server
(no DNS rebinding) and a browser's ``Origin`` must be this server's own page (no cross-site
WebSocket hijacking); messages from the page are validated (``messages``) and at most
``MAX_MESSAGE_BYTES`` long (``max_size``: larger ones close the connection with code 1009).
"""

from __future__ import annotations

import asyncio
import email.utils
import http
import json
import logging
import math
from collections import deque

from websockets.asyncio.server import ServerConnection, serve
from websockets.datastructures import Headers
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Request, Response

from ..errors import ConfigError, SslComboError
from ..world.ball_model import load_ball
from .adapt_view import adapt_message
from .messages import DOMINANT_MODELS, OVERLAYS, MAX_MESSAGE_BYTES, MessageError, parse_message
from .overlays import ball_path, clean_shapes
from .robots import team_profiles
from .series import roles_of, series_message
from .static_files import load_static, lookup
from .timeline import Player, Timeline, check_speed

log = logging.getLogger("sslcombo.viewer")

FRAME_RATE = 60.0  #: [Hz] how often a session looks for a new frame to send
TIMELINE_INFO_PERIOD = 0.25  #: [s] slider updates of a growing timeline at most this often
EVENT_WINDOW = 1.5  #: [s] events this recent are listed with a frame
MAX_CONTROL_BACKLOG = 64  #: unsent control messages kept per page (oldest dropped beyond)
DOMINANT_PATIENCE = 0.3  #: [s] a dominant-region map that takes longer is announced on the page
DEFAULT_OVERLAYS = {"dominant": False, "passes": True, "prediction": True, "roles": True, "debug": True,
                    "trails": True}
LOOPBACK = ("127.0.0.1", "localhost", "::1")


def dumps(msg: dict) -> str:
    return json.dumps(msg, separators=(",", ":"), allow_nan=False)


def _text(v, limit: int = 60) -> str:
    return v[:limit] if isinstance(v, str) else ""


def _plain(v) -> bool:
    """A metadata value the page can show: text, integer, boolean or finite number."""
    return isinstance(v, (str, int)) or (isinstance(v, float) and math.isfinite(v))


class ViewerServer:
    """Serve one source (recording or live) or a results folder to any number of pages.

    ``source``: an object of ``sources`` (``open(loop) -> Timeline``, ``close()``);
    ``results``: a ``results.ResultsFolder``. Exactly one of them.
    """

    def __init__(self, *, source=None, results=None, host: str = "127.0.0.1", port: int = 0,
                 speed: float = 1.0, dominant_model: str = "bang-bang", dominant_resolution: float = 0.05) -> None:
        if (source is None) == (results is None):
            raise ConfigError("the viewer needs exactly one of a source (recording, live run, vision) "
                              "or a results folder")
        if dominant_model not in DOMINANT_MODELS:
            raise ConfigError(f"dominant-region model must be one of {list(DOMINANT_MODELS)}, got {dominant_model!r}")
        if not dominant_resolution > 0:
            raise ConfigError(f"dominant-region resolution must be > 0 m, got {dominant_resolution!r}")
        self.source = source
        self.results = results
        self.host = host
        self.port = port
        self.speed = check_speed(speed)
        self.dominant_model = dominant_model
        self.dominant_resolution = dominant_resolution
        self.timeline: Timeline | None = None
        self.source_error: str | None = None
        self.static = load_static()
        self.sessions: set[Session] = set()
        self._server = None
        self.ball = load_ball()

    # -- lifecycle -------------------------------------------------------------------------------
    async def start(self) -> str:
        """Open the source, bind, and return the page's URL."""
        loop = asyncio.get_running_loop()
        if self.source is not None:
            try:
                self.timeline = self.source.open(loop)
            except SslComboError as exc:
                self.source_error = str(exc)
                log.error("cannot open %s: %s", getattr(self.source, "name", "the source"), exc)
        self._server = await serve(self._handle, self.host, self.port, process_request=self._process_request,
                                   max_size=MAX_MESSAGE_BYTES, max_queue=8, compression=None,
                                   server_header=None, logger=logging.getLogger("sslcombo.viewer.ws"))
        self.port = self._server.sockets[0].getsockname()[1]
        return self.url

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host else self.host
        return f"http://{host}:{self.port}/"

    async def close(self) -> None:
        if self._server is not None:
            self._server.close()
            await self._server.wait_closed()
        if self.source is not None:
            await asyncio.get_running_loop().run_in_executor(None, self.source.close)

    # -- HTTP --------------------------------------------------------------------------------------
    def _allowed_hosts(self) -> set[str] | None:
        if self.host not in LOOPBACK:
            return None  # bound to another interface on purpose: any Host header
        return {f"{h}:{self.port}" for h in ("127.0.0.1", "localhost", "[::1]")}

    def _process_request(self, connection: ServerConnection, request: Request) -> Response | None:
        host = request.headers.get("Host", "")
        allowed = self._allowed_hosts()
        if allowed is not None and host not in allowed:
            log.warning("refused a request for Host %r", host)
            return _response(403, "text/plain; charset=utf-8", b"forbidden host\n")
        path = request.path.split("?", 1)[0]
        if path == "/ws":
            origin = request.headers.get("Origin")
            if origin is not None and origin != f"http://{host}":
                log.warning("refused a WebSocket from origin %r", origin)
                return _response(403, "text/plain; charset=utf-8", b"forbidden origin\n")
            return None  # go on with the WebSocket handshake
        f = lookup(self.static, request.path)
        if f is None:
            return _response(404, "text/plain; charset=utf-8", b"not found\n")
        return _response(200, f.content_type, f.body)

    # -- WebSocket ---------------------------------------------------------------------------------
    async def _handle(self, ws: ServerConnection) -> None:
        session = Session(self, ws)
        self.sessions.add(session)
        try:
            await session.run()
        finally:
            self.sessions.discard(session)

    def source_message(self, tl: Timeline) -> dict:
        meta = tl.meta if isinstance(tl.meta, dict) else {}
        profile, _ = team_profiles(meta)
        safe_meta = {_text(k, 40): (_text(v, 200) if isinstance(v, str) else v)
                     for k, v in list(meta.items())[:40] if _plain(v)}
        return {"type": "source", "kind": getattr(self.source, "kind", "results") if self.results is None else "trial",
                "name": tl.name, "meta": safe_meta, "field": tl.field,
                "robot": {"radius": profile.radius, "kicker_offset": profile.kicker_offset},
                "ball": {"radius": self.ball.radius}, "roles": roles_of(meta), "adapt": adapt_message(meta.get("adapt"))}


def _response(status: int, content_type: str, body: bytes) -> Response:
    headers = Headers([
        ("Date", email.utils.formatdate(usegmt=True)),
        ("Connection", "close"),
        ("Content-Length", str(len(body))),
        ("Content-Type", content_type),
        ("Cache-Control", "no-store"),
        ("X-Content-Type-Options", "nosniff"),
        ("Content-Security-Policy", "default-src 'self'; img-src 'self' data:; connect-src 'self'; "
                                    "frame-ancestors 'none'"),
    ])
    return Response(status, http.HTTPStatus(status).phrase, headers, body)


class Session:
    """One page: its player, overlay switches and latest-wins outbox."""

    def __init__(self, server: ViewerServer, ws: ServerConnection) -> None:
        self.server = server
        self.ws = ws
        self.loop = asyncio.get_running_loop()
        self.player: Player | None = None
        self.overlays = dict(DEFAULT_OVERLAYS)
        self.model = server.dominant_model
        self.control: deque = deque()
        self.latest: dict[str, dict] = {}
        self.wake = asyncio.Event()
        self.sent_index: int | None = None
        self.waiting = False  # told the page that no frame has come yet
        self.field_version = 0
        self.dirty = True
        self.info_key = None
        self.info_time = -1.0
        self.dominant_index: int | None = None
        self.dominant_task: asyncio.Future | None = None
        self.dominant_cache: dict[tuple, dict] = {}
        self.series_sent = False

    # -- outbox ------------------------------------------------------------------------------------
    def post(self, msg: dict) -> None:
        """Queue a control message (kept in order)."""
        if len(self.control) >= MAX_CONTROL_BACKLOG:
            self.control.popleft()
            log.warning("page is not reading: dropped an old control message")
        self.control.append(msg)
        self.wake.set()

    def offer(self, kind: str, msg: dict) -> None:
        """Offer the newest message of a kind; an unsent older one is replaced (dropped)."""
        self.latest[kind] = msg
        self.wake.set()

    def error(self, message: str) -> None:
        self.post({"type": "error", "message": message})

    async def _sender(self) -> None:
        while True:
            await self.wake.wait()
            self.wake.clear()
            while self.control:
                await self.ws.send(dumps(self.control.popleft()))
            for kind in ("timeline", "frame", "dominant"):
                msg = self.latest.pop(kind, None)
                if msg is not None:
                    await self.ws.send(dumps(msg))

    async def _ticker(self) -> None:
        period = 1.0 / FRAME_RATE
        due = self.loop.time()
        failed = False
        while True:
            now = self.loop.time()
            try:
                self.tick(now)
            except Exception as exc:  # noqa: BLE001 - keep streaming; tell the page once, log the traceback
                if not failed:
                    log.exception("cannot show a frame")
                    self.error(f"cannot show this frame: {type(exc).__name__}: {exc}")
                failed = True
            else:
                failed = False
            due += period
            if due < now:  # fell behind (a busy machine): skip the missed ticks, do not burst
                due = now + period
            await asyncio.sleep(due - now)

    async def run(self) -> None:
        srv = self.server
        self.post({"type": "hello", "version": 1, "overlays": self.overlays, "models": list(DOMINANT_MODELS),
                   "model": self.model, "mode": "results" if srv.results is not None else "source"})
        if srv.results is not None:
            self.post(srv.results.listing())
        elif srv.timeline is None:
            self.error(srv.source_error or "the source could not be opened")
        else:
            self.attach(srv.timeline)
        tasks = [asyncio.create_task(self._sender()), asyncio.create_task(self._ticker())]
        try:
            async for raw in self.ws:
                try:
                    msg = parse_message(raw)
                except MessageError as exc:
                    log.warning("refused a message from the page: %s", exc)
                    self.error(f"refused message: {exc}")
                    continue
                try:
                    await self.handle(msg)
                except SslComboError as exc:
                    self.error(str(exc))
                except Exception as exc:  # noqa: BLE001 - one line to the page, the traceback to the log
                    log.exception("failed to handle %s", msg["type"])
                    self.error(f"internal error handling {msg['type']!r}: {type(exc).__name__}: {exc}")
        except ConnectionClosed as exc:
            if exc.rcvd is not None and exc.rcvd.code != 1000 or exc.sent is not None and exc.sent.code == 1009:
                log.info("page connection closed: %s", exc)
        finally:
            for t in tasks:
                t.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)

    # -- playback ----------------------------------------------------------------------------------
    def attach(self, tl: Timeline) -> None:
        """Show timeline ``tl`` from its start (a live vision feed: from its newest frame)."""
        vision = getattr(self.server.source, "kind", "") == "vision"
        # a recording or a trial opens paused on its first frame; live vision plays its newest
        self.player = Player(tl, speed=self.server.speed, playing=vision, live_edge=vision)
        self.series_sent = False
        self.sent_index = None
        self.field_version = tl.field_version
        self.dominant_index = None
        self.dominant_cache.clear()
        self.latest.pop("frame", None)
        self.latest.pop("dominant", None)
        self.info_key = None
        self.post(self.server.source_message(tl))
        if tl.error:
            self.error(tl.error)
        warning = tl.meta.get("warning") if isinstance(tl.meta, dict) else None
        if isinstance(warning, str) and warning:
            self.post({"type": "status", "message": warning})
        self.send_series(tl)

    def send_series(self, tl: Timeline) -> None:
        """The plots and markers of a complete timeline, once (a live one: when it completes)."""
        if self.series_sent or not tl.complete or not len(tl):
            return
        self.series_sent = True
        self.post(series_message(tl, team_profiles(tl.meta)[0].kicker_offset))

    def tick(self, now: float) -> None:
        p = self.player
        if p is None:
            return
        tl = p.timeline
        if tl.field_version != self.field_version:  # live vision: a geometry packet changed the field
            self.field_version = tl.field_version
            self.post(self.server.source_message(tl))
            self.dominant_index = None
            self.dominant_cache.clear()
            self.dirty = True
        idx = p.current(now)
        self.send_series(tl)
        info = tl.info()
        key = (info["first"], info["last"], info["complete"], info["error"], p.playing, p.speed)
        structural = self.info_key is None or key[2:] != self.info_key[2:]
        if key != self.info_key and (structural or now - self.info_time >= TIMELINE_INFO_PERIOD):
            if structural and info["error"] and (self.info_key is None or self.info_key[3] != info["error"]):
                self.error(info["error"])
            self.offer("timeline", {"type": "timeline", **info, **p.state()})
            self.info_key = key
            self.info_time = now
        if idx is None:
            if not self.waiting and not tl.complete:
                self.waiting = True
                what = "the episode is being simulated" if tl.live and getattr(self.server.source, "kind", "") \
                    == "live-sim" else "waiting for the first frame"
                self.post({"type": "status", "message": f"{tl.name}: {what}…"})
            return
        if self.waiting:
            self.waiting = False
            self.post({"type": "status", "message": ""})
        if idx != self.sent_index or self.dirty:
            self.offer("frame", self.frame_message(tl, idx))
            self.sent_index = idx
            self.dirty = False
        if self.overlays["dominant"] and idx != self.dominant_index and (
                self.dominant_task is None or self.dominant_task.done()):
            self.start_dominant(tl, idx)

    def frame_message(self, tl: Timeline, idx: int) -> dict:
        fr = tl.frame(idx)
        t = float(fr["t"])
        shapes, dropped = clean_shapes(fr.get("debug", []))
        tactics = fr.get("tactics") if isinstance(fr.get("tactics"), dict) else {}
        ball = fr.get("ball")
        msg = {"type": "frame", "index": idx, "t": t,
               "ball": None if ball is None else {k: ball[k] for k in ("x", "y", "vx", "vy") if k in ball},
               "robots": [{"team": r["team"], "id": r["id"], "x": r["x"], "y": r["y"], "theta": r["theta"],
                           **{k: r[k] for k in ("vx", "vy") if isinstance(r.get(k), (int, float))}}
                          for r in fr["robots"]],
               "commands": [_command(c) for c in fr.get("commands", [])[:32] if isinstance(c, dict)],
               "play": _text(fr.get("play")),
               "tactics": {_text(k, 20): _text(v) for k, v in list(tactics.items())[:32]},
               "shapes": shapes, "dropped_shapes": dropped,
               "events": [_event(e) for e in tl.events if isinstance(e, dict) and _is_recent(e, t)][:20]}
        if self.overlays["prediction"] and tl.geometry is not None:
            msg["ball_path"] = ball_path(ball, self.server.ball, tl.geometry)
        return msg

    # -- dominant region ---------------------------------------------------------------------------
    def start_dominant(self, tl: Timeline, idx: int) -> None:
        self.dominant_index = idx
        key = (id(tl), idx, self.model)
        if key in self.dominant_cache:
            self.offer("dominant", self.dominant_cache[key])
            return
        from .dominant import dominant_message

        srv = self.server
        frame = tl.frame(idx)
        model = self.model
        geometry = tl.geometry
        meta = tl.meta

        def compute() -> dict:
            return dominant_message(geometry, frame, meta, model=model, resolution=srv.dominant_resolution)

        fut = self.loop.run_in_executor(None, compute)
        self.dominant_task = fut
        # say so when a map takes long (the first map of a model compiles its kernels: seconds,
        # a minute on a busy machine), so a model changed while paused does not look ignored
        told = []

        def slow() -> None:
            if not fut.done():
                told.append(True)
                self.post({"type": "status", "message": f"computing the dominant region ({model} model) of frame "
                                                        f"{idx}… (the first map of a model compiles it)"})

        timer = self.loop.call_later(DOMINANT_PATIENCE, slow)

        def done(f: asyncio.Future) -> None:
            timer.cancel()
            if told:
                self.post({"type": "status", "message": ""})
            if f.cancelled():
                return
            exc = f.exception()
            if exc is not None:
                msg = str(exc) if isinstance(exc, SslComboError) else f"{type(exc).__name__}: {exc}"
                log.error("dominant region of frame %d failed: %s", idx, msg)
                self.error(f"dominant region: {msg}")
                self.overlays["dominant"] = False
                return
            out = {**f.result(), "index": idx}
            if len(self.dominant_cache) > 256:
                self.dominant_cache.clear()
            self.dominant_cache[key] = out
            if self.player is not None and self.player.timeline is tl and self.overlays["dominant"]:
                self.offer("dominant", out)

        fut.add_done_callback(done)

    # -- messages from the page --------------------------------------------------------------------
    async def handle(self, msg: dict) -> None:
        kind = msg["type"]
        now = self.loop.time()
        if kind == "ping":
            self.post({"type": "pong", **({"seq": msg["seq"]} if "seq" in msg else {})})
            return
        if kind == "list_trials":
            if self.server.results is None:
                self.error("no results folder is open")
            else:
                self.post(self.server.results.listing())
            return
        if kind == "open_trial":
            await self.open_trial(msg["id"])
            return
        if kind == "overlay":
            self.overlays[msg["name"]] = msg["on"]
            if msg["name"] == "dominant":
                self.dominant_index = None
                if not msg["on"]:
                    self.latest.pop("dominant", None)
            self.dirty = True
            self.post({"type": "overlays", "overlays": self.overlays})
            return
        if kind == "dominant_model":
            self.model = msg["model"]
            self.dominant_index = None
            self.latest.pop("dominant", None)  # an unsent map of the old model is stale
            self.tick(now)  # paused or not: compute the new model's map now
            return
        if kind == "compare":
            await self.compare(msg["run"])
            return
        p = self.player
        if p is None:
            self.error("nothing is open yet: pick a trial first")
            return
        if kind == "play":
            p.play(now)
        elif kind == "pause":
            p.pause(now)
        elif kind == "step":
            p.step(msg["delta"], now)
        elif kind == "seek":
            p.seek(msg["index"], now)
        elif kind == "speed":
            p.set_speed(msg["value"], now)
        self.dirty = True
        self.info_key = None  # send the timeline state now
        self.tick(now)

    async def compare(self, run: str) -> None:
        """Send the comparison of the recorded trials of ``run`` (ball paths, failure heat map)."""
        from .compare import compare_message

        results = self.server.results
        if results is None:
            self.error("no results folder is open: trials can be compared only in one")
            return
        self.post({"type": "status", "message": f"reading the recorded trials of {run}…"})
        try:
            msg = await self.loop.run_in_executor(None, compare_message, list(results.trials.values()), run)
        except SslComboError as exc:
            self.error(str(exc))
            return
        finally:
            self.post({"type": "status", "message": ""})
        self.post(msg)

    async def open_trial(self, trial_id: str) -> None:
        results = self.server.results
        if results is None:
            self.error("no results folder is open")
            return
        if not results.has(trial_id):
            self.error(f"unknown trial {trial_id!r}")
            return
        self.post({"type": "status", "message": results.opening_text(trial_id)})
        try:
            tl = await self.loop.run_in_executor(None, results.open, trial_id)
        except SslComboError as exc:
            log.error("cannot open trial %s: %s", trial_id, exc)
            self.error(str(exc))
            return
        self.post({"type": "status", "message": ""})
        self.attach(tl)


def _is_recent(e: dict, t: float) -> bool:
    et = e.get("t")
    return isinstance(et, (int, float)) and t - EVENT_WINDOW <= et <= t


def _command(c: dict) -> dict:
    """A frame's command to one robot, for the page's robot panel (numbers and short names only)."""
    return {k: (_text(v, 20) if isinstance(v, str) else v) for k, v in c.items()
            if k in ("team", "id", "forward", "left", "angular", "kick_speed", "kick_mode", "dribble")
            and (_plain(v) or isinstance(v, bool))}


def _event(e: dict) -> dict:
    out = {"t": e["t"], "kind": _text(e.get("kind"), 20)}
    if isinstance(e.get("team"), str):
        out["team"] = _text(e["team"], 20)
    rid = e.get("robot_id", e.get("id"))
    if isinstance(rid, int) and not isinstance(rid, bool):
        out["robot_id"] = rid
    return out


__all__ = ["ViewerServer", "Session", "OVERLAYS", "FRAME_RATE"]
