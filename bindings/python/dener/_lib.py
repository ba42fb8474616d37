"""Finding, checking and declaring libdener and libdener_render.

Where libdener is looked for, first match wins:
  1. $DENER_LIBRARY: the full path of the library file (e.g. .../libdener.so.2);
  2. $DENER_LIB_DIR: a directory holding libdener.so.2;
  3. the install prefix, relative to this package (written into _install.py by
     `cmake --install`, so an installed tree can be moved as a whole; a pip-installed package
     has no _install.py and skips this);
  4. the system loader (LD_LIBRARY_PATH, ld.so.cache, /lib, /usr/lib), by its SONAME;
  5. the library directories of the usual prefixes (STANDARD_LIB_DIRS: <sys.prefix>/lib and
     /usr/local/lib, each with <multiarch>/ first): where `cmake --install` put libdener for a
     pip-installed package, when ldconfig has not been run since (the loader only finds
     /usr/local/lib through ld.so.cache).
A path given by 1 or 2 that cannot be loaded is an error (it is never silently skipped).

libdener_render, first match wins:
  1. $DENER_RENDER_LIBRARY: the full path of the file (an error if it cannot be loaded);
  2. $DENER_LIB_DIR: libdener_render.so.2 in that directory, if it is there (an error if it is
     there and cannot be loaded);
  3. the directory libdener was loaded from (as given, and with symlinks resolved);
  4. in a CMake build tree (that directory's parent holds CMakeCache.txt, as build/ci/capi/
     does), the renderer's own output directory, ../frontends/render/: CMake builds each
     library in its source directory's binary directory, so there libdener_render is never
     next to libdener, and $DENER_LIBRARY alone is enough to render from a build tree;
  5. the install prefix (_install.py), the system loader and STANDARD_LIB_DIRS, as for libdener.
libdener is always loaded first, so the renderer's own dependency on libdener.so.2 binds to
that very library (the loader matches it by SONAME), never to a second copy.

A library whose ABI major differs from the one this package was written for is refused
(AbiVersionError): its structs and functions may differ in ways ctypes cannot see.

Every function of both headers is declared here with its exact argument types; functions that
return a dener_status raise the matching dener.Error subclass through ctypes' errcheck.
"""
from __future__ import annotations

import ctypes as C
import os
import sys
import sysconfig
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from . import _structs as S
from .errors import AbiVersionError, InvalidArgument, LibraryError, RenderUnavailable, error_for_status

# The ABI majors this package was written for (DENER_ABI_VERSION, DENER_RENDER_ABI_VERSION).
ABI_VERSION = 2
RENDER_ABI_VERSION = 2

try:  # written by `cmake --install`: where the libraries are, relative to this directory
    from ._install import LIBDIR as _INSTALL_LIBDIR  # type: ignore[import]
except ImportError:  # the source tree, or a pip-installed package
    _INSTALL_LIBDIR = None

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))


def _file_name(stem: str, abi: int) -> str:
    if sys.platform == "darwin":
        return "lib%s.%d.dylib" % (stem, abi)
    if sys.platform == "win32":
        return "%s.dll" % stem
    return "lib%s.so.%d" % (stem, abi)


DENER_FILE = _file_name("dener", ABI_VERSION)
RENDER_FILE = _file_name("dener_render", RENDER_ABI_VERSION)


def _standard_lib_dirs() -> List[str]:
    if os.name != "posix":
        return []
    multiarch = sysconfig.get_config_var("MULTIARCH")
    dirs = []
    for prefix in (sys.prefix, "/usr/local"):
        if multiarch:
            dirs.append(os.path.join(prefix, "lib", multiarch))
        dirs.append(os.path.join(prefix, "lib"))
    return [d for i, d in enumerate(dirs) if d not in dirs[:i]]


# Tried after the system loader (see the module's docstring), in this order.
STANDARD_LIB_DIRS: Tuple[str, ...] = tuple(_standard_lib_dirs())

P = C.POINTER
_status = C.c_int32
_vp, _sz, _i32, _i64, _u64, _str = C.c_void_p, C.c_size_t, C.c_int32, C.c_int64, C.c_uint64, C.c_char_p

