#!/usr/bin/env python3
"""`longstream run --foxglove` checked with a WebSocket client from PyPI (websockets) during
live MJPEG runs (a local MJPEG-over-HTTP server, 127.0.0.1, ephemeral port). The messages
are decoded twice: by mcap_ros2 from the schemas the server advertised, and by rosbags from
its own ROS 2 Humble definitions. Run by ctest (tests/robotics/CMakeLists.txt) with the
readers' venv python; one case per call:

  subscribe   serverInfo, advertise, subscribe, decode and check every topic's fields
              (with --frame-id-world / --frame-id-camera), unsubscribe; refused handshakes (Host header, no subprotocol, plain HTTP);
              Ctrl-C ends the run (exit 130) and closes the client (1001) cleanly
  slow        a client that subscribes and never reads: the run's latency and rate stay
              those of a run without it, and the dropped messages are counted
  options     a port in use is one error line and exit 1; bad option values exit 2
"""
import argparse
import asyncio
import base64
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import websockets
from mcap_ros2._dynamic import generate_dynamic
from rosbags.typesys import Stores, get_typestore

SUBPROTOCOL = "foxglove.websocket.v1"
TOPICS = {
    "/tf": "tf2_msgs/msg/TFMessage",
    "/camera/pose": "geometry_msgs/msg/PoseStamped",
    "/trajectory": "nav_msgs/msg/Path",
    "/camera/camera_info": "sensor_msgs/msg/CameraInfo",
    "/camera/image/compressed": "sensor_msgs/msg/CompressedImage",
    "/camera/depth": "sensor_msgs/msg/Image",
    "/camera/confidence": "sensor_msgs/msg/Image",
    "/points": "sensor_msgs/msg/PointCloud2",
}
WIDTH, HEIGHT = 70, 56  # the MJPEG frames; --size 70 keeps them (multiples of 14)
WORLD, CAMERA = "map", "cam_optical"  # the subscribe case's --frame-id-world, --frame-id-camera


def check(condition, message):
    if not condition:
        raise AssertionError(message)


class MjpegServer:
    """multipart/x-mixed-replace JPEG frames at a fixed rate, every client from frame 0."""

    def __init__(self, jpegs, fps):
        self.jpegs, self.fps, self.stopping = jpegs, fps, threading.Event()
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen(4)
        self.url = f"http://127.0.0.1:{self.sock.getsockname()[1]}/stream.mjpg"
        self.thread = threading.Thread(target=self.accept, daemon=True)
        self.thread.start()

    def accept(self):
        self.sock.settimeout(0.2)
        while not self.stopping.is_set():
            try:
                conn, _ = self.sock.accept()
            except OSError:
                continue
            threading.Thread(target=self.serve, args=(conn,), daemon=True).start()

    def serve(self, conn):
        try:
            conn.recv(4096)
            conn.sendall(b"HTTP/1.0 200 OK\r\nCache-Control: no-cache\r\nConnection: close\r\n"
                         b"Content-Type: multipart/x-mixed-replace;boundary=frame\r\n\r\n")
            n = 0
            while not self.stopping.is_set():
                jpeg = self.jpegs[n % len(self.jpegs)]
                conn.sendall(b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: %d\r\n\r\n" % len(jpeg)
                             + jpeg + b"\r\n")
                n += 1
                time.sleep(1 / self.fps)
        except OSError:
            pass
        finally:
            conn.close()

    def stop(self):
        self.stopping.set()
        self.thread.join()
        self.sock.close()


