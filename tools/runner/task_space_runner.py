#!/usr/bin/env python3
"""End-to-end run of a declared task space through the real processes (issue 16).

Scene hand3d (src/protocol/task_spaces/hand3d.json, ilogmr-sim3d): two 3-D tasks, selected only by
where the cup is (never labelled):
  reach  -- cup in region A (x, y around (0.4, 0.3), on the table z = 0.1): the hand goes to the
            cup from above (it comes down only once it is over the cup); frame: hand - cup.
  circle -- cup in region B (around (-0.4, 0.3)): the hand draws a horizontal circle of radius
            0.1 m through its start, centred 0.1 m beyond it in +y, counter-clockwise, 1.25 turns;
            frame: hand - start.
Scene two_objects (src/protocol/task_spaces/two_objects.json: hand, start, base, a, b; 2-D, in
ilogmr-sim3d with --task-space two_objects.json): which object is near which corner selects the task,
so the framing inference must also pick the object:
  reach_a -- a around the upper-left corner (-0.3, 1.05), b around the lower-right (0.3, 0.45): the
             hand reaches a; frame: hand - a.
  reach_b -- a around the lower-left (-0.3, 0.45), b around the upper-right (0.3, 1.05): the hand
             reaches b; frame: hand - b.
  Starts in the square of half-size 0.08 m around (0, 0.75), objects in squares of half-size 0.06 m
  (the arm's scene). Success: final distance to the reached object < 0.03 m after 450 steps.

The runner writes the demonstrations as a CSV (one column per point coordinate, with the
velocities), imports it with `ilogmr-recorder --task-space`, starts `ilogmr-sim3d --lockstep` and
`ilogmr-controller --task-space ... --lockstep --mode reproduce` on a private udpm URL, resets the
scene to random in-area starts and cups (seeds apart from the demonstrations') and prints a table.

Success rules (fixed before any run):
  reach  -- final distance hand-cup < 0.03 m, and from above: at every step whose horizontal
            distance to the cup is >= 0.05 m the hand is at least 0.05 m above the cup.
  circle -- shape error < 0.02 m: the mean over the run of the distance from the hand to the ideal
            circle (through the start, radius 0.1 m, at the start's height), and the hand sweeps
            at least 330 degrees around the circle's centre.

  .venv/bin/python tools/runner/task_space_runner.py --build build --runs 10 --port 7791
  .venv/bin/python tools/runner/task_space_runner.py --build build --runs 10 --port 7791 --scene two_objects
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import threading
import time

DT = 0.01  # [s] sim and demonstration step
START_C, START_H = (0.0, 0.0, 0.6), 0.05  # start box centre and half-size [m] (--start-half)
REGION = {"reach": (0.4, 0.3, 0.1), "circle": (-0.4, 0.3, 0.1)}  # cup region centres [m]
REGION_H = 0.05  # region half-size in x and y [m] (--region-half); the cup stays on the table (z 0.1)
RADIUS = 0.1  # [m] circle radius
STEPS = {"reach": 450, "circle": 400}  # reproduction length [steps]


def clamp_speed(v, cap):
    s = math.sqrt(sum(c * c for c in v))
    return v if s <= cap else [c * cap / s for c in v]


def reach_velocity(h, cup, k, cap, height):
    dx, dy = cup[0] - h[0], cup[1] - h[1]
    dh = math.hypot(dx, dy)
    z_goal = cup[2] + height * min(1.0, dh / 0.1)  # down only once over the cup
    return clamp_speed([k * dx, k * dy, k * (z_goal - h[2])], cap)


def circle_velocity(h, start, speed, radius, k):
    c = (start[0], start[1] + radius)
    px, py = h[0] - c[0], h[1] - c[1]
    rho = math.hypot(px, py) or 1e-9
    tx, ty = -py / rho, px / rho  # counter-clockwise tangent
    rad = k * (radius - rho)
    return [speed * tx + rad * px / rho, speed * ty + rad * py / rho, k * (start[2] - h[2])]


def draw_scene(rng, task):
    start = [START_C[i] + rng.uniform(-START_H, START_H) for i in range(3)]
    r = REGION[task]
    cup = [r[0] + rng.uniform(-REGION_H, REGION_H), r[1] + rng.uniform(-REGION_H, REGION_H), r[2]]
    return start, cup


def demonstration(rng, task):
    """One demonstration: (start, cup, [(t, hand, velocity)]), human-like variability."""
    start, cup = draw_scene(rng, task)
    h, rows = list(start), []
    if task == "reach":
        # Slows into the cup and rests there (the resting samples make the attractor).
        k, cap, height = rng.uniform(2.5, 3.5), rng.uniform(0.25, 0.32), rng.uniform(0.18, 0.22)
        n = 400
        field = lambda p: reach_velocity(p, cup, k, cap, height)
    else:
        speed, k = rng.uniform(0.18, 0.22), rng.uniform(4.0, 6.0)
        n = int(1.25 * 2 * math.pi * RADIUS / speed / DT)
        field = lambda p: circle_velocity(p, start, speed, RADIUS, k)
    for i in range(n):
        v = [c + rng.gauss(0.0, 0.003) for c in field(h)]
        rows.append((i * DT, list(h), v))
        h = [h[j] + v[j] * DT for j in range(3)]
    return start, cup, rows


def write_csv(path, demos):
    with open(path, "w") as f:
        f.write("demo,t,hand_x,hand_y,hand_z,start_x,start_y,start_z,base_x,base_y,base_z,cup_x,cup_y,cup_z,"
                "vel_x,vel_y,vel_z\n")
        for label, (start, cup, rows) in demos:
            for t, h, v in rows:
                vals = [t] + h + start + [0.0, 0.0, 0.0] + cup + v
                f.write(label + "," + ",".join(repr(float(x)) for x in vals) + "\n")


def success(task, start, cup, path):
    if task == "reach":
        final = math.dist(path[-1], cup)
        above = all(p[2] - cup[2] >= 0.05 for p in path if math.hypot(p[0] - cup[0], p[1] - cup[1]) >= 0.05)
        return final < 0.03 and above, {"final_distance": final, "from_above": above}
    c = (start[0], start[1] + RADIUS)
    err = sum(math.hypot(math.hypot(p[0] - c[0], p[1] - c[1]) - RADIUS, p[2] - start[2]) for p in path) / len(path)
    swept, prev = 0.0, math.atan2(path[0][1] - c[1], path[0][0] - c[0])
    for p in path[1:]:
        a = math.atan2(p[1] - c[1], p[0] - c[0])
        d = (a - prev + math.pi) % (2 * math.pi) - math.pi
        swept += d
        prev = a
    swept_deg = math.degrees(swept)
    return err < 0.02 and swept_deg >= 330.0, {"shape_error": err, "swept_deg": swept_deg}


# The two-object scene (2-D).
TWO_START, TWO_START_H, TWO_REGION_H = (0.0, 0.75), 0.08, 0.06
TWO_CORNERS = {"reach_a": ((-0.3, 1.05), (0.3, 0.45)), "reach_b": ((-0.3, 0.45), (0.3, 1.05))}  # (a, b) centres


def two_scene(rng, task):
    start = [TWO_START[i] + rng.uniform(-TWO_START_H, TWO_START_H) for i in range(2)]
    a, b = ([c[i] + rng.uniform(-TWO_REGION_H, TWO_REGION_H) for i in range(2)] for c in TWO_CORNERS[task])
    return start, a, b


def two_demonstration(rng, task):
    start, a, b = two_scene(rng, task)
    target = a if task == "reach_a" else b
    k, cap = rng.uniform(2.5, 3.5), rng.uniform(0.25, 0.32)
    h, rows = list(start), []
    for i in range(400):
        v = clamp_speed([k * (target[0] - h[0]), k * (target[1] - h[1])], cap)
        v = [c + rng.gauss(0.0, 0.003) for c in v]
        rows.append((i * DT, list(h), v))
        h = [h[j] + v[j] * DT for j in range(2)]
    return start, a, b, rows


def write_two_csv(path, demos):
    with open(path, "w") as f:
        f.write("demo,t,hand_x,hand_y,start_x,start_y,base_x,base_y,a_x,a_y,b_x,b_y,vel_x,vel_y\n")
        for label, (start, a, b, rows) in demos:
            for t, h, v in rows:
                vals = [t] + h + start + [0.0, 0.0] + a + b + v
                f.write(label + "," + ",".join(repr(float(x)) for x in vals) + "\n")


class Listener:
    """The task_state_t stream (hand positions per episode) on the private URL."""

    def __init__(self, url, types):
        import lcm
        self.lc = lcm.LCM(url)
        self.types = types
        self.lock = threading.Condition()
        self.episodes = {}  # episode_id -> [hand]
        self.latest = None
        self.weights = {}  # episode_id -> [framing weights of each status during it]
        self.lc.subscribe("ILOGMR_TASK_STATE", self.on_state)
        self.lc.subscribe("ILOGMR_STATUS", self.on_status)
        self.stop = False
        self.thread = threading.Thread(target=self.loop, daemon=True)
        self.thread.start()

    def on_state(self, channel, data):
        s = self.types.task_state_t.decode(data)
        with self.lock:
            self.latest = s
            self.episodes.setdefault(s.episode_id, []).append(tuple(s.position[0:s.dim]))
            self.lock.notify_all()

    def on_status(self, channel, data):
        try:
            st = self.types.controller_status_t.decode(data)
        except ValueError:
            return
        with self.lock:
            if self.latest is not None and st.num_framings > 0:
                self.weights.setdefault(self.latest.episode_id, []).append(list(st.framing_weight[:st.num_framings]))

    def loop(self):
        while not self.stop:
            self.lc.handle_timeout(50)

    def wait(self, pred, timeout):
        with self.lock:
            return self.lock.wait_for(pred, timeout)

    def reset(self, start, cup):
        m = self.types.scene3d_reset_t()
        m.utime = int(time.time() * 1e6)
        m.start, m.object = list(start), list(cup)
        self.lc.publish("ILOGMR_TASK_RESET", m.encode())

    def reset_points(self, points, dim):
        """task_reset_t: every point in the space's order (the hand's entry is the start)."""
        m = self.types.task_reset_t()
        m.utime = int(time.time() * 1e6)
        m.dim, m.num_points = dim, len(points)
        flat = [c for p in points for c in p]
        m.position = flat + [0.0] * (24 - len(flat))
        self.lc.publish("ILOGMR_TASK_SCENE", m.encode())


def main():
    global START_H, REGION_H
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build", help="build tree (bin/, gen/python)")
    ap.add_argument("--scene", choices=("hand3d", "two_objects"), default="hand3d", help="the scene and its tasks")
    ap.add_argument("--runs", type=int, default=10, help="in-area reproductions per task")
    ap.add_argument("--demos", type=int, default=10, help="demonstrations per task")
    ap.add_argument("--seed", type=int, default=1, help="demonstrations' seed (reproductions: seed + 1000)")
    ap.add_argument("--port", type=int, default=7791, help="udpm port of the private URL (never 7667)")
    ap.add_argument("--out", default="", help="folder for demos.csv, store.db, results.json (default: a temp dir)")
    ap.add_argument("--controller-arg", action="append", default=[],
                    help="extra ilogmr-controller argument (repeatable), e.g. --controller-arg=--num-neighbors=200")
    ap.add_argument("--start-half", type=float, default=START_H, help="half-size of the start box [m]")
    ap.add_argument("--region-half", type=float, default=REGION_H, help="half-size of the cup regions in x, y [m]")
    ap.add_argument("--min-success", type=float, default=0.0, help="exit 1 if any task is below this in-area rate")
    args = ap.parse_args()
    START_H, REGION_H = args.start_half, args.region_half
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    sys.path.insert(0, os.path.join(args.build, "gen", "python"))
    import ilogmr as types  # the generated LCM types (build/gen/python)
    space = os.path.join(root, "src", "protocol", "task_spaces", args.scene + ".json")
    two = args.scene == "two_objects"
    tasks = ("reach_a", "reach_b") if two else ("reach", "circle")
    bindir = os.path.join(args.build, "bin")
    out = args.out or tempfile.mkdtemp(prefix="ilogmr-hand3d-")
    os.makedirs(out, exist_ok=True)
    url = "udpm://239.255.76.67:%d?ttl=0" % args.port

    rng = random.Random(args.seed)
    demos = []
    for i in range(args.demos):  # interleaved, unlabelled in the store (the label is the CSV's demo column)
        for task in tasks:
            demos.append(("%s%d" % (task, i + 1), (two_demonstration if two else demonstration)(rng, task)))
    csv, store = os.path.join(out, "demos.csv"), os.path.join(out, "store.db")
    (write_two_csv if two else write_csv)(csv, demos)
    if os.path.exists(store):
        os.remove(store)
    subprocess.run([os.path.join(bindir, "ilogmr-recorder"), "--store", store, "--task-space", space, "import",
                    "--csv", csv, "--no-publish"], check=True, stdout=subprocess.DEVNULL)

    procs = []
    logs = [open(os.path.join(out, n), "w") for n in ("sim3d.log", "controller.log")]
    try:
        procs.append(subprocess.Popen([os.path.join(bindir, "ilogmr-sim3d"), "--url", url, "--lockstep",
                                       "--task-space", space] + (["--start", "0,0.75,0"] if two else []),
                                      stdout=logs[0], stderr=logs[0]))
        procs.append(subprocess.Popen([os.path.join(bindir, "ilogmr-controller"), "--url", url, "--task-space", space,
                                       "--store", store, "--lockstep", "--mode", "reproduce", "--watchdog-ms", "2000"] + args.controller_arg,
                                      stdout=logs[1], stderr=logs[1]))
        bus = Listener(url, types)
        if not bus.wait(lambda: bus.latest is not None and bus.latest.seq > 20, 60):
            raise SystemExit("task_space_runner: no states from ilogmr-sim3d on " + url)
        rrng = random.Random(args.seed + 1000)
        results = {t: [] for t in tasks}
        for run in range(args.runs):
            for task in tasks:
                with bus.lock:
                    episode = bus.latest.episode_id + 1
                if two:
                    start, a, b = two_scene(rrng, task)
                    bus.reset_points([start, start, [0.0, 0.0], a, b], 2)
                else:
                    start, cup = draw_scene(rrng, task)
                    bus.reset(start, cup)
                steps = 450 if two else STEPS[task]
                if not bus.wait(lambda: len(bus.episodes.get(episode, [])) >= steps, 120):
                    raise SystemExit("task_space_runner: episode %d did not complete (see %s)" % (episode, out))
                with bus.lock:
                    path = bus.episodes[episode][:steps]
                    w = bus.weights.get(episode, [])
                if two:
                    cup = a if task == "reach_a" else b  # the reached object
                    final = math.dist(path[-1], cup)
                    ok, figures = final < 0.03, {"final_distance": final}
                else:
                    ok, figures = success(task, start, cup, path)
                # The framing weights (hand-start, hand-robot, hand-cup) averaged over the episode's statuses.
                figures["framing_weights"] = [sum(x[f] for x in w) / len(w) for f in range(len(w[0]))] if w else []
                results[task].append({"ok": ok, "start": start, "cup": cup, **figures, "path": path[::10]})
        bus.stop = True
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
        for f in logs:
            f.close()

    print(args.scene + ": %d demonstrations per task (seed %d), %d in-area reproductions per task, through ilogmr-sim3d "
          "+ ilogmr-controller over %s" % (args.demos, args.seed, args.runs, url))
    print("| task (frame) | in-area success | figure (mean over runs) | mean weight of its framing |")
    print("|---|---|---|---|")
    worst = 1.0
    rows = ((("reach_a", "hand-a", "final_distance", 2), ("reach_b", "hand-b", "final_distance", 3)) if two else
            (("reach", "hand-cup", "final_distance", 2), ("circle", "hand-start", "shape_error", 0)))
    for task, frame, key, f in rows:
        r = results[task]
        rate = sum(x["ok"] for x in r) / len(r)
        worst = min(worst, rate)
        mean = sum(x[key] for x in r) / len(r)
        ws = [x["framing_weights"][f] for x in r if x["framing_weights"]]
        weight = "%.2f" % (sum(ws) / len(ws)) if ws else "-"
        print("| %s (%s) | %d / %d = %.0f %% | %s %.4f m | %s |" % (task, frame, sum(x["ok"] for x in r), len(r),
                                                                 100 * rate, key.replace("_", " "), mean, weight))
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    print("details: " + os.path.join(out, "results.json"))
    return 1 if worst < args.min_success else 0


if __name__ == "__main__":
    sys.exit(main())
