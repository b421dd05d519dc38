#!/usr/bin/env python3
"""`run --mcap` and `export --mcap` (docs/robotics.md) read by independent readers from PyPI.

- A tiny random-weights run over 8 images records run.mcap (zstd). mcap + mcap-ros2-support
  decode every message (CRCs checked) and its fields are compared with the run folder: poses
  with trajectory_tum.txt, intrinsics with intri.txt, depth and confidence with the .npy files,
  the points with the dpt_unproj PLY files, JPEG size, stamps (image position / --fps), frame ids.
- `export OUT --mcap` writes the same messages, byte for byte, with lz4 and without compression.
- rosbags (a separate rosbag2 / ROS 2 type-system implementation) reads each file as a ROS 2
  bag, with a typestore made from the file's own schemas, and deserializes every message.
- A run killed with SIGKILL mid-run (LONGSTREAM_CRASH_AT_FRAME) leaves NAME.partial.mcap that a
  stream reader reads up to its last complete chunk (also with its last chunk torn), and
  `run --resume` finishes the recording with the uninterrupted run's messages.
- A synthetic run folder of 5000 frames exported to MCAP has its summary, chunk indexes and
  per-channel counts right, and an indexed time-range read returns the right messages.
Usage: mcap_recording_test.py --build B --work W
"""
import argparse
import json
import os
import shutil
import struct
import subprocess
import sys
import zlib

import numpy as np
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Channel, Chunk, Message, Schema
from mcap_ros2.decoder import DecoderFactory
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

FRAMES, WIDTH, HEIGHT, SIZE, FPS = 8, 160, 120, 112, 30.0  # 160x120 -> 112x84 model input
SESSION = ["--mode", "streaming", "--keyframe-stride", "2", "--refresh", "3", "--size", str(SIZE)]
TOPICS = {"/tf": "tf2_msgs/msg/TFMessage", "/camera/pose": "geometry_msgs/msg/PoseStamped",
          "/trajectory": "nav_msgs/msg/Path", "/camera/camera_info": "sensor_msgs/msg/CameraInfo",
          "/camera/image/compressed": "sensor_msgs/msg/CompressedImage", "/camera/depth": "sensor_msgs/msg/Image",
          "/camera/confidence": "sensor_msgs/msg/Image", "/points": "sensor_msgs/msg/PointCloud2"}


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


def check(condition, message):
    if not condition:
        fail(message)


def run(cmd, env=None, expect=0):
    p = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != expect:
        fail("%s: exit %d (expected %d)\n%s%s" % (" ".join(cmd), p.returncode, expect, p.stdout, p.stderr))
    return p


def write_png(path, i):
    rgb = bytes(((x * 3 + y * 2 + i * 17) % 256 if c == 0 else (x + y * 5 + i * 29) % 256 if c == 1 else
                 (x * y + i * 7) % 256) for y in range(HEIGHT) for x in range(WIDTH) for c in range(3))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    rows = b"".join(b"\0" + rgb[y * WIDTH * 3:(y + 1) * WIDTH * 3] for y in range(HEIGHT))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", WIDTH, HEIGHT, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def read_ply(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    n = int(next(l for l in data[:end].decode().splitlines() if l.startswith("element vertex")).split()[2])
    v = np.frombuffer(data[end:end + n * 15], dtype=[("xyz", "<f4", 3), ("rgb", "u1", 3)])
    return v["xyz"], v["rgb"]


def jpeg_size(data):
    """(width, height) from a JPEG's SOF marker."""
    check(data[:2] == b"\xff\xd8", "not a JPEG")
    at = 2
    while at < len(data):
        marker, length = data[at + 1], struct.unpack(">H", data[at + 2:at + 4])[0]
        if marker in (0xC0, 0xC1, 0xC2):
            h, w = struct.unpack(">HH", data[at + 5:at + 9])
            return w, h
        at += 2 + length
    fail("JPEG without a SOF marker")


def decoded(path):
    """Every message, in file order, decoded by mcap-ros2-support; the summary."""
    with open(path, "rb") as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        msgs = [(channel.topic, message.log_time, bytes(message.data), ros)
                for schema, channel, message, ros in reader.iter_decoded_messages(log_time_order=False)]
    return msgs, summary


