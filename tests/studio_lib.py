"""Helpers of the studio tests (tests/studio_*_test.py): a private bus, tools/studio started as one
process group, and a listener that records what goes over the bus (the tests check the bus, not the page).

Environment (set by ctest, tests/studio.cmake): ILOGMR_SOURCE, ILOGMR_BUILD, PYTHONPATH (lcm-gen types).
"""

import os
import random
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

SOURCE = os.environ.get("ILOGMR_SOURCE", os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("ILOGMR_BUILD", os.path.join(SOURCE, "build"))
sys.path.insert(0, os.path.join(BUILD, "gen", "python"))
sys.path.insert(0, os.path.join(SOURCE, "tools", "studio-web"))


def private_url():
    """A udpm URL no other run uses: its own group and port (the port alone separates udpm buses on Linux).
    The port must be free for a UDP bind, as ilogmr's programs check (src/protocol/udpm_port.hpp)."""
    for _ in range(50):
        port = random.randint(20000, 30000)
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.bind(("0.0.0.0", port))
        except OSError:
            continue
        finally:
            s.close()
        return "udpm://239.255.76.%d:%d?ttl=0" % (random.randint(100, 200), port)
    raise RuntimeError("no free UDP port in 20000-30000")


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr, flush=True)
    sys.exit(1)


class Studio:
    """tools/studio --no-setup on a private bus and store, HTTP on a free port; stop() ends its process group."""

    def __init__(self, workdir):
        self.dir = workdir
        self.url = private_url()
        self.store = os.path.join(workdir, "studio.db")
        self.logs = os.path.join(workdir, "logs")
        env = dict(os.environ, ILOGMR_BUILD_DIR=BUILD, ILOGMR_STUDIO_LOGS=self.logs)
        self.out = open(os.path.join(workdir, "studio.out"), "w+")
        self.proc = subprocess.Popen([os.path.join(SOURCE, "tools", "studio"), "--no-setup", "--store", self.store,
                                      "--port", "0", "--lcm-url", self.url, "--exit-with", str(os.getpid())], stdout=self.out,
                                     stderr=subprocess.STDOUT, env=env, start_new_session=True)
        deadline = time.monotonic() + 60
        self.http = None
        while time.monotonic() < deadline and self.proc.poll() is None:
            text = open(self.out.name).read()
            m = re.search(r"open (http://127\.0\.0\.1:(\d+)/)", text)
            if m:
                self.http, self.port = m.group(1), int(m.group(2))
                break
            time.sleep(0.1)
        if self.http is None:
            self.dump()
            self.stop()
            fail("tools/studio printed no URL within 60 s")

    def dump(self):
        for f in [self.out.name] + [os.path.join(self.logs, x) for x in sorted(os.listdir(self.logs))
                                    if os.path.isdir(self.logs)]:
            try:
                lines = open(f).read().splitlines()[-25:]
            except OSError:
                continue
            print("--- %s\n%s" % (f, "\n".join(lines)), file=sys.stderr)

    def stop(self):
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait()

    def pid(self, name):
        """The pid of one of the launcher's processes (ilogmr-sim, ilogmr-recorder, ilogmr-controller, bridge)."""
        path = os.path.join(self.logs, "pids")
        wait_for(lambda: os.path.exists(path), 30, "the launcher's pids file")
        for line in open(path):
            n, p = line.split()
            if n == name:
                return int(p)
        fail("no %s in %s" % (name, path))

    def stored_demos(self):
        """[(id, samples)] from the store (read-only)."""
        import sqlite3
        if not os.path.exists(self.store):
            return []
        con = sqlite3.connect("file:%s?mode=ro" % self.store, uri=True, timeout=5)
        try:
            return con.execute("SELECT id, num_samples FROM demos ORDER BY id").fetchall()
        finally:
            con.close()


class Bus:
    """Records states, events and modes on the studio's bus from a thread of its own."""

    def __init__(self, url):
        import lcm
        import ilogmr
        self.t = ilogmr
        self.lc = lcm.LCM(url)
        self.lock = threading.Lock()
        self.states, self.events, self.modes, self.teacher_commands = [], [], [], 0
        self.lc.subscribe("ILOGMR_STATE", self._state)
        self.lc.subscribe("ILOGMR_DEMO_EVENT", self._event)
        self.lc.subscribe("ILOGMR_MODE", self._mode)
        self.lc.subscribe("ILOGMR_COMMAND", self._command)
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while self.running:
            self.lc.handle_timeout(100)

    def _state(self, _c, data):
        s = self.t.arm_state_t.decode(data)
        with self.lock:
            self.states.append((time.monotonic(), s.episode_id, tuple(s.hand), tuple(s.start), tuple(s.object)))

    def _event(self, _c, data):
        e = self.t.demo_event_t.decode(data)
        with self.lock:
            self.events.append((time.monotonic(), e.type, e.demo_id))

    def _mode(self, _c, data):
        m = self.t.controller_mode_t.decode(data)
        with self.lock:
            self.modes.append((time.monotonic(), m.mode))

    def _command(self, _c, data):
        c = self.t.velocity_command_t.decode(data)
        if c.flags & self.t.velocity_command_t.FLAG_TEACHER:
            with self.lock:
                self.teacher_commands += 1

    def event_types(self, since=0.0):
        with self.lock:
            return [e[1] for e in self.events if e[0] >= since]

    def last_state(self):
        with self.lock:
            return self.states[-1] if self.states else None

    def episode_states(self, after_episode):
        """States of the first episode numbered above after_episode (the next scene reset's)."""
        with self.lock:
            out, ep = [], None
            for st in self.states:
                if st[1] <= after_episode:
                    continue
                if ep is None:
                    ep = st[1]
                if st[1] != ep:
                    break
                out.append(st)
            return out

    def close(self):
        self.running = False
        self.thread.join(2)


def wait_for(cond, seconds, what):
    """Waits until cond() is true; the seconds are a ceiling for a hung process, not an expected time."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        v = cond()
        if v:
            return v
        time.sleep(0.05)
    fail("timed out after %.0f s waiting for %s" % (seconds, what))


def workdir(name):
    return tempfile.mkdtemp(prefix="ilogmr-%s." % name)
