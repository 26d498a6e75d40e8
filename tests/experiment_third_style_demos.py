#!/usr/bin/env python3
"""A third demonstrator, independent of tools/teacher: writes a demonstrations CSV for
ilogmr-experiment --demos (header demo,t,hand_x,hand_y,object_x,object_y; robot frame, m, s;
100 Hz; t from 0 per demonstration).

Every shape here is this script's own, like a user's own recordings: a path is built as a dense
polyline, then timed along its arclength with a speed profile (a ramp from a small initial speed,
a per-demonstration peak, slowing in curves by a lateral-acceleration cap, a slow random speed
wobble, a smooth stop for the tasks that end at rest), plus a smooth positional noise of 1-2 mm.
Tasks are told apart only by where the object is (src/protocol/scene.hpp):
  1 reach     object upper left:   start -> object on a mildly bowed curve, stop on it, hold
  2 S         object upper right:  an S relative to the start (first down-left), two arcs, stop
  3 encircle  object lower left:   to the object, 380-450 deg counter-clockwise around it, moving
  4 square    object lower right:  a rounded square about (0, 0.75), counter-clockwise, moving
  5 loop      object upper middle: a clockwise circle about the start, first heading up, moving
  6 around    object lower middle: down to the object, clockwise half circle past its right side,
                                   stop below it
Deterministic per seed (pure standard library, so it runs with any python3). Prints nothing on
success.
"""
import argparse
import math
import os
import random
import sys

CENTER = (0.0, 0.75)
START_HALF = 0.08
REGION_HALF = 0.06
REGIONS = {1: (-0.30, 1.05), 2: (0.30, 1.05), 3: (-0.30, 0.45), 4: (0.30, 0.45), 5: (0.0, 1.05), 6: (0.0, 0.45)}
TASK_NAMES = {1: "reach", 2: "S", 3: "encircle", 4: "square", 5: "loop", 6: "around"}
WS_MIN, WS_MAX = (-0.75, 0.15), (0.75, 1.30)
WS_MARGIN = 0.01       # [m] every sample this far inside the workspace box
RATE_HZ = 100.0
SPEED_LIMIT = 0.47     # [m/s] the generated finite-difference speed stays below this (< 0.5)
DS = 0.0005            # [m] arclength step of the dense path


# ---- geometry ----------------------------------------------------------------------------------

def unit(a):
    return (math.cos(a), math.sin(a))


def add(p, q, k=1.0):
    return (p[0] + k * q[0], p[1] + k * q[1])


def sub(p, q):
    return (p[0] - q[0], p[1] - q[1])


def norm(v):
    return math.hypot(v[0], v[1])


def arc_by_heading(p, heading, radius, sweep, turn, n=None):
    """Arc starting at p with the given heading, turning left (turn=+1, ccw) or right (-1, cw)
    by `sweep` [rad]; returns (points without p, end heading)."""
    c = add(p, unit(heading + turn * math.pi / 2), radius)
    phi0 = heading - turn * math.pi / 2
    n = n or max(8, int(radius * sweep / 0.001))
    pts = [add(c, unit(phi0 + turn * sweep * i / n), radius) for i in range(1, n + 1)]
    return pts, heading + turn * sweep


def arc_about(c, radius, phi0, sweep, turn):
    """Points on the circle (c, radius) from angle phi0, turning by sweep (turn=+1 ccw, -1 cw)."""
    n = max(8, int(radius * sweep / 0.001))
    return [add(c, unit(phi0 + turn * sweep * i / n), radius) for i in range(n + 1)]


def hermite(p0, t0, p1, t1, n=400):
    pts = []
    for i in range(n + 1):
        u = i / n
        h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
        h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
        pts.append((h00 * p0[0] + h10 * t0[0] + h01 * p1[0] + h11 * t1[0],
                    h00 * p0[1] + h10 * t0[1] + h01 * p1[1] + h11 * t1[1]))
    return pts


def bezier3(p0, p1, p2, p3, n=400):
    pts = []
    for i in range(n + 1):
        u = i / n
        a, b, c, d = (1 - u)**3, 3 * u * (1 - u)**2, 3 * u**2 * (1 - u), u**3
        pts.append((a * p0[0] + b * p1[0] + c * p2[0] + d * p3[0], a * p0[1] + b * p1[1] + c * p2[1] + d * p3[1]))
    return pts


