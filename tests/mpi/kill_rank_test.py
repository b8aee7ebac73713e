#!/usr/bin/env python3
"""A rank of `mpiexec -n 2 contactmg-mpi run` killed in the middle of the run
(SIGKILL, as a crash or the batch system would): the whole run must end
(no hang), with a non-zero exit status, a message naming the dead rank,
no JSON report that looks complete, and the solution files of the run
before it still the visible ones (out/NAME.xdmf and out/NAME.h5 of the
earlier run id, no file of the killed run under those names).

usage: kill_rank_test.py CONTACTMG_MPI MPIEXEC DATA_DIR
"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

contactmg_mpi, mpiexec, data = sys.argv[1:4]
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1", OPENBLAS_NUM_THREADS="1")


def ranks_of(parent):
    """The contactmg-mpi processes below mpiexec (pid parent)."""
    out = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().split(b"\0")[0]
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        if ppid == parent and cmd.endswith(b"contactmg-mpi"):
            out.append(int(pid))
    return sorted(out)


def visible_run_id(out_dir):
    """The run id of the visible solution file (its XDMF's <Information>)."""
    with open(os.path.join(out_dir, "membrane_obstacle.xdmf")) as f:
        text = f.read()
    return text.split('Name="run_id" Value="', 1)[1].split('"', 1)[0]


with tempfile.TemporaryDirectory() as tmp:
    report = os.path.join(tmp, "report.json")
    out_dir = os.path.join(tmp, "out")
    membrane = os.path.join(data, "membrane_obstacle.toml")
    # A complete earlier run whose files must survive the killed one.
    subprocess.run([mpiexec, "-n", "2", contactmg_mpi, "run", membrane, "--set", "mesh.levels=2", "-q",
                    "--output", out_dir, "--json", report], env=env, check=True, stdout=subprocess.DEVNULL)
    with open(report) as f:
        earlier = json.load(f)["run_id"]
    os.remove(report)
    if visible_run_id(out_dir) != earlier:
        sys.exit(f"FAILED: the first run's files are not the visible ones ({visible_run_id(out_dir)}, {earlier})")
    p = subprocess.Popen([mpiexec, "-n", "2", contactmg_mpi, "run", membrane,
                          "--set", "mesh.levels=8", "--set", "solver.tolerance=1e-14", "--output", out_dir,
                          "-q", "--json", report], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ranks = []
    for _ in range(100):  # until both ranks are up
        time.sleep(0.1)
        ranks = ranks_of(p.pid)
        if len(ranks) == 2:
            break
    if len(ranks) != 2:
        p.kill()
        sys.exit(f"FAILED: found the ranks {ranks}")
    time.sleep(3.0)  # into the hierarchy, assembly or solve
    if p.poll() is not None:
        sys.exit("FAILED: the run ended before a rank could be killed; make it longer")
    os.kill(ranks[-1], signal.SIGKILL)
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        sys.exit("FAILED: the run hung after a rank was killed")
    print(f"exit {p.returncode}; stderr: {err.strip()[:400]}")
    failures = []
    if p.returncode == 0:
        failures.append("exit status 0")
    if "rank" not in err:
        failures.append("no message naming the rank")
    if os.path.exists(report):
        failures.append("a complete-looking report was written")
    if visible_run_id(out_dir) != earlier:
        failures.append("the visible solution file is no longer the earlier run's")
    if not os.path.exists(os.path.join(out_dir, "membrane_obstacle.h5")):
        failures.append("the earlier run's .h5 is gone")
    if failures:
        sys.exit("FAILED: " + "; ".join(failures))
