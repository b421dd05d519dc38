"""A long loop does not grow memory: results (and the arrays that own the C++ vectors) are
freed with their last reference. Two measures: the process's RSS (/proc/self/statm), whose
one-off steps (allocator arenas of the driver and the validation layer: up to 2 MiB seen)
set its bound, and Python's allocated blocks (sys.getallocatedblocks), which count every
leaked FrameResult, array or capsule exactly."""
import os
import sys

import longstream

PAGE = os.sysconf("SC_PAGE_SIZE")
RSS_BOUND = 4 * 2**20
BLOCKS_BOUND = 100  # a leaked FrameResult holds at least 4 blocks


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * PAGE


def measure(session, images, warm_up, pushes, check):
    for i in range(warm_up):  # caches full, allocator pools grown
        session.push(images[i % len(images)])
    rss, blocks = rss_bytes(), sys.getallocatedblocks()
    for i in range(pushes):
        (r,) = session.push(images[i % len(images)])
        check(r, warm_up + i)
        del r
    return rss_bytes() - rss, sys.getallocatedblocks() - blocks


def test_240_poses_only_pushes(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))
    session = longstream.Session(tiny, dense_outputs=False, long_side=70)

    def check(r, index):
        assert r.index == index and r.depth is None

    rss, blocks = measure(session, images, 40, 200, check)
    print(f"over 200 poses-only pushes: RSS {rss / 2**10:+.0f} KiB, {blocks:+d} Python blocks")
    assert rss < RSS_BOUND and blocks < BLOCKS_BOUND, (rss, blocks)


def test_dense_results_are_freed(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))
    session = longstream.Session(tiny, long_side=70)

    def check(r, index):  # ~110 KiB of arrays per frame: leaked, 6.5 MiB over the loop
        assert r.index == index and r.depth.shape == (56, 70)
        assert longstream.depth_points(r).shape == (56, 70, 3)

    rss, blocks = measure(session, images, 10, 60, check)
    print(f"over 60 dense pushes: RSS {rss / 2**10:+.0f} KiB, {blocks:+d} Python blocks")
    assert rss < RSS_BOUND and blocks < BLOCKS_BOUND, (rss, blocks)