class Run:
    """`longstream run` on the tiny golden model, stdout/stderr in files of `out`'s parent."""

    def __init__(self, args, name, source, extra):
        self.dir = Path(args.work) / name
        self.dir.mkdir(parents=True, exist_ok=True)
        self.out = self.dir / "out"
        self.err_path = self.dir / "stderr.txt"
        cmd = [args.longstream, "run", "--model", args.model, "--input", source, "--output", str(self.out),
               "--overwrite", "--size", "70", "--mode", "streaming", "--keyframe-stride", "4", "--refresh", "3"]
        self.proc = subprocess.Popen(cmd + extra, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=open(self.err_path, "w"))

    def err(self):
        return self.err_path.read_text()

    def feed_url(self, timeout=120):
        end = time.time() + timeout
        while time.time() < end:
            m = re.search(r"Foxglove feed at (ws://\S+)", self.err())
            if m:
                return m.group(1)
            check(self.proc.poll() is None, "the run ended before its feed listened:\n" + self.err())
            time.sleep(0.05)
        raise AssertionError("no feed address after %d s:\n%s" % (timeout, self.err()))

    def wait(self, timeout=300):
        try:
            return self.proc.wait(timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError("the run did not end in %d s:\n%s" % (timeout, self.err()))

    def summary(self):
        return json.loads((self.out / "summary.json").read_text())

    def check_clean(self):
        check("[vulkan validation]" not in self.err(), "validation messages:\n" + self.err())


def make_jpegs(work):
    folder = Path(work) / "frames"
    folder.mkdir(parents=True, exist_ok=True)
    subprocess.run(["ffmpeg", "-loglevel", "error", "-y", "-f", "lavfi", "-i",
                    f"testsrc2=size={WIDTH}x{HEIGHT}:rate=10", "-frames:v", "10", "-q:v", "3",
                    str(folder / "frame_%03d.jpg")], check=True)
    files = sorted(folder.glob("*.jpg"))
    check(len(files) == 10, "ffmpeg made %d frames" % len(files))
    return folder, [f.read_bytes() for f in files]


# ---- raw WebSocket pieces: the refused handshakes and the client that never reads ----

def handshake(port, host_header, subprotocol=True, upgrade=True, rcvbuf=None):
    s = socket.socket()
    if rcvbuf:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
    s.settimeout(10)
    s.connect(("127.0.0.1", port))
    key = base64.b64encode(os.urandom(16)).decode()
    lines = [f"GET / HTTP/1.1", f"Host: {host_header}"]
    if upgrade:
        lines += ["Upgrade: websocket", "Connection: Upgrade", f"Sec-WebSocket-Key: {key}",
                  "Sec-WebSocket-Version: 13"]
        if subprotocol:
            lines.append(f"Sec-WebSocket-Protocol: {SUBPROTOCOL}")
    s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
    response = b""
    while b"\r\n\r\n" not in response:
        chunk = s.recv(1 if rcvbuf else 4096)  # a small reader takes only the headers
        if not chunk:
            break
        response += chunk
    return s, response.decode(errors="replace")


def masked_text_frame(text):
    data, mask = text.encode(), os.urandom(4)
    check(len(data) < 65536, "frames under 64 KiB only")
    length = bytes([0x80 | len(data)]) if len(data) < 126 else bytes([0x80 | 126]) + struct.pack(">H", len(data))
    return bytes([0x81]) + length + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(data))


def expect_refused(port, status, **kwargs):
    s, response = handshake(port, **kwargs)
    s.close()
    check(response.startswith(f"HTTP/1.1 {status}"), f"expected {status}, got: {response!r}")


# ---- the decoders ----

class Decoders:
    def __init__(self, channels):
        self.mcap = {cid: generate_dynamic(c["schemaName"], c["schema"])[c["schemaName"]] for cid, c in channels.items()}
        self.store = get_typestore(Stores.ROS2_HUMBLE)

    def both(self, channel, schema_name, payload):
        return self.mcap[channel](payload), self.store.deserialize_cdr(payload, schema_name)


def stamp_ns(t):
    return t.sec * 1_000_000_000 + t.nanosec