def join(*parts):
    out = []
    for part in parts:
        for p in part:
            if not out or norm(sub(p, out[-1])) > 1e-9:
                out.append(p)
    return out


def resample(pts, ds=DS):
    """The polyline at uniform arclength steps ds (the last step may be shorter)."""
    cum = [0.0]
    for a, b in zip(pts, pts[1:]):
        cum.append(cum[-1] + norm(sub(b, a)))
    length = cum[-1]
    n = max(2, int(math.ceil(length / ds)))
    out, j = [], 0
    for i in range(n + 1):
        s = min(length, i * ds)
        while j < len(cum) - 2 and cum[j + 1] < s:
            j += 1
        seg = cum[j + 1] - cum[j]
        w = 0.0 if seg <= 0 else (s - cum[j]) / seg
        out.append((pts[j][0] + w * (pts[j + 1][0] - pts[j][0]), pts[j][1] + w * (pts[j + 1][1] - pts[j][1])))
    return out, [min(length, i * ds) for i in range(n + 1)]


def curvature(pts, half=6):
    """|curvature| [1/m] at each point from the turn of the chords over +-half points."""
    n = len(pts)
    k = [0.0] * n
    for i in range(n):
        a, b = max(0, i - half), min(n - 1, i + half)
        if b - a < 2:
            continue
        m = (a + b) // 2
        h1, h2 = sub(pts[m], pts[a]), sub(pts[b], pts[m])
        l1, l2 = norm(h1), norm(h2)
        if l1 < 1e-9 or l2 < 1e-9:
            continue
        turn = math.atan2(h1[0] * h2[1] - h1[1] * h2[0], h1[0] * h2[0] + h1[1] * h2[1])
        k[i] = abs(turn) / (0.5 * (l1 + l2))
    return k


# ---- the six shapes (each returns the dense path and how it is timed) ----------------------------

class Plan:
    def __init__(self, path, v_peak, v0, end, up, down=0.0, end_ratio=1.0, hold=0.0, a_lat=1.1):
        self.path = path          # polyline from the start, robot frame [m]
        self.v_peak = v_peak      # [m/s] peak speed before the curvature cap
        self.v0 = v0              # [m/s] speed at t = 0 (already moving)
        self.end = end            # "rest" (slow to 0, then hold) or "moving"
        self.up = up              # [m] arclength of the speed-up ramp
        self.down = down          # [m] arclength of the slow-down at the end
        self.end_ratio = end_ratio  # "moving": final speed / peak
        self.hold = hold          # [s] at rest after a "rest" ending
        self.a_lat = a_lat        # [m/s^2] lateral acceleration cap in curves


def shape_reach(rnd, s, o):
    chord = sub(o, s)
    d = norm(chord)
    a = math.atan2(chord[1], chord[0])
    side = rnd.choice((-1.0, 1.0))
    b0 = side * math.radians(rnd.uniform(8.0, 22.0))        # leaves off the chord ...
    b1 = -b0 * rnd.uniform(0.4, 1.0)                        # ... and comes back: a mild bow
    p1 = add(s, unit(a + b0), d * rnd.uniform(0.25, 0.40))
    p2 = add(o, unit(a + b1), -d * rnd.uniform(0.22, 0.38))
    path = bezier3(s, p1, p2, o)
    up_frac = rnd.uniform(0.35, 0.50)                       # a skewed bell over the whole path
    return Plan(path, v_peak=rnd.uniform(0.32, 0.45), v0=rnd.uniform(0.02, 0.06), end="rest",
                up=up_frac * d, down=(1.0 - up_frac) * d * 1.02, hold=rnd.uniform(0.25, 0.40),
                a_lat=rnd.uniform(1.0, 1.5))


