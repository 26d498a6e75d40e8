"""The studio bridge's teaching logic without processes: a fake LCM records what the bridge publishes while a
simulated hand (integrating the bridge's own commands, 100 Hz) is driven by a pointer path.
Checks the teacher's rules: one FLAG_TEACHER command per state with its state_seq, v = v_ref + gain (p - hand)
clamped to 0.95 x 0.6 m/s, BEGIN only with the hand at rest at the start, END after release, CANCEL (never
END) when the owner disconnects, presses Escape or the scene is reset, a click (no drag) cancelled, a press
away from the hand refused, the reference kept inside the workspace box."""

import argparse
import asyncio
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import studio_lib  # noqa: E402,F401  (paths: lcm-gen types of the build tree, tools/studio-web)
import bridge as B  # noqa: E402
import ilogmr  # noqa: E402


class FakeLcm:
    def __init__(self):
        self.sent = []  # (channel, decoded message)

    def publish(self, channel, data):
        kind = {"ILOGMR_COMMAND": ilogmr.velocity_command_t, "ILOGMR_DEMO_EVENT": ilogmr.demo_event_t,
                "ILOGMR_MODE": ilogmr.controller_mode_t, "ILOGMR_RESET": ilogmr.scene_reset_t}[channel]
        self.sent.append((channel, kind.decode(data)))

    def of(self, channel):
        return [m for c, m in self.sent if c == channel]


class Arm:
    """A hand that moves exactly as commanded (the last command, over one 10 ms step)."""

    def __init__(self, bridge, lc):
        self.b, self.lc = bridge, lc
        self.seq, self.utime, self.episode = 0, 0, 0
        self.hand, self.vel = [0.0, 0.75], [0.0, 0.0]
        self.start, self.object = [0.0, 0.75], [-0.3, 1.05]

    def step(self, n=1):
        for _ in range(n):
            cmds = [m for m in self.lc.of("ILOGMR_COMMAND") if m.state_seq == self.seq]
            v = cmds[-1].velocity if cmds else (0.0, 0.0)
            self.vel = list(v)
            self.hand = [self.hand[0] + 0.01 * v[0], self.hand[1] + 0.01 * v[1]]
            for r in self.lc.of("ILOGMR_RESET")[self.resets_seen():]:
                self.episode += 1
                self.hand, self.vel, self.start, self.object = list(r.start), [0.0, 0.0], list(r.start), list(r.object)
            self._resets = len(self.lc.of("ILOGMR_RESET"))
            self.seq += 1
            self.utime += 10000
            s = ilogmr.arm_state_t()
            s.utime, s.seq, s.episode_id = self.utime, self.seq, self.episode
            s.hand, s.hand_velocity, s.start, s.object = self.hand, self.vel, self.start, self.object
            s.num_joints = 3
            self.b.on_state("ILOGMR_STATE", s.encode())

    def resets_seen(self):
        return getattr(self, "_resets", 0)


def make():
    args = argparse.Namespace(gain=8.0, lcm_url="memq://", store="/nonexistent.db", bin="/nonexistent", max_fps=60)
    lc = FakeLcm()
    b = B.Bridge(args, lc, ilogmr)
    arm = Arm(b, lc)
    arm.step(3)
    return b, lc, arm


def events(lc):
    return [e.type for e in lc.of("ILOGMR_DEMO_EVENT")]


E = ilogmr.demo_event_t
OWNER = object()


def msg(b, text, ws=OWNER):
    return b.handle_message(ws, text)


