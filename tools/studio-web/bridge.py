#!/usr/bin/env python3
"""ilogmr-studio's bridge: joins the LCM bus and serves the studio page (static files + one WebSocket).

One asyncio thread does everything: LCM's file descriptor is watched by the event loop, so each
arm_state_t is handled as it arrives and, while a person teaches, answered at once by one
velocity_command_t (FLAG_TEACHER, state_seq = its seq) the way ilogmr-teacher does:
v = v_ref + gain * (p_ref - hand), clamped to 0.95 x the hand speed limit, where p_ref is the pointer's
latest position and v_ref its velocity over the last ~60 ms (zero once the pointer rests).
Browsers never slow the bus: each one has a sender task that sends the *latest* scene when it is
ready for the next frame (at most --max-fps), so a slow browser gets fewer frames, never a backlog.

Usage: bridge.py --lcm-url URL --store DB --bin BUILD/bin [--port 8767] [--bind 127.0.0.1]
                 [--lcm-types BUILD/gen/python]
"""

import argparse
import asyncio
import json
import math
import os
import socket
import sqlite3
import sys
import tempfile
import time
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import studio_protocol as proto  # noqa: E402

MAX_HAND_SPEED = 0.6  # [m/s] scene::kMaxHandSpeed
WORKSPACE = ((-0.75, 0.15), (0.75, 1.30))  # scene::kWorkspaceMin / Max
EDGE_MARGIN = 0.01  # [m] the pointer's reference is clamped this far inside the workspace box
SETTLE_TOL = 0.005  # [m] the teacher's --settle-tol
GRAB_RADIUS = 0.06  # [m] a stroke must start this close to the hand
FINISH_TOL = 0.003  # [m] after release, track the last pointer point until this close (or FINISH_S)
FINISH_S = 1.0
MIN_STATES = 10  # a stroke shorter than this many states is a click: cancelled, not stored
PHASE_TIMEOUT_S = 10.0  # reset / settle must finish within this
AUTO_RESET_S = 0.5  # [s] after END the hand is put back at the start, ready for the next one
SEND_BUFFER_BYTES = 32 * 1024  # [B] per browser: ~20 frames
MISSING_S = 1.0  # a process is reported missing after this long without its messages


def log(msg):
    print("studio: " + msg, file=sys.stderr, flush=True)


def find_lcm_types(arg):
    cands = [arg] if arg else []
    root = os.path.dirname(os.path.dirname(HERE))
    cands += [os.path.join(root, "build", "gen", "python")]
    for c in cands:
        if c and os.path.isfile(os.path.join(c, "ilogmr", "arm_state_t.py")):
            return c
    raise SystemExit("studio: no lcm-gen Python types (ilogmr/arm_state_t.py) in %s; build first or pass --lcm-types"
                     % (cands,))


class Stroke:
    """One demonstration given with the pointer."""

    def __init__(self, owner, x, y, now):
        self.owner = owner
        self.phase = "settle"  # settle (hand at rest at the start) -> run -> finish (released) -> END
        self.phase_since = now
        self.episode = None
        self.target = (x, y)
        self.history = [(now, x, y)]  # pointer positions with their arrival time (bridge clock)
        self.states = 0
        self.released_at = None
        self.begin_utime = 0  # [us] sim clock of the state BEGIN answered

    def pointer(self, x, y, now):
        # The hand is kept EDGE_MARGIN inside the workspace box, whatever the pointer does.
        (lo, hi) = WORKSPACE
        x = min(max(x, lo[0] + EDGE_MARGIN), hi[0] - EDGE_MARGIN)
        y = min(max(y, lo[1] + EDGE_MARGIN), hi[1] - EDGE_MARGIN)
        self.target = (x, y)
        self.history.append((now, x, y))
        while len(self.history) > 2 and now - self.history[1][0] > 0.06:
            self.history.pop(0)

    def v_ref(self, now):
        if self.released_at is not None or len(self.history) < 2:
            return (0.0, 0.0)
        t1, x1, y1 = self.history[-1]
        if now - t1 > 0.1:  # the pointer rests
            return (0.0, 0.0)
        t0, x0, y0 = self.history[0]
        dt = t1 - t0
        if dt < 0.01:
            return (0.0, 0.0)
        return ((x1 - x0) / dt, (y1 - y0) / dt)


