"""The Java types (build/java/ilogmr-lcmtypes.jar) decode a logged message as lcm-spy would.

Writes an LCM log with the Python lcm package and the generated Python types (known values, one
channel per type, and one message of no ilogmr type), compiles tests/java/DecodeLog.java against
lcm.jar, runs it with the jar on the class path, and checks every field it prints against the values
written (the same doubles: Java's Double.toString reads back as the double it printed).
Environment: ILOGMR_LCM_JAR, ILOGMR_LCM_TYPES_JAR, ILOGMR_SOURCE; PYTHONPATH=build/gen/python.
"""
import glob
import os
import subprocess
import sys
import tempfile

import lcm
from ilogmr import arm_state_t, controller_mode_t, velocity_command_t


def parse(text):
    """A value as DecodeLog prints it: a number or a list of numbers (ints stay ints)."""
    if text.startswith("["):
        return [parse(w) for w in text[1:-1].split(",") if w]
    return float(text) if any(c in text for c in ".EN") else int(text)


def main():
    lcm_jar, types_jar = os.environ["ILOGMR_LCM_JAR"], os.environ["ILOGMR_LCM_TYPES_JAR"]
    src = os.path.join(os.environ["ILOGMR_SOURCE"], "tests", "java", "DecodeLog.java")
    with tempfile.TemporaryDirectory(prefix="ilogmr-java.") as tmp:
        s = arm_state_t()
        s.utime, s.seq, s.episode_id = 1234567, 42, 3
        s.hand, s.hand_velocity, s.start, s.object = [0.1, 0.7500000000000001], [-0.25, 1e-300], [0.0, 0.75], [-0.3, 1.05]
        s.num_joints, s.joint_angle, s.joint_velocity = 3, [0.5, -1.25, 2.0], [0.125, 0.0, -3.5]
        c = velocity_command_t()
        c.utime, c.state_seq, c.velocity, c.covariance = 99, -1, [0.2, -0.1], [1e-4, 0.0, 0.0, 2.5e-5]
        c.flags = velocity_command_t.FLAG_VALID | velocity_command_t.FLAG_CLAMPED
        m = controller_mode_t()
        m.utime, m.mode = 5, controller_mode_t.REPRODUCE
        msgs = [("ILOGMR_STATE", s), ("ILOGMR_COMMAND", c), ("ILOGMR_MODE", m)]
        path = os.path.join(tmp, "run.lcmlog")
        log = lcm.EventLog(path, "w", overwrite=True)
        for i, (ch, msg) in enumerate(msgs):
            log.write_event(1000 + i, ch, msg.encode())
        log.write_event(2000, "STRANGER", b"\x01\x02\x03\x04\x05\x06\x07\x08payload")
        log.close()

        subprocess.run(["javac", "-cp", lcm_jar, "-d", tmp, src], check=True)
        out = subprocess.run(["java", "-Djava.awt.headless=true", "-cp", os.pathsep.join([tmp, lcm_jar, types_jar]),
                              "DecodeLog", path], check=True, capture_output=True, text=True).stdout
        lines = [line[len("event "):] for line in out.splitlines() if line.startswith("event ")]
        print("\n".join("  java: " + line for line in lines))
        n_types = len(glob.glob(os.path.join(os.environ["ILOGMR_SOURCE"], "lcmtypes", "*.lcm")))
        if f"Found {n_types} LCM types" not in out:
            sys.exit(f"lcm_java_test: FAIL: lcm-spy's type database did not find the {n_types} types: {out}")
        if len(lines) != len(msgs) + 1:
            sys.exit(f"lcm_java_test: FAIL: {len(lines)} lines for {len(msgs) + 1} events")
        for line, (ch, msg) in zip(lines, msgs):
            words = line.split(" ")
            if words[0] != ch or words[1] != "ilogmr." + type(msg).__name__:
                sys.exit(f"lcm_java_test: FAIL: {line!r}: expected {ch} ilogmr.{type(msg).__name__}")
            fields = {k: parse(v) for k, v in (w.split("=", 1) for w in words[2:])}
            want = {name: (list(v) if isinstance(v, (list, tuple)) else v)
                    for name, v in ((n, getattr(msg, n)) for n in msg.__slots__)}
            if fields != want:
                sys.exit(f"lcm_java_test: FAIL: {ch}: java {fields} != python {want}")
        if lines[-1] != "STRANGER unknown":
            sys.exit(f"lcm_java_test: FAIL: a message of no ilogmr type decoded: {lines[-1]!r}")
    print(f"lcm_java_test: OK ({len(msgs)} messages decoded by the jar field for field, a stranger left unknown)")


if __name__ == "__main__":
    main()
