#!/usr/bin/env python3
"""Scheduler.SlurmJobArray: the documented job-array script (docs/examples/slurm/) on a
one-node Slurm cluster started here from Debian's slurm-wlm and munge.

Everything lives below --work: a munge key and munged on its own socket, a generated
slurm.conf (this node's real CPUs and memory, free ports, eight fake GPUs so that
`--gres=gpu:1` is honoured), slurmctld and slurmd in the foreground (-D) as children of
this script, stopped at the end whatever happens (and by the kernel if this script dies).

A dataset of 6 sequences (the golden evaluation dataset's two, 6 and 8 frames with their
ground truth; a generated 50-frame one, still running when it is cancelled; three generated
3-frame ones) on the tiny golden model, at 70 px; 4 shards. Checks, each against one single-process `run --dataset`:
  - `sbatch --array=0-3`: every sequence run exactly once, outputs equal byte for byte
    (timings aside), `eval --dataset` over them equal to the single-process evaluation;
  - task 1 cancelled (scancel) mid-sequence, then resubmitted alone: the half-written
    sequence redone, the result equal;
  - a second array submitted while the first runs: no sequence run twice (claim files);
  - the GPUs Slurm allocates reach `--devices allocated` (CUDA_VISIBLE_DEVICES).
Exit status 0 when all hold; 77 (skipped) when Slurm or munge is not installed.
"""
import argparse
import ctypes
import json
import os
import pwd
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
import zlib

