"""The module's results equal `longstream run`'s on the same inputs with the golden tiny
weights: the same frames (longstream.frames reads as --input does), the same computation,
so poses, intrinsics, depth and points are bit-equal."""
import numpy as np
import pytest

import longstream
from conftest import run_cli


def read_rows(path):
    """Rows of a pose file (comment lines skipped). The CLI prints shortest round-trip
    decimals (Python's repr), so the parsed doubles are exactly the values it wrote."""
    rows = [line.split() for line in path.read_text().splitlines() if line and not line.startswith("#")]
    return np.array(rows, dtype=np.float64)


def push_all(session, frames):
    results = []
    for rgb in frames:
        results += session.push(rgb)
    return results + session.finish()


def assert_poses_equal(out, results):
    abs_pose = read_rows(out / "poses" / "abs_pose.txt")  # i, R row-major, t
    assert len(abs_pose) == len(results)
    for row, r in zip(abs_pose, results):
        assert row[0] == r.index
        w2c = r.world_to_camera
        np.testing.assert_array_equal(row[1:10], w2c[:3, :3].ravel())
        np.testing.assert_array_equal(row[10:13], w2c[:3, 3])
        np.testing.assert_array_equal(r.world_to_camera[3], [0, 0, 0, 1])
    intri = read_rows(out / "poses" / "intri.txt")  # i, fx, fy, cx, cy
    for row, r in zip(intri, results):
        k = r.intrinsics
        np.testing.assert_array_equal(row[1:], [k[0, 0], k[1, 1], k[0, 2], k[1, 2]])
    kitti = read_rows(out / "poses" / "trajectory_kitti.txt")  # c2w [R | t] row-major
    for row, r in zip(kitti, results):
        np.testing.assert_array_equal(row, r.camera_to_world[:3].ravel())


@pytest.fixture(scope="module")
def streamed(cli, golden_weights, frames_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "stream"
    run_cli(cli, "run", "--model", golden_weights, "--input", frames_dir, "--output", out, "--mode", "streaming",
            "--keyframe-stride", 4, "--refresh", 3, "--size", 70, "--quiet")
    return out


def test_streaming_folder_equals_cli(tiny, frames_dir, streamed):
    session = longstream.Session(tiny, mode="streaming", keyframe_stride=4, refresh=3, long_side=70)
    results = push_all(session, longstream.frames(frames_dir, long_side=70))
    assert [r.index for r in results] == list(range(6))
    assert [r.is_keyframe for r in results] == [True, False, False, False, True, False]
    assert (session.width, session.height) == (70, 56)
    assert_poses_equal(streamed, results)
    for r in results:
        np.testing.assert_array_equal(np.load(streamed / "depth" / "dpt" / f"frame_{r.index:06d}.npy"), r.depth)
        np.testing.assert_array_equal(np.load(streamed / "depth" / "dpt_conf" / f"frame_{r.index:06d}.npy"),
                                      r.depth_confidence)
    # The merged clouds hold every point in frame order (under the 2,000,000-point budget).
    head = np.concatenate([r.points.reshape(-1, 3) for r in results])
    np.testing.assert_array_equal(np.load(streamed / "points" / "point_head_full.npy"), head)
    unproj = np.concatenate([longstream.depth_points(r).reshape(-1, 3) for r in results])
    np.testing.assert_array_equal(np.load(streamed / "points" / "dpt_unproj_full.npy"), unproj)


def test_batch_on_a_video_equals_cli(cli, tiny, golden_weights, streamed, tmp_path):
    # The CLI's own H.264 preview of the streamed frames is the video input.
    video = streamed / "images" / "rgb.mp4"
    assert video.is_file()
    out = tmp_path / "batch"
    run_cli(cli, "run", "--model", golden_weights, "--input", video, "--output", out, "--mode", "batch",
            "--window", 4, "--keyframe-stride", 2, "--refresh", 3, "--size", 70, "--poses-only", "--quiet")
    frames = list(longstream.frames(video, long_side=70))
    assert len(frames) == 6 and frames[0].shape == (56, 70, 3) and frames[0].dtype == np.uint8
    session = longstream.Session(tiny, mode="batch", window=4, keyframe_stride=2, refresh=3, long_side=70,
                                 dense_outputs=False)
    results = push_all(session, frames)
    assert [r.index for r in results] == list(range(6))
    assert all(r.depth is None and r.points is None and r.rgb is None for r in results)
    assert_poses_equal(out, results)
