"""tools/py/replay_scene.py: a recorded store's scene replayed in process (run by the bindings' ctest,
tests/python.cmake, with PYTHONPATH=<build>/python)."""
import importlib.util
import io
import os

import numpy as np
import pytest

import ilogmr

_SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "py", "replay_scene.py")
_spec = importlib.util.spec_from_file_location("replay_scene", _SCRIPT)
replay_scene = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(replay_scene)

HEADER = "demo,t,hand_x,hand_y,object_x,object_y,start_x,start_y,vel_x,vel_y\n"


def _write_reaches(path, starts, obj, n=120):
    """An export CSV of straight reaches from each start to obj, a bell speed profile, at 100 Hz."""
    with open(path, "w") as f:
        f.write(HEADER)
        for d, s in enumerate(starts, 1):
            s = np.array(s)
            tau = np.linspace(0.0, 1.0, n)
            pos = s + (np.array(obj) - s) * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)[:, None]
            vel = np.gradient(pos, 0.01, axis=0)
            for k in range(n):
                f.write(f"{d},{0.01 * k},{pos[k, 0]},{pos[k, 1]},{obj[0]},{obj[1]},{s[0]},{s[1]},{vel[k, 0]},{vel[k, 1]}\n")


def test_arm_state_and_options_are_the_cxx_arm_ones():
    assert list(ilogmr.arm_state((1.0, 2.0), (0.5, 0.25), (0.1, 0.2))) == [0.5, 1.75, 1.0, 2.0, 0.9, 1.8, 0.1, 0.2]
    o = ilogmr.arm_options()
    assert (o.state_dim, o.output_dim) == (8, 2)
    assert o.framings == [[0, 1, 6, 7], [2, 3, 6, 7], [4, 5, 6, 7]]
    assert o.stable_end and o.path_attraction and o.local_speed_cap
    assert ilogmr.Options(state_dim=8, output_dim=2).framings != o.framings  # not the library's defaults


def test_a_taught_reach_is_replayed_to_its_object(tmp_path):
    obj = (0.30, 1.00)
    starts = [(0.0, 0.75), (0.04, 0.72), (-0.03, 0.78), (0.02, 0.80), (-0.05, 0.70)]
    csv = tmp_path / "demos.csv"
    _write_reaches(csv, starts, obj)
    demos = replay_scene.load_export(str(csv))
    assert sorted(demos) == [1, 2, 3, 4, 5] and demos[1][0].shape == (120, 8)
    model = ilogmr.Model(ilogmr.arm_options())
    for demo, (x, y) in demos.items():
        model.insert_batch(x, y, demo)
    out = io.StringIO()
    start = (0.01, 0.76)
    hand, path, weights = replay_scene.replay(model, start, obj, 250, 50, out)
    d0 = np.hypot(start[0] - obj[0], start[1] - obj[1])
    assert np.hypot(hand[0] - obj[0], hand[1] - obj[1]) < 0.1 * d0  # it arrives
    assert d0 <= path < 2.0 * d0  # along about the straight line, not around
    assert abs(weights.sum() - 1.0) < 1e-9
    assert out.getvalue().count("\n") == 5 and out.getvalue().startswith("step    0 hand-obj")


def test_options_override_and_bad_input_name_the_problem(tmp_path):
    o = ilogmr.arm_options()
    replay_scene.parse_option(o, "warm_start=false")
    replay_scene.parse_option(o, "num_neighbors=50")
    assert not o.warm_start and o.num_neighbors == 50
    for bad in ("warm_start=maybe", "nonsense=1", "num_neighbors"):
        with pytest.raises(SystemExit, match="--option"):
            replay_scene.parse_option(o, bad)
    csv = tmp_path / "short.csv"
    csv.write_text("demo,t,hand_x,hand_y\n1,0,0,0\n")
    with pytest.raises(SystemExit, match=r"short.csv:1: missing column\(s\) object_x"):
        replay_scene.load_export(str(csv))
    csv.write_text(HEADER + "1,0,0,0,0,0,0,0,0,0\n1,0.01,0,nan,0,0,0,0,0,0\n")
    with pytest.raises(SystemExit, match=r"short.csv:3: a value that is not a finite number"):
        replay_scene.load_export(str(csv))