# int32_t (*)(const dener_episode_metrics*, void*)
EPISODE_CALLBACK = C.CFUNCTYPE(C.c_int32, P(S.EpisodeMetrics), C.c_void_p)
# int32_t (*)(int64_t episode, int64_t episodes, void*)
EVAL_CALLBACK = C.CFUNCTYPE(C.c_int32, C.c_int64, C.c_int64, C.c_void_p)
# int32_t (*)(void*)
STOP_CALLBACK = C.CFUNCTYPE(C.c_int32, C.c_void_p)

# name: (returns a dener_status?, restype, argtypes). Handles and bulk buffers are void*
# (NumPy arrays pass their data address); sizes are element counts. Config structs are void*
# too: their ctypes types are built from the library's reflection after it is loaded
# (_structs.config_struct), so callers pass C.byref(cfg).
DENER_FUNCTIONS: Dict[str, Tuple[bool, Any, List[Any]]] = {
    "dener_version": (False, _str, []),
    "dener_abi_version": (False, _i32, []),
    "dener_last_error": (False, _str, []),
    "dener_status_name": (False, _str, [_status]),
    "dener_config_field_count": (True, _status, [_i32, P(_i32)]),
    "dener_config_field_info_get": (True, _status, [_i32, _i32, P(S.FieldInfo)]),
    "dener_config_kind_get": (True, _status, [_i32, P(_str), P(_sz)]),
    "dener_world_config_default": (True, _status, [_vp, _sz]),
    "dener_world_config_validate": (True, _status, [_vp]),
    "dener_world_create": (True, _status, [_vp, P(_vp)]),
    "dener_world_destroy": (False, None, [_vp]),
    "dener_world_config_get": (True, _status, [_vp, _vp]),
    "dener_world_info_get": (True, _status, [_vp, P(S.WorldInfo)]),
    "dener_world_reset": (True, _status, [_vp]),
    "dener_world_reset_seeded": (True, _status, [_vp, _u64]),
    "dener_world_step": (True, _status, [_vp, _vp, _sz]),
    "dener_world_observe": (True, _status, [_vp, _vp, _sz]),
    "dener_world_obs_dim_get": (True, _status, [_vp, _i32, P(_i32)]),
    "dener_world_rewards_get": (True, _status, [_vp, _vp, _sz]),
    "dener_world_reward_terms_get": (True, _status, [_vp, _vp, _sz]),
    "dener_world_state_get": (True, _status, [_vp, _vp, _sz, _vp, _sz, _vp, _sz]),
    "dener_world_state_set": (True, _status, [_vp, _vp, _sz, _vp, _sz, _vp, _sz]),
    "dener_world_counters_set": (True, _status, [_vp, _i64, _i64, _u64]),
    "dener_world_neighbours_get": (True, _status, [_vp, _vp, _sz, _vp, _sz, P(_sz)]),
    "dener_world_network_stats_get": (True, _status, [_vp, P(S.NetworkStats)]),
    "dener_world_metrics_get": (True, _status, [_vp, P(S.StepMetrics)]),
    "dener_vecenv_config_default": (True, _status, [_vp, _sz]),
    "dener_vecenv_create": (True, _status, [_vp, _vp, P(_vp)]),
    "dener_vecenv_destroy": (False, None, [_vp]),
    "dener_vecenv_info_get": (True, _status, [_vp, P(S.WorldInfo), P(_i32)]),
    "dener_vecenv_reset": (True, _status, [_vp, _u64, _vp, _sz]),
    "dener_vecenv_step": (True, _status, [_vp, _vp, _sz] + [_vp, _sz] * 5),
    "dener_vecenv_world_get": (True, _status, [_vp, _i32, P(_vp)]),
    "dener_trainer_config_default": (True, _status, [_vp, _sz]),
    "dener_trainer_config_validate": (True, _status, [_vp]),
    "dener_trainer_create": (True, _status, [_vp, _vp, P(_vp)]),
    "dener_trainer_destroy": (False, None, [_vp]),
    "dener_trainer_train": (True, _status, [_vp, _i64, EPISODE_CALLBACK, _vp]),
    "dener_trainer_stop_callback_set": (True, _status, [_vp, STOP_CALLBACK, _vp]),
    "dener_trainer_progress_get": (True, _status, [_vp, P(_i64), P(_i64), P(_i64)]),
    "dener_trainer_act": (True, _status, [_vp, _vp, _sz, _vp, _sz, _i32]),
    "dener_trainer_config_get": (True, _status, [_vp, _vp, _vp]),
    "dener_trainer_save": (True, _status, [_vp, _str, _i32]),
    "dener_trainer_load": (True, _status, [_str, P(_vp)]),
    "dener_trainer_export_policy": (True, _status, [_vp, _str]),
    "dener_policy_load": (True, _status, [_str, P(_vp)]),
    "dener_policy_destroy": (False, None, [_vp]),
    "dener_policy_world_config_get": (True, _status, [_vp, _vp]),
    "dener_policy_act": (True, _status, [_vp, _i32, _vp, _sz, _vp, _sz]),
    "dener_eval_config_default": (True, _status, [P(S.EvalConfig), _sz]),
    "dener_policy_evaluate": (True, _status, [_vp, _vp, P(S.EvalConfig), P(S.EvalReport), _vp, _sz,
                                              EVAL_CALLBACK, _vp]),
    "dener_eval_report_json": (True, _status, [_str, _vp, P(S.EvalReport), _vp, _sz, _vp, _sz, P(_sz)]),
    "dener_run_config_default": (True, _status, [_vp, _sz]),
    "dener_run_config_validate": (True, _status, [_vp]),
    "dener_run_create": (True, _status, [_str, _vp, _vp, _vp, _str, P(_vp)]),
    "dener_run_open": (True, _status, [_str, _vp, _str, P(_vp)]),
    "dener_run_destroy": (False, None, [_vp]),
    "dener_run_train": (True, _status, [_vp, _i64, EPISODE_CALLBACK, _vp]),
    "dener_run_evaluate": (True, _status, [_vp, P(S.EvalConfig), P(S.EvalReport), EVAL_CALLBACK, _vp]),
    "dener_run_info_get": (True, _status, [_vp, P(S.RunInfo)]),
    "dener_run_config_get": (True, _status, [_vp, _vp]),
    "dener_run_trainer_get": (True, _status, [_vp, P(_vp)]),
    "dener_deploy_config_default": (True, _status, [_vp, _sz]),
    "dener_policy_deploy_config_get": (True, _status, [_vp, _vp]),
    "dener_deploy_create": (True, _status, [_vp, _vp, P(_vp)]),
    "dener_deploy_destroy": (False, None, [_vp]),
    "dener_deploy_counts_get": (True, _status, [_vp, P(_i32), P(_i32), P(_i32)]),
    "dener_deploy_pose_set": (True, _status, [_vp, _i32, P(S.DeployPose)]),
    "dener_deploy_obstacles_set": (True, _status, [_vp, _vp, _sz]),
    "dener_deploy_takeoff": (True, _status, [_vp]),
    "dener_deploy_land": (True, _status, [_vp]),
    "dener_deploy_estop": (True, _status, [_vp, _i32]),
    "dener_deploy_tick": (True, _status, [_vp, C.c_double, _vp, _sz]),
    "dener_deploy_status_get": (True, _status, [_vp, P(S.DeployStatus)]),
}

