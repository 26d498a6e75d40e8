"""Property and fuzz test of the studio's WebSocket message decoder (tools/studio-web/studio_protocol.py):
whatever arrives, decode() returns a well-formed message or raises Rejected with a known reason, never
anything else; valid messages round-trip; each kind of bad input is refused for its own reason."""

import json
import math
import os
import random
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools", "studio-web"))
import studio_protocol as P  # noqa: E402
from hypothesis import given, settings, HealthCheck, strategies as st  # noqa: E402

FAST = settings(max_examples=400, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])


def check_output(m):
    """A decoded message has exactly its type's fields, each of the promised type and range."""
    assert m["type"] in P.TYPES
    if m["type"] in ("stroke_begin", "stroke_move"):
        assert set(m) == {"type", "x", "y"}
        for k in "xy":
            assert type(m[k]) is float and math.isfinite(m[k]) and abs(m[k]) <= P.COORD_LIMIT
    elif m["type"] == "scene":
        for k in ("object", "start"):
            assert len(m[k]) == 2 and all(type(v) is float and abs(v) <= P.COORD_LIMIT for v in m[k])
    elif m["type"] == "reproduce":
        assert type(m["on"]) is bool
    elif m["type"] == "delete":
        assert type(m["id"]) is int and m["id"] >= 1
    else:
        assert set(m) == {"type"}


def decode_safely(data):
    try:
        m = P.decode(data)
    except P.Rejected as e:
        assert e.reason in P.REASONS, e.reason
        return None
    check_output(m)
    return m


json_values = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20),
                           lambda c: st.lists(c, max_size=4) | st.dictionaries(st.text(max_size=8), c, max_size=4),
                           max_leaves=12)
coord = st.floats(min_value=-P.COORD_LIMIT, max_value=P.COORD_LIMIT, allow_nan=False)


