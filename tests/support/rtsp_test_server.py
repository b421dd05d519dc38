#!/usr/bin/python3
"""An RTSP server for the live-source tests: rtsp://127.0.0.1:PORT/x serves H.264 over RTP
from a videotestsrc (GStreamer's RTSP server, Debian gir1.2-gst-rtsp-server-1.0).

  rtsp_test_server.py [--port N] [--width W --height H --fps F]
  rtsp_test_server.py --check    # exit 0 when everything it needs is installed

--port 0 (the default) takes a free port. Prints "PORT <n>" on standard output once it
listens, and serves until SIGTERM or SIGINT.
"""
import argparse
import signal
import sys

ELEMENTS = ("videotestsrc", "videoconvert", "x264enc", "rtph264pay")
PACKAGES = "python3-gi gir1.2-gst-rtsp-server-1.0 gstreamer1.0-plugins-base, -good and -ugly"


def missing():
    """What is not installed, or None."""
    try:
        import gi

        gi.require_version("Gst", "1.0")
        gi.require_version("GstRtspServer", "1.0")
        from gi.repository import Gst, GstRtspServer  # noqa: F401
    except (ImportError, ValueError) as e:
        return f"{e} (Debian: {PACKAGES})"
    Gst.init(None)
    absent = [e for e in ELEMENTS if Gst.ElementFactory.find(e) is None]
    return f"GStreamer elements {', '.join(absent)} (Debian: {PACKAGES})" if absent else None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--check", action="store_true")
    parser.add_argument("--port", type=int, default=0)
    parser.add_argument("--width", type=int, default=112)
    parser.add_argument("--height", type=int, default=84)
    parser.add_argument("--fps", type=int, default=15)
    args = parser.parse_args()
    why = missing()
    if why or args.check:
        print(f"missing: {why}" if why else "ok", file=sys.stderr)
        return 1 if why else 0
    from gi.repository import GLib, Gst, GstRtspServer
    server = GstRtspServer.RTSPServer()
    server.set_address("127.0.0.1")
    server.set_service(str(args.port))
    factory = GstRtspServer.RTSPMediaFactory()
    # A keyframe every second and no B-frames: a client that joins (or rejoins) decodes
    # within a second.
    factory.set_launch(
        f"( videotestsrc is-live=true pattern=ball ! video/x-raw,width={args.width},height={args.height},"
        f"framerate={args.fps}/1 ! videoconvert ! x264enc tune=zerolatency speed-preset=ultrafast "
        f"key-int-max={args.fps} ! rtph264pay name=pay0 pt=96 config-interval=1 )")
    factory.set_shared(True)
    server.get_mount_points().add_factory("/x", factory)
    if server.attach(None) == 0:
        print(f"cannot listen on 127.0.0.1:{args.port}", file=sys.stderr)
        return 1
    loop = GLib.MainLoop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        GLib.unix_signal_add(GLib.PRIORITY_DEFAULT, sig, loop.quit)
    print(f"PORT {server.get_bound_port()}", flush=True)
    loop.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
