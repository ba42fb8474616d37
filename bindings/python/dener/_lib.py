"""Finding, checking and declaring libdener and libdener_render.

Where libdener is looked for, first match wins:
  1. $DENER_LIBRARY: the full path of the library file (e.g. .../libdener.so.2);
  2. $DENER_LIB_DIR: a directory holding libdener.so.2;
  3. the install prefix, relative to this package (written into _install.py by
     `cmake --install`, so an installed tree can be moved as a whole);
  4. the system loader (ld.so.conf, LD_LIBRARY_PATH), by its SONAME.
A path given by 1 or 2 that cannot be loaded is an error (it is never silently skipped).
libdener_render: $DENER_RENDER_LIBRARY, then $DENER_LIB_DIR, the directory libdener was loaded
from, the install prefix, the system loader. libdener is always loaded first, so the
renderer's own dependency on libdener.so.2 binds to that very library (the loader matches it
by SONAME), never to a second copy.

A library whose ABI major differs from the one this package was written for is refused
(AbiVersionError): its structs and functions may differ in ways ctypes cannot see.

Every function of both headers is declared here with its exact argument types; functions that
return a dener_status raise the matching dener.Error subclass through ctypes' errcheck.
"""
import ctypes as C
import os
import sys

from . import _structs as S
from .errors import AbiVersionError, InvalidArgument, LibraryError, RenderUnavailable, error_for_status

# The ABI majors this package was written for (DENER_ABI_VERSION, DENER_RENDER_ABI_VERSION).
ABI_VERSION = 2
RENDER_ABI_VERSION = 2

try:  # written by `cmake --install`: where the libraries are, relative to this directory
    from ._install import LIBDIR as _INSTALL_LIBDIR
except ImportError:
    _INSTALL_LIBDIR = None

_PKG_DIR = os.path.dirname(os.path.abspath(__file__))


def _file_name(stem, abi):
    if sys.platform == "darwin":
        return "lib%s.%d.dylib" % (stem, abi)
    if sys.platform == "win32":
        return "%s.dll" % stem
    return "lib%s.so.%d" % (stem, abi)


DENER_FILE = _file_name("dener", ABI_VERSION)
RENDER_FILE = _file_name("dener_render", RENDER_ABI_VERSION)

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
DENER_FUNCTIONS = {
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
RENDER_FUNCTIONS = {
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


class Library:
    """A loaded and checked library: its functions as attributes (raising on a bad status),
    `path` (what was loaded), `version` and `abi_version`."""

    def __init__(self, cdll, path, functions, last_error_name):
        self.cdll = cdll
        self.path = path
        last_error = getattr(cdll, last_error_name)
        last_error.restype, last_error.argtypes = _str, []

        def errcheck(status, func, args):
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


def _open(path):
    try:
        return C.CDLL(path)
    except OSError as e:
        raise LibraryError("cannot load %s: %s" % (path, e)) from None


def _check_abi(cdll, path, symbol, expected, what):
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


def _candidates(env_file, file_name, environ, extra_dirs=()):
    """[(path, explicit)]: explicit ones are errors when they fail; the others may be skipped."""
    if environ.get(env_file):
        return [(environ[env_file], True)]
    if environ.get("DENER_LIB_DIR"):
        return [(os.path.join(environ["DENER_LIB_DIR"], file_name), True)]
    out = [(os.path.join(d, file_name), False) for d in extra_dirs]
    if _INSTALL_LIBDIR is not None:
        out.append((os.path.normpath(os.path.join(_PKG_DIR, _INSTALL_LIBDIR, file_name)), False))
    out.append((file_name, False))  # the system loader
    return out


def _load(env_file, file_name, environ, extra_dirs, abi_symbol, abi, what, functions, last_error):
    tried = []
    for path, explicit in _candidates(env_file, file_name, environ, extra_dirs):
        if os.sep in path and not explicit and not os.path.exists(path):
            tried.append(path)
            continue
        if explicit and not os.path.exists(path):
            source = "$" + env_file if environ.get(env_file) else "$DENER_LIB_DIR"
            raise LibraryError("%s: %s does not exist" % (source, path))
        try:
            cdll = _open(path)
        except LibraryError:
            if explicit:
                raise
            tried.append(path)
            continue
        _check_abi(cdll, path, abi_symbol, abi, what)
        return Library(cdll, path, functions, last_error)
    raise LibraryError("cannot find %s (tried %s); set $%s to its full path or $DENER_LIB_DIR to its directory"
                       % (file_name, ", ".join(tried), env_file))


def load_dener(environ=None):
    """Find, load and check libdener (a new Library each call; normally use dener_lib())."""
    return _load("DENER_LIBRARY", DENER_FILE, os.environ if environ is None else environ, (),
                 "dener_abi_version", ABI_VERSION, "libdener", DENER_FUNCTIONS, "dener_last_error")


def load_render(environ=None, dener=None):
    """Find, load and check libdener_render, after libdener (see the module's docstring)."""
    environ = os.environ if environ is None else environ
    dener = dener_lib() if dener is None else dener
    dirs = [os.path.dirname(os.path.abspath(dener.path))] if os.sep in dener.path else []
    try:
        return _load("DENER_RENDER_LIBRARY", RENDER_FILE, environ, dirs, "dener_render_abi_version",
                     RENDER_ABI_VERSION, "libdener_render", RENDER_FUNCTIONS, "dener_render_last_error")
    except AbiVersionError:
        raise
    except LibraryError as e:
        raise RenderUnavailable("rendering is unavailable: %s" % e) from None


_dener = None
_render = None


def dener_lib():
    """The process's libdener, loaded on first use."""
    global _dener
    if _dener is None:
        _dener = load_dener()
    return _dener


def render_lib():
    """The process's libdener_render, loaded on first use; RenderUnavailable if it is absent."""
    global _render
    if _render is None:
        _render = load_render()
    return _render


def path_arg(path):
    """A file path argument as the C functions take it (bytes, no NUL)."""
    b = os.fsencode(path)
    if b"\0" in b:
        raise InvalidArgument("path contains a NUL byte: %r" % (path,))
    return b
