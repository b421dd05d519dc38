"""`cmake --install` (into a temporary DESTDIR, never the system): the module lands in the
configured site-packages folder and, imported from there, loads the installed
liblongstream_vk.so through its RPATH."""
import os
import subprocess
import sys
from pathlib import Path

from conftest import _env_path

PROBE = """
import longstream
print(longstream.__file__)
print(len(longstream.list_devices()) > 0)
print([line.split()[-1] for line in open('/proc/self/maps') if 'liblongstream_vk.so' in line][0])
"""


def test_installed_module_finds_the_installed_library(tmp_path):
    build, cmake = _env_path("LONGSTREAM_BUILD_DIR"), os.environ["CMAKE_COMMAND"]
    site = Path(os.environ["LONGSTREAM_PYTHON_INSTALL_DIR"])
    r = subprocess.run([cmake, "--install", str(build)], env=dict(os.environ, DESTDIR=str(tmp_path)),
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    cache = dict(line.split(":", 1)[0:1] + line.split("=", 1)[1:] for line in
                 (build / "CMakeCache.txt").read_text().splitlines() if "=" in line and not line.startswith(("#", "//")))
    prefix = Path(cache["CMAKE_INSTALL_PREFIX"])
    installed_site = tmp_path / (prefix / site).relative_to("/")
    modules = list(installed_site.glob("longstream.cpython-*.so"))
    assert len(modules) == 1, list(tmp_path.rglob("longstream*"))
    env = {k: v for k, v in os.environ.items() if k not in ("LD_LIBRARY_PATH", "PYTHONPATH")}
    env["PYTHONPATH"] = str(installed_site)
    if site.is_absolute():  # the RPATH is then the configured prefix's, outside DESTDIR
        env["LD_LIBRARY_PATH"] = str(tmp_path / (prefix / cache["CMAKE_INSTALL_LIBDIR"]).relative_to("/"))
    probe = subprocess.run([sys.executable, "-c", PROBE], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert probe.returncode == 0, probe.stderr
    module_file, has_devices, library = probe.stdout.split("\n")[:3]
    assert Path(module_file) == modules[0]
    assert has_devices == "True"
    assert Path(library).is_relative_to(tmp_path), library
