"""Bad inputs raise longstream exceptions with one clear message, never crash, and leave
the session usable where the API says so."""
import numpy as np
import pytest

import longstream


def frame(h=56, w=70, value=100):
    return np.full((h, w, 3), value, np.uint8)


def test_exception_classes():
    assert issubclass(longstream.Error, RuntimeError)
    assert issubclass(longstream.InvalidArgument, longstream.Error)
    assert issubclass(longstream.InvalidArgument, ValueError)
    assert issubclass(longstream.DeviceError, longstream.Error)
    assert not issubclass(longstream.DeviceError, ValueError)


@pytest.mark.parametrize("value, words", [
    (np.zeros((56, 70, 3), np.float32), ["uint8", "float32", "(56, 70, 3)"]),
    (np.zeros((56, 70, 4), np.uint8), ["(H, W, 3)", "(56, 70, 4)"]),
    (np.zeros((56, 70), np.uint8), ["(H, W, 3)", "(56, 70)"]),
    (np.zeros((0, 70, 3), np.uint8), ["image side of 0"]),
    ([[1, 2, 3]], ["numpy.ndarray", "got list"]),
])
def test_push_rejects_bad_arrays(tiny, value, words):
    session = longstream.Session(tiny)
    with pytest.raises(longstream.InvalidArgument) as e:
        session.push(value)
    for w in words:
        assert w in str(e.value)
    assert str(e.value).startswith("Session.push: rgb")
    assert session.frames_pushed == 0


@pytest.mark.parametrize("value, words", [
    (np.zeros((3, 56, 70), np.float64), ["float32", "float64"]),
    (np.zeros((56, 70, 3), np.float32), ["(3, H, W)", "(56, 70, 3)"]),
    (np.zeros((3, 50, 70), np.float32), ["multiples of 14"]),
    (np.full((3, 56, 70), 2, np.float32), ["outside [0, 1]"]),
    (np.full((3, 56, 70), np.nan, np.float32), ["outside [0, 1]"]),
])
def test_push_tensor_rejects_bad_arrays(tiny, value, words):
    session = longstream.Session(tiny)
    with pytest.raises(longstream.InvalidArgument) as e:
        session.push_tensor(value)
    for w in words:
        assert w in str(e.value)


@pytest.mark.parametrize("options, words", [
    (dict(mode="fast"), ["mode must be 'streaming' or 'batch', got 'fast'"]),
    (dict(attention="global"), ["attention must be 'causal' or 'window'"]),
    (dict(kv_cache="f8"), ["kv_cache must be 'f32' or 'f16', got 'f8'"]),
    (dict(refresh=1), ["--refresh"]),
    (dict(keyframe_stride=0), ["--keyframe-stride"]),
    (dict(long_side=10), ["long_side must be at least 14"]),
])
def test_bad_session_options(tiny, options, words):
    with pytest.raises(longstream.InvalidArgument) as e:
        longstream.Session(tiny, **options)
    for w in words:
        assert w in str(e.value)


def test_session_needs_a_model(device):
    with pytest.raises(longstream.InvalidArgument, match="model must be a longstream.Model, got longstream.Device"):
        longstream.Session(device)


def test_bad_models(device, tmp_path):
    missing = tmp_path / "missing.safetensors"
    with pytest.raises(longstream.InvalidArgument, match="missing.safetensors"):
        longstream.Model(device, missing)
    not_weights = tmp_path / "junk.safetensors"
    not_weights.write_bytes(b"not a safetensors file")
    with pytest.raises(longstream.InvalidArgument, match="junk.safetensors"):
        longstream.Model(device, str(not_weights))
    with pytest.raises(longstream.InvalidArgument, match="exactly one of path"):
        longstream.Model(device)
    with pytest.raises(longstream.InvalidArgument, match="exactly one of path"):
        longstream.Model(device, missing, random_config="tiny")
    with pytest.raises(longstream.InvalidArgument, match="huge"):
        longstream.Model(device, random_config="huge")
    with pytest.raises(longstream.InvalidArgument, match="weights must be 'f32' or 'f16', got 'f64'"):
        longstream.Model(device, random_config="tiny", weights="f64")
    with pytest.raises(longstream.InvalidArgument, match="path must be a str or os.PathLike path, got int"):
        longstream.Model(device, 3)
    with pytest.raises(longstream.InvalidArgument, match="device must be a longstream.Device, got str"):
        longstream.Model("cpu", random_config="tiny")


def test_bad_devices():
    with pytest.raises(longstream.DeviceError, match="no-such-gpu"):
        longstream.Device("no-such-gpu")
    with pytest.raises(longstream.InvalidArgument, match="fast"):
        longstream.Device(kernels="gemm=fast")
    with pytest.raises(longstream.InvalidArgument, match="device index must be >= 0"):
        longstream.Device(-1)
    with pytest.raises(longstream.InvalidArgument, match="int index or a str, got float"):
        longstream.Device(1.5)


def test_push_after_finish_and_finish_twice(tiny):
    session = longstream.Session(tiny, dense_outputs=False, long_side=70)
    assert len(session.push(frame())) == 1
    session.finish()
    with pytest.raises(longstream.Error, match="push after finish") as e:
        session.push(frame())
    assert not isinstance(e.value, longstream.InvalidArgument)
    with pytest.raises(longstream.Error, match="push after finish"):
        session.push_tensor(np.zeros((3, 56, 70), np.float32))
    with pytest.raises(longstream.Error, match="finish"):
        session.finish()


def test_a_frame_of_another_size_is_refused_and_the_session_goes_on(tiny):
    session = longstream.Session(tiny, dense_outputs=False, long_side=70)
    session.push(frame())
    with pytest.raises(longstream.InvalidArgument, match="70x70|70 x 70|after preprocessing"):
        session.push(frame(70, 70))
    assert [r.index for r in session.push(frame())] == [1]


def test_bad_frame_sources(cli, tmp_path, frames_dir):
    with pytest.raises(longstream.InvalidArgument, match="nowhere: no such file or folder"):
        longstream.frames(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(longstream.InvalidArgument, match="empty"):
        longstream.frames(tmp_path / "empty")
    with pytest.raises(longstream.InvalidArgument, match="long_side must be at least 14, got 5"):
        longstream.frames(frames_dir, 5)
    with pytest.raises(longstream.InvalidArgument, match="stride must be at least 1"):
        longstream.frames(frames_dir, stride=0)
    not_video = tmp_path / "clip.mp4"
    not_video.write_bytes(b"\0" * 100)
    with pytest.raises(longstream.InvalidArgument, match="clip.mp4"):
        list(longstream.frames(not_video))
    # A corrupt frame in the middle: the frames before it, then the error naming the file.
    broken = tmp_path / "broken"
    broken.mkdir()
    for name in ["frame_0000.png", "frame_0001.png", "frame_0002.png"]:
        (broken / name).write_bytes((frames_dir / name).read_bytes())
    (broken / "frame_0001.png").write_bytes(b"not a png")
    it = longstream.frames(broken, 70)
    assert next(it).shape == (56, 70, 3)
    with pytest.raises(longstream.InvalidArgument, match="frame_0001.png"):
        next(it)
