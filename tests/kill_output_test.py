#!/usr/bin/env python3
"""Kill test of `contactmg run`'s output set (apps/output_set.hh).

An old set (square.toml, 1 level: out/sq.xdmf, out/sq.h5, report out/sq.json)
is in place; a new run (2 levels: other sizes, so every file tells which run
wrote it) is killed with SIGKILL
  - at 20 random moments of the run, and
  - at every file operation on the output folder (strace -f -e inject=SYSCALL:
    signal=SIGKILL:when=N for each such call of a traced run: open, write,
    pwrite, fsync, mkdir, symlink, rename, unlink, ...),
and after each kill the visible set must be the complete old one or the
complete new one: every file present and whole (the .h5 as long as its
superblock says, the report valid JSON), all three written by one run (the
run id in the report, the .xdmf and the .h5; without run ids, their sizes).

Usage: kill_output_test.py CONTACTMG DATA_DIR [--random N] [--seed S]
Exit status 0 pass, 1 fail, 77 skipped (no strace, or ptrace not allowed).
"""
import argparse
import json
import os
import random
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

NAME = "sq"
FILES = [NAME + ".xdmf", NAME + ".h5", NAME + ".json"]
MODIFYING = ("openat,creat,write,pwrite64,writev,pwritev,fsync,fdatasync,ftruncate,rename,renameat,renameat2,"
             "link,linkat,symlink,symlinkat,unlink,unlinkat,mkdir,mkdirat,rmdir")


def run_args(exe, data, out, levels):
    return [exe, "run", str(Path(data) / "square.toml"), "--quiet", "--output", str(out), "--json",
            str(out / (NAME + ".json")), "--set", "output.name=" + NAME, "--set", f"mesh.levels={levels}"]


def h5_whole(data):
    """The file is as long as its superblock's end-of-file address."""
    if len(data) < 48 or data[:8] != b"\x89HDF\r\n\x1a\n":
        return False
    version = data[8]
    offset = {0: 40, 1: 44}.get(version, 28)
    eof = struct.unpack_from("<Q", data, offset)[0]
    return eof <= len(data)


def describe(out):
    """What a reader finds: per file None (missing) or (run id, size key)."""
    found = {}
    for f in FILES:
        p = out / f
        if not p.exists():  # follows links: a dangling link is a missing file
            found[f] = None
            continue
        data = p.read_bytes()
        if f.endswith(".json"):
            try:
                r = json.loads(data)
                found[f] = (r.get("run_id"), r["levels"][-1]["dofs"], r.get("status"))
            except (ValueError, KeyError, IndexError) as e:
                found[f] = ("BROKEN", f"report not valid ({e}, {len(data)} bytes)", None)
        elif f.endswith(".xdmf"):
            text = data.decode(errors="replace")
            m = re.search(r'Name="run_id" Value="([^"]*)"', text)
            g = re.search(r'<Geometry[^>]*>\s*<DataItem Dimensions="(\d+) 3"', text)
            whole = text.rstrip().endswith("</Xdmf>") and g
            found[f] = (m.group(1) if m else None, 2 * int(g.group(1)) if whole else "partial xdmf", None)
        else:
            found[f] = ("BROKEN" if not h5_whole(data) else None, len(data), None)
            m = re.search(rb"\d{8}T\d{6}Z-\d+-[0-9a-f]{8}", data)
            if found[f][0] is None and m:
                found[f] = (m.group(0).decode(), len(data), None)
    return found


class Checker:
    def __init__(self, old, new_h5_size, old_h5_size):
        self.old = old  # describe() of the old set
        self.h5_dofs = {old_h5_size: old[NAME + ".json"][1]}
        self.new_h5_size = new_h5_size

    def problem(self, found, new_dofs):
        if found == self.old:
            return None
        if any(v is None for v in found.values()):
            return "missing files: " + ", ".join(f for f, v in found.items() if v is None)
        r, x, h = found[NAME + ".json"], found[NAME + ".xdmf"], found[NAME + ".h5"]
        if "BROKEN" in (r[0], h[0]):
            return f"a broken file: {found}"
        ids = {r[0], x[0], h[0]}
        if r[0] is not None and len(ids) != 1:
            return f"files of different runs (run ids {sorted(map(str, ids))})"
        h5_dofs = self.h5_dofs.get(h[1], new_dofs if h[1] == self.new_h5_size else "other")
        if not (r[1] == x[1] == h5_dofs):
            return f"files of different runs (dofs report {r[1]}, xdmf {x[1]}, h5 {h5_dofs})"
        if r[1] != new_dofs and r[0] != self.old[NAME + ".json"][0]:
            return f"an unknown set: {found}"
        return None