def check_message(topic, a, b, ns, camera_info):
    """Fields of one message decoded by mcap_ros2 (a) and rosbags (b); `ns` the messageData stamp."""
    if topic == "/tf":
        check(len(a.transforms) == 1 and len(b.transforms) == 1, "/tf: one transform")
        ta, tb = a.transforms[0], b.transforms[0]
        check(ta.header.frame_id == tb.header.frame_id == WORLD, "/tf parent frame")
        check(ta.child_frame_id == tb.child_frame_id == CAMERA, "/tf child frame")
        check(stamp_ns(ta.header.stamp) == stamp_ns(tb.header.stamp) == ns, "/tf stamp = messageData stamp")
        q = ta.transform.rotation
        check(abs(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2 - 1) < 1e-6, "/tf rotation is a unit quaternion")
        check(ta.transform.translation.x == tb.transform.translation.x, "/tf: the decoders agree")
    elif topic == "/camera/pose":
        check(a.header.frame_id == b.header.frame_id == WORLD, "/camera/pose frame")
        check(stamp_ns(a.header.stamp) == ns, "/camera/pose stamp")
        check(a.pose.position.z == b.pose.position.z, "/camera/pose: the decoders agree")
    elif topic == "/trajectory":
        check(len(a.poses) == len(b.poses) >= 1, "/trajectory has poses")
        check(a.header.frame_id == WORLD, "/trajectory frame")
        check(stamp_ns(a.poses[-1].header.stamp) <= ns, "/trajectory ends at or before its stamp")
    elif topic == "/camera/camera_info":
        check((a.width, a.height) == (b.width, b.height) == (WIDTH, HEIGHT), f"camera_info size {a.width}x{a.height}")
        check(a.header.frame_id == CAMERA and len(a.k) == 9 and a.k[0] > 0 and a.k[8] == 1, "camera_info K")
        camera_info.append(a)
    elif topic == "/camera/image/compressed":
        check("jpeg" in a.format and a.format == b.format, f"compressed image format {a.format!r}")
        check(bytes(a.data[:2]) == b"\xff\xd8" and bytes(b.data[:2]) == b"\xff\xd8", "the image is a JPEG")
    elif topic in ("/camera/depth", "/camera/confidence"):
        check(a.encoding == b.encoding == "32FC1", f"{topic} encoding {a.encoding}")
        check((a.width, a.height) == (WIDTH, HEIGHT) and a.step == 4 * WIDTH, f"{topic} size")
        check(len(a.data) == len(b.data) == a.step * a.height, f"{topic} data size")
        values = struct.unpack("<%df" % (WIDTH * HEIGHT), bytes(a.data))
        check(all(v == v and v >= 0 for v in values), f"{topic}: finite, >= 0")
        check(any(v > 0 for v in values), f"{topic}: not all zero")
    elif topic == "/points":
        check([f.name for f in a.fields] == [f.name for f in b.fields] == ["x", "y", "z", "rgb"], "/points fields")
        check(a.header.frame_id == WORLD and a.point_step == 16, "/points frame and step")
        check(a.width * a.height > 0 and len(a.data) == a.width * a.height * a.point_step, "/points data size")