def check_summary(path, msgs, summary):
    check(summary is not None and summary.statistics is not None, path + ": no summary / statistics")
    check(len(summary.chunk_indexes) == summary.statistics.chunk_count > 0, path + ": chunk indexes")
    topics = {c.id: c.topic for c in summary.channels.values()}
    check(sorted(topics.values()) == sorted(TOPICS), path + ": channels %s" % topics)
    for c in summary.channels.values():
        check(c.message_encoding == "cdr", path + ": message encoding")
        s = summary.schemas[c.schema_id]
        check(s.encoding == "ros2msg" and s.name == TOPICS[c.topic], path + ": schema of %s: %s" % (c.topic, s.name))
    counts = {topics[i]: n for i, n in summary.statistics.channel_message_counts.items()}
    for topic in TOPICS:
        check(counts.get(topic, 0) == sum(1 for m in msgs if m[0] == topic),
              path + ": statistics count of %s: %s" % (topic, counts))
    check(summary.statistics.message_count == len(msgs), path + ": message count")


def rosbags_read(path):
    """The file through rosbags, with a typestore from its own schemas: {topic: [message]}."""
    store = get_typestore(Stores.EMPTY)
    out = {}
    with RosbagsReader(path) as reader:
        types = {}
        for c in reader.connections:
            check(c.msgdef.format.name.lower() == "msg", path + ": rosbags sees schema format %s" % c.msgdef.format)
            types.update(get_types_from_msg(c.msgdef.data, c.msgtype))
        store.register(types)
        for c, stamp, raw in reader.messages():
            out.setdefault(c.topic, []).append((stamp, store.deserialize_cdr(raw, c.msgtype)))
        check(sum(len(v) for v in out.values()) == reader.message_count, path + ": rosbags message count")
    return out


def stamp_ns(header):
    return header.stamp.sec * 10**9 + header.stamp.nanosec


def check_against_run(path, msgs, out):
    tum = np.loadtxt(os.path.join(out, "poses/trajectory_tum.txt"), ndmin=2)
    intri = np.loadtxt(os.path.join(out, "poses/intri.txt"), ndmin=2)
    by_topic = {}
    for topic, t, data, ros in msgs:
        by_topic.setdefault(topic, []).append((t, ros))
    for topic in TOPICS:
        if topic != "/trajectory":
            check(len(by_topic.get(topic, [])) == FRAMES, "%s: %d %s messages" % (path, len(by_topic.get(topic, [])), topic))
    for i in range(FRAMES):
        want_ns = round(i / FPS * 1e9)
        pos, quat = list(tum[i, 1:4]), list(tum[i, 4:8])
        t, tf = by_topic["/tf"][i]
        (tr,) = tf.transforms
        check(t == want_ns and stamp_ns(tr.header) == want_ns, "frame %d: /tf stamp %d" % (i, t))
        check(tr.header.frame_id == "map" and tr.child_frame_id == "cam_optical", "frame %d: /tf frame ids" % i)
        got = [tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z]
        q = tr.transform.rotation
        check(got == pos and [q.x, q.y, q.z, q.w] == quat, "frame %d: /tf %s %s vs TUM %s %s" % (i, got, q, pos, quat))
        _, ps = by_topic["/camera/pose"][i]
        p, o = ps.pose.position, ps.pose.orientation
        check([p.x, p.y, p.z] == pos and [o.x, o.y, o.z, o.w] == quat and ps.header.frame_id == "map",
              "frame %d: /camera/pose" % i)
        _, info = by_topic["/camera/camera_info"][i]
        fx, fy, cx, cy = intri[i, 1:5]
        check(info.header.frame_id == "cam_optical" and (info.width, info.height) == (112, 84), "frame %d: info" % i)
        check(list(info.k) == [fx, 0, cx, 0, fy, cy, 0, 0, 1] and list(info.p) == [fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0],
              "frame %d: camera_info k %s vs intri.txt %s" % (i, list(info.k), intri[i]))
        _, img = by_topic["/camera/image/compressed"][i]
        check(img.format == "jpeg" and jpeg_size(bytes(img.data)) == (112, 84), "frame %d: JPEG" % i)
        for topic, folder in (("/camera/depth", "dpt"), ("/camera/confidence", "dpt_conf")):
            _, im = by_topic[topic][i]
            want = np.load(os.path.join(out, "depth/%s/frame_%06d.npy" % (folder, i)))
            got = np.frombuffer(bytes(im.data), dtype="<f4").reshape(im.height, im.width)
            check(im.encoding == "32FC1" and im.step == 4 * im.width and np.array_equal(got, want),
                  "frame %d: %s differs from depth/%s" % (i, topic, folder))
        _, pc = by_topic["/points"][i]
        xyz, rgb = read_ply(os.path.join(out, "points/dpt_unproj/frame_%06d.ply" % i))
        check([(f.name, f.offset, f.datatype, f.count) for f in pc.fields] ==
              [("x", 0, 7, 1), ("y", 4, 7, 1), ("z", 8, 7, 1), ("rgb", 12, 7, 1)], "frame %d: point fields" % i)
        pts = np.frombuffer(bytes(pc.data), dtype=[("xyz", "<f4", 3), ("rgb", "<u4")])
        packed = (rgb[:, 0].astype(np.uint32) << 16) | (rgb[:, 1].astype(np.uint32) << 8) | rgb[:, 2]
        check(pc.header.frame_id == "map" and pc.width == len(xyz) and pc.point_step == 16 and pc.height == 1,
              "frame %d: PointCloud2 header" % i)
        check(np.array_equal(pts["xyz"], xyz) and np.array_equal(pts["rgb"], packed),
              "frame %d: /points differ from points/dpt_unproj/frame_%06d.ply" % (i, i))
    # /trajectory: at most once a second of stamp time, and after the last frame: every pose.
    paths = by_topic["/trajectory"]
    check([t for t, _ in paths] == [0, round((FRAMES - 1) / FPS * 1e9)], "%s: /trajectory stamps %s" % (path, [t for t, _ in paths]))
    last = paths[-1][1]
    check([[q.pose.position.x, q.pose.position.y, q.pose.position.z] for q in last.poses] == tum[:, 1:4].tolist(),
          "/trajectory: the last path is not every pose")


