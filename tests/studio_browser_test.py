"""The studio in a real browser: headless Chromium (Debian chromium + chromium-driver, Selenium) opens the
page served by tools/studio (real-time sim, recorder, controller, bridge on a private bus), then, with
pointer events only:
  task A, upper-left corner: the object dragged into the corner, two demonstrations drawn from the hand to
          the object (a reach: the experiment's task 1);
  task B, lower-right corner: the object dragged there, two demonstrations drawn to a point 0.1 m below
          the object, passing left of it (ends at an offset from the object: the experiment's task 6 idea);
a stroke cancelled by Escape in between stores nothing; then for a new scene of each (the object dragged to a
place not demonstrated) presses Reproduce (the button for A, Space for B) and checks ON
THE BUS (its own LCM subscriber) that the hand did the task, with the experiment's criteria
(tools/runner/metrics.hpp): A ends within 0.15 x the reach size of the object; B ends within 0.15 x the reach
size of the demonstrations' final offset from the object, and not on the object. It also checks that the page
showed the framing weights while reproducing. Screenshots go to $ILOGMR_TEST_OUT (the build tree's
tests/studio_browser_test/). Exit 77 (ctest: skipped) only when Chromium or chromedriver is missing or
cannot start.
"""

import math
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import studio_lib as L  # noqa: E402

