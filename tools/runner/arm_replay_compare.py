#!/usr/bin/env python3
"""The arm path before and after a change, on one replayed log: the same commands, byte for byte?

Writes an arm CSV (reach demonstrations towards the four corners), imports it with the *base*
build's recorder (a store of the base's schema), writes a file:// log of arm_state_t (a hand moving
through the scene), replays it through the base controller and the new one (--lockstep,
--mode reproduce, the same store; the new one also on a copy migrated to its schema) and compares
every ILOGMR_COMMAND message's bytes.

  .venv/bin/python tools/runner/arm_replay_compare.py --base /tmp/base/build --new build
  (the new controller at the base's model settings where the defaults changed since: --new-arg=...)
"""
import argparse
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile


def write_csv(path, rng):
    corners = [(-0.3, 1.05), (0.3, 1.05), (-0.3, 0.45), (0.3, 0.45)]
    with open(path, "w") as f:
        f.write("demo,t,hand_x,hand_y,object_x,object_y\n")
        for d in range(12):
            ox, oy = corners[d % 4]
            ox, oy = ox + rng.uniform(-0.05, 0.05), oy + rng.uniform(-0.05, 0.05)
            hx, hy = rng.uniform(-0.07, 0.07), 0.75 + rng.uniform(-0.07, 0.07)
            for i in range(150):
                f.write("d%d,%.2f,%r,%r,%r,%r\n" % (d, 0.01 * i, hx, hy, ox, oy))
                vx, vy = 2.0 * (ox - hx), 2.0 * (oy - hy)
                s = math.hypot(vx, vy)
                if s > 0.3:
                    vx, vy = vx * 0.3 / s, vy * 0.3 / s
                hx, hy = hx + 0.01 * vx, hy + 0.01 * vy


def write_states(path, types, rng):
    import lcm
    log = lcm.EventLog(path, "w", overwrite=True)
    seq = 0
    for episode in range(4):
        ox, oy = [(-0.3, 1.05), (0.3, 1.05), (-0.3, 0.45), (0.3, 0.45)][episode]
        hx, hy = rng.uniform(-0.05, 0.05), 0.75 + rng.uniform(-0.05, 0.05)
        sx, sy = hx, hy
        for i in range(150):
            s = types.arm_state_t()
            s.utime, s.seq, s.episode_id = 1_000_000 + seq * 10_000, seq, episode
            s.hand, s.hand_velocity, s.start, s.object = [hx, hy], [0.0, 0.0], [sx, sy], [ox, oy]
            s.num_joints, s.joint_angle, s.joint_velocity = 3, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
            log.write_event(s.utime, "ILOGMR_STATE", s.encode())
            seq += 1
            hx, hy = hx + 0.002 * (ox - hx) * 2, hy + 0.002 * (oy - hy) * 2  # open loop, towards the object
    log.close()


def commands(path):
    import lcm
    return [e.data for e in lcm.EventLog(path, "r") if e.channel == "ILOGMR_COMMAND"]


def replay(bindir, store, states, out, extra=()):
    subprocess.run([os.path.join(bindir, "ilogmr-controller"), "--url", "file://" + states, "--output-url",
                    "file://" + out + "?mode=w", "--store", store, "--lockstep", "--mode", "reproduce", "--quiet"]
                   + list(extra),
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return commands(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", required=True, help="the base build tree (bin/ilogmr-controller, bin/ilogmr-recorder)")
    ap.add_argument("--new", default="build", help="the new build tree (also gen/python)")
    ap.add_argument("--new-arg", action="append", default=[],
                    help="extra argument of the new controller (repeatable), e.g. the base's defaults where they "
                         "changed: --new-arg=--num-components=2")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(args.new, "gen", "python"))
    import ilogmr as types
    rng = random.Random(3)
    t = tempfile.mkdtemp(prefix="ilogmr-arm-replay-")
    csv, store, states = os.path.join(t, "demos.csv"), os.path.join(t, "base.db"), os.path.join(t, "states.lcmlog")
    write_csv(csv, rng)
    subprocess.run([os.path.join(args.base, "bin", "ilogmr-recorder"), "--store", store, "import", "--csv", csv,
                    "--no-publish"], check=True, stdout=subprocess.DEVNULL)
    write_states(states, types, rng)
    base = replay(os.path.join(args.base, "bin"), store, states, os.path.join(t, "base.lcmlog"))
    new = replay(os.path.join(args.new, "bin"), store, states, os.path.join(t, "new.lcmlog"), args.new_arg)
    migrated = os.path.join(t, "migrated.db")
    shutil.copy(store, migrated)
    # Opened for writing by the new recorder: migrated (a delete of no demonstration changes nothing else).
    subprocess.run([os.path.join(args.new, "bin", "ilogmr-recorder"), "--store", migrated, "delete", "999999",
                    "--no-publish"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    import sqlite3
    versions = [sqlite3.connect(p).execute("PRAGMA user_version").fetchone()[0] for p in (store, migrated)]
    new_migrated = replay(os.path.join(args.new, "bin"), migrated, states, os.path.join(t, "new_migrated.lcmlog"),
                          args.new_arg)
    valid = sum(1 for c in base if types.velocity_command_t.decode(c).flags & 1)
    same = base == new
    same_m = base == new_migrated
    print("arm replay: %d states, %d commands from the base (%d FLAG_VALID), store schema %d; new build: %s; new "
          "build on the store migrated to schema %d: %s" % (600, len(base), valid, versions[0],
                                                          "identical bytes" if same else "DIFFERENT", versions[1],
                                                          "identical bytes" if same_m else "DIFFERENT"))
    shutil.rmtree(t)
    return 0 if same and same_m and valid > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
