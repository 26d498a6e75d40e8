"""pytest suite of the Python bindings (src/python): the module `ilogmr` of this build.

Run by ctest (tests/python.cmake) with PYTHONPATH=<build>/python and ILOGMR_PREDICT_DUMP=<the C++
program tests/python/predict_dump.cpp>; by hand:
  PYTHONPATH=build/python ILOGMR_PREDICT_DUMP=build/tests/predict_dump .venv/bin/python -m pytest tests/python
"""
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import ilogmr


def _field(rng, n):
    """n samples of a 3-D state with a 2-D output that depends on it non-linearly."""
    x = rng.uniform(-1.0, 1.0, size=(n, 3))
    y = np.stack([np.sin(2 * x[:, 0]) + x[:, 2], x[:, 1] * x[:, 0] - 0.5 * x[:, 2]], axis=1)
    return x, y


def _cxx_predictions(tmp_path, opt_line, steps):
    """Runs the script `steps` ([('s', x, y) | ('q', x)]) through the C++ library; returns its
    predictions as lists of doubles (parsed from hex floats: exact)."""
    script = tmp_path / "script.txt"
    with open(script, "w") as f:
        f.write(opt_line + "\n")
        for step in steps:
            f.write(" ".join([step[0]] + [float(v).hex() for part in step[1:] for v in part]) + "\n")
    dump = os.environ["ILOGMR_PREDICT_DUMP"]
    out = subprocess.run([dump, str(script)], check=True, capture_output=True, text=True).stdout
    return [[float.fromhex(w) for w in line.split()[1:]] for line in out.splitlines()]


def _flatten(p):
    row = list(p.mean) + list(p.covariance.ravel()) + [len(p.framings)]
    for f in p.framings:
        row += list(f.prediction) + [f.error, f.weight]
    return row


@pytest.mark.parametrize("batch", [False, True])
def test_predictions_equal_the_cxx_library(tmp_path, batch):
    """The same samples and queries (inserts between predictions, warm starts, three framings):
    the bindings give exactly the C++ library's doubles (mean, covariance, per-framing)."""
    rng = np.random.default_rng(18)
    x, y = _field(rng, 600)
    queries = rng.uniform(-0.9, 0.9, size=(30, 3))
    opt = ilogmr.Options(state_dim=3, output_dim=2, num_neighbors=80, num_components=2,
                         framings=[[0, 1], [1, 2], [0, 2]])
    steps = [("s", x[i], y[i]) for i in range(400)] + [("q", q) for q in queries[:15]]
    steps += [("s", x[i], y[i]) for i in range(400, 600)] + [("q", q) for q in queries[15:]]
    want = _cxx_predictions(tmp_path, "options 3 2 80 2 0,1;1,2;0,2", steps)
    assert len(want) == len(queries)

    model = ilogmr.Model(opt)
    got = []
    if batch:
        assert model.insert_batch(x[:400], y[:400]) == 400
    for step in steps[(400 if batch else 0):]:
        if step[0] == "s":
            model.insert(step[1], step[2])
        else:
            got.append(_flatten(model.predict(step[1])))
    assert len(model) == 600
    assert len(got) == len(want)
    for i, (g, w) in enumerate(zip(got, want)):
        assert g == w, f"query {i}: bindings {g} != C++ {w}"
    # Three framings, each with a weight: the per-framing results are really there.
    assert want[0][6] == 3 and abs(sum(got[0][10::4]) - 1.0) < 1e-12 and len(got[0]) == 7 + 3 * 4


def test_returned_arrays_are_plain_float64():
    """Every array the bindings return is an ordinary C-contiguous float64 array (Debian's pybind11
    2.10 under NumPy 2 made 1-D arrays with zero strides: every element the first)."""
    model = ilogmr.Model(ilogmr.Options(state_dim=2, output_dim=3, num_neighbors=30))
    x = np.random.default_rng(1).uniform(size=(200, 2))
    y = np.stack([x[:, 0], 10 + x[:, 1], -5 + x[:, 0] * x[:, 1]], axis=1)
    model.insert_batch(x, y)
    p = model.predict([0.5, 0.5])
    mean, std = model.statistics()
    arrays = [p.mean, p.covariance, p.framings[0].prediction, model.predict_batch(x[:4]), mean, std]
    for a in arrays:
        assert a.dtype == np.float64 and a.flags["C_CONTIGUOUS"] and a.strides[-1] == 8, a.strides
    assert p.mean.shape == (3,) and p.covariance.shape == (3, 3) and std.shape == (5,)
    assert abs(p.mean[0] - 0.5) < 0.05 and abs(p.mean[1] - 10.5) < 0.05 and abs(p.mean[2] + 4.75) < 0.05
    assert np.allclose(mean, np.concatenate([x.mean(0), y.mean(0)]))


def test_options_fields_named_like_cxx():
    o = ilogmr.Options(state_dim=4, output_dim=2, num_neighbors=123, covariance_regularization=1e-3,
                       conditioning=ilogmr.Conditioning.ALL_DIMS, warm_start=False)
    assert (o.state_dim, o.output_dim, o.num_neighbors) == (4, 2, 123)
    assert o.covariance_regularization == 1e-3 and o.warm_start is False
    assert o.conditioning == ilogmr.Conditioning.ALL_DIMS
    assert ilogmr.Options().num_neighbors == 500 and ilogmr.Options().num_components == 2  # C++ defaults
    header = open(os.path.join(os.path.dirname(__file__), "../../src/ilogmr/include/ilogmr/options.hpp")).read()
    for name in ilogmr.Options.fields:
        assert f" {name} =" in header or f" {name};" in header, name


