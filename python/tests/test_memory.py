"""A long loop does not grow memory: results (and the arrays that own the C++ vectors) are
freed with their last reference."""
import os

import longstream

PAGE = os.sysconf("SC_PAGE_SIZE")


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def test_240_poses_only_pushes(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))
    session = longstream.Session(tiny, dense_outputs=False, long_side=70)
    for i in range(40):  # warm up: caches full, allocator pools grown
        session.push(images[i % len(images)])
    before = rss_bytes()
    for i in range(200):
        (r,) = session.push(images[i % len(images)])
        assert r.index == 40 + i
    grown = rss_bytes() - before
    assert grown < 2 * 2**20, f"RSS grew {grown / 2**20:.2f} MiB over 200 pushes"


def test_dense_results_are_freed(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))
    session = longstream.Session(tiny, long_side=70)
    for i in range(10):
        session.push(images[i % len(images)])
    before = rss_bytes()
    for i in range(40):  # ~100 KiB of arrays per frame: a leak would show as ~4 MiB
        (r,) = session.push(images[i % len(images)])
        assert r.depth.shape == (56, 70)
        longstream.depth_points(r)
    grown = rss_bytes() - before
    assert grown < 2 * 2**20, f"RSS grew {grown / 2**20:.2f} MiB over 40 dense pushes"
