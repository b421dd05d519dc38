#!/usr/bin/env bash
# The independent readers the robotics tests check our files and feed with, from PyPI, in a
# virtual environment of the build tree (never system-wide): mcap + mcap-ros2-support (the
# MCAP reference library), rosbags (a separate rosbag2 / ROS 2 type-system implementation)
# and websockets (a Foxglove WebSocket client). Kept between runs; rebuilt when this list changes.
# Usage: make_readers_venv.sh VENV_DIR
set -euo pipefail
venv="$1"
wanted="mcap mcap-ros2-support rosbags websockets"
if [ -x "$venv/bin/python" ] && [ "$(cat "$venv/.wanted" 2>/dev/null)" = "$wanted" ]; then
  exit 0
fi
rm -rf "$venv"
/usr/bin/python3 -m venv "$venv"
"$venv/bin/pip" install -q --disable-pip-version-check $wanted
echo "$wanted" > "$venv/.wanted"