def test_bad_options_raise_with_the_cxx_message():
    with pytest.raises(ValueError, match=r"Options::num_neighbors must be >= num_components \(got 1 < 2\)"):
        ilogmr.Model(ilogmr.Options(state_dim=2, output_dim=1, num_neighbors=1))
    with pytest.raises(ValueError, match="state_dim"):
        ilogmr.Options(output_dim=1).validate()
    with pytest.raises(TypeError, match="no field 'num_neighbours'"):
        ilogmr.Options(state_dim=2, output_dim=1, num_neighbours=10)
    with pytest.raises(TypeError):
        ilogmr.Options(state_dim="two")


def test_bad_input_raises():
    model = ilogmr.Model(ilogmr.Options(state_dim=2, output_dim=1, num_neighbors=10))
    with pytest.raises(ilogmr.StatusError, match="empty store"):
        model.predict([0.0, 0.0])
    with pytest.raises(ilogmr.StatusError, match="invalid input"):
        model.insert([np.nan, 0.0], [1.0])
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        model.insert([0.0, 0.0, 0.0], [1.0])
    with pytest.raises(ValueError, match=r"shape \(rows, 1\)"):
        model.insert_batch(np.zeros((5, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="same number of rows"):
        model.insert_batch(np.zeros((5, 2)), np.zeros((4, 1)))
    assert len(model) == 0
    assert isinstance(ilogmr.StatusError("x"), RuntimeError)
    x = np.array([[0.0, 0.0], [np.inf, 1.0], [1.0, 1.0]])
    with pytest.raises(ilogmr.StatusError, match=r"2 of 3 rows stored\): invalid input"):
        model.insert_batch(x, np.ones((3, 1)))
    assert len(model) == 2
    with pytest.raises(ValueError):
        model.predict([0.0])


def test_numpy_round_trip_10k_predictions():
    rng = np.random.default_rng(7)
    x, y = _field(rng, 5000)
    model = ilogmr.Model(ilogmr.Options(state_dim=3, output_dim=2, num_neighbors=50))
    assert model.insert_batch(x, y) == 5000
    q = rng.uniform(-0.9, 0.9, size=(10000, 3))
    t0 = time.perf_counter()
    means = model.predict_batch(q)
    dt = time.perf_counter() - t0
    assert means.shape == (10000, 2) and means.dtype == np.float64 and np.all(np.isfinite(means))
    truth = np.stack([np.sin(2 * q[:, 0]) + q[:, 2], q[:, 1] * q[:, 0] - 0.5 * q[:, 2]], axis=1)
    rmse = np.sqrt(np.mean((means - truth) ** 2))
    assert rmse < 0.1, rmse
    # The batch call is predict() row after row: the same doubles as single calls on a fresh model
    # (warm starts depend on the query order).
    again = ilogmr.Model(ilogmr.Options(state_dim=3, output_dim=2, num_neighbors=50))
    again.insert_batch(x, y)
    single = np.array([again.predict(row).mean for row in q[:200]])
    assert np.array_equal(single, means[:200])
    print(f"10k predictions: {dt:.2f} s, rmse {rmse:.4f}")


def test_gil_released_during_predict_batch():
    """Another Python thread runs while predict_batch computes (it could not with the GIL held)."""
    rng = np.random.default_rng(3)
    x, y = _field(rng, 3000)
    model = ilogmr.Model(ilogmr.Options(state_dim=3, output_dim=2, num_neighbors=200))
    model.insert_batch(x, y)
    q = rng.uniform(-0.9, 0.9, size=(3000, 3))
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    before = len(ticks)
    t0 = time.perf_counter()
    model.predict_batch(q)
    elapsed = time.perf_counter() - t0
    during = len(ticks) - before
    done.set()
    t.join()
    assert elapsed > 0.05, "too fast to tell"
    assert during >= 5, f"the other thread ticked {during} times in {elapsed:.2f} s"


def test_threads_insert_and_predict_at_once():
    """One thread inserts batches while two predict (the C++ contract: one writer, one reader at a
    time, kept by the bindings' locks): no error, no deadlock, every prediction finite."""
    rng = np.random.default_rng(5)
    x, y = _field(rng, 4000)
    model = ilogmr.Model(ilogmr.Options(state_dim=3, output_dim=2, num_neighbors=60))
    model.insert_batch(x[:1000], y[:1000])
    q = rng.uniform(-0.9, 0.9, size=(300, 3))
    errors, results = [], []

    def writer():
        try:
            for k in range(1000, 4000, 500):
                model.insert_batch(x[k:k + 500], y[k:k + 500])
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    def reader():
        try:
            results.append(model.predict_batch(q))
            results.append(np.array([model.predict(row).mean for row in q[:50]]))
        except Exception as e:  # noqa: BLE001
            errors.append(e)

    threads = [threading.Thread(target=f) for f in (writer, reader, reader)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "deadlock"
    assert not errors, errors
    assert len(model) == 4000 and len(results) == 4
    assert all(np.all(np.isfinite(r)) for r in results)