# Options are void* (C.byref(opts.c)): RenderOptions is built from the renderer's reflection.
RENDER_FUNCTIONS: Dict[str, Tuple[bool, Any, List[Any]]] = {
    "dener_render_abi_version": (False, _i32, []),
    "dener_render_last_error": (False, _str, []),
    "dener_render_options_default": (True, _status, [_vp, _sz]),
    "dener_render_options_validate": (True, _status, [_vp]),
    "dener_render_options_field_count": (True, _status, [P(_i32)]),
    "dener_render_options_field_info_get": (True, _status, [_i32, P(S.FieldInfo)]),
    "dener_render_layout_get": (True, _status, [_vp, _vp, P(S.RenderLayout)]),
    "dener_render_snapshot_png": (True, _status, [_vp, _vp, _str]),
    "dener_render_snapshot_rgb": (True, _status, [_vp, _vp, _vp, _sz]),
    "dener_render_recorder_create": (True, _status, [_vp, _vp, P(_vp)]),
    "dener_render_recorder_destroy": (False, None, [_vp]),
    "dener_render_recorder_capture": (True, _status, [_vp, _vp]),
    "dener_render_recorder_frame_count_get": (True, _status, [_vp, P(_i64)]),
    "dener_render_recorder_clear": (True, _status, [_vp]),
    "dener_render_recorder_frame_rgb": (True, _status, [_vp, _i64, _vp, _sz]),
    "dener_render_recorder_trajectory_png": (True, _status, [_vp, _str]),
    "dener_render_recorder_trajectory_rgb": (True, _status, [_vp, _vp, _sz]),
    "dener_render_video_mp4_supported_get": (True, _status, [P(_i32)]),
    "dener_render_recorder_video": (True, _status, [_vp, _str, C.c_double, P(_i32)]),
}


