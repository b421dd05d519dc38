"""NumPy in and out: strided inputs read in place, other layouts copied once, results as
arrays that own the C++ vectors, push_tensor equal to push on the same model input."""
import numpy as np

import longstream


def poses(results):
    return [(r.index, r.world_to_camera.tobytes(), r.intrinsics.tobytes()) for r in results]


def run(tiny, images, tensors=False, **options):
    session = longstream.Session(tiny, long_side=70, keyframe_stride=2, refresh=3, **options)
    results = []
    for image in images:
        results += session.push_tensor(image) if tensors else session.push(image)
    return results + session.finish()


def test_result_arrays(tiny, frames_dir):
    (r,) = run(tiny, list(longstream.frames(frames_dir, 70))[:1])
    assert (r.index, r.is_keyframe, r.reference, r.height, r.width) == (0, True, 0, 56, 70)
    for name, shape, dtype in [("camera_to_world", (4, 4), np.float64), ("world_to_camera", (4, 4), np.float64),
                               ("intrinsics", (3, 3), np.float64), ("depth", (56, 70), np.float32),
                               ("depth_confidence", (56, 70), np.float32), ("points", (56, 70, 3), np.float32),
                               ("points_confidence", (56, 70), np.float32), ("rgb", (56, 70, 3), np.uint8)]:
        a = getattr(r, name)
        assert a.shape == shape and a.dtype == dtype, name
    # The dense arrays are the C++ vectors themselves (moved into a capsule), not copies.
    for name in ["depth", "depth_confidence", "points", "points_confidence", "rgb"]:
        a = getattr(r, name)
        assert type(a.base).__name__ == "PyCapsule" and not a.flags.owndata, name
        assert a.flags.c_contiguous and a.flags.writeable, name
    np.testing.assert_allclose(r.camera_to_world @ r.world_to_camera, np.eye(4), atol=1e-6)
    assert np.isfinite(r.depth).all() and (r.depth > 0).all()
    assert "FrameResult(index=0, is_keyframe=True" in repr(r)
    points = longstream.depth_points(r)
    assert points.shape == (56, 70, 3) and points.dtype == np.float32
    # Pixel (u, v) at depth d: camera point d * K^-1 (u, v, 1), then camera_to_world.
    v, u = np.mgrid[0:56, 0:70]
    k = r.intrinsics
    camera = np.stack([(u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], np.ones(u.shape)], -1) * r.depth[..., None]
    world = camera @ r.camera_to_world[:3, :3].T + r.camera_to_world[:3, 3]
    np.testing.assert_allclose(points, world, rtol=1e-4, atol=1e-5 * np.abs(world).max())


def test_strided_and_copied_inputs_give_the_same_results(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))[:3]
    reference = poses(run(tiny, images, dense_outputs=False))
    # Rows 300 bytes apart: a column window of a wider image, read in place.
    wide = [np.zeros((56, 100, 3), np.uint8) for _ in images]
    for w, image in zip(wide, images):
        w[:, 10:80] = image
    views = [w[:, 10:80] for w in wide]
    assert not views[0].flags.c_contiguous and views[0].strides == (300, 3, 1)
    assert poses(run(tiny, views, dense_outputs=False)) == reference
    # Pixels not packed (a channel flip of BGR data, every other column): copied once.
    bgr = [np.ascontiguousarray(image[:, :, ::-1]) for image in images]
    assert poses(run(tiny, [b[:, :, ::-1] for b in bgr], dense_outputs=False)) == reference
    doubled = [np.repeat(image, 2, axis=1) for image in images]
    assert poses(run(tiny, [d[:, ::2] for d in doubled], dense_outputs=False)) == reference
    # A read-only array is fine too.
    for image in images:
        image.flags.writeable = False
    assert poses(run(tiny, images, dense_outputs=False)) == reference


def test_push_tensor_equals_push(tiny, frames_dir):
    images = list(longstream.frames(frames_dir, 70))[:3]
    by_rgb = run(tiny, images)
    # The official loader's float conversion, in float32 and in this order.
    x = np.float32
    tensors = [((image.transpose(2, 0, 1).astype(x) / x(255) - x(0.5)) / x(0.5) + x(1)) / x(2) for image in images]
    by_tensor = run(tiny, tensors, tensors=True)
    assert poses(by_tensor) == poses(by_rgb)
    for a, b in zip(by_tensor, by_rgb):
        np.testing.assert_array_equal(a.depth, b.depth)
        assert a.rgb is None and b.rgb.shape == (56, 70, 3)


def test_frames_are_the_preprocessed_model_inputs(frames_dir):
    it = longstream.frames(frames_dir, 70)
    assert "image folder" in it.description and "(6 frames)" in it.description
    images = list(it)
    assert len(images) == 6
    assert all(i.shape == (56, 70, 3) and i.dtype == np.uint8 and i.flags.c_contiguous for i in images)
    assert type(images[0].base).__name__ == "PyCapsule"
    assert len(list(longstream.frames(frames_dir, 70, stride=2))) == 3
    assert len(list(longstream.frames(frames_dir, 70, max_frames=4))) == 4
    # At the default long side: 140x112 -> 518x414 -> 518x406 (multiples of 14).
    assert next(iter(longstream.frames(str(frames_dir)))).shape == (406, 518, 3)


def test_devices_and_reprs(device, tiny):
    devices = longstream.list_devices()
    assert devices and all(isinstance(d, longstream.DeviceInfo) for d in devices)
    info = device.info
    assert info.name in [d.name for d in devices]
    assert info.type in ("discrete", "integrated", "virtual", "cpu", "other")
    assert "gemm=" in device.kernel_policy
    assert repr(device).startswith("Device(") and info.name in repr(device)
    assert "tiny_weights.safetensors" in tiny.description and tiny.device is device
    session = longstream.Session(tiny, long_side=70)
    assert session.model is tiny and repr(session) == "Session(frames_pushed=0, size=0x0)"
    assert longstream.__version__.count(".") == 2