class BridgeTest(unittest.TestCase):
    def setUp(self):
        self.loop = asyncio.new_event_loop()  # the bridge schedules store refreshes on the running loop
        asyncio.set_event_loop(self.loop)

    def tearDown(self):
        self.loop.close()

    def stroke(self, b, arm, path, release=True):
        h = arm.hand
        self.assertIsNone(msg(b, '{"type": "stroke_begin", "x": %r, "y": %r}' % (h[0], h[1])))
        for p in path:
            msg(b, '{"type": "stroke_move", "x": %r, "y": %r}' % tuple(p))
            arm.step()
        if release:
            msg(b, '{"type": "stroke_end"}')
            arm.step(150)

    def test_a_stroke_is_one_command_per_state_and_begin_end(self):
        b, lc, arm = make()
        n0 = len(lc.of("ILOGMR_COMMAND"))
        path = [(-0.3 * k / 150, 0.75 + 0.3 * k / 150) for k in range(151)]
        first_seq = arm.seq
        self.stroke(b, arm, path)
        self.assertEqual(events(lc), [E.BEGIN, E.END])
        cmds = lc.of("ILOGMR_COMMAND")[n0:]
        seqs = [c.state_seq for c in cmds]
        self.assertEqual(len(seqs), len(set(seqs)), "two commands answered one state")
        # every state from the press to END answered, FLAG_TEACHER, within the speed limit
        end_seq = max(seqs)
        self.assertEqual(sorted(seqs), list(range(first_seq + 1, end_seq + 1)))
        for c in cmds:
            self.assertEqual(c.flags, ilogmr.velocity_command_t.FLAG_TEACHER)
            self.assertLessEqual(math.hypot(*c.velocity), 0.95 * 0.6 + 1e-12)
        self.assertLess(math.hypot(arm.hand[0] + 0.3, arm.hand[1] - 1.05), 0.01)
        self.assertIsNone(b.stroke)

    def test_tracking_law(self):
        b, lc, arm = make()
        msg(b, '{"type": "stroke_begin", "x": 0.0, "y": 0.75}')
        arm.step()  # BEGIN
        msg(b, '{"type": "stroke_move", "x": 0.02, "y": 0.75}')  # one pointer sample: v_ref 0
        arm.step()
        c = lc.of("ILOGMR_COMMAND")[-1]
        self.assertAlmostEqual(c.velocity[0], 8.0 * 0.02, places=9)  # gain x (pointer - hand), hand at 0
        self.assertAlmostEqual(c.velocity[1], 0.0, places=9)
        msg(b, '{"type": "stroke_move", "x": 1.0, "y": 0.75}')  # far: clamped to 0.95 x 0.6 m/s
        arm.step()
        c = lc.of("ILOGMR_COMMAND")[-1]
        self.assertAlmostEqual(math.hypot(*c.velocity), 0.57, places=9)

    def test_reference_stays_inside_the_workspace(self):
        b, lc, arm = make()
        self.stroke(b, arm, [(0.0, 0.75 - 0.01 * k) for k in range(1, 120)] + [(0.0, -3.0)] * 100)
        self.assertGreater(arm.hand[1], B.WORKSPACE[0][1])  # the pointer went to y = -3 m
        self.assertAlmostEqual(arm.hand[1], B.WORKSPACE[0][1] + B.EDGE_MARGIN, delta=B.FINISH_TOL + 1e-3)

    def test_disconnect_mid_stroke_cancels(self):
        b, lc, arm = make()
        self.stroke(b, arm, [(-0.002 * k, 0.75) for k in range(50)], release=False)
        self.assertEqual(events(lc), [E.BEGIN])
        other = object()
        msg(b, '{"type": "stroke_end"}', ws=other)  # not the owner: ignored
        self.assertIsNotNone(b.stroke)
        # the WebSocket handler's finally: the owner is gone
        if b.stroke is not None and b.stroke.owner is OWNER:
            b.stroke_cancel("the browser disconnected")
        arm.step(200)
        self.assertEqual(events(lc), [E.BEGIN, E.CANCEL])
        self.assertIsNone(b.stroke)

    def test_escape_and_scene_reset_cancel(self):
        for text in ('{"type": "cancel"}', '{"type": "scene", "object": [0.3, 0.45], "start": [0.0, 0.75]}',
                     '{"type": "reproduce", "on": true}'):
            b, lc, arm = make()
            self.stroke(b, arm, [(-0.002 * k, 0.75) for k in range(50)], release=False)
            msg(b, text)
            arm.step(100)
            self.assertEqual(events(lc), [E.BEGIN, E.CANCEL], text)

    def test_click_without_drag_is_not_stored(self):
        b, lc, arm = make()
        self.stroke(b, arm, [tuple(arm.hand)] * 3)
        self.assertEqual(events(lc), [E.BEGIN, E.CANCEL])

    def test_press_away_from_the_hand_or_not_at_the_start(self):
        b, lc, arm = make()
        self.assertIn("press on the hand", msg(b, '{"type": "stroke_begin", "x": 0.3, "y": 0.75}'))
        self.assertIsNone(b.stroke)
        arm.hand = [0.05, 0.75]
        arm.step()
        self.assertIn("back at the start", msg(b, '{"type": "stroke_begin", "x": 0.05, "y": 0.75}'))
        self.assertIsNone(b.stroke)
        self.assertEqual(len(lc.of("ILOGMR_RESET")), 1)  # the hand is put back
        self.assertEqual(events(lc), [])

    def test_begin_waits_for_the_hand_at_rest_at_the_start(self):
        b, lc, arm = make()
        arm.hand = [0.0, 0.7535]  # within the settle tolerance, but moving
        arm.vel = [0.0, 0.1]
        s = ilogmr.arm_state_t()
        msg(b, '{"type": "stroke_begin", "x": 0.0, "y": 0.75}')
        for _ in range(3):
            arm.seq += 1
            s.seq, s.utime, s.episode_id, s.num_joints = arm.seq, arm.utime, arm.episode, 3
            s.hand, s.hand_velocity, s.start, s.object = arm.hand, [0.0, 0.1], arm.start, arm.object
            b.on_state("ILOGMR_STATE", s.encode())
        self.assertEqual(events(lc), [])
        arm.step()  # at rest now
        self.assertEqual(events(lc), [E.BEGIN])

    def test_return_to_start_after_end_unless_a_new_scene(self):
        import time
        b, lc, arm = make()
        self.stroke(b, arm, [(-0.002 * k, 0.75 + 0.002 * k) for k in range(60)])
        self.assertEqual(events(lc), [E.BEGIN, E.END])
        n = len(lc.of("ILOGMR_RESET"))
        b.return_to_start(time.monotonic() + 1.0)
        self.assertEqual(len(lc.of("ILOGMR_RESET")), n + 1)  # back to the start, same scene
        r = lc.of("ILOGMR_RESET")[-1]
        self.assertEqual((list(r.object), list(r.start)), ([-0.3, 1.05], [0.0, 0.75]))
        # a new scene set right after END is not overridden by the pending return (a race the browser test hit)
        arm.step()
        self.stroke(b, arm, [(-0.002 * k, 0.75 + 0.002 * k) for k in range(60)])
        msg(b, '{"type": "scene", "object": [0.3, 0.45], "start": [0.0, 0.75]}')
        n = len(lc.of("ILOGMR_RESET"))
        b.return_to_start(time.monotonic() + 1.0)
        self.assertEqual(len(lc.of("ILOGMR_RESET")), n)

    def test_bad_messages_counted_by_reason(self):
        b, lc, arm = make()
        msg(b, "{")
        msg(b, b"\x00")
        msg(b, '{"type": "delete", "id": 0}')
        self.assertEqual(b.counts["rejected_messages"], 3)
        self.assertEqual((b.rejected["malformed"], b.rejected["binary"], b.rejected["out_of_range"]), (1, 1, 1))


if __name__ == "__main__":
    unittest.main(verbosity=1)