def shape_s(rnd, s, o):
    del o  # the S is drawn relative to the start only
    h0 = math.radians(rnd.uniform(-140.0, -120.0))          # first down and to the left
    r1 = rnd.uniform(0.06, 0.10)
    r2 = min(0.10, max(0.06, r1 * rnd.uniform(0.85, 1.15)))
    sw1 = math.radians(rnd.uniform(140.0, 170.0))
    sw2 = sw1 + math.radians(rnd.uniform(-10.0, 10.0))
    a1, h1 = arc_by_heading(s, h0, r1, sw1, +1)             # upper bowl, bulging left (ccw)
    mid = add(a1[-1], unit(h1), rnd.uniform(0.005, 0.02))   # a short straight at the inflection
    a2, _ = arc_by_heading(mid, h1, r2, sw2, -1)            # lower bowl, bulging right (cw)
    path = join([s], a1, [mid], a2)
    return Plan(path, v_peak=rnd.uniform(0.26, 0.38), v0=rnd.uniform(0.02, 0.05), end="rest",
                up=rnd.uniform(0.04, 0.08), down=rnd.uniform(0.08, 0.14), hold=rnd.uniform(0.15, 0.30),
                a_lat=rnd.uniform(1.1, 1.6))


def shape_encircle(rnd, s, o):
    r = rnd.uniform(0.08, 0.14)
    d = sub(s, o)
    dist = norm(d)
    phi_t = math.atan2(d[1], d[0]) + math.acos(min(1.0, r / dist))  # tangent point for ccw
    phi_e = phi_t + math.radians(rnd.uniform(10.0, 30.0))           # join a little further on
    e = add(o, unit(phi_e), r)
    q = add(o, unit(phi_t), r)
    h0 = math.atan2(q[1] - s[1], q[0] - s[0]) + math.radians(rnd.uniform(-8.0, 8.0))
    m = norm(sub(e, s)) * rnd.uniform(0.9, 1.2)
    approach = hermite(s, (m * math.cos(h0), m * math.sin(h0)), e,
                       (-m * math.sin(phi_e), m * math.cos(phi_e)))
    circle = arc_about(o, r, phi_e, math.radians(rnd.uniform(380.0, 450.0)), +1)
    return Plan(join(approach, circle), v_peak=rnd.uniform(0.26, 0.38), v0=rnd.uniform(0.03, 0.07),
                end="moving", up=rnd.uniform(0.06, 0.12), down=rnd.uniform(0.10, 0.25),
                end_ratio=rnd.uniform(0.6, 0.9), a_lat=rnd.uniform(0.9, 1.4))


def rounded_square(c, half, rc, tilt):
    """Closed ccw polyline of a square with rounded corners, from the middle of its bottom edge."""
    a = half - rc                     # half-length of each straight edge
    pts = []

    def line(p, q):
        steps = max(1, int(norm(sub(q, p)) / 0.001))
        pts.extend(add(p, sub(q, p), i / steps) for i in range(steps))

    line((0.0, -half), (a, -half))
    for k, (cx, cy) in enumerate([(a, -a), (a, a), (-a, a), (-a, -a)]):
        phi0 = -math.pi / 2 + k * math.pi / 2
        pts.extend(arc_about((cx, cy), rc, phi0, math.pi / 2, +1)[:-1])
        p = add((cx, cy), unit(phi0 + math.pi / 2), rc)            # end of this corner
        q = [(half, a), (-a, half), (-half, -a), (0.0, -half)][k]   # start of the next corner (or the end)
        line(p, q)
    pts.append((0.0, -half))
    ct, st = math.cos(tilt), math.sin(tilt)
    return [(c[0] + ct * px - st * py, c[1] + st * px + ct * py) for px, py in pts]