class Bridge:
    def __init__(self, args, lc, t):
        self.a = args
        self.lc = lc
        self.t = t  # the lcm-gen module ilogmr
        self.state = None
        self.state_wall = 0.0
        self.status = None
        self.status_wall = 0.0
        self.cov = None
        self.cov_wall = 0.0
        self.stroke = None
        self.clients = {}  # ws -> asyncio.Event (new data to send)
        self.send_started = {}  # ws -> when its frame being sent was started (None: not sending)
        self.counts = {"rejected_origin": 0, "rejected_messages": 0, "states": 0, "frames_sent": 0,
                       "frames_skipped": 0, "demos_ended": 0, "demos_cancelled": 0, "commands": 0}
        self.rejected = {r: 0 for r in proto.REASONS}
        self.demos = []
        self.demos_error = ""
        self.demos_version = 0
        self.pending_commit = None  # wall time of an END not yet confirmed by a COMMITTED
        self.recorder_missing = False
        self.last_message = ""
        self.reset_at = None
        self.reset_scene = None

    # ---------------------------------------------------------------- LCM in
    def on_state(self, _chan, data):
        try:
            s = self.t.arm_state_t.decode(data)
        except Exception:
            return
        vals = list(s.hand) + list(s.start) + list(s.object) + list(s.hand_velocity)
        if not all(math.isfinite(v) for v in vals):
            return
        if self.state is not None and s.seq == self.state.seq:  # repeated
            return
        self.state = s
        self.state_wall = time.monotonic()
        self.counts["states"] += 1
        if self.stroke is not None:
            self.stroke_step(s)
        self.wake()

    def on_status(self, _chan, data):
        try:
            self.status = self.t.controller_status_t.decode(data)
            self.status_wall = time.monotonic()
        except Exception:
            pass

    def on_command(self, _chan, data):
        try:
            c = self.t.velocity_command_t.decode(data)
        except Exception:
            return
        if c.flags & self.t.velocity_command_t.FLAG_VALID and all(math.isfinite(v) for v in c.covariance):
            self.cov = list(c.covariance)
            self.cov_wall = time.monotonic()

    def on_event(self, _chan, data):
        try:
            e = self.t.demo_event_t.decode(data)
        except Exception:
            return
        E = self.t.demo_event_t
        if e.type == E.COMMITTED:
            self.pending_commit = None
            self.recorder_missing = False
            asyncio.get_running_loop().create_task(self.refresh_demos())
        elif e.type == E.DELETED:
            asyncio.get_running_loop().create_task(self.refresh_demos())

    # ---------------------------------------------------------------- LCM out
    def publish_event(self, kind):
        e = self.t.demo_event_t()
        e.utime = int(time.time() * 1e6)
        e.type = kind
        e.demo_id = -1
        self.lc.publish("ILOGMR_DEMO_EVENT", e.encode())

    def publish_mode(self, mode):
        m = self.t.controller_mode_t()
        m.utime = int(time.time() * 1e6)
        m.mode = mode
        self.lc.publish("ILOGMR_MODE", m.encode())

    def publish_reset(self, obj, start):
        self.reset_at = None  # a later scene replaces the pending return to the start
        r = self.t.scene_reset_t()
        r.utime = int(time.time() * 1e6)
        r.object = [float(obj[0]), float(obj[1])]
        r.start = [float(start[0]), float(start[1])]
        self.lc.publish("ILOGMR_RESET", r.encode())

    def command(self, s, vx, vy):
        speed, limit = math.hypot(vx, vy), 0.95 * MAX_HAND_SPEED
        if speed > limit:
            vx, vy = vx * limit / speed, vy * limit / speed
        c = self.t.velocity_command_t()
        c.utime = int(time.time() * 1e6)
        c.state_seq = s.seq
        c.velocity = [vx, vy]
        c.covariance = [0.0, 0.0, 0.0, 0.0]
        c.flags = self.t.velocity_command_t.FLAG_TEACHER
        self.lc.publish("ILOGMR_COMMAND", c.encode())
        self.counts["commands"] += 1

    # ---------------------------------------------------------------- teaching
    def stroke_begin(self, ws, x, y):
        s = self.state
        if s is None:
            return "no arm state: is ilogmr-sim running?"
        if self.stroke is not None:
            return "a demonstration is already in progress"
        if math.hypot(x - s.hand[0], y - s.hand[1]) > GRAB_RADIUS:
            return "press on the hand to teach"
        if self.status is not None and self.status.mode == self.t.controller_mode_t.REPRODUCE:
            self.publish_mode(self.t.controller_mode_t.IDLE)  # the person takes over
        if math.hypot(s.hand[0] - s.start[0], s.hand[1] - s.start[1]) > SETTLE_TOL:
            # Every demonstration starts at the scene's start: the hand is put back there first.
            self.publish_reset(s.object, s.start)
            return "the hand is back at the start: press on it to teach"
        now = time.monotonic()
        st = Stroke(ws, x, y, now)
        st.episode = s.episode_id
        self.stroke = st
        return ""

    def stroke_cancel(self, why):
        st = self.stroke
        if st is None:
            return
        self.stroke = None
        if st.phase in ("run", "finish"):
            self.publish_event(self.t.demo_event_t.CANCEL)
            self.counts["demos_cancelled"] += 1
            log("demonstration cancelled (%s)" % why)
        else:
            log("stroke dropped before BEGIN (%s)" % why)
        if self.state is not None:
            self.command(self.state, 0.0, 0.0)
        self.last_message = "demonstration cancelled: " + why

    def stroke_release(self):
        st = self.stroke
        if st is None or st.released_at is not None:
            return
        st.released_at = time.monotonic()
        if st.phase == "settle":
            self.stroke_cancel("released before the hand was ready")
        else:
            st.phase = "finish"

    def stroke_step(self, s):
        st = self.stroke
        now = time.monotonic()
        hand = (s.hand[0], s.hand[1])
        if s.episode_id != st.episode:
            return self.stroke_cancel("the scene was reset during the demonstration")
        if st.phase == "settle":
            if math.hypot(hand[0] - s.start[0], hand[1] - s.start[1]) < SETTLE_TOL and \
                    math.hypot(*s.hand_velocity) < 0.02:
                self.publish_event(self.t.demo_event_t.BEGIN)  # starts with the next state
                st.phase, st.phase_since, st.begin_utime = "run", now, s.utime
                log("BEGIN")
            self.command(s, 0.0, 0.0)
            return
        st.states += 1
        tx, ty = st.target
        err = math.hypot(tx - hand[0], ty - hand[1])
        if st.phase == "finish":
            if (err < FINISH_TOL and math.hypot(*s.hand_velocity) < 0.05) or now - st.released_at > FINISH_S:
                self.command(s, 0.0, 0.0)
                self.stroke = None
                if st.states < MIN_STATES:
                    self.publish_event(self.t.demo_event_t.CANCEL)
                    self.counts["demos_cancelled"] += 1
                    self.last_message = "too short: not stored"
                    log("stroke of %d states: cancelled (too short)" % st.states)
                    return
                self.publish_event(self.t.demo_event_t.END)
                self.counts["demos_ended"] += 1
                self.pending_commit = now
                self.reset_at = now + AUTO_RESET_S  # then the hand goes back to the start (this scene's)
                self.reset_scene = ((s.object[0], s.object[1]), (s.start[0], s.start[1]))
                self.last_message = "demonstration of %.2f s sent to the recorder" % ((s.utime - st.begin_utime) * 1e-6)
                log("END after %d states" % st.states)
                return
        vx, vy = st.v_ref(now)
        self.command(s, vx + self.a.gain * (tx - hand[0]), vy + self.a.gain * (ty - hand[1]))

    # ---------------------------------------------------------------- store
    def _read_demos(self):
        path = self.a.store
        if not os.path.exists(path):
            return [], "no store yet (%s)" % path
        con = sqlite3.connect("file:%s?mode=ro" % urllib.request.pathname2url(os.path.abspath(path)), uri=True,
                              timeout=2.0)
        try:
            rows = con.execute("SELECT id, num_samples, substr(samples, 1, 8), "
                               "substr(samples, length(samples) - 87, 8) FROM demos ORDER BY id").fetchall()
        finally:
            con.close()
        out = []
        for i, n, first, last in rows:
            dur = 0.0
            if isinstance(first, bytes) and isinstance(last, bytes) and len(first) == 8 and len(last) == 8:
                dur = (int.from_bytes(last, "little", signed=True) - int.from_bytes(first, "little", signed=True)) * 1e-6
            out.append({"id": i, "samples": n, "duration": round(dur, 3)})
        return out, ""

    async def refresh_demos(self):
        try:
            demos, err = await asyncio.to_thread(self._read_demos)
        except Exception as e:  # a locked or damaged store: shown, never fatal
            demos, err = self.demos, "store: %s" % e
        if demos != self.demos or err != self.demos_error:
            self.demos, self.demos_error = demos, err
            self.demos_version += 1
            self.wake()

    async def run_recorder(self, *args):
        p = await asyncio.create_subprocess_exec(
            os.path.join(self.a.bin, "ilogmr-recorder"), "--url", self.a.lcm_url, "--store", self.a.store, *args,
            stdout=asyncio.subprocess.PIPE, stderr=asyncio.subprocess.STDOUT)
        out, _ = await p.communicate()
        return p.returncode, out.decode("utf-8", "replace").strip()

    async def delete_demo(self, demo_id):
        rc, out = await self.run_recorder("delete", str(demo_id))
        self.last_message = out.splitlines()[-1] if out else "delete: exit %d" % rc
        log(self.last_message)
        await self.refresh_demos()

    # ---------------------------------------------------------------- browser
    def wake(self):
        for ev in self.clients.values():
            if ev.is_set():
                self.counts["frames_skipped"] += 1  # that browser has not taken the previous one yet
            ev.set()

    def banners(self):
        now = time.monotonic()
        out = []
        if self.state is None or now - self.state_wall > MISSING_S:
            out.append("no arm state for %.0f s: ilogmr-sim is not running (or not on %s)"
                       % (MISSING_S, self.a.lcm_url) if self.state is not None else
                       "no arm state yet: ilogmr-sim is not running (or not on %s)" % self.a.lcm_url)
        if self.status is None or now - self.status_wall > MISSING_S:
            out.append("no controller status: ilogmr-controller is not running")
        if self.pending_commit is not None and now - self.pending_commit > 5.0:
            self.recorder_missing = True
        if self.recorder_missing:
            out.append("the recorder did not confirm the last demonstration: ilogmr-recorder is not running?")
        return out

    def frame(self):
        s, st, c = self.state, self.status, self.stroke
        f = {"type": "frame", "banners": self.banners(), "message": self.last_message,
             "bridge": dict(self.counts, rejected=dict(self.rejected)),
             "stroke": None if c is None else c.phase, "demos_version": self.demos_version}
        if s is not None:
            f["state"] = {"seq": s.seq, "episode": s.episode_id, "hand": list(s.hand), "start": list(s.start),
                          "object": list(s.object), "joints": list(s.joint_angle[:max(0, min(3, s.num_joints))]),
                          "hand_velocity": list(s.hand_velocity)}
        if st is not None:
            nf = max(0, min(4, st.num_framings))
            rej = (st.rejected_decode + st.rejected_nonfinite + st.rejected_size + st.rejected_out_of_order +
                   st.rejected_repeated + st.rejected_samples)
            f["status"] = {"mode": st.mode, "stale": bool(st.stale), "ticks": st.ticks, "overruns": st.overruns,
                           "tick_us": st.tick_compute_us, "tick_p99_us": st.tick_compute_p99_us,
                           "store_size": st.store_size, "demos": st.demos, "rejected": rej,
                           "weights": [w if math.isfinite(w) else 0.0 for w in st.framing_weight[:nf]],
                           "prediction_failures": st.prediction_failures}
        if self.cov is not None and time.monotonic() - self.cov_wall < 0.5:
            f["cov"] = self.cov
        return f

    def handle_message(self, ws, data):
        try:
            m = proto.decode(data)
        except proto.Rejected as e:
            self.counts["rejected_messages"] += 1
            self.rejected[e.reason] += 1
            n = self.counts["rejected_messages"]
            if n <= 20 or n % 100 == 0:
                log("rejected message #%d: %s" % (n, e))
            return None
        k = m["type"]
        if k == "stroke_begin":
            return self.stroke_begin(ws, m["x"], m["y"]) or None
        if k == "stroke_move":
            if self.stroke is not None and self.stroke.owner is ws and self.stroke.released_at is None:
                self.stroke.pointer(m["x"], m["y"], time.monotonic())
        elif k == "stroke_end":
            if self.stroke is not None and self.stroke.owner is ws:
                self.stroke_release()
        elif k == "cancel":
            if self.stroke is not None:
                self.stroke_cancel("Escape")
        elif k == "scene":
            (lo, hi) = WORKSPACE
            if not all(lo[i] <= p[i] <= hi[i] for p in (m["object"], m["start"]) for i in (0, 1)):
                return "the object and the start must stay inside the workspace box"
            self.stroke_cancel("new scene")
            self.publish_reset(m["object"], m["start"])
            log("scene: object (%.3f, %.3f), start (%.3f, %.3f)" % (m["object"] + m["start"]))
        elif k == "reproduce":
            self.stroke_cancel("reproduce pressed")
            M = self.t.controller_mode_t
            if m["on"] and self.state is not None:
                # from the scene's start: the hand is put back there, then the controller drives
                self.publish_reset(self.state.object, self.state.start)
            self.publish_mode(M.REPRODUCE if m["on"] else M.IDLE)
            log("mode %s" % ("REPRODUCE" if m["on"] else "IDLE"))
        elif k == "delete":
            asyncio.get_running_loop().create_task(self.delete_demo(m["id"]))
        return None

    async def sender(self, ws, ev):
        sent_demos = -1
        while not ws.closed:
            try:
                await asyncio.wait_for(ev.wait(), 0.25)  # banners still update with no state
            except asyncio.TimeoutError:
                pass
            ev.clear()
            self.send_started[ws] = time.monotonic()
            if sent_demos != self.demos_version:
                sent_demos = self.demos_version
                await ws.send_str(json.dumps({"type": "demos", "demos": self.demos, "error": self.demos_error}))
            await ws.send_str(json.dumps(self.frame()))  # waits while the browser is slow
            self.send_started[ws] = None
            self.counts["frames_sent"] += 1
            await asyncio.sleep(1.0 / self.a.max_fps)

    def return_to_start(self, now):
        """After END (AUTO_RESET_S later) the hand goes back to the start of the scene it was taught in,
        unless a scene was set since (publish_reset clears reset_at) or a new stroke runs."""
        if self.reset_at is not None and now >= self.reset_at:
            self.reset_at = None
            if self.stroke is None:
                self.publish_reset(*self.reset_scene)

    async def periodic(self):
        ticks = 0
        while True:
            await asyncio.sleep(0.2)
            ticks += 1
            st = self.stroke
            now = time.monotonic()
            self.return_to_start(now)
            if st is not None:
                if st.phase == "settle" and now - st.phase_since > PHASE_TIMEOUT_S:
                    self.stroke_cancel("the arm did not reach the start within %.0f s" % PHASE_TIMEOUT_S)
                elif now - self.state_wall > MISSING_S:
                    self.stroke_cancel("no arm state for %.0f s" % MISSING_S)
            if ticks % 10 == 0:
                await self.refresh_demos()


