"""The GIL is released while the device works: other Python threads run during a push, and
pushes into two sessions of one device from two threads are serialised, not corrupted."""
import threading
import time

import numpy as np

import longstream


def test_another_thread_runs_while_a_push_works(tiny, frames_dir):
    image = next(iter(longstream.frames(frames_dir, 140)))  # 140x112: a push takes ~0.1 s
    session = longstream.Session(tiny, dense_outputs=False, long_side=140)
    session.push(image)  # the session starts (pipelines, caches) outside the measurement
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        time.sleep(0.02)
        begin = time.perf_counter()
        session.push(image)
        end = time.perf_counter()
    finally:
        stop.set()
        counter.join()
    # With the GIL held for the whole push no tick could fall inside it (but at its edges).
    inside = [t for t in ticks if begin + 0.2 * (end - begin) < t < end - 0.2 * (end - begin)]
    assert end - begin > 0.02, f"push took only {end - begin:.3f} s: too short to tell"
    assert len(inside) >= 3, f"{len(inside)} ticks during a {end - begin:.3f} s push"


def test_two_threads_pushing_into_one_device(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))

    def run():
        session = longstream.Session(tiny, dense_outputs=False, long_side=70, keyframe_stride=2, refresh=3)
        out = []
        for image in images:
            out += session.push(image)
        return [r.world_to_camera.tobytes() for r in out + session.finish()]

    reference = run()
    results = [None, None]

    def worker(i):
        results[i] = run()

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [reference, reference]