def shape_square(rnd, s, o):
    del o
    half = rnd.uniform(0.15, 0.19)
    rc = rnd.uniform(0.03, 0.055)
    sq, _ = resample(rounded_square(CENTER, half, rc, math.radians(rnd.uniform(-3.0, 3.0))), 0.001)
    perimeter = 0.001 * (len(sq) - 1)
    off = sub(s, CENTER)
    h0 = math.atan2(off[1], off[0]) if norm(off) > 0.02 else rnd.uniform(-math.pi, math.pi)
    h0 += math.radians(rnd.uniform(-15.0, 15.0))
    # where the outward heading meets the square, then join it a little further ccw
    angles = [math.atan2(p[1] - CENTER[1], p[0] - CENTER[0]) for p in sq]
    iq = min(range(len(sq)), key=lambda i: abs(math.remainder(angles[i] - h0, 2 * math.pi)))
    n = len(sq) - 1
    ie = (iq + int(rnd.uniform(0.07, 0.12) / 0.001)) % n
    e = sq[ie]
    te = sub(sq[(ie + 1) % n], sq[(ie - 1) % n])
    te = (te[0] / norm(te), te[1] / norm(te))
    m = norm(sub(e, s)) * rnd.uniform(1.0, 1.3)
    approach = hermite(s, (m * math.cos(h0), m * math.sin(h0)), e, (m * te[0], m * te[1]))
    cycles = rnd.uniform(1.1, 1.3)
    laps = [sq[(ie + i) % n] for i in range(int(cycles * perimeter / 0.001) + 1)]
    return Plan(join(approach, laps), v_peak=rnd.uniform(0.28, 0.40), v0=rnd.uniform(0.03, 0.07),
                end="moving", up=rnd.uniform(0.06, 0.12), down=rnd.uniform(0.10, 0.25),
                end_ratio=rnd.uniform(0.6, 0.9), a_lat=rnd.uniform(0.9, 1.4))


def shape_loop(rnd, s, o):
    del o
    r = rnd.uniform(0.06, 0.10)
    total = 2 * math.pi * rnd.uniform(1.1, 1.3)             # including the way out from the centre
    spiral = math.radians(rnd.uniform(70.0, 110.0))         # angle over which it reaches radius r
    theta0 = math.pi / 2 + math.radians(rnd.uniform(-12.0, 12.0))   # first motion upward
    n = int(r * total / 0.0005)
    path = []
    for i in range(n + 1):
        a = total * i / n
        rho = r * math.sin(math.pi / 2 * min(1.0, a / spiral))
        path.append(add(s, unit(theta0 - a), rho))          # clockwise
    return Plan(path, v_peak=rnd.uniform(0.20, 0.32), v0=rnd.uniform(0.02, 0.05), end="moving",
                up=rnd.uniform(0.04, 0.08), down=rnd.uniform(0.08, 0.15), end_ratio=rnd.uniform(0.6, 0.9),
                a_lat=rnd.uniform(0.9, 1.3))


def shape_around(rnd, s, o):
    r = rnd.uniform(0.09, 0.13)
    gap = (s[1] - o[1]) - r                                 # vertical room above the circle's top
    # join the circle at its top, or a little to the right of it when there is little room
    gamma = math.radians(35.0) * min(1.0, max(0.0, (0.12 - gap) / 0.09))
    phi_e = math.pi / 2 - gamma
    e = add(o, unit(phi_e), r)
    h0 = -math.pi / 2 + math.radians(rnd.uniform(-20.0, 5.0))   # first downward
    m = max(0.05, norm(sub(e, s)) * rnd.uniform(0.9, 1.2))
    approach = hermite(s, (m * math.cos(h0), m * math.sin(h0)), e,
                       (m * math.sin(phi_e), -m * math.cos(phi_e)))       # cw tangent at e
    sweep = (phi_e + math.pi / 2) + math.radians(rnd.uniform(-5.0, 5.0))  # to below the object
    half = arc_about(o, r, phi_e, sweep, -1)
    return Plan(join(approach, half), v_peak=rnd.uniform(0.22, 0.36), v0=rnd.uniform(0.02, 0.06),
                end="rest", up=rnd.uniform(0.05, 0.10), down=rnd.uniform(0.08, 0.14),
                hold=rnd.uniform(0.15, 0.30), a_lat=rnd.uniform(0.9, 1.4))


SHAPES = {1: shape_reach, 2: shape_s, 3: shape_encircle, 4: shape_square, 5: shape_loop, 6: shape_around}


# ---- timing and noise ----------------------------------------------------------------------------

def smooth_cap(cap, window):
    """A smooth speed cap never above `cap`: a moving minimum, then a moving average (same window)."""
    n = len(cap)
    mn = [min(cap[max(0, i - window):i + window + 1]) for i in range(n)]
    pre = [0.0]
    for v in mn:
        pre.append(pre[-1] + v)
    return [(pre[min(n, i + window + 1)] - pre[max(0, i - window)]) / (min(n, i + window + 1) - max(0, i - window))
            for i in range(n)]