CHROMIUM = os.environ.get("ILOGMR_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = os.environ.get("ILOGMR_CHROMEDRIVER") or shutil.which("chromedriver") or "/usr/bin/chromedriver"
OUT = os.environ.get("ILOGMR_TEST_OUT") or L.workdir("studio-browser-out")
START = (0.0, 0.75)
REACH_TOL = 0.15  # metrics::Criteria::reach_tolerance


def skip(why):
    print("studio_browser_test: SKIPPED: %s" % why, flush=True)
    sys.exit(77)


def start_browser():
    if not (os.path.exists(CHROMIUM) and os.path.exists(DRIVER)):
        skip("Chromium or chromedriver not installed (Debian: apt-get install chromium chromium-driver; "
             "tools/setup installs them)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    o = webdriver.ChromeOptions()
    o.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1000,800", "--user-data-dir=" + L.workdir("studio-chromium")):
        o.add_argument(a)
    try:
        return webdriver.Chrome(service=Service(DRIVER), options=o)  # the given driver: no download
    except Exception as e:
        skip("Chromium did not start: %s" % str(e).splitlines()[0])


class Page:
    def __init__(self, driver, http):
        from selenium.webdriver.common.by import By
        self.d = driver
        self.d.get(http)
        self.canvas = self.d.find_element(By.ID, "scene")
        self.By = By
        L.wait_for(lambda: self.js("return window.studio && window.studio.frame && window.studio.frame.state"),
                   30, "the page to show an arm state")
        g = self.js("const c = document.getElementById('scene'); return [+c.dataset.x0, +c.dataset.y1, "
                    "+c.dataset.scale, c.width, c.height]")
        self.x0, self.y1, self.s, self.w, self.h = g
        self.shots = 0

    def js(self, code):
        return self.d.execute_script(code)

    def state(self):
        return self.js("return window.studio.frame.state")

    def pixels(self, path):
        """Viewport pixels of robot-frame points (the canvas's content box, as the page's toRobot())."""
        left, top = self.js("const c = document.getElementById('scene'), r = c.getBoundingClientRect(); "
                            "return [r.left + c.clientLeft, r.top + c.clientTop]")
        return [(int(round(left + (p[0] - self.x0) * self.s)), int(round(top + (self.y1 - p[1]) * self.s)))
                for p in path]

    def _stroke(self, path, step_ms):
        """A mouse pressed at path[0] and moved through path (step_ms per point), not yet released."""
        from selenium.webdriver.common.actions.action_builder import ActionBuilder
        from selenium.webdriver.common.actions.pointer_input import PointerInput
        from selenium.webdriver.common.actions import interaction
        mouse = PointerInput(interaction.POINTER_MOUSE, "mouse")
        ab = ActionBuilder(self.d, mouse=mouse, duration=step_ms)
        px = self.pixels(path)
        ab.pointer_action.move_to_location(*px[0])
        ab.pointer_action.pointer_down()
        for x, y in px[1:]:
            ab.pointer_action.move_to_location(x, y)
        return mouse, ab

    def drag(self, path, step_ms):
        """Presses at path[0], moves through path (step_ms per point), releases: real pointer events."""
        _, ab = self._stroke(path, step_ms)
        ab.pointer_action.pointer_up()
        ab.perform()

    def press_key(self, key):
        from selenium.webdriver.common.action_chains import ActionChains
        ActionChains(self.d).send_keys(key).perform()

    def cancelled_stroke(self, path, step_ms):
        """Presses on path[0] and moves along path, presses Escape while still holding, then releases."""
        from selenium.webdriver.common.actions.action_builder import ActionBuilder
        from selenium.webdriver.common.keys import Keys
        mouse, ab = self._stroke(path, step_ms)
        ab.perform()  # the button stays pressed
        self.press_key(Keys.ESCAPE)
        time.sleep(0.3)
        up = ActionBuilder(self.d, mouse=mouse)
        up.pointer_action.pointer_up()
        up.perform()

    def move_object(self, target):
        s = self.state()
        self.drag([s["object"], ((s["object"][0] + target[0]) / 2, (s["object"][1] + target[1]) / 2), target], 50)
        # one pixel is 1 / scale m: the object lands within a pixel of the target
        L.wait_for(lambda: self.near(self.state()["object"], target, 1.5 / self.s), 20, "the object at %s" % (target,))
        return tuple(self.state()["object"])

    @staticmethod
    def near(a, b, tol):
        return math.hypot(a[0] - b[0], a[1] - b[1]) <= tol

    def hand_at_start(self):
        s = self.state()
        return self.near(s["hand"], s["start"], 0.003) and math.hypot(*s["hand_velocity"]) < 0.01

    def shot(self, name):
        self.shots += 1
        f = os.path.join(OUT, "%02d_%s.png" % (self.shots, name))
        self.d.save_screenshot(f)
        return f

    def click_reproduce(self):
        self.d.find_element(self.By.ID, "reproduce").click()


def min_jerk(u):
    return u * u * u * (10 - 15 * u + 6 * u * u)


def path_to(start, end, bulge, seconds, step_ms, hold_s=0.3):
    """A slightly curved minimum-jerk path from start to end (bulge: sideways, share of the distance)."""
    n = int(seconds * 1000 / step_ms)
    dx, dy = end[0] - start[0], end[1] - start[1]
    nx, ny = -dy, dx
    pts = []
    for k in range(n + 1):
        u = min_jerk(k / n)
        b = bulge * math.sin(math.pi * u)
        pts.append((start[0] + dx * u + nx * b, start[1] + dy * u + ny * b))
    pts += [end] * int(hold_s * 1000 / step_ms)
    return pts


def teach(page, bus, end, bulge, name):
    E = bus.t.demo_event_t
    L.wait_for(page.hand_at_start, 30, "the hand at the start before %s" % name)
    s = page.state()
    t0 = time.monotonic()
    page.drag(path_to(s["hand"], end, bulge, 1.8, 20), 20)
    L.wait_for(lambda: E.COMMITTED in bus.event_types(t0), 30, "the recorder to commit %s" % name)
    ev = bus.event_types(t0)
    if E.BEGIN not in ev or E.END not in ev or E.CANCEL in ev:
        L.fail("%s: events %s (expected BEGIN, END, COMMITTED)" % (name, ev))
    page.shot("taught_" + name)
    print("ok: taught %s" % name, flush=True)


def escape_cancels(page, bus, studio, end):
    """A stroke cancelled with Escape while the button is still held: BEGIN, CANCEL, nothing stored."""
    E = bus.t.demo_event_t
    L.wait_for(page.hand_at_start, 30, "the hand at the start before the Escape stroke")
    before = studio.stored_demos()
    s = page.state()
    t0 = time.monotonic()
    page.cancelled_stroke(path_to(s["hand"], end, 0.06, 1.0, 20, hold_s=0.0), 20)
    L.wait_for(lambda: E.CANCEL in bus.event_types(t0), 20, "CANCEL after Escape")
    time.sleep(2.0)  # a commit, if one were wrongly made, is published within this
    ev = bus.event_types(t0)
    if E.BEGIN not in ev or E.END in ev or E.COMMITTED in ev or studio.stored_demos() != before:
        L.fail("Escape: events %s, store %s (was %s)" % (ev, studio.stored_demos(), before))
    print("ok: Escape cancelled a stroke in progress (events %s), nothing stored" % ev, flush=True)


def reproduce(page, bus, obj, seconds, name, use_space=False):
    """Moves the object to obj (a new scene), presses Reproduce, returns the episode's states from the bus."""
    obj = page.move_object(obj)
    L.wait_for(page.hand_at_start, 30, "the hand at the start before reproducing %s" % name)
    from selenium.webdriver.common.keys import Keys
    toggle = (lambda: page.press_key(Keys.SPACE)) if use_space else page.click_reproduce
    episode = bus.last_state()[1]
    t0 = time.monotonic()
    frames0 = page.js("return window.studio.frames")
    toggle()  # resets the scene (a new episode), then REPRODUCE
    L.wait_for(lambda: 2 in [m for _, m in bus.modes if _ >= t0], 10, "REPRODUCE requested on the bus")
    L.wait_for(lambda: page.js("const s = window.studio.frame.status; return s && s.mode === 2"), 10,
               "the controller in REPRODUCE")
    time.sleep(1.0)
    page.shot("reproducing_" + name)
    weights = page.js("return window.studio.weightsShown")
    bars = page.js("return Array.from(document.querySelectorAll('#weights .fill')).map(e => e.style.width)")
    time.sleep(seconds - 1.0)
    page.shot("reproduced_" + name)
    fps = (page.js("return window.studio.frames") - frames0) / (time.monotonic() - t0)
    print("  the page received %.0f frames/s while reproducing (the bridge sends at most 60)" % fps, flush=True)
    toggle()  # back to IDLE
    L.wait_for(lambda: page.js("const s = window.studio.frame.status; return s && s.mode === 0"), 10,
               "the controller back in IDLE")
    states = bus.episode_states(episode)
    if any(not page.near(st[4], obj, 1e-6) for st in states):
        L.fail("%s: the reproduction's episode does not show the object at %s" % (name, obj))
    if len(states) < 50:
        L.fail("%s: only %d states of the reproduction's episode on the bus" % (name, len(states)))
    if not weights or not any(w > 0 for w in weights) or not bars:
        L.fail("%s: the page showed no framing weights while reproducing (%s, bars %s)" % (name, weights, bars))
    print("  page showed framing weights %s (bars %s)" % (["%.2f" % w for w in weights], bars), flush=True)
    return states, obj


def main():
    os.makedirs(OUT, exist_ok=True)
    driver = start_browser()
    wd = L.workdir("studio-browser")
    studio = L.Studio(wd)
    bus = L.Bus(studio.url)
    ok = False
    try:
        page = Page(driver, studio.http)
        page.shot("opened")
        # task A: upper-left, a reach onto the object
        demos_a = [(-0.33, 1.02), (-0.27, 1.08)]
        for i, obj in enumerate(demos_a):
            demos_a[i] = obj = page.move_object(obj)
            teach(page, bus, obj, 0.06, "A%d" % (i + 1))
            if i == 0:
                escape_cancels(page, bus, studio, obj)
        # task B: lower-right, to 0.1 m below the object, passing left of it
        offset_b = (0.0, -0.10)
        demos_b = [(0.27, 0.48), (0.33, 0.44)]
        for i, obj in enumerate(demos_b):
            demos_b[i] = obj = page.move_object(obj)
            teach(page, bus, (obj[0] + offset_b[0], obj[1] + offset_b[1]), -0.08, "B%d" % (i + 1))
        stored = studio.stored_demos()
        if len(stored) != 4:
            L.fail("the store holds %s, expected 4 demonstrations" % stored)
        L.wait_for(lambda: page.js("const s = window.studio.frame.status; return s ? s.demos : -1") == 4, 30, "the controller to hold 4")
        # new scenes, not demonstrated
        new_a, new_b = (-0.30, 1.05), (0.30, 0.46)
        reach_a = sum(math.hypot(o[0] - START[0], o[1] - START[1]) for o in demos_a) / 2
        reach_b = sum(math.hypot(o[0] - START[0], o[1] - START[1]) for o in demos_b) / 2
        sa, new_a = reproduce(page, bus, new_a, 5.0, "A")
        hand = sa[-1][2]
        d = math.hypot(hand[0] - new_a[0], hand[1] - new_a[1])
        print("task A (reach) on a new scene: final hand-object distance %.3f m (bound %.3f m)"
              % (d, REACH_TOL * reach_a), flush=True)
        if d > REACH_TOL * reach_a:
            L.fail("task A not reproduced: the hand ends %.3f m from the object" % d)
        sb, new_b = reproduce(page, bus, new_b, 5.0, "B", use_space=True)  # the keyboard's toggle
        hand = sb[-1][2]
        off = (hand[0] - new_b[0], hand[1] - new_b[1])
        e = math.hypot(off[0] - offset_b[0], off[1] - offset_b[1])
        print("task B (below the object) on a new scene: final offset (%.3f, %.3f), error %.3f m (bound %.3f m)"
              % (off[0], off[1], e, REACH_TOL * reach_b), flush=True)
        if e > REACH_TOL * reach_b:
            L.fail("task B not reproduced: final offset error %.3f m" % e)
        if math.hypot(*off) < 0.05:
            L.fail("task B ended on the object: the controller did task A there")
        print("screenshots in %s" % OUT)
        ok = True
    finally:
        if not ok:
            try:
                driver.save_screenshot(os.path.join(OUT, "failure.png"))
            except Exception:
                pass
            studio.dump()
        driver.quit()
        bus.close()
        studio.stop()
    print("studio_browser_test: passed")


if __name__ == "__main__":
    main()
