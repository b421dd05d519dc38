#!/usr/bin/env python3
"""ctest Install.ExampleAgainstInstalledPackage (label install).

Installs the build tree into a temporary prefix, builds examples/ (copied out of the source
tree) against that prefix alone with find_package, runs it on a few generated frames and
checks its poses against the installed `longstream run` on the same frames: bit for bit,
the same computation. Then compiles the README's C++ example, taken from README.md as
written, with `pkg-config --cflags --libs longstream-vk` and runs it. Every run has the
validation layer on; a validation message fails the test.
"""
import argparse
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import time
import zlib

FRAMES, WIDTH, HEIGHT, SIZE = 4, 160, 120, 112  # 160x120 -> 112x84 model input
SESSION = ["--mode", "streaming", "--keyframe-stride", "2", "--refresh", "3", "--size", str(SIZE)]


def fail(message):
    print("install test: " + message, file=sys.stderr)
    sys.exit(1)


def run(cmd, env=None, cwd=None):
    started = time.monotonic()
    p = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    print("$ %s  (%.1f s)" % (" ".join(cmd), time.monotonic() - started))
    if p.returncode != 0:
        fail("%s exited %d\n%s%s" % (cmd[0], p.returncode, p.stdout[-4000:], p.stderr[-4000:]))
    if "[vulkan validation]" in p.stderr:
        fail("the validation layer reported problems in %s:\n%s" % (cmd[0], p.stderr[-4000:]))
    return p.stdout


def frame_pixels(i):
    """A smooth moving pattern, RGB8 rows."""
    return bytes(((x * 3 + y * 2 + i * 17) % 256 if c == 0 else (x + y * 5 + i * 29) % 256 if c == 1 else (x * y + i * 7) % 256)
                 for y in range(HEIGHT) for x in range(WIDTH) for c in range(3))


def write_png(path, rgb):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    rows = b"".join(b"\0" + rgb[y * WIDTH * 3:(y + 1) * WIDTH * 3] for y in range(HEIGHT))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", WIDTH, HEIGHT, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def write_ppm(path, rgb):
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (WIDTH, HEIGHT) + rgb)