def noise_fn(rnd, end_taper, length):
    """A smooth 2-D offset [m] along the arclength, 1-2 mm, zero at the start (and at a resting end)."""
    comps = []
    for _axis in range(2):
        amp = rnd.uniform(0.0010, 0.0020)
        w = [rnd.uniform(0.3, 1.0) for _ in range(3)]
        comps.append([(amp * wi / sum(w), rnd.uniform(0.12, 0.40), rnd.uniform(0, 2 * math.pi)) for wi in w])

    def f(s):
        env = min(1.0, s / 0.04)
        if end_taper:
            env = min(env, max(0.0, (length - s) / 0.04))
        env = env * env * (3 - 2 * env)
        return tuple(env * sum(a * math.sin(2 * math.pi * s / lam + ph) for a, lam, ph in c) for c in comps)
    return f


def timed_samples(plan, rnd, scale):
    """Samples at RATE_HZ of the plan's path with its speed profile; speeds x scale."""
    pts, s = resample(plan.path)
    length = s[-1]
    n = len(pts)
    vp = plan.v_peak * scale
    kap = curvature(pts)
    cap = smooth_cap([min(vp, math.sqrt(plan.a_lat * scale * scale / max(k, 1e-9))) for k in kap],
                     int(0.02 / DS))
    wobble = (rnd.uniform(0.03, 0.07), rnd.uniform(0.3, 0.6), rnd.uniform(0, 2 * math.pi))
    r0 = min(1.0, plan.v0 / vp)
    up = max(plan.up, vp * vp * math.pi / (4 * 1.2))   # the ramp's initial acceleration <= 1.2 m/s^2

    def envelope(x):
        y = min(1.0, x / up)
        e = math.sqrt(r0 * r0 + (1 - r0 * r0) * math.sin(math.pi / 2 * y))   # finite acceleration from v0
        if plan.end == "rest":
            z = min(1.0, max(0.0, (length - x) / plan.down))
            e *= math.sin(math.pi / 2 * z) ** (2.0 / 3.0)   # v ~ (remaining)^(2/3): a smooth stop
        else:
            z = min(1.0, max(0.0, (length - x) / plan.down))
            e *= plan.end_ratio + (1 - plan.end_ratio) * math.sin(math.pi / 2 * z) ** 2
        return e * (1 + wobble[0] * math.sin(2 * math.pi * x / wobble[1] + wobble[2]) * min(1.0, x / 0.05))

    def softmin(a, b, p=4.0):
        return (a ** -p + b ** -p) ** (-1.0 / p)

    # time at each arclength node: t = sum ds / v(midpoint); v > 0 at every midpoint
    t = [0.0]
    for i in range(n - 1):
        ds = s[i + 1] - s[i]
        xm = 0.5 * (s[i] + s[i + 1])
        v = softmin(vp * envelope(xm), 0.5 * (cap[i] + cap[i + 1]))
        t.append(t[-1] + ds / max(v, 1e-6))
    t_move = t[-1]
    noise = noise_fn(rnd, plan.end == "rest", length)
    out, j = [], 0
    k = 0
    while True:
        tk = k / RATE_HZ
        if tk > t_move:
            if plan.end != "rest" or tk > t_move + plan.hold:
                break
            sk, p = length, pts[-1]
        else:
            while j < n - 2 and t[j + 1] < tk:
                j += 1
            w = (tk - t[j]) / (t[j + 1] - t[j])
            sk = s[j] + w * (s[j + 1] - s[j])
            p = (pts[j][0] + w * (pts[j + 1][0] - pts[j][0]), pts[j][1] + w * (pts[j + 1][1] - pts[j][1]))
        d = noise(sk)
        out.append((tk, p[0] + d[0], p[1] + d[1]))
        k += 1
    return out


def max_speed(samples):
    return max(math.hypot(b[1] - a[1], b[2] - a[2]) / (b[0] - a[0]) for a, b in zip(samples, samples[1:]))


def inside(samples):
    return all(WS_MIN[0] + WS_MARGIN <= x <= WS_MAX[0] - WS_MARGIN and WS_MIN[1] + WS_MARGIN <= y <= WS_MAX[1] - WS_MARGIN
               for _, x, y in samples)


