"""Prints where the module goes under an install prefix (argv[1]), relative to it: the
interpreter's own site folder under that prefix where it has one (Debian, prefix /usr/local:
lib/python3.11/dist-packages, on sys.path; the shortest one if several, so that prefix /usr
gets lib/python3/dist-packages rather than local/...), else the standard
lib/python3.X/site-packages."""
import os
import site
import sys
import sysconfig

prefix = os.path.normpath(sys.argv[1])
under = [os.path.relpath(f, prefix) for f in site.getsitepackages() if os.path.normpath(f).startswith(prefix + os.sep)]
if under:
    print(min(under, key=lambda p: (p.count(os.sep), len(p))))
else:
    scheme = {"base": prefix, "platbase": prefix}
    print(os.path.relpath(sysconfig.get_path("platlib", "posix_prefix", vars=scheme), prefix))