def make_app(bridge, allowed_hosts):
    from aiohttp import web, WSMsgType

    static = os.path.join(HERE, "static")

    @web.middleware
    async def host_check(request, handler):
        if request.headers.get("Host") not in allowed_hosts:
            bridge.counts["rejected_origin"] += 1
            log("refused a request for Host %r" % request.headers.get("Host"))
            return web.Response(status=403, text="unknown Host\n")
        return await handler(request)

    async def index(_request):
        return web.FileResponse(os.path.join(static, "index.html"), headers={"Cache-Control": "no-store"})

    async def export(_request):
        fd, tmp = tempfile.mkstemp(suffix=".csv")
        os.close(fd)
        try:
            rc, out = await bridge.run_recorder("export", "--csv", tmp)
            if rc != 0:
                return web.Response(status=500, text=out + "\n")
            with open(tmp, "rb") as f:
                body = f.read()
        finally:
            os.unlink(tmp)
        return web.Response(body=body, content_type="text/csv",
                            headers={"Content-Disposition": 'attachment; filename="demonstrations.csv"'})

    async def ws_handler(request):
        if not proto.origin_allowed(request.headers.get("Origin"), request.headers.get("Host"), allowed_hosts):
            bridge.counts["rejected_origin"] += 1
            log("refused a WebSocket from Origin %r" % request.headers.get("Origin"))
            return web.Response(status=403, text="WebSocket from another origin refused\n")
        ws = web.WebSocketResponse(max_msg_size=64 * 1024, heartbeat=10.0)  # no pong: closed after ~15 s
        sock = request.transport.get_extra_info("socket") if request.transport else None
        if sock is not None:
            # A fixed, small send buffer (no autotuning to megabytes): a slow browser makes its sender wait
            # after a few frames, instead of being fed a backlog of old scenes from the kernel's buffer.
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER_BYTES)
        await ws.prepare(request)
        ev = asyncio.Event()
        ev.set()
        bridge.clients[ws] = ev
        task = asyncio.get_running_loop().create_task(bridge.sender(ws, ev))
        log("browser connected (%d)" % len(bridge.clients))
        try:
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    err = bridge.handle_message(ws, msg.data)
                elif msg.type == WSMsgType.BINARY:
                    err = bridge.handle_message(ws, bytes(msg.data))
                else:
                    break
                if err:
                    bridge.last_message = err
        finally:
            # A browser gone mid-stroke cancels that demonstration: nothing half-stored.
            if bridge.stroke is not None and bridge.stroke.owner is ws:
                bridge.stroke_cancel("the browser disconnected")
            if ws.exception() is not None and "size" in str(ws.exception()).lower():
                bridge.counts["rejected_messages"] += 1
                bridge.rejected["oversized"] += 1
                log("rejected an oversized message (connection closed): %s" % ws.exception())
            bridge.clients.pop(ws, None)
            bridge.send_started.pop(ws, None)
            task.cancel()
            log("browser disconnected (%d)" % len(bridge.clients))
        return ws

    async def stats(_request):
        now = time.monotonic()
        slow = sum(1 for t in bridge.send_started.values() if t is not None and now - t > 0.5)
        return web.json_response(dict(bridge.counts, rejected=bridge.rejected, clients=len(bridge.clients),
                                      clients_stalled=slow,
                                      stroke=None if bridge.stroke is None else bridge.stroke.phase))

    app = web.Application(middlewares=[host_check])
    app.router.add_get("/", index)
    app.router.add_get("/ws", ws_handler)
    app.router.add_get("/export.csv", export)
    app.router.add_get("/stats.json", stats)
    app.router.add_static("/static/", static)
    return app


