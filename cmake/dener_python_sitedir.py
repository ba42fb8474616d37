"""Prints where a pure-Python package goes under an install prefix, relative to that prefix, for
the interpreter running this script: bindings/python/CMakeLists.txt runs it at configure time
(with -E -s, so PYTHONPATH and the user site do not count) to choose DENER_INSTALL_PYTHONDIR's
default, and tests/python/test_sitedir.py checks it.

    python3 -E -s cmake/dener_python_sitedir.py /usr/local     # Debian: lib/python3.11/dist-packages

1. The first directory on the interpreter's default sys.path that is a site directory of the
   prefix: <prefix>/lib[64]/python3[.Y]/{site,dist}-packages. This is what the interpreter will
   import from without PYTHONPATH: on Debian's /usr/bin/python3, /usr/local ->
   lib/python3.11/dist-packages and /usr -> lib/python3/dist-packages (Debian's own schemes,
   which sysconfig's posix_prefix does not give); in a venv or a python built with --prefix,
   its lib/pythonX.Y/site-packages.
2. Otherwise (a prefix this interpreter does not look in, e.g. a staging directory), the
   purelib path of sysconfig's posix_prefix scheme (nt on Windows) for that prefix:
   lib/python3.11/site-packages.
"""
import os
import re
import sys
import sysconfig

SITE_DIR = re.compile(r"^lib(64)?/python3(\.[0-9]+)?/(site|dist)-packages$")


def site_dir(prefix, path=None):
    """The site directory for `prefix`, relative to it (with / separators)."""
    prefix = os.path.normpath(os.path.abspath(prefix))
    under = os.path.join(prefix, "")  # with a trailing separator ("/" stays "/")
    for entry in sys.path if path is None else path:
        if not entry:
            continue
        entry = os.path.normpath(os.path.abspath(entry))
        if entry.startswith(under):
            rel = os.path.relpath(entry, prefix).replace(os.sep, "/")
            if SITE_DIR.match(rel):
                return rel
    scheme = "nt" if os.name == "nt" else "posix_prefix"
    purelib = sysconfig.get_path("purelib", scheme, vars={"base": prefix, "platbase": prefix})
    return os.path.relpath(purelib, prefix).replace(os.sep, "/")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: %s <install prefix>" % sys.argv[0])
    print(site_dir(sys.argv[1]))