def stream_messages(path):
    """Messages a stream reader gets from a file without a summary (up to its last whole chunk)."""
    got = []
    with open(path, "rb") as f:
        try:
            for record in StreamReader(f, validate_crcs=True).records:
                if isinstance(record, Message):
                    got.append((record.channel_id, record.log_time, bytes(record.data)))
        except Exception as e:  # the end of a file a kill left: no footer, or a torn last chunk
            print("stream reader stopped: %s: %s" % (type(e).__name__, e))
    return got


def synthetic_run_folder(folder, frames):
    os.makedirs(os.path.join(folder, "poses"))
    with open(os.path.join(folder, "poses/abs_pose.txt"), "w") as f:
        f.write("# w2c\n")
        for i in range(frames):
            f.write("%d 1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0 %r 0.0 0.0\n" % (i, -0.01 * i))
    with open(os.path.join(folder, "poses/intri.txt"), "w") as f:
        f.write("# fx fy cx cy\n" + "".join("%d 100.0 100.0 56.0 42.0\n" % i for i in range(frames)))
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump({"live": False, "settings": {"model_input": {"height": 84, "width": 112}}}, f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    exe = os.path.join(a.build, "cli", "longstream")
    shutil.rmtree(a.work, ignore_errors=True)
    images = os.path.join(a.work, "images")
    os.makedirs(images)
    for i in range(FRAMES):
        write_png(os.path.join(images, "frame_%02d.png" % i), i)
    env = dict(os.environ, LONGSTREAM_VALIDATION="1")
    common = ["run", "--random-weights", "--config", "tiny", "--input", images, "--quiet", "--no-videos",
              "--mcap-max-points", "1000000", "--frame-id-world", "map", "--frame-id-camera", "cam_optical"] + SESSION

    # The run's recording against its own folder, and against mcap + rosbags.
    out, rec = os.path.join(a.work, "out"), os.path.join(a.work, "run.mcap")
    run([exe] + common + ["--output", out, "--mcap", rec], env=env)
    check(not os.path.exists(os.path.join(a.work, "run.partial.mcap")), "the partial file is left after the run")
    summary = json.load(open(os.path.join(out, "summary.json")))
    check(summary["outputs"]["mcap"]["compression"] == "zstd", "summary.json outputs.mcap: %s" % summary["outputs"])
    msgs, mcap_summary = decoded(rec)
    check_summary(rec, msgs, mcap_summary)
    check(summary["outputs"]["mcap"]["messages"] == len(msgs), "summary.json's message count")
    check_against_run(rec, msgs, out)
    print("run.mcap: %d messages, %d chunks, fields equal to the run folder's" % (len(msgs), len(mcap_summary.chunk_indexes)))

    # A second run refuses the existing file; export writes the same messages, each compression.
    p = run([exe] + common + ["--output", out + "2", "--mcap", rec], env=env, expect=1)
    check("exists" in p.stderr and len(p.stderr.strip().splitlines()) == 1, "an existing --mcap FILE: %r" % p.stderr)
    for compression in ("lz4", "none"):
        path = os.path.join(a.work, "export_%s.mcap" % compression)
        run([exe, "export", out, "--mcap", path, "--mcap-compression", compression, "--mcap-max-points", "1000000",
             "--frame-id-world", "map", "--frame-id-camera", "cam_optical", "--quiet"])
        got, s = decoded(path)
        check_summary(path, got, s)
        check({c.compression for c in s.chunk_indexes} == {"" if compression == "none" else compression},
              path + ": chunk compression")
        check([m[:3] for m in got] == [m[:3] for m in msgs], path + ": messages differ from the run's recording")
    for path in (rec, os.path.join(a.work, "export_lz4.mcap"), os.path.join(a.work, "export_none.mcap")):
        bag = rosbags_read(path)
        check({t: len(v) for t, v in bag.items()} == {t: sum(1 for m in msgs if m[0] == t) for t in TOPICS},
              path + ": rosbags' per-topic counts")
        pc = bag["/points"][3][1]
        check(pc.width == len(read_ply(os.path.join(out, "points/dpt_unproj/frame_000003.ply"))[0]), "rosbags: /points")
        check(bag["/camera/depth"][0][1].encoding == "32FC1" and bag["/tf"][5][0] == round(5 / FPS * 1e9),
              "rosbags: depth encoding / stamps")
    print("export (lz4, none): the same messages; rosbags reads all three files")

    # kill -9 mid-run: the partial file reads to its last complete chunk; --resume finishes it.
    out_k, rec_k = os.path.join(a.work, "out_killed"), os.path.join(a.work, "killed.mcap")
    killed = dict(env, LONGSTREAM_CRASH_AT_FRAME="5")
    p = subprocess.run([exe] + common + ["--output", out_k, "--mcap", rec_k, "--mcap-chunk-size", "1",
                                         "--checkpoint-every", "2"], env=killed, capture_output=True, text=True)
    check(p.returncode == -9, "the crash point: exit %d %s" % (p.returncode, p.stderr))
    partial = os.path.join(a.work, "killed.partial.mcap")
    check(os.path.exists(partial) and not os.path.exists(rec_k), "after the kill: %s" % os.listdir(a.work))
    got = stream_messages(partial)
    want = [m for m in msgs if m[1] < round(5 / FPS * 1e9)]  # frames 0..4 (stamps), each chunk one message
    check([g[1:] for g in got] == [(m[1], m[2]) for m in want],
          "the killed file holds %d messages, expected the %d of frames 0-4" % (len(got), len(want)))
    torn = os.path.join(a.work, "torn.mcap")
    with open(partial, "rb") as f, open(torn, "wb") as g:
        g.write(f.read()[:-40])  # a kill during a write: the last chunk torn
    got_torn = stream_messages(torn)
    check(len(got_torn) == len(got) - 1 and got_torn == got[:-1], "a torn last chunk: %d messages" % len(got_torn))
    run([exe, "run", "--resume", out_k, "--quiet"], env=env)
    resumed, s = decoded(rec_k)
    check_summary(rec_k, resumed, s)
    check([m[:3] for m in resumed] == [m[:3] for m in msgs], "the resumed recording differs from the uninterrupted one")
    print("kill -9: %d messages readable from the partial file; --resume: the uninterrupted run's messages" % len(got))

    # Thousands of frames: the summary, the indexes and the counts of a long recording.
    frames = 5000
    synthetic = os.path.join(a.work, "synthetic")
    synthetic_run_folder(synthetic, frames)
    long_rec = os.path.join(a.work, "long.mcap")
    run([exe, "export", synthetic, "--mcap", long_rec, "--fps", "1000", "--mcap-chunk-size", "65536", "--quiet"])
    with open(long_rec, "rb") as f:
        reader = make_reader(f, validate_crcs=True)
        s = reader.get_summary()
        topics = {c.id: c.topic for c in s.channels.values()}
        counts = {topics[i]: n for i, n in s.statistics.channel_message_counts.items()}
        paths = frames // 1000 + 1  # one a second of stamp time (frame 0, 1000, ...), the last frame's
        check(counts == {"/tf": frames, "/camera/pose": frames, "/camera/camera_info": frames, "/trajectory": paths,
                         "/camera/image/compressed": 0, "/camera/depth": 0, "/camera/confidence": 0, "/points": 0},
              "long.mcap counts: %s" % counts)
        check(s.statistics.chunk_count == len(s.chunk_indexes) > 10, "long.mcap: %d chunks" % len(s.chunk_indexes))
        check(s.statistics.message_end_time == round((frames - 1) / 1000 * 1e9), "long.mcap: end time")
        # An indexed read of one second in the middle: frames 2000..2999 of /camera/pose.
        window = list(reader.iter_messages(topics=["/camera/pose"], start_time=2 * 10**9, end_time=3 * 10**9))
        check(len(window) == 1000 and window[0][2].log_time == 2 * 10**9, "long.mcap time range: %d" % len(window))
    check(sum(len(v) for v in rosbags_read(long_rec).values()) == 3 * frames + paths, "long.mcap through rosbags")
    print("long.mcap: %d frames, %d chunks, counts and an indexed time range right" % (frames, len(s.chunk_indexes)))
    print("PASS")


if __name__ == "__main__":
    main()