async def amain(a):
    import lcm
    from aiohttp import web

    sys.path.insert(0, find_lcm_types(a.lcm_types))
    import ilogmr as t

    lc = lcm.LCM(a.lcm_url)
    bridge = Bridge(a, lc, t)
    lc.subscribe("ILOGMR_STATE", bridge.on_state)
    lc.subscribe("ILOGMR_STATUS", bridge.on_status)
    lc.subscribe("ILOGMR_COMMAND", bridge.on_command)
    lc.subscribe("ILOGMR_DEMO_EVENT", bridge.on_event)
    loop = asyncio.get_running_loop()

    def readable():
        for _ in range(200):  # drain what is queued, then let the browsers run
            if lc.handle_timeout(0) <= 0:
                break

    loop.add_reader(lc.fileno(), readable)
    runner = web.AppRunner(make_app(bridge, allowed := set()), access_log=None)
    await runner.setup()
    site = web.TCPSite(runner, a.bind, a.port)
    await site.start()
    port = site._server.sockets[0].getsockname()[1]
    allowed.update({"%s:%d" % (a.bind, port), "127.0.0.1:%d" % port, "localhost:%d" % port})
    allowed.update("%s:%d" % (h, port) for h in a.allow_host)
    if a.bind != "127.0.0.1":
        log("WARNING: serving on %s:%d (--bind): reachable from other machines, no authentication; pages "
            "accepted under Host %s" % (a.bind, port, ", ".join(sorted(allowed))))
    await bridge.refresh_demos()
    loop.create_task(bridge.periodic())
    print("studio: open http://%s:%d/  (LCM %s, store %s)" % ("127.0.0.1" if a.bind in ("127.0.0.1", "0.0.0.0")
                                                            else a.bind, port, a.lcm_url, a.store), flush=True)
    stop = asyncio.Event()
    import signal
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    await stop.wait()
    bridge.stroke_cancel("the studio stopped")
    log("stopping: %s, rejected %s" % (json.dumps(bridge.counts), json.dumps(bridge.rejected)))
    await runner.cleanup()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL", "udpm://239.255.76.67:7667?ttl=0"))
    p.add_argument("--store", default="ilogmr.db", help="the recorder's store (read-only here; deletes run "
                   "ilogmr-recorder delete)")
    p.add_argument("--bin", default=os.path.join(os.path.dirname(os.path.dirname(HERE)), "build", "bin"),
                   help="folder of ilogmr-recorder")
    p.add_argument("--lcm-types", default="", help="folder holding the lcm-gen Python package ilogmr")
    p.add_argument("--port", type=int, default=8767, help="HTTP port (0: any free one)")
    p.add_argument("--bind", default="127.0.0.1", help="address to serve on (default: this machine only)")
    p.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                   help="also accept pages loaded as http://NAME:PORT/ (with --bind: this machine's name or "
                   "address as other machines reach it); repeatable")
    p.add_argument("--gain", type=float, default=8.0, help="tracking gain [1/s], as ilogmr-teacher --gain")
    p.add_argument("--max-fps", type=float, default=60.0, help="most frames per second sent to a browser")
    a = p.parse_args(argv)
    try:
        asyncio.run(amain(a))
    except OSError as e:
        raise SystemExit("studio: %s" % e)


if __name__ == "__main__":
    main()