def demonstration(seed, task, index):
    """(start, object, samples) of the index-th demonstration of a task; its own random stream."""
    rnd = random.Random("ilogmr-third-style/%d/%d/%d" % (seed, task, index))
    for _attempt in range(100):
        s = (CENTER[0] + rnd.uniform(-START_HALF, START_HALF), CENTER[1] + rnd.uniform(-START_HALF, START_HALF))
        oc = REGIONS[task]
        o = (oc[0] + rnd.uniform(-REGION_HALF, REGION_HALF), oc[1] + rnd.uniform(-REGION_HALF, REGION_HALF))
        plan = SHAPES[task](rnd, s, o)
        state = rnd.getstate()
        scale = 1.0
        for _slow in range(30):
            rnd.setstate(state)  # the same noise and wobble at every speed scale
            samples = timed_samples(plan, rnd, scale)
            if max_speed(samples) <= SPEED_LIMIT:
                break
            scale *= 0.93
        else:
            continue
        if inside(samples):
            return s, o, samples
    raise RuntimeError("task %d demonstration %d: no path inside the workspace below %.2f m/s" % (task, index, SPEED_LIMIT))


# ---- command line --------------------------------------------------------------------------------

def parse_tasks(text):
    try:
        tasks = [int(x) for x in text.split(",") if x.strip() != ""]
    except ValueError:
        raise argparse.ArgumentTypeError("expected a comma-separated list of tasks 1..6, got %r" % text)
    if not tasks:
        raise argparse.ArgumentTypeError("no task given")
    bad = [t for t in tasks if t not in SHAPES]
    if bad:
        raise argparse.ArgumentTypeError("unknown task %d (tasks are 1..6)" % bad[0])
    if len(set(tasks)) != len(tasks):
        raise argparse.ArgumentTypeError("a task is listed twice in %r" % text)
    return tasks


def positive(text):
    try:
        k = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError("expected a whole number, got %r" % text)
    if not 1 <= k <= 1000:
        raise argparse.ArgumentTypeError("must be 1..1000, got %d" % k)
    return k


def seed_arg(text):
    try:
        return int(text, 0)
    except ValueError:
        raise argparse.ArgumentTypeError("expected an integer seed, got %r" % text)


def main(argv):
    ap = argparse.ArgumentParser(
        description="Write demonstrations of the ilogmr tasks (1 reach, 2 S, 3 encircle, 4 square, 5 loop, "
                    "6 around) as a CSV for ilogmr-experiment --demos, from this script's own shapes.")
    ap.add_argument("--seed", type=seed_arg, required=True, help="random seed (same seed, same file)")
    ap.add_argument("--demos-per-task", type=positive, required=True, help="demonstrations of each task")
    ap.add_argument("--out", required=True, help="CSV file to write")
    ap.add_argument("--tasks", type=parse_tasks, default=[1, 2, 3, 4, 5, 6],
                    help="comma-separated tasks to demonstrate (default 1,2,3,4,5,6)")
    args = ap.parse_args(argv)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        ap.error("--out: folder %s does not exist" % out_dir)

    order = [(task, k) for task in args.tasks for k in range(args.demos_per_task)]
    random.Random("ilogmr-third-style/order/%d" % args.seed).shuffle(order)
    lines = ["# ilogmr third-style demonstrations: tests/experiment_third_style_demos.py --seed %d "
             "--demos-per-task %d --tasks %s" % (args.seed, args.demos_per_task, ",".join(map(str, args.tasks))),
             "demo,t,hand_x,hand_y,object_x,object_y"]
    for n, (task, k) in enumerate(order):
        _start, o, samples = demonstration(args.seed, task, k)
        label = "third-%03d" % n
        lines.extend("%s,%.2f,%.6f,%.6f,%.6f,%.6f" % (label, t, x, y, o[0], o[1]) for t, x, y in samples)
    tmp = args.out + ".tmp%d" % os.getpid()
    try:
        with open(tmp, "w") as f:
            f.write("\n".join(lines) + "\n")
        os.replace(tmp, args.out)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        sys.exit("experiment_third_style_demos.py: cannot write %s: %s" % (args.out, e.strerror))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