async def subscribe_case(args, run, jpegs_unused):
    url = run.feed_url()
    port = int(url.rsplit(":", 1)[1])
    # Refused: another host name (DNS rebinding), no subprotocol, not a WebSocket request.
    expect_refused(port, 403, host_header="evil.example:%d" % port)
    expect_refused(port, 400, host_header="127.0.0.1:%d" % port, subprotocol=False)
    expect_refused(port, 400, host_header="127.0.0.1:%d" % port, upgrade=False)
    async with websockets.connect(url, subprotocols=[SUBPROTOCOL], max_size=None) as ws:
        check(ws.subprotocol == SUBPROTOCOL, f"subprotocol {ws.subprotocol}")
        info = json.loads(await ws.recv())
        check(info["op"] == "serverInfo" and "name" in info and info["capabilities"] == [], f"serverInfo {info}")
        advertise = json.loads(await ws.recv())
        check(advertise["op"] == "advertise", f"advertise {advertise}")
        channels = {c["id"]: c for c in advertise["channels"]}
        check({c["topic"]: c["schemaName"] for c in channels.values()} == TOPICS, f"channels {channels}")
        for c in channels.values():
            check(c["encoding"] == "cdr" and c["schemaEncoding"] == "ros2msg", f"channel encodings {c}")
        decoders = Decoders(channels)
        by_topic = {c["topic"]: cid for cid, c in channels.items()}
        subscription = {cid: 100 + cid for cid in channels}  # our ids, not the channels'
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": sid, "channelId": cid} for cid, sid in subscription.items()]}))
        # A bad request is answered with a status message, and the feed goes on.
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": 1, "channelId": 999}]}))
        channel_of = {sid: cid for cid, sid in subscription.items()}
        counts, camera_info, statuses, frame_stamps = {}, [], [], []
        points_after_unsubscribe, tf_after_unsubscribe, unsubscribed = 0, 0, False
        deadline = time.time() + 240
        while tf_after_unsubscribe < 6:
            check(time.time() < deadline, f"too few messages in time: {counts}\n" + run.err())
            data = await asyncio.wait_for(ws.recv(), 60)
            if isinstance(data, str):
                statuses.append(json.loads(data))
                continue
            op, sid, ns = struct.unpack_from("<BIQ", data)
            check(op == 1 and sid in channel_of, f"messageData header {op} {sid}")
            cid = channel_of[sid]
            topic = channels[cid]["topic"]
            a, b = decoders.both(cid, channels[cid]["schemaName"], data[13:])
            check_message(topic, a, b, ns, camera_info)
            counts[topic] = counts.get(topic, 0) + 1
            if topic == "/tf":
                frame_stamps.append(ns)
                if unsubscribed:
                    tf_after_unsubscribe += 1
                    if tf_after_unsubscribe == 3:  # the frames in flight are through
                        points_after_unsubscribe = 0
            if topic == "/points" and unsubscribed:
                points_after_unsubscribe += 1
            if counts.get("/tf") == 5 and not unsubscribed:
                await ws.send(json.dumps({"op": "unsubscribe", "subscriptionIds": [subscription[by_topic["/points"]]]}))
                unsubscribed = True
        check(points_after_unsubscribe == 0, f"/points after unsubscribing: {points_after_unsubscribe}")
        check(any(s["op"] == "status" and s["level"] >= 1 and "999" in s["message"] for s in statuses),
              f"a status for the unknown channel: {statuses}")
        check(frame_stamps == sorted(frame_stamps) and len(set(frame_stamps)) == len(frame_stamps),
              "one /tf per frame, stamps increasing")
        # Live source: capture stamps (Unix time).
        check(abs(frame_stamps[-1] / 1e9 - time.time()) < 120, "stamps are capture times")
        for t in ("/camera/pose", "/camera/camera_info", "/camera/image/compressed", "/camera/depth",
                  "/camera/confidence"):
            check(counts.get(t, 0) >= 5, f"{t}: {counts}")
        # /trajectory goes out at most once a second of stamp time (and with the first frame),
        # so how many arrived depends on how fast the frames were made.
        span_s = (frame_stamps[-1] - frame_stamps[0]) / 1e9
        check(1 <= counts.get("/trajectory", 0) <= span_s + 2, f"/trajectory over {span_s:.1f} s: {counts}")
        # Ctrl-C: the run stops cleanly and closes the client ("going away").
        run.proc.send_signal(signal.SIGINT)
        try:
            while True:
                await asyncio.wait_for(ws.recv(), 60)
        except websockets.ConnectionClosed as closed:
            check(closed.rcvd is not None and closed.rcvd.code == 1001, f"close frame {closed.rcvd}")
    check(run.wait() == 130, "exit code after SIGINT:\n" + run.err())
    run.check_clean()
    summary = run.summary()
    check(summary["interrupted"] is True, "summary: interrupted")
    feed = summary["foxglove"]
    check(feed["clients"] == 1 and feed["messages_sent"] >= sum(counts.values()), f"summary foxglove {feed}")
    check(feed["messages_dropped"] == 0, f"a reading client loses nothing: {feed}")
    print("subscribe: %d messages, %s" % (sum(counts.values()), counts))


