"""Shared fixtures of the longstream module's tests (run by ctest `Python.Pytest`, which sets
PYTHONPATH to the built module, LONGSTREAM_VALIDATION=1, LONGSTREAM_GOLDEN_DIR and
LONGSTREAM_CLI)."""
import os
import sys
import subprocess
from pathlib import Path

import pytest

import longstream


def _env_path(name):
    value = os.environ.get(name)
    if not value:
        pytest.fail(f"{name} is not set (run these tests through ctest -R Python.Pytest)")
    return Path(value)


@pytest.fixture(scope="session")
def golden_weights():
    path = _env_path("LONGSTREAM_GOLDEN_DIR") / "tiny_weights.safetensors"
    assert path.is_file(), f"missing golden file {path}"
    return path


@pytest.fixture(scope="session")
def cli():
    path = _env_path("LONGSTREAM_CLI")
    assert path.is_file(), f"missing {path}"
    return path


@pytest.fixture(scope="session")
def source_dir():
    return _env_path("LONGSTREAM_SOURCE_DIR")


def run_cli(cli, *args, cwd=None):
    """`longstream ARGS` as a user runs it; fails the test with its stderr on a non-zero exit."""
    r = subprocess.run([str(cli), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, f"longstream {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}"
    assert "[vulkan validation]" not in r.stderr, r.stderr
    return r


@pytest.fixture(scope="session")
def device():
    return longstream.Device()


@pytest.fixture(scope="session")
def tiny(device, golden_weights):
    """The tiny golden model (70x56 frames are its native input size in these tests)."""
    return longstream.Model(device, golden_weights)


@pytest.fixture(scope="session")
def frames_dir(cli, tmp_path_factory):
    """Six synthetic 140x112 PNG frames: long_side=70 resamples them to 70x56."""
    d = tmp_path_factory.mktemp("frames") / "images"
    run_cli(cli, "example", "--output", d, "--frames", 6, "--width", 140, "--height", 112)
    return d


@pytest.fixture(autouse=True)
def no_validation_messages(capfd):
    """Every test: the validation layer (LONGSTREAM_VALIDATION=1) reported nothing."""
    yield
    out, err = capfd.readouterr()
    print(out, end="")
    print(err, end="", file=sys.stderr)  # for ctest's FAIL_REGULAR_EXPRESSION too
    assert "[vulkan validation]" not in err, err
