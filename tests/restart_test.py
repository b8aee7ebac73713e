#!/usr/bin/env python3
"""A large-deformation run killed (SIGKILL) after load step k and restarted
from its checkpoint (contactmg run --restart, apps/checkpoint.hh) ends in the
same state as an uninterrupted run, to 1e-12 (in fact bit for bit): the
neo-Hooke compression example, killed once its checkpoint holds 3 of 10
load steps. Also: a restart with other parameters is refused with the line
that differs.

Usage: restart_test.py CONTACTMG DATA_DIR
"""
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time


def solutions(path):
    with open(path, "rb") as f:
        data = f.read()
    assert data[:8] == b"CMGSOL2\0", path
    (count,) = struct.unpack_from("<q", data, 8)
    pos, out = 16, {}
    for _ in range(count):
        level, size, _mesh = struct.unpack_from("<qqQ", data, pos)
        pos += 24
        out[level] = struct.unpack_from("<%dd" % size, data, pos)
        pos += 8 * size
    return out


def steps_done(checkpoint):
    try:
        with open(checkpoint) as f:
            for line in f:
                if line.startswith("steps "):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def main():
    exe, data = sys.argv[1], sys.argv[2]
    example = os.path.join(data, "compression_neo_hooke.toml")
    common = ["--set", "output.write=false", "--quiet"]
    with tempfile.TemporaryDirectory() as tmp:
        full = os.path.join(tmp, "full.bin")
        subprocess.run([exe, "run", example, *common, "--solutions-out", full], check=True)
        ck = os.path.join(tmp, "ck")
        checkpoint = os.path.join(ck, "level2.checkpoint")
        killed_at = 0
        for attempt in range(5):  # the kill must land between steps 3 and 10
            if os.path.isdir(ck):
                for f in os.listdir(ck):
                    os.remove(os.path.join(ck, f))
            p = subprocess.Popen([exe, "run", example, *common, "--checkpoint", ck])
            while p.poll() is None and steps_done(checkpoint) < 3:
                time.sleep(0.002)
            if p.poll() is None:
                p.send_signal(signal.SIGKILL)
                p.wait()
                killed_at = steps_done(checkpoint)
                if 3 <= killed_at < 10:
                    break
        if not 3 <= killed_at < 10:
            print("could not kill the run between load steps (machine too fast?)")
            return 77
        resumed = os.path.join(tmp, "resumed.bin")
        r = subprocess.run([exe, "run", example, "--set", "output.write=false", "--restart", ck, "--solutions-out",
                            resumed], capture_output=True, text=True)
        if r.returncode != 0 or "resumed from" not in r.stdout:
            print("restart failed:", r.returncode, r.stdout, r.stderr)
            return 1
        a, b = solutions(full), solutions(resumed)
        worst = max(abs(x - y) for x, y in zip(a[2], b[2]))
        scale = max(abs(x) for x in a[2])
        print(f"killed after load step {killed_at} of 10; resumed; max difference {worst:.3e} (scale {scale:.3e})")
        if len(a[2]) != len(b[2]) or worst > 1e-12 * scale:
            return 1
        # Another parameter set is refused, naming the line.
        r = subprocess.run([exe, "run", example, *common, "--set", "load.steps=20", "--restart", ck],
                           capture_output=True, text=True)
        if r.returncode == 0 or "another configuration" not in r.stderr or "steps" not in r.stderr:
            print("a mismatching restart was not refused:", r.returncode, r.stderr)
            return 1
        print("mismatch refused:", r.stderr.strip().splitlines()[-1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
