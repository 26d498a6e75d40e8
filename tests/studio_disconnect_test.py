"""The studio's bridge against the real sim, recorder and controller (tools/studio on a private bus), driven
by a WebSocket client in place of the page:
  1. a WebSocket from another origin is refused (403) and counted; a malformed and an oversized message are
     rejected and counted, and the connection goes on;
  2. a complete stroke is stored (the recorder commits one demonstration): the control for 3; meanwhile a
     second browser that never reads is connected, and every state is still answered (the bus never waits);
  3. a browser killed (SIGKILL) mid-stroke: the bridge publishes CANCEL, no END, and the store still holds
     one demonstration only; nothing half-stored;
  4. export CSV returns the stored demonstration; delete removes it from the store and publishes DELETED;
  5. no banner while all run; the controller stopped -> its banner; the sim stopped -> the arm-state banner.
Checked on the bus and in the store, not in the bridge's words.
"""

import asyncio
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import studio_lib as L  # noqa: E402


async def stroke_client(http, origin, seconds, finish, ready_file=None):
    """Presses on the hand, drags it up-left for `seconds`, releases if finish. Writes ready_file once the
    bridge reports the demonstration running."""
    import aiohttp
    async with aiohttp.ClientSession() as s:
        async with s.ws_connect(http + "ws", headers={"Origin": origin}) as ws:
            frame = {}

            async def reader():
                async for m in ws:
                    d = json.loads(m.data)
                    if d["type"] == "frame":
                        frame.update(d)
            task = asyncio.create_task(reader())
            t0 = time.monotonic()
            while "state" not in frame or abs(frame["state"]["hand"][0] - frame["state"]["start"][0]) > 0.003 \
                    or abs(frame["state"]["hand"][1] - frame["state"]["start"][1]) > 0.003:
                await asyncio.sleep(0.05)
                if time.monotonic() - t0 > 30:
                    raise SystemExit("client: no state with the hand at the start")
            h = frame["state"]["hand"]
            await ws.send_str(json.dumps({"type": "stroke_begin", "x": h[0], "y": h[1]}))
            t0 = time.monotonic()
            announced = False
            while time.monotonic() - t0 < seconds:
                u = (time.monotonic() - t0) / seconds
                await ws.send_str(json.dumps({"type": "stroke_move", "x": h[0] - 0.25 * u, "y": h[1] + 0.25 * u}))
                if ready_file and not announced and frame.get("stroke") == "run":
                    open(ready_file, "w").close()
                    announced = True
                await asyncio.sleep(0.016)
            if finish:
                await ws.send_str(json.dumps({"type": "stroke_end"}))
                t0 = time.monotonic()
                while frame.get("stroke") is not None and time.monotonic() - t0 < 10:
                    await asyncio.sleep(0.05)
            else:
                await asyncio.sleep(60)  # killed here
            task.cancel()


def stats(studio):
    import urllib.request
    with urllib.request.urlopen(studio.http + "stats.json", timeout=5) as r:
        return json.loads(r.read())


def stalled_client(studio, origin):
    """A WebSocket client that completes the handshake and then never reads (a frozen tab)."""
    import base64
    import socket
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect(("127.0.0.1", studio.port))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(("GET /ws HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                  "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\nOrigin: %s\r\n\r\n"
                  % (studio.port, key, origin)).encode())
    head = sock.recv(1024)
    if not head.startswith(b"HTTP/1.1 101"):
        L.fail("stalled client: handshake answered %r" % head[:60])
    return sock


async def bad_input(studio):
    import aiohttp
    origin = "http://127.0.0.1:%d" % studio.port
    async with aiohttp.ClientSession() as s:
        try:
            async with s.ws_connect(studio.http + "ws", headers={"Origin": "http://evil.example:%d" % studio.port}):
                L.fail("a WebSocket from another origin was accepted")
        except aiohttp.WSServerHandshakeError as e:
            if e.status != 403:
                L.fail("other origin: status %d, expected 403" % e.status)
        async with s.ws_connect(studio.http + "ws", headers={"Origin": origin}) as ws:
            await ws.send_str("{not json")
            await ws.send_str(json.dumps({"type": "scene", "object": [0.1, 0.2], "start": "x" * 2000}))
            await ws.send_bytes(b"\x00\x01")
            await ws.send_str(json.dumps({"type": "reproduce", "on": 1}))
            await asyncio.sleep(0.5)
            if ws.closed:
                L.fail("the bridge closed the connection on a bad message")
        async with s.get(studio.http + "stats.json") as r:
            stats = await r.json()
    if stats["rejected_origin"] < 1:
        L.fail("the refused origin was not counted: %s" % stats)
    want = {"malformed": 1, "oversized": 1, "binary": 1, "wrong_type": 1}
    for k, n in want.items():
        if stats["rejected"][k] != n:
            L.fail("rejected[%s] = %d, expected %d: %s" % (k, stats["rejected"][k], n, stats))
    print("ok: other origin refused, 4 bad messages rejected and counted: %s" % stats["rejected"])