# A candidate path: (path, how it is required). REQUIRED: missing or unloadable is an error;
# IF_PRESENT: skipped when missing, an error when it exists and cannot be loaded; OPTIONAL:
# skipped when missing or unloadable (a bare file name is the system loader's to find).
REQUIRED, IF_PRESENT, OPTIONAL = "required", "if-present", "optional"
Candidate = Tuple[str, str]


class Library:
    """A loaded and checked library: its functions as attributes (raising on a bad status),
    `cdll` (the ctypes library) and `path` (what was loaded)."""

    def __init__(self, cdll: C.CDLL, path: str, functions: Mapping[str, Tuple[bool, Any, List[Any]]],
                 last_error_name: str) -> None:
        self.cdll = cdll
        self.path = path
        last_error = getattr(cdll, last_error_name)
        last_error.restype, last_error.argtypes = _str, []

        def errcheck(status: int, func: Any, args: Any) -> int:
            if status != 0:
                # Read the thread-local message at once: the next call on this thread replaces it.
                message = (last_error() or b"").decode("utf-8", "replace")
                raise error_for_status(status, message or "%s failed with status %d" % (func.__name__, status))
            return status

        for name, (checked, restype, argtypes) in functions.items():
            try:
                f = getattr(cdll, name)
            except AttributeError:
                raise LibraryError("%s lacks %s: it is older than the dener.h this package was written for "
                                   "(DENER_ABI_VERSION %d)" % (path, name, ABI_VERSION)) from None
            f.restype, f.argtypes = restype, argtypes
            if checked:
                f.errcheck = errcheck
            setattr(self, name, f)

    if TYPE_CHECKING:  # the C functions, set in __init__ from the tables above
        def __getattr__(self, name: str) -> Any: ...


def _open(path: str) -> C.CDLL:
    try:
        return C.CDLL(path)
    except OSError as e:
        raise LibraryError("cannot load %s: %s" % (path, e)) from None


def _check_abi(cdll: C.CDLL, path: str, symbol: str, expected: int, what: str) -> None:
    try:
        f = getattr(cdll, symbol)
    except AttributeError:
        raise LibraryError("%s is not %s: it has no %s()" % (path, what, symbol)) from None
    f.restype, f.argtypes = C.c_int32, []
    actual = f()
    if actual != expected:
        version = ""
        if hasattr(cdll, "dener_version"):
            cdll.dener_version.restype = C.c_char_p
            version = " (version %s)" % cdll.dener_version().decode("utf-8", "replace")
        raise AbiVersionError("%s has ABI version %d%s, but this dener package was written for ABI version %d; "
                              "use a library of ABI %d or a matching dener package"
                              % (path, actual, version, expected, expected))


def _candidates(env_file: str, file_name: str, environ: Mapping[str, str],
                extra_dirs: Sequence[str] = (), lib_dir_required: bool = True) -> List[Candidate]:
    """The paths to try, in order, with how each is required (see REQUIRED, IF_PRESENT, OPTIONAL).
    $<env_file> alone when set; $DENER_LIB_DIR alone for libdener (lib_dir_required), first for
    the renderer; then extra_dirs, the install prefix, the loader and STANDARD_LIB_DIRS."""
    if environ.get(env_file):
        return [(environ[env_file], REQUIRED)]
    out: List[Candidate] = []
    if environ.get("DENER_LIB_DIR"):
        path = os.path.join(environ["DENER_LIB_DIR"], file_name)
        if lib_dir_required:
            return [(path, REQUIRED)]
        out.append((path, IF_PRESENT))
    out += [(os.path.join(d, file_name), OPTIONAL) for d in extra_dirs]
    if _INSTALL_LIBDIR is not None:
        out.append((os.path.normpath(os.path.join(_PKG_DIR, _INSTALL_LIBDIR, file_name)), OPTIONAL))
    out.append((file_name, OPTIONAL))  # the system loader
    out += [(os.path.join(d, file_name), OPTIONAL) for d in STANDARD_LIB_DIRS]
    seen = set()
    unique = []
    for path, how in out:
        if path not in seen:
            seen.add(path)
            unique.append((path, how))
    return unique


