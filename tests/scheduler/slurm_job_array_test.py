#!/usr/bin/env python3
"""Scheduler.SlurmJobArray: the documented job-array script (docs/examples/slurm/) on a
one-node Slurm cluster started below --work (slurm_cluster.py), stopped at the end whatever
happens.

A dataset of 6 sequences (the golden evaluation dataset's two, 6 and 8 frames with their
ground truth; a generated 75-frame one, still running when it is cancelled; three generated
3-frame ones) on the tiny golden model, at 70 px, in 4 shards. Checks, each against one
single-process `run --dataset`:
  - `sbatch --array=0-3`: every sequence run exactly once, outputs equal byte for byte
    (timings aside), `eval --dataset` over them equal to the single-process evaluation;
  - task 1 cancelled (scancel) mid-sequence, then resubmitted alone: the half-written
    sequence redone, the result equal;
  - a second array submitted while the first runs: no sequence run twice (claim files);
  - the GPUs Slurm allocates reach `--devices allocated` (CUDA_VISIBLE_DEVICES).
Exit status 0 when all hold; 77 (skipped) when Slurm or munge is not installed, a failure
instead under CI=true or LONGSTREAM_REQUIRE_SLURM=1.
"""
import argparse
import json
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import time
import zlib

from slurm_cluster import TOOLS, Cluster, fail, wait_job

SHARDS = 4
RUN_OPTIONS = ["--size", "70", "--no-videos", "--no-frame-points"]


def check(condition, message):
    if not condition:
        fail(message)


def write_png(path, width, height, pixel):
    rows = b"".join(b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(width)) for y in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def make_dataset(root, golden):
    """s0, s2: the golden evaluation dataset's seq_a and seq_b (linked, with ground truth); s1
    75 generated frames, three chunks of the default batch mode and a tail (the first chunk's
    outputs are written while the others are computed: a cancel then lands mid-sequence);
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
        for i in range(75 if k == 1 else 3):
            write_png(os.path.join(images, "%06d.png" % i), 70, 56,
                      lambda x, y, i=i, k=k: ((x * 3 + i * 5) % 256, (y * 4 + i * 3 + k * 40) % 256, (x * y + i) % 256))
    with open(os.path.join(root, "data_roots.txt"), "w") as f:
        f.write("\n".join(names) + "\n")
    return names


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
        required = os.environ.get("LONGSTREAM_REQUIRE_SLURM") == "1" or os.environ.get("CI") == "true"
        return 1 if required else 77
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
        cluster.wait_for(lambda: os.path.exists(os.path.join(out, "logs", "s1.claim")), "the first array under way",
                         timeout=120)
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
    shutil.rmtree(work)  # ~100 MB of outputs; kept when a check fails, to be looked at
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