async def export_and_delete(studio, bus):
    import aiohttp
    async with aiohttp.ClientSession() as s:
        async with s.get(studio.http + "export.csv") as r:
            text = await r.text()
        rows = text.splitlines()
        if r.status != 200 or not rows or not rows[0].startswith("demo,") or len(rows) < 100:
            L.fail("export.csv: status %d, %d rows: %r" % (r.status, len(rows), text[:200]))
        t0 = time.monotonic()
        async with s.ws_connect(studio.http + "ws", headers={"Origin": "http://127.0.0.1:%d" % studio.port}) as ws:
            async def controller_demos(want):
                deadline = time.monotonic() + 20
                while time.monotonic() < deadline:
                    m = json.loads((await ws.receive(timeout=10)).data)
                    if m["type"] == "frame" and m.get("status", {}).get("demos") == want:
                        return
                L.fail("the controller does not hold %d demonstration(s)" % want)
            await controller_demos(1)
            demo_id = studio.stored_demos()[0][0]
            await ws.send_str(json.dumps({"type": "delete", "id": demo_id}))
            await controller_demos(0)  # it forgot the deleted one
    if studio.stored_demos():
        L.fail("delete: the store still holds %s" % studio.stored_demos())
    L.wait_for(lambda: bus.t.demo_event_t.DELETED in bus.event_types(t0), 10, "DELETED on the bus")
    print("ok: export.csv has %d rows; delete removed demonstration %d, published DELETED, the controller forgot it"
          % (len(rows), demo_id))


async def banners(studio):
    import aiohttp
    async with aiohttp.ClientSession() as s:
        async with s.ws_connect(studio.http + "ws", headers={"Origin": "http://127.0.0.1:%d" % studio.port}) as ws:
            async def next_frame():
                while True:
                    m = json.loads((await ws.receive(timeout=10)).data)
                    if m["type"] == "frame":
                        return m
            async def wait_banner(word, present, seconds):
                deadline = time.monotonic() + seconds
                while time.monotonic() < deadline:
                    f = await next_frame()
                    hits = [b for b in f["banners"] if word in b]
                    if bool(hits) == present:
                        return hits
                L.fail("banner with %r %s after %.0f s" % (word, "never shown" if present else "still shown", seconds))
            await wait_banner("", False, 10)  # all running: no banner
            for name, word in (("ilogmr-controller", "controller"), ("ilogmr-sim", "arm state")):
                t0 = time.monotonic()
                os.kill(studio.pid(name), signal.SIGTERM)
                shown = await wait_banner(word, True, 10)
                print("ok: %s stopped -> banner %r after %.1f s" % (name, shown[0], time.monotonic() - t0))


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--client":
        http, origin, ready = sys.argv[2:5]
        asyncio.run(stroke_client(http, origin, 30.0, False, ready))
        return
    wd = L.workdir("studio-disconnect")
    studio = L.Studio(wd)
    bus = L.Bus(studio.url)
    origin = "http://127.0.0.1:%d" % studio.port
    try:
        L.wait_for(lambda: bus.last_state() is not None, 30, "a state from ilogmr-sim")
        asyncio.run(bad_input(studio))
        # 2. a complete stroke is stored, while another browser takes no frame at all (the bridge must not
        #    wait for it: one command per state all the same)
        stalled = stalled_client(studio, origin)
        L.wait_for(lambda: stats(studio)["clients_stalled"] >= 1, 60, "the bridge's sends to the stalled client to wait")
        t0 = time.monotonic()
        commands0 = bus.teacher_commands
        asyncio.run(stroke_client(studio.http, origin, 1.5, True))
        if stats(studio)["clients_stalled"] < 1:
            L.fail("the stalled client was not stalled any more at the stroke's end (test broken)")
        E = bus.t.demo_event_t
        L.wait_for(lambda: E.COMMITTED in bus.event_types(t0), 30, "the recorder's COMMITTED")
        stored = studio.stored_demos()
        if len(stored) != 1:
            L.fail("a complete stroke: %d demonstrations stored, expected 1" % len(stored))
        commands = bus.teacher_commands - commands0
        if commands < stored[0][1]:
            L.fail("%d teacher commands for a demonstration of %d samples: states went unanswered" % (commands, stored[0][1]))
        stalled.close()
        print("ok: a complete stroke is stored: %s, %d FLAG_TEACHER commands, with a stalled browser connected"
              % (stored, commands))
        # 3. a browser killed mid-stroke
        ready = os.path.join(wd, "running")
        t1 = time.monotonic()
        child = subprocess.Popen([sys.executable, os.path.abspath(__file__), "--client", studio.http, origin, ready])
        L.wait_for(lambda: os.path.exists(ready) or child.poll() is not None, 60, "the stroke to run")
        if child.poll() is not None:
            L.fail("the stroke client exited with %s before its stroke ran" % child.returncode)
        time.sleep(0.7)  # well inside the demonstration
        child.send_signal(signal.SIGKILL)
        child.wait()
        L.wait_for(lambda: E.CANCEL in bus.event_types(t1), 20, "CANCEL after the browser was killed")
        time.sleep(2.0)  # a commit, if one were wrongly made, is published within this
        types = bus.event_types(t1)
        if E.BEGIN not in types:
            L.fail("no BEGIN: the killed stroke never started (test broken)")
        if E.END in types or E.COMMITTED in types:
            L.fail("a killed stroke was ended or committed: events %s" % types)
        if len(studio.stored_demos()) != 1:
            L.fail("after the kill the store holds %s, expected only the first demonstration" % studio.stored_demos())
        print("ok: a browser killed mid-stroke: CANCEL, nothing stored (events %s)" % types)
        # 4. export CSV and delete one, as the page's buttons do
        asyncio.run(export_and_delete(studio, bus))
        # 5. a missing process is shown: the controller, then the sim, stopped
        asyncio.run(banners(studio))
    except SystemExit:
        studio.dump()
        raise
    finally:
        bus.close()
        studio.stop()
    print("studio_disconnect_test: passed")


if __name__ == "__main__":
    main()