def _load(env_file: str, file_name: str, environ: Mapping[str, str], extra_dirs: Sequence[str], abi_symbol: str,
          abi: int, what: str, functions: Mapping[str, Tuple[bool, Any, List[Any]]], last_error: str,
          lib_dir_required: bool = True) -> Library:
    tried = []
    for path, how in _candidates(env_file, file_name, environ, extra_dirs, lib_dir_required):
        if how == REQUIRED and not os.path.exists(path):
            source = "$" + env_file if environ.get(env_file) else "$DENER_LIB_DIR"
            raise LibraryError("%s: %s does not exist" % (source, path))
        if os.sep in path and not os.path.exists(path):
            tried.append(path)
            continue
        try:
            cdll = _open(path)
        except LibraryError:
            if how != OPTIONAL:
                raise
            tried.append(path)
            continue
        _check_abi(cdll, path, abi_symbol, abi, what)
        return Library(cdll, path, functions, last_error)
    raise LibraryError("cannot find %s (tried %s); set $%s to its full path or $DENER_LIB_DIR to its directory"
                       % (file_name, ", ".join(tried), env_file))


def load_dener(environ: Optional[Mapping[str, str]] = None) -> Library:
    """Find, load and check libdener (a new Library each call; normally use dener_lib()).
    `environ` (default os.environ) supplies $DENER_LIBRARY and $DENER_LIB_DIR."""
    return _load("DENER_LIBRARY", DENER_FILE, os.environ if environ is None else environ, (),
                 "dener_abi_version", ABI_VERSION, "libdener", DENER_FUNCTIONS, "dener_last_error")


def render_dirs(dener_path: str) -> List[str]:
    """The directories libdener_render is looked for in because libdener was loaded from
    `dener_path`: its directory, that directory with symlinks resolved, and, for each of these
    that is in a CMake build tree (its parent holds CMakeCache.txt), the build tree's
    frontends/render/ (see the module's docstring). Nothing for a bare SONAME."""
    if os.sep not in dener_path:
        return []
    dirs: List[str] = []
    for d in (os.path.dirname(os.path.abspath(dener_path)), os.path.dirname(os.path.realpath(dener_path))):
        here = [d]
        build = os.path.dirname(d)
        if os.path.isfile(os.path.join(build, "CMakeCache.txt")):
            here.append(os.path.join(build, "frontends", "render"))
        dirs += [c for c in here if c not in dirs]
    return dirs


def load_render(environ: Optional[Mapping[str, str]] = None, dener: Optional[Library] = None) -> Library:
    """Find, load and check libdener_render, after libdener (see the module's docstring);
    RenderUnavailable if it cannot be found or loaded."""
    environ = os.environ if environ is None else environ
    dener = dener_lib() if dener is None else dener
    try:
        return _load("DENER_RENDER_LIBRARY", RENDER_FILE, environ, render_dirs(dener.path), "dener_render_abi_version",
                     RENDER_ABI_VERSION, "libdener_render", RENDER_FUNCTIONS, "dener_render_last_error",
                     lib_dir_required=False)
    except AbiVersionError:
        raise
    except LibraryError as e:
        raise RenderUnavailable("rendering is unavailable: %s" % e) from None


_dener: Optional[Library] = None
_render: Optional[Library] = None


def dener_lib() -> Library:
    """The process's libdener, loaded on first use."""
    global _dener
    if _dener is None:
        _dener = load_dener()
    return _dener


def render_lib() -> Library:
    """The process's libdener_render, loaded on first use; RenderUnavailable if it is absent."""
    global _render
    if _render is None:
        _render = load_render()
    return _render


# A file path argument: str, bytes or a path object (pathlib.Path).
PathArg = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]


def path_arg(path: PathArg) -> bytes:
    """A file path argument as the C functions take it (bytes, no NUL)."""
    b = os.fsencode(path)
    if b"\0" in b:
        raise InvalidArgument("path contains a NUL byte: %r" % (path,))
    return b