class DecoderTest(unittest.TestCase):
    @FAST
    @given(st.binary(max_size=3000))
    def test_random_bytes_are_refused_as_binary(self, b):
        with self.assertRaises(P.Rejected) as c:
            P.decode(b)
        self.assertEqual(c.exception.reason, "binary")

    @FAST
    @given(st.text(max_size=1500))
    def test_random_text_never_escapes(self, s):
        decode_safely(s)

    @FAST
    @given(st.binary(max_size=400))
    def test_random_bytes_as_text(self, b):
        decode_safely(b.decode("utf-8", "surrogateescape"))  # lone surrogates: not encodable UTF-8
        decode_safely(b.decode("latin-1"))

    @FAST
    @given(json_values)
    def test_random_json_never_escapes(self, v):
        decode_safely(json.dumps(v))

    @FAST
    @given(st.sampled_from(P.TYPES), st.dictionaries(st.sampled_from(["x", "y", "object", "start", "on", "id", "z"]),
                                                      json_values, max_size=4))
    def test_right_type_random_fields(self, kind, fields):
        decode_safely(json.dumps(dict(fields, type=kind)))

    @FAST
    @given(coord, coord, st.sampled_from(["stroke_begin", "stroke_move"]))
    def test_valid_pointer_round_trips(self, x, y, kind):
        m = P.decode(json.dumps({"type": kind, "x": x, "y": y}))
        self.assertEqual((m["x"], m["y"]), (x, y))

    @FAST
    @given(coord, coord, coord, coord)
    def test_valid_scene_round_trips(self, a, b, c, d):
        m = P.decode(json.dumps({"type": "scene", "object": [a, b], "start": [c, d]}))
        self.assertEqual((m["object"], m["start"]), ((a, b), (c, d)))

    @FAST
    @given(st.integers(min_value=1, max_value=2**63 - 1))
    def test_valid_delete(self, i):
        self.assertEqual(P.decode(json.dumps({"type": "delete", "id": i}))["id"], i)

    def reason(self, data):
        with self.assertRaises(P.Rejected) as c:
            P.decode(data)
        return c.exception.reason

    def test_each_bad_input_for_its_reason(self):
        self.assertEqual(self.reason('{"type": "stroke_end"' + " " * P.MAX_MESSAGE_BYTES + "}"), "oversized")
        self.assertEqual(self.reason("é" * (P.MAX_MESSAGE_BYTES // 2 + 1)), "oversized")  # bytes, not characters
        self.assertEqual(self.reason("{"), "malformed")
        self.assertEqual(self.reason("[1, 2]"), "malformed")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": NaN, "y": 1}'), "malformed")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": Infinity, "y": 1}'), "malformed")
        self.assertEqual(self.reason("[" * 5000 + "]" * 5000), "oversized")
        self.assertEqual(self.reason("[" * 500 + "]" * 500), "malformed")  # not an object (nor a recursion error)
        self.assertEqual(self.reason('{"type": "launch"}'), "unknown_type")
        self.assertEqual(self.reason('{"type": 3}'), "unknown_type")
        self.assertEqual(self.reason('{"x": 1}'), "unknown_type")
        self.assertEqual(self.reason('{"type": "stroke_end", "x": 1}'), "fields")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": 1}'), "fields")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": true, "y": 1}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": "1", "y": 1}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": 1e400, "y": 1}'), "out_of_range")
        self.assertEqual(self.reason('{"type": "stroke_move", "x": 5.5, "y": 1}'), "out_of_range")
        self.assertEqual(self.reason('{"type": "scene", "object": [1], "start": [0, 0]}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "scene", "object": [1, 2, 3], "start": [0, 0]}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "reproduce", "on": 1}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "delete", "id": 1.0}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "delete", "id": true}'), "wrong_type")
        self.assertEqual(self.reason('{"type": "delete", "id": 0}'), "out_of_range")
        self.assertEqual(self.reason('{"type": "delete", "id": 9223372036854775808}'), "out_of_range")
        self.assertEqual(self.reason(b'{"type": "stroke_end"}'), "binary")
        self.assertEqual(self.reason("\ud800"), "malformed")

    def test_mutated_valid_messages(self):
        """Byte-level mutations of valid messages (seeded, reproducible): never an unexpected exception."""
        rng = random.Random(17)
        valid = ['{"type": "stroke_move", "x": 0.1, "y": 0.75}', '{"type": "scene", "object": [-0.3, 1.05], '
                 '"start": [0, 0.75]}', '{"type": "reproduce", "on": true}', '{"type": "delete", "id": 3}',
                 '{"type": "cancel"}']
        alphabet = '{}[]":,.-+eE0123456789 truefalsnul\\\x00\u00e9\ud800'
        accepted = 0
        for _ in range(20000):
            s = list(rng.choice(valid))
            for _ in range(rng.randint(1, 4)):
                op, i = rng.randint(0, 2), rng.randrange(len(s) + 1)
                if op == 0 and s:
                    del s[min(i, len(s) - 1)]
                elif op == 1:
                    s.insert(i, rng.choice(alphabet))
                elif s:
                    s[min(i, len(s) - 1)] = rng.choice(alphabet)
            if decode_safely("".join(s)) is not None:
                accepted += 1
        self.assertGreater(accepted, 0)  # some mutations stay valid (e.g. a digit changed): the check is live

    def test_origin(self):
        hosts = {"127.0.0.1:8767", "localhost:8767"}
        self.assertTrue(P.origin_allowed("http://127.0.0.1:8767", "127.0.0.1:8767", hosts))
        self.assertTrue(P.origin_allowed("http://localhost:8767", "localhost:8767", hosts))
        self.assertFalse(P.origin_allowed("http://evil.example", "127.0.0.1:8767", hosts))
        self.assertFalse(P.origin_allowed(None, "127.0.0.1:8767", hosts))  # no Origin: not a page of ours
        self.assertFalse(P.origin_allowed("http://evil.example:8767", "evil.example:8767", hosts))  # rebinding
        self.assertFalse(P.origin_allowed("https://127.0.0.1:8767", "127.0.0.1:8767", hosts))
        self.assertFalse(P.origin_allowed("http://127.0.0.1:8768", "127.0.0.1:8767", hosts))


if __name__ == "__main__":
    unittest.main(verbosity=1)