async def slow_case(args, mjpeg):
    frames = "36"
    base = Run(args, "slow_baseline", mjpeg.url, ["--max-frames", frames, "--foxglove", "0"])
    base.feed_url()
    check(base.wait() == 0, base.err())
    base.check_clean()
    # The stalled client: a tiny receive buffer, subscribed to everything, never reads.
    slow = Run(args, "slow_client", mjpeg.url, ["--max-frames", frames, "--foxglove", "0"])
    port = int(slow.feed_url().rsplit(":", 1)[1])
    s, response = handshake(port, "127.0.0.1:%d" % port, rcvbuf=4096)
    check(response.startswith("HTTP/1.1 101"), response)
    subscribe = {"op": "subscribe", "subscriptions": [{"id": i, "channelId": i} for i in range(1, 9)]}
    s.sendall(masked_text_frame(json.dumps(subscribe, separators=(",", ":"))))
    check(slow.wait() == 0, slow.err())
    s.close()
    slow.check_clean()
    a, b = base.summary(), slow.summary()
    la, lb = a["latency_ms"], b["latency_ms"]
    print("latency p50/p95 ms without a client %.0f/%.0f, with a stalled one %.0f/%.0f; fps %.2f, %.2f" %
          (la["p50_ms"], la["p95_ms"], lb["p50_ms"], lb["p95_ms"], a["timings"]["fps"], b["timings"]["fps"]))
    print("feed with the stalled client:", b["foxglove"])
    check(b["foxglove"]["messages_dropped"] > 0, f"drops counted: {b['foxglove']}")
    check(a["foxglove"]["messages_dropped"] == 0, f"no client, no drops: {a['foxglove']}")
    check(re.search(r"foxglove feed: \d+ messages sent to 1 clients, [1-9]\d* dropped", slow.err()),
          "the final line counts the drops:\n" + slow.err())
    check(re.search(r"longstream run: \d+ frames.* FPS, .*, foxglove feed: [1-9]\d* dropped", slow.err()),
          "the progress line counts the drops:\n" + slow.err())
    check(b["frames"] == a["frames"] == int(frames), "every frame processed")
    # Never slowed. A send that waited on this client would stop the run for good once the
    # buffers are full (it would never finish); the bounds are loose only for the noise of
    # a shared, loaded machine between the two runs.
    check(lb["p50_ms"] <= 2.5 * la["p50_ms"] + 200, "a stalled client slowed the frames")
    check(b["timings"]["fps"] >= 0.4 * a["timings"]["fps"], "a stalled client slowed the run")


def options_case(args, folder):
    taken = socket.socket()
    taken.bind(("127.0.0.1", 0))
    taken.listen(1)
    port = taken.getsockname()[1]
    run = Run(args, "port_in_use", str(folder), ["--quiet", "--foxglove", str(port)])
    rc = run.wait()
    lines = run.err().strip().splitlines()
    check(rc == 1 and len(lines) == 1 and f"127.0.0.1:{port}" in lines[0], f"port in use: rc {rc}, {lines}")
    taken.close()
    for extra, why in ((["--foxglove", "70000"], "port"), (["--foxglove-host", "127.0.0.1"], "needs --foxglove"),
                       (["--fps", "10"], "needs --mcap FILE or --foxglove")):
        run = Run(args, "bad_option", str(folder), ["--quiet"] + extra)
        rc = run.wait()
        check(rc == 2 and why in run.err(), f"{extra}: rc {rc}, {run.err()}")
    print("options: port in use ->", lines[0])


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--case", required=True, choices=["subscribe", "slow", "options"])
    p.add_argument("--longstream", required=True)
    p.add_argument("--model", required=True)
    p.add_argument("--work", required=True)
    args = p.parse_args()
    folder, jpegs = make_jpegs(Path(args.work) / args.case)
    args.work = str(Path(args.work) / args.case)
    if args.case == "options":
        return options_case(args, folder)
    mjpeg = MjpegServer(jpegs, fps=30)
    run = None
    try:
        if args.case == "subscribe":
            run = Run(args, "subscribe", mjpeg.url, ["--quiet", "--foxglove", "0", "--frame-id-world", WORLD,
                                                     "--frame-id-camera", CAMERA])
            asyncio.run(subscribe_case(args, run, jpegs))
        else:
            asyncio.run(slow_case(args, mjpeg))
    finally:
        if run and run.proc.poll() is None:
            run.proc.kill()
        mjpeg.stop()


if __name__ == "__main__":
    try:
        main()
    except AssertionError as e:
        print("FAILED:", e, file=sys.stderr)
        sys.exit(1)