def main():
    # LeakSanitizer cannot run in a process under ptrace (strace): in a
    # sanitized build the traced runs would end in its fatal error. Leaks are
    # checked by every other test; the kills here do not leak by design.
    if "ASAN_OPTIONS" in os.environ:
        os.environ["ASAN_OPTIONS"] += ":detect_leaks=0"
    ap = argparse.ArgumentParser()
    ap.add_argument("contactmg")
    ap.add_argument("data")
    ap.add_argument("--random", type=int, default=20)
    ap.add_argument("--seed", type=int, default=int(time.time()))
    args = ap.parse_args()
    strace = shutil.which("strace")
    if not strace or subprocess.run([strace, "-o", os.devnull, "true"], capture_output=True).returncode != 0:
        print("SKIPPED: strace is missing or may not trace here (scripts/install_deps.sh installs it)")
        return 77
    scratch = Path(tempfile.mkdtemp(prefix="contactmg_kill_"))
    try:
        return kill_test(args, strace, scratch)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def kill_test(args, strace, scratch):
    out, old_copy = scratch / "out", scratch / "old"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # The old set, kept as a copy (links included) to restore before each kill.
    if subprocess.run(run_args(args.contactmg, args.data, out, 1), **quiet).returncode != 0:
        print("FAIL: the run of the old set failed")
        return 1
    shutil.copytree(out, old_copy, symlinks=True)
    old = describe(out)
    old_h5 = (out / (NAME + ".h5")).stat().st_size

    # A traced complete run of the new set: its file operations on `out`.
    trace = scratch / "trace.txt"
    t0 = time.time()
    subprocess.run([strace, "-f", "-qq", "-y", "-o", str(trace), "-e", "trace=" + MODIFYING] +
                   run_args(args.contactmg, args.data, out, 2), check=True, **quiet)
    traced_seconds = time.time() - t0
    new = describe(out)
    new_dofs, new_h5 = new[NAME + ".json"][1], (out / (NAME + ".h5")).stat().st_size
    checker = Checker(old, new_h5, old_h5)
    failures = []
    if new[NAME + ".json"][0] is None or len({v[0] for v in new.values()}) != 1:
        failures.append(f"a complete run's files do not carry one run id: {new}")
    counts, points, main_pid = {}, [], None
    for line in trace.read_text().splitlines():
        m = re.match(r"(\d+)\s+(\w+)\(", line)
        if not m:
            continue
        pid, call = m.group(1), m.group(2)
        main_pid = main_pid or pid
        counts[(pid, call)] = counts.get((pid, call), 0) + 1
        if pid == main_pid and str(out) in line:
            points.append((call, counts[(pid, call)], line[:140]))

    def restore():
        shutil.rmtree(out, ignore_errors=True)
        shutil.copytree(old_copy, out, symlinks=True)

    def check(what):
        p = checker.problem(describe(out), new_dofs)
        if p:
            failures.append(f"{what}: {p}")
            print(f"FAIL {what}: {p}", flush=True)

    # 1. SIGKILL at random moments (the plain run takes about a third of the traced one).
    rng = random.Random(args.seed)
    t0 = time.time()
    subprocess.run(run_args(args.contactmg, args.data, out, 2), **quiet)
    plain_seconds = time.time() - t0
    for k in range(args.random):
        restore()
        delay = rng.uniform(0, 1.2 * plain_seconds)
        p = subprocess.Popen(run_args(args.contactmg, args.data, out, 2), **quiet)
        time.sleep(delay)
        p.send_signal(signal.SIGKILL)
        p.wait()
        check(f"random kill {k} at {delay:.3f} s (seed {args.seed})")

    # 2. SIGKILL at each file operation on the output folder.
    killed = 0
    for call, n, line in points:
        restore()
        log = scratch / "inject.txt"
        subprocess.run([strace, "-f", "-qq", "-o", str(log), "-e", "trace=" + call, "-e",
                        f"inject={call}:signal=SIGKILL:when={n}"] + run_args(args.contactmg, args.data, out, 2),
                       **quiet)
        killed += "killed by SIGKILL" in log.read_text()
        check(f"kill at {call} #{n} ({line})")
    print(f"kill test: {args.random} random kills (run {plain_seconds:.2f} s, seed {args.seed}), "
          f"{len(points)} file operations killed ({killed} confirmed by strace), traced run {traced_seconds:.2f} s")
    per_call = {}
    for call, _, _ in points:
        per_call[call] = per_call.get(call, 0) + 1
    print("kill points per call:", ", ".join(f"{c} {n}" for c, n in sorted(per_call.items())))

    # 3. After all that, a complete run publishes its set and tidies the leftovers.
    restore()
    subprocess.run(run_args(args.contactmg, args.data, out, 2), check=True, **quiet)
    final = describe(out)
    if checker.problem(final, new_dofs) or final == old:
        failures.append(f"a complete run after the kills did not publish its set: {final}")
    leftovers = [p.name for p in out.iterdir() if p.is_dir() and not p.is_symlink()]
    if len(leftovers) > 1:
        failures.append(f"run folders left behind: {leftovers}")
    for f in failures:
        print("FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
