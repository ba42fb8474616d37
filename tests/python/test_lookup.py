"""Where the package looks for libdener and libdener_render (dener._lib's docstring), in order:
the candidates for a given environment, and the renderer's directories next to libdener and in
a CMake build tree (test_render.py renders with $DENER_LIBRARY alone)."""
import os
import sys

import pytest

from dener import _lib

LOADER = "the system loader"


def order(env_file, file_name, environ, extra_dirs=(), lib_dir_required=True):
    """The candidates with the bare file name (the loader's) shown as LOADER."""
    return [(LOADER if p == file_name else p, how)
            for p, how in _lib._candidates(env_file, file_name, environ, extra_dirs, lib_dir_required)]


def after_loader(file_name):
    return [(os.path.join(d, file_name), _lib.OPTIONAL) for d in _lib.STANDARD_LIB_DIRS]


def install_dir(file_name):
    if _lib._INSTALL_LIBDIR is None:  # the source tree, or a pip-installed package
        return []
    return [(os.path.normpath(os.path.join(_lib._PKG_DIR, _lib._INSTALL_LIBDIR, file_name)), _lib.OPTIONAL)]


def test_libdener_candidates_in_order():
    f = _lib.DENER_FILE
    assert order("DENER_LIBRARY", f, {"DENER_LIBRARY": "/x/libdener.so.2", "DENER_LIB_DIR": "/y"}) == \
        [("/x/libdener.so.2", _lib.REQUIRED)]
    assert order("DENER_LIBRARY", f, {"DENER_LIB_DIR": "/y"}) == [(os.path.join("/y", f), _lib.REQUIRED)]
    assert order("DENER_LIBRARY", f, {}) == install_dir(f) + [(LOADER, _lib.OPTIONAL)] + after_loader(f)


def test_standard_lib_dirs_cover_the_cmake_prefix_without_ldconfig():
    if os.name != "posix":
        pytest.skip("POSIX prefixes only")
    assert "/usr/local/lib" in _lib.STANDARD_LIB_DIRS
    assert os.path.join(sys.prefix, "lib") in _lib.STANDARD_LIB_DIRS
    assert len(set(_lib.STANDARD_LIB_DIRS)) == len(_lib.STANDARD_LIB_DIRS)


def test_renderer_candidates_in_order():
    f = _lib.RENDER_FILE
    dirs = ["/b/capi", "/b/frontends/render"]
    assert order("DENER_RENDER_LIBRARY", f, {"DENER_RENDER_LIBRARY": "/r.so", "DENER_LIB_DIR": "/y"}, dirs, False) == \
        [("/r.so", _lib.REQUIRED)]
    # $DENER_LIB_DIR first, but a directory without the renderer is not the end of the search.
    assert order("DENER_RENDER_LIBRARY", f, {"DENER_LIB_DIR": "/y"}, dirs, False) == \
        [(os.path.join("/y", f), _lib.IF_PRESENT)] + [(os.path.join(d, f), _lib.OPTIONAL) for d in dirs] + \
        install_dir(f) + [(LOADER, _lib.OPTIONAL)] + after_loader(f)


def test_render_dirs_next_to_libdener_and_in_a_build_tree(tmp_path):
    assert _lib.render_dirs(_lib.DENER_FILE) == []  # found by the loader: no directory of its own
    # A prefix: only libdener's own directory.
    (tmp_path / "prefix" / "lib").mkdir(parents=True)
    lib = tmp_path / "prefix" / "lib" / _lib.DENER_FILE
    lib.write_bytes(b"")
    assert _lib.render_dirs(str(lib)) == [str(tmp_path / "prefix" / "lib")]
    # A build tree (CMakeCache.txt in the parent): also ../frontends/render.
    build = tmp_path / "build"
    (build / "capi").mkdir(parents=True)
    (build / "CMakeCache.txt").write_text("")
    lib = build / "capi" / _lib.DENER_FILE
    lib.write_bytes(b"")
    assert _lib.render_dirs(str(lib)) == [str(build / "capi"), str(build / "frontends" / "render")]
    # A symlink to it elsewhere: its own directory, then the build tree's.
    (tmp_path / "elsewhere").mkdir()
    link = tmp_path / "elsewhere" / "libdener.so"
    link.symlink_to(lib)
    assert _lib.render_dirs(str(link)) == [str(tmp_path / "elsewhere"), str(build / "capi"),
                                           str(build / "frontends" / "render")]
