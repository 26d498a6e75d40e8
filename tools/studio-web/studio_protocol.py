"""The studio's browser -> bridge messages: one strict decoder, no LCM, no I/O (unit- and fuzz-tested
by tests/studio_decoder_test.py).

Every WebSocket message from the page is one JSON object in a text frame, at most MAX_MESSAGE_BYTES
bytes, with a "type" and exactly the fields of that type (no more, no fewer):

  {"type": "stroke_begin", "x": <m>, "y": <m>}        press on the hand: a demonstration starts
  {"type": "stroke_move",  "x": <m>, "y": <m>}        the pointer, robot frame [m]
  {"type": "stroke_end"}                              release: the demonstration ends (END)
  {"type": "cancel"}                                  Escape: the demonstration is dropped (CANCEL)
  {"type": "scene", "object": [x, y], "start": [x, y]} new scene (scene_reset_t)
  {"type": "reproduce", "on": true|false}             controller mode REPRODUCE / IDLE
  {"type": "delete", "id": <int >= 1>}                delete a stored demonstration

Numbers must be finite JSON numbers (not booleans, not strings) within COORD_LIMIT of the robot's
base; ids are integers. Anything else raises Rejected with a short reason, which the bridge counts
and logs; the decoder never raises anything else, whatever the input (bytes, invalid UTF-8, deep
nesting, huge numbers).
"""

import json
import math

MAX_MESSAGE_BYTES = 1024  # the largest valid message is ~90 bytes
COORD_LIMIT = 5.0  # [m] no position of the arm's scene is farther from its base
MAX_DEMO_ID = 2**63 - 1

_FIELDS = {
    "stroke_begin": ("x", "y"),
    "stroke_move": ("x", "y"),
    "stroke_end": (),
    "cancel": (),
    "scene": ("object", "start"),
    "reproduce": ("on",),
    "delete": ("id",),
}
TYPES = tuple(_FIELDS)


class Rejected(ValueError):
    """A message the bridge refuses; str(e) is the reason (one of REASONS' keys, then details)."""

    def __init__(self, reason, detail=""):
        super().__init__(reason + (": " + detail if detail else ""))
        self.reason = reason


REASONS = ("binary", "oversized", "malformed", "unknown_type", "fields", "wrong_type", "out_of_range")


def _coord(v, name):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise Rejected("wrong_type", name + " is not a number")
    v = float(v)
    if not math.isfinite(v):
        raise Rejected("out_of_range", name + " is not finite")
    if abs(v) > COORD_LIMIT:
        raise Rejected("out_of_range", name + " beyond %g m" % COORD_LIMIT)
    return v


def _point(v, name):
    if not isinstance(v, list) or len(v) != 2:
        raise Rejected("wrong_type", name + " is not [x, y]")
    return (_coord(v[0], name + "[0]"), _coord(v[1], name + "[1]"))


def _reject_constant(c):
    raise Rejected("malformed", "non-standard JSON constant " + c)


def decode(data):
    """Decodes one WebSocket message (str: a text frame; bytes: a binary frame, always refused).
    Returns a dict with "type" and the type's fields converted (floats, (x, y) tuples, bool, int)."""
    if not isinstance(data, str):
        raise Rejected("binary", "only text frames are accepted")
    try:
        size = len(data.encode("utf-8"))
    except UnicodeError:
        raise Rejected("malformed", "not UTF-8") from None
    if size > MAX_MESSAGE_BYTES:
        raise Rejected("oversized", "%d bytes > %d" % (size, MAX_MESSAGE_BYTES))
    try:
        msg = json.loads(data, parse_constant=_reject_constant)
    except Rejected:
        raise
    except (ValueError, RecursionError) as e:
        raise Rejected("malformed", type(e).__name__) from None
    if not isinstance(msg, dict):
        raise Rejected("malformed", "not a JSON object")
    kind = msg.get("type")
    if not isinstance(kind, str) or kind not in _FIELDS:
        raise Rejected("unknown_type", repr(kind)[:40])
    want = set(_FIELDS[kind]) | {"type"}
    if set(msg) != want:
        raise Rejected("fields", "%s needs exactly %s" % (kind, sorted(want)))
    out = {"type": kind}
    if kind in ("stroke_begin", "stroke_move"):
        out["x"] = _coord(msg["x"], "x")
        out["y"] = _coord(msg["y"], "y")
    elif kind == "scene":
        out["object"] = _point(msg["object"], "object")
        out["start"] = _point(msg["start"], "start")
    elif kind == "reproduce":
        if not isinstance(msg["on"], bool):
            raise Rejected("wrong_type", "on is not a boolean")
        out["on"] = msg["on"]
    elif kind == "delete":
        v = msg["id"]
        if isinstance(v, bool) or not isinstance(v, int):
            raise Rejected("wrong_type", "id is not an integer")
        if not 1 <= v <= MAX_DEMO_ID:
            raise Rejected("out_of_range", "id not in 1..2^63-1")
        out["id"] = v
    return out


def origin_allowed(origin, host, allowed_hosts):
    """True if a WebSocket handshake comes from the page itself: the Host header is one of the names the
    bridge serves under (allowed_hosts: "127.0.0.1:PORT", "localhost:PORT", ...; this also defeats DNS
    rebinding) and the Origin header is http://<that host>."""
    return (isinstance(origin, str) and isinstance(host, str) and host in allowed_hosts
            and origin == "http://" + host)