SHARDS = 4
RUN_OPTIONS = ["--size", "70", "--no-videos", "--no-frame-points"]
TOOLS = ["munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "scontrol", "sinfo"]


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def die_with_parent():
    # The daemons get SIGTERM when this script ends in any way, a kill -9 included.
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG


def write_png(path, width, height, pixel):
    rows = b"".join(b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(width)) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def make_dataset(root, golden):
    """s0, s2: the golden evaluation dataset's seq_a and seq_b (linked, with ground truth); s1
    50 generated frames, two chunks of the default batch mode and a tail (the first chunk's
    outputs are written while the second is computed: a cancel then lands mid-sequence);
    s3..s5 3 generated frames."""
    os.makedirs(root)
    names = ["s%d" % k for k in range(6)]
    for k, name in enumerate(names):
        if k in (0, 2):
            os.symlink(os.path.join(golden, "eval_dataset", "dataset", "seq_a" if k == 0 else "seq_b"),
                       os.path.join(root, name))
            continue
        images = os.path.join(root, name, "images", "00")
        os.makedirs(images)
        for i in range(50 if k == 1 else 3):
            write_png(os.path.join(images, "%06d.png" % i), 70, 56,
                      lambda x, y, i=i, k=k: ((x * 3 + i * 5) % 256, (y * 4 + i * 3 + k * 40) % 256, (x * y + i) % 256))
    with open(os.path.join(root, "data_roots.txt"), "w") as f:
        f.write("\n".join(names) + "\n")
    return names


class Cluster:
    """munged, slurmctld and slurmd under `root`, for the invoking user."""

    def __init__(self, root):
        self.root = root
        self.procs = []
        self.env = dict(os.environ, SLURM_CONF=os.path.join(root, "slurm.conf"))

    def path(self, *parts):
        return os.path.join(self.root, *parts)

    def spawn(self, name, argv):
        log = open(self.path("log", name + ".out"), "w")
        self.procs.append((name, subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                                                  preexec_fn=die_with_parent)))

    def start(self):
        user = pwd.getpwuid(os.getuid()).pw_name
        # munged refuses a key folder others can read and a socket folder they cannot enter.
        for d, mode in (("munge-key", 0o700), ("munge-run", 0o755), ("state", 0o755), ("spool", 0o755),
                        ("log", 0o755), ("fake-gpus", 0o755)):
            os.makedirs(self.path(d))
            os.chmod(self.path(d), mode)
        os.chmod(self.root, 0o755)
        subprocess.run(["mungekey", "--create", "--keyfile", self.path("munge-key", "munge.key")], check=True)
        socket_path = self.path("munge-run", "munge.socket")
        self.spawn("munged", ["munged", "--foreground", "--socket", socket_path,
                              "--key-file", self.path("munge-key", "munge.key"),
                              "--log-file", self.path("log", "munged.log"),
                              "--pid-file", self.path("munge-run", "munged.pid"),
                              "--seed-file", self.path("munge-key", "munged.seed")])
        self.wait_for(lambda: os.path.exists(socket_path), "munged's socket")
        # The node as slurmd itself measures it (CPUs, sockets, cores, threads, memory).
        node = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True).stdout.split("\n")[0]
        hw = dict(kv.split("=", 1) for kv in node.split())
        hostname = hw.pop("NodeName")
        # Fake GPUs: Slurm wants a device file per GPU; links to /dev/null serve (no cgroups here).
        gpus = 8
        for i in range(gpus):
            os.symlink("/dev/null", self.path("fake-gpus", "gpu%d" % i))
        with open(self.path("gres.conf"), "w") as f:
            f.write("NodeName=%s Name=gpu File=%s\n" % (hostname, self.path("fake-gpus", "gpu[0-%d]" % (gpus - 1))))
        ctld_port, d_port = free_port(), free_port()
        while d_port == ctld_port:
            d_port = free_port()
        conf = {
            "ClusterName": "longstream-test", "SlurmctldHost": "%s(127.0.0.1)" % hostname,
            "SlurmUser": user, "SlurmdUser": user, "SlurmctldPort": ctld_port, "SlurmdPort": d_port,
            "AuthType": "auth/munge", "CredType": "cred/munge", "AuthInfo": "socket=" + socket_path,
            "StateSaveLocation": self.path("state"), "SlurmdSpoolDir": self.path("spool"),
            "SlurmctldPidFile": self.path("slurmctld.pid"), "SlurmdPidFile": self.path("slurmd.pid"),
            "SlurmctldLogFile": self.path("log", "slurmctld.log"), "SlurmdLogFile": self.path("log", "slurmd.log"),
            "ProctrackType": "proctrack/linuxproc", "TaskPlugin": "task/none", "MpiDefault": "none",
            "SelectType": "select/cons_tres", "SelectTypeParameters": "CR_CPU", "SchedulerType": "sched/builtin",
            "AccountingStorageType": "accounting_storage/none", "JobCompType": "jobcomp/none",
            "JobAcctGatherType": "jobacct_gather/none", "MailProg": "/bin/true", "ReturnToService": 2,
            # Time for a cancelled run to stop its workers and release their claims.
            "KillWait": 30, "MinJobAge": 3600, "GresTypes": "gpu",
        }
        with open(self.path("slurm.conf"), "w") as f:
            for k, v in conf.items():
                f.write("%s=%s\n" % (k, v))
            f.write("NodeName=%s NodeAddr=127.0.0.1 %s Gres=gpu:%d State=UNKNOWN\n" %
                    (hostname, " ".join("%s=%s" % kv for kv in hw.items() if kv[0] != "UpTime"), gpus))
            # Two array jobs at once on a small machine: up to 4 tasks share a CPU.
            f.write("PartitionName=test Nodes=%s Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4\n" %
                    hostname)
        self.spawn("slurmctld", ["slurmctld", "-D", "-f", self.path("slurm.conf")])
        self.spawn("slurmd", ["slurmd", "-D", "-f", self.path("slurm.conf")])
        self.wait_for(lambda: self.slurm("sinfo", "-h", "-o", "%T", check=False).strip() == "idle", "an idle node")

    def wait_for(self, ready, what, timeout=60):
        end = time.time() + timeout
        while time.time() < end:
            for name, p in self.procs:
                if p.poll() is not None:
                    fail("%s exited (%s) while waiting for %s: %s" % (name, p.returncode, what,
                                                                     self.tail(self.path("log", name + ".out"))))
            if ready():
                return
            time.sleep(0.2)
        fail("timed out waiting for %s (logs in %s)" % (what, self.path("log")))

    def tail(self, path):
        try:
            with open(path) as f:
                return " | ".join(f.read().strip().split("\n")[-5:])
        except OSError:
            return "(no log)"

    def slurm(self, *argv, check=True, env=None):
        r = subprocess.run(list(argv), capture_output=True, text=True, env=env or self.env)
        if check and r.returncode != 0:
            fail("%s: exit %d: %s" % (" ".join(argv), r.returncode, r.stderr.strip()))
        return r.stdout

    def stop(self):
        # Jobs first (their steps are not children of slurmd's foreground process alone).
        self.slurm("scancel", "--user", pwd.getpwuid(os.getuid()).pw_name, check=False)
        if any(p.poll() is None for _, p in self.procs):
            end = time.time() + 20
            while time.time() < end and self.slurm("squeue", "-h", check=False).strip():
                time.sleep(0.3)
        for name, p in reversed(self.procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def job_states(cluster, job):
    """{array task id: JobState} of an array job (scontrol keeps finished jobs for MinJobAge)."""
    out = cluster.slurm("scontrol", "-o", "show", "job", str(job), check=False)
    states = {}
    for line in out.strip().split("\n"):
        task = re.search(r"\bArrayTaskId=(\S+)", line)
        state = re.search(r"\bJobState=(\S+)", line)
        if task and state:
            states[task.group(1)] = state.group(1)
    return states


def wait_job(cluster, job, timeout=240):
    end = time.time() + timeout
    while time.time() < end:
        states = job_states(cluster, job)
        if states and all(s not in ("PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED")
                          for s in states.values()):
            return states
        time.sleep(0.5)
    fail("job %s did not finish in %d s: %s" % (job, timeout, job_states(cluster, job)))


def rows(path):
    try:
        with open(path) as f:
            return sum(1 for line in f if line.strip() and not line.startswith("#"))
    except OSError:
        return 0


def complete(seq_dir):
    try:
        with open(os.path.join(seq_dir, "summary.json")) as f:
            j = json.load(f)
    except (OSError, ValueError):
        return False
    return not j.get("interrupted", False) and j.get("stop_reason", "end of input") in ("end of input", "max frames")


def files_below(root):
    out = []
    for d, _, files in os.walk(root):
        out += [os.path.relpath(os.path.join(d, f), root) for f in files]
    return sorted(out)


def comparable(path, rel):
    """A file's bytes, less what differs between any two runs (as tests/support/run_folder_compare.hpp)."""
    with open(path, "rb") as f:
        data = f.read()
    if rel == "summary.json":
        j = json.loads(data)
        for key in ("timings", "latency_ms", "resumes"):
            j.pop(key, None)
        return j
    if rel.endswith("frame_times.txt"):
        return [line.split()[:3] for line in data.decode().split("\n")]
    return data


def expect_same_runs(want_root, got_root, names, what):
    for name in names:
        want, got = os.path.join(want_root, name), os.path.join(got_root, name)
        a, b = files_below(want), files_below(got)
        check(a == b, "%s: %s wrote other files than the single-process run: %s" %
              (what, name, sorted(set(a) ^ set(b))))
        for rel in a:
            check(comparable(os.path.join(want, rel), rel) == comparable(os.path.join(got, rel), rel),
                  "%s: %s/%s differs from the single-process run" % (what, name, rel))
    leftover = [f for f in os.listdir(os.path.join(got_root, "logs")) if ".claim" in f]
    check(not leftover, "%s: claim files left: %s" % (what, leftover))


def expect_same_evaluations(want_pred, want_root, got_pred, got_root):
    """Two `eval --dataset` folders hold the same files, byte for byte once the folders they
    name (the predictions', their own) are put in the same words."""
    a, b = files_below(want_root), files_below(got_root)
    check(a == b, "eval: other files: %s" % sorted(set(a) ^ set(b)))
    for rel in a:
        with open(os.path.join(want_root, rel), "rb") as x, open(os.path.join(got_root, rel), "rb") as y:
            want, got = x.read(), y.read()
        if rel.endswith(".json"):
            want = want.replace(want_root.encode(), b"EVAL").replace(want_pred.encode(), b"PRED")
            got = got.replace(got_root.encode(), b"EVAL").replace(got_pred.encode(), b"PRED")
        check(want == got, "eval: %s differs from the single-process run's" % rel)


def started_counts(log_paths, names):
    """How often each sequence was started, over the tasks' outputs (`<seq>: started` lines)."""
    counts = {n: 0 for n in names}
    for p in log_paths:
        with open(p) as f:
            for line in f:
                m = re.match(r"(\S+): started", line)
                if m and m.group(1) in counts:
                    counts[m.group(1)] += 1
    return counts


def expect_documented(script, doc):
    """docs/datasets.md shows the tested script: its block is the script's lines less comments."""
    with open(script) as f:
        lines = [l.rstrip("\n") for l in f]
    code = [l for l in lines if not l.startswith("#") or l.startswith(("#!", "#SBATCH"))]
    code = [l for l in code if not l.strip().startswith("# ")]
    with open(doc) as f:
        text = f.read()
    block = re.search(r"The script `docs/examples/slurm/longstream_array.sbatch`.*?```bash\n(.*?)```", text, re.S)
    check(block is not None, doc + ": no block after the script's name")
    check(block.group(1).rstrip("\n").split("\n") == code,
          "%s shows another script than %s:\n%s" % (doc, script, "\n".join(code)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--golden", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    missing = [t for t in TOOLS if not shutil.which(t, path=os.environ.get("PATH", "") + ":/usr/sbin:/sbin")]
    if missing:
        print("SKIP: not installed: %s (Debian packages slurm-wlm, munge)" % " ".join(missing))
        return 1 if os.environ.get("LONGSTREAM_REQUIRE_SLURM") == "1" else 77
    os.environ["PATH"] = os.path.join(os.path.abspath(args.build), "cli") + ":" + os.environ["PATH"] + ":/usr/sbin:/sbin"
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    script = os.path.join(os.path.abspath(args.source), "docs", "examples", "slurm", "longstream_array.sbatch")
    expect_documented(script, os.path.join(os.path.abspath(args.source), "docs", "datasets.md"))
    golden = os.path.abspath(args.golden)
    meta = os.path.join(work, "dataset")
    names = make_dataset(meta, golden)
    run_options = ["--model", os.path.join(golden, "tiny_weights.safetensors")] + RUN_OPTIONS
    t0 = time.time()

    # The single-process twin, and its evaluation.
    single = os.path.join(work, "single")
    r = subprocess.run(["longstream", "run", "--dataset", meta, "--output", single] + run_options,
                       capture_output=True, text=True)
    check(r.returncode == 0, "single-process run --dataset: exit %d: %s" % (r.returncode, r.stderr[-2000:]))

    def evaluate(pred, out):
        r = subprocess.run(["longstream", "eval", "--dataset", meta, "--pred", pred, "--output", out, "--size", "70",
                            "--quiet"], capture_output=True, text=True)
        check(r.returncode == 0, "eval --dataset %s: exit %d: %s" % (pred, r.returncode, r.stderr[-2000:]))

    evaluate(single, os.path.join(work, "single_eval"))
    print("single-process run and eval: %.0f s" % (time.time() - t0), flush=True)

    cluster = Cluster(os.path.join(work, "cluster"))
    # A SIGTERM (ctest's timeout, Ctrl-C's cousin) still runs the `finally` that stops the cluster.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("stopped by SIGTERM"))
    try:
        cluster.start()
        print("cluster up: %.0f s" % (time.time() - t0), flush=True)
        task_logs = os.path.join(work, "task_logs")
        os.makedirs(task_logs)
        submit_env = dict(cluster.env, LONGSTREAM_DEVICES="0")  # lavapipe: no GPU for `allocated`

        def sbatch(tag, array, out_root, env=submit_env, extra=()):
            out = cluster.slurm("sbatch", "--parsable", "--array=" + array, "-o",
                                os.path.join(task_logs, tag + "-%a.out"), *extra, script, str(SHARDS), meta,
                                out_root, *run_options, env=env)
            return out.strip().split(";")[0]

        def logs_of(tag):
            return [os.path.join(task_logs, f) for f in sorted(os.listdir(task_logs)) if f.startswith(tag + "-")]

        # 1. The array: each sequence once, the single-process outputs and evaluation.
        out = os.path.join(work, "array")
        job = sbatch("array", "0-%d" % (SHARDS - 1), out)
        states = wait_job(cluster, job)
        check(set(states.values()) == {"COMPLETED"}, "array tasks: %s (%s)" % (states, logs_of("array")))
        counts = started_counts(logs_of("array"), names)
        check(all(c == 1 for c in counts.values()), "array: sequences started %s times" % counts)
        expect_same_runs(single, out, names, "array")
        evaluate(out, os.path.join(work, "array_eval"))
        expect_same_evaluations(single, os.path.join(work, "single_eval"), out, os.path.join(work, "array_eval"))
        print("array of %d: equal to the single-process run and eval: %.0f s" % (SHARDS, time.time() - t0), flush=True)

        # 2. Task 1 (s1, then s5) cancelled while s1 is half-written, then resubmitted alone.
        out = os.path.join(work, "cancelled")
        job = sbatch("cancel", "0-%d" % (SHARDS - 1), out)
        s1 = os.path.join(out, "s1")
        cluster.wait_for(lambda: rows(os.path.join(s1, "poses", "abs_pose.txt")) >= 1 or complete(s1),
                         "s1 under way", timeout=120)
        cluster.slurm("scancel", "%s_1" % job)
        states = wait_job(cluster, job)
        check(states.get("1") == "CANCELLED", "the cancelled task: %s" % states)
        check(not complete(s1), "s1 completed before the cancel landed (make it longer)")
        check(os.listdir(s1), "s1 has no partial outputs")
        check(not os.path.exists(os.path.join(out, "s5")), "the cancelled task started s5")
        check(not os.path.exists(os.path.join(out, "logs", "s1.claim")), "the cancelled run left its claim")
        job = sbatch("cancel-again", "1", out)
        states = wait_job(cluster, job)
        check(states == {"1": "COMPLETED"}, "the resubmitted task: %s" % states)
        counts = started_counts(logs_of("cancel-again"), names)
        check(counts["s1"] == 1 and counts["s5"] == 1 and sum(counts.values()) == 2,
              "resubmitted task 1 started %s" % counts)
        expect_same_runs(single, out, names, "cancelled and resubmitted")
        print("cancelled task resubmitted: equal: %.0f s" % (time.time() - t0), flush=True)

        # 3. A second array while the first runs: the claims keep each sequence to one run.
        out = os.path.join(work, "twice")
        first = sbatch("first", "0-%d" % (SHARDS - 1), out)
        cluster.wait_for(lambda: rows(os.path.join(out, "s1", "poses", "abs_pose.txt")) >= 1,
                         "the first array under way", timeout=120)
        second = sbatch("second", "0-%d" % (SHARDS - 1), out)
        for j in (first, second):
            states = wait_job(cluster, j)
            check(set(states.values()) == {"COMPLETED"}, "array %s: %s" % (j, states))
        both = logs_of("first") + logs_of("second")
        counts = started_counts(both, names)
        check(all(c == 1 for c in counts.values()), "two arrays: sequences started %s times" % counts)
        held = sum(open(p).read().count("claimed by") for p in logs_of("second"))
        check(held >= 1, "the second array never met a claim of the first (they did not overlap)")
        expect_same_runs(single, out, names, "two arrays")
        print("second array: no sequence twice (%d claims met): %.0f s" % (held, time.time() - t0), flush=True)

        # 4. The GPUs Slurm allocates, read by `--devices allocated` (here it names GPUs that
        # lavapipe, a CPU driver, cannot serve: the one-line error shows what was read).
        env = dict(cluster.env)
        env.pop("LONGSTREAM_DEVICES", None)
        job = sbatch("gpus", "0", os.path.join(work, "gpus"), env=env, extra=("--gres=gpu:2",))
        states = wait_job(cluster, job)
        check(states == {"0": "FAILED"}, "the allocated-GPU task: %s" % states)
        text = open(logs_of("gpus")[0]).read()
        check(re.search(r"--devices allocated: CUDA_VISIBLE_DEVICES=\d,\d: names GPU \d, but Vulkan lists 0 GPU",
                        text), "the allocated-GPU task said: " + text[-1000:])
        print("allocated GPUs read from CUDA_VISIBLE_DEVICES: %.0f s" % (time.time() - t0), flush=True)
    finally:
        cluster.stop()
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