def readme_cpp_example(readme):
    """The first ```cpp block of README.md, as written."""
    blocks = re.findall(r"```cpp\n(.*?)```", open(readme).read(), re.S)
    if not blocks:
        fail("README.md has no ```cpp block")
    return blocks[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--cxx", required=True)
    a = ap.parse_args()
    shutil.rmtree(a.work, ignore_errors=True)
    prefix = os.path.join(a.work, "prefix")
    os.makedirs(a.work)
    env = dict(os.environ, LONGSTREAM_VALIDATION="1")

    run(["cmake", "--install", a.build, "--prefix", prefix])
    for rel in ["include/longstream/longstream.hpp", "lib/cmake/longstream_vk/longstream_vkConfig.cmake",
                "lib/cmake/longstream_vk/longstream_vkConfigVersion.cmake",
                "lib/cmake/longstream_vk/longstream_vkTargets.cmake", "lib/pkgconfig/longstream-vk.pc",
                "bin/longstream", "lib/liblongstream_vk.so"]:
        if not os.path.exists(os.path.join(prefix, rel)):
            fail("not installed: " + rel)
    soname = subprocess.run(["objdump", "-p", os.path.join(prefix, "lib/liblongstream_vk.so")],
                            stdout=subprocess.PIPE, text=True).stdout
    if not re.search(r"SONAME\s+liblongstream_vk\.so\.\d+\.\d+", soname):
        fail("no versioned SONAME:\n" + soname)

    # The example, out of the source tree, against the prefix only.
    example_src = os.path.join(a.work, "examples")
    shutil.copytree(os.path.join(a.source, "examples"), example_src)
    example_build = os.path.join(a.work, "examples-build")
    run(["cmake", "-S", example_src, "-B", example_build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
         "-DCMAKE_CXX_COMPILER=" + a.cxx, "-DCMAKE_PREFIX_PATH=" + os.path.abspath(prefix),
         "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF", "-DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF"])
    run(["cmake", "--build", example_build])

    # A library error crosses the library boundary as longstream::Error: one line, exit 1.
    missing = os.path.join(a.work, "missing.safetensors")
    p = subprocess.run([os.path.join(example_build, "poses_from_images"), "--model", missing, "x.ppm"], env=env,
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    expected = "poses_from_images: model: %s: cannot open: No such file or directory\n" % missing
    if p.returncode != 1 or p.stderr != expected:
        fail("a missing model file: exit %d, stderr %r, expected exit 1 and %r" % (p.returncode, p.stderr, expected))

    pngs, ppms = os.path.join(a.work, "png"), []
    os.makedirs(pngs)
    for i in range(FRAMES):
        rgb = frame_pixels(i)
        write_png(os.path.join(pngs, "frame_%02d.png" % i), rgb)
        ppms.append(os.path.join(a.work, "frame_%02d.ppm" % i))
        write_ppm(ppms[-1], rgb)

    out = run([os.path.join(example_build, "poses_from_images"), "--random-weights", "tiny"] + SESSION + ppms, env=env)
    example = [json.loads(line) for line in out.splitlines()]
    results = os.path.join(a.work, "cli_results.jsonl")
    run([os.path.join(prefix, "bin/longstream"), "run", "--random-weights", "--config", "tiny", "--input", pngs,
         "--output", os.path.join(a.work, "cli_out"), "--results", results, "--frame-files", "no", "--no-videos",
         "--poses-only", "--quiet"] + SESSION, env=env)
    cli = [json.loads(line) for line in open(results)]
    if len(example) != FRAMES or len(cli) != FRAMES:
        fail("frames: example %d, CLI %d, expected %d" % (len(example), len(cli), FRAMES))
    for e, c in zip(example, cli):
        k = c["intrinsics"]
        if e["frame"] != c["frame"] or e["keyframe"] != c["keyframe"]:
            fail("frame %d: index or keyframe differ: %s vs %s" % (c["frame"], e, c))
        if e["c2w"] != c["c2w"]:
            fail("frame %d: c2w differs\nexample %s\nCLI     %s" % (c["frame"], e["c2w"], c["c2w"]))
        if [k[n] for n in ("fx", "fy", "cx", "cy")] != e["intrinsics"]:
            fail("frame %d: intrinsics differ: %s vs %s" % (c["frame"], e["intrinsics"], k))
        if k["width"] != SIZE or k["height"] != 84:
            fail("frame %d: model input %dx%d, expected %dx84" % (c["frame"], k["width"], k["height"], SIZE))
    if all(e["c2w"] == example[0]["c2w"] for e in example[1:]):
        fail("every frame has the same pose: nothing was compared")
    print("example and CLI poses equal bit for bit on %d frames" % FRAMES)

    # The README's C++ example through pkg-config.
    readme_src = os.path.join(a.work, "readme_example.cpp")
    open(readme_src, "w").write(readme_cpp_example(os.path.join(a.source, "README.md")))
    pc_env = dict(env, PKG_CONFIG_PATH=os.path.join(prefix, "lib/pkgconfig"))
    flags = run(["pkg-config", "--cflags", "--libs", "longstream-vk"], env=pc_env).split()
    if not any(f.startswith("-I") and f.endswith("/include") for f in flags):
        fail("pkg-config --cflags names no include folder: %s" % flags)
    exe = os.path.join(a.work, "readme_example")
    run([a.cxx, "-std=c++20", "-O1", readme_src, "-o", exe] + flags, env=pc_env)
    out = run([exe], env=dict(env, LD_LIBRARY_PATH=os.path.join(prefix, "lib")))
    if not re.search(r"^frame 0: camera at \S+ \S+ \S+$", out, re.M):
        fail("the README example printed:\n" + out)
    print("README C++ example: " + out.strip())


if __name__ == "__main__":
    main()
