"""C statuses become dener.Error subclasses carrying the C message; the library is found
through the environment and refused when it is not the libdener this package was written for."""
import ctypes as C
import os
import threading

import numpy as np
import pytest

import dener
from dener import _lib
from dener import _structs as S
from dener.errors import error_for_status


def test_each_status_raises_its_class_with_the_c_message(raw, tmp_path):
    world, small = dener.World(), np.zeros(3)  # alive for the whole test: raw calls take their address
    empty = tmp_path / "empty.safetensors"
    empty.write_bytes(b"")
    cases = [
        (dener.InvalidArgument, -1, r"dener_world_create: .*n_pursuers = 0", lambda: dener.World(n_pursuers=0)),
        (dener.NullPointer, -2, r"dener_world_create: world config is NULL",
         lambda: raw.dener_world_create(None, C.byref(C.c_void_p()))),
        (dener.BufferTooSmall, -3, r"dener_world_observe: obs holds 3",
         lambda: raw.dener_world_observe(world.handle, small.ctypes.data, small.size)),
        (dener.StructSizeError, -4, r"struct_size = 8 is not a size this library knows",
         lambda: raw.dener_world_config_default(C.byref(S.WorldConfig()), 8)),
        (dener.IoError, -6, r"dener_policy_load: .*missing\.safetensors",
         lambda: dener.Policy(tmp_path / "missing.safetensors")),
        (dener.FormatError, -7, r"dener_trainer_load: .*empty\.safetensors",
         lambda: dener.Trainer.load(empty)),
    ]
    for cls, status, pattern, call in cases:
        with pytest.raises(cls, match=pattern) as info:
            call()
        e = info.value
        assert e.status == status and isinstance(e, dener.Error)
        assert e.status_name == raw.dener_status_name(status).decode()
        assert e.message == str(e)


def test_render_statuses_carry_the_renderers_message(render_lib):
    rec = dener.Recorder(dener.World())
    with pytest.raises(dener.StateError, match="dener_render_recorder_trajectory_rgb: .*frame") as info:
        rec.trajectory()
    assert info.value.status == -8 and info.value.status_name == "DENER_ERR_STATE"


def test_status_to_class_mapping():
    for status, cls in ((-1, dener.InvalidArgument), (-2, dener.NullPointer), (-3, dener.BufferTooSmall),
                        (-4, dener.StructSizeError), (-5, dener.OutOfMemory), (-6, dener.IoError),
                        (-7, dener.FormatError), (-8, dener.StateError), (-9, dener.InternalError)):
        e = error_for_status(status, "msg")
        assert type(e) is cls and e.status == status and str(e) == "msg"
    unknown = error_for_status(-42, "new code")
    assert type(unknown) is dener.Error and unknown.status == -42 and unknown.status_name == "DENER_ERR_UNKNOWN"
    # Built-in bases, so generic handlers keep working.
    assert issubclass(dener.InvalidArgument, ValueError) and issubclass(dener.IoError, OSError)
    assert issubclass(dener.OutOfMemory, MemoryError) and issubclass(dener.LibraryError, ImportError)


def test_messages_are_per_thread():
    # dener_last_error() is thread-local: each thread's exception carries its own call's message
    # even while the other thread fails at the same time (the GIL is released during C calls).
    results = {}

    def fail(field, n):
        got = set()
        for _ in range(200):
            try:
                dener.World(**{field: 0})
            except dener.InvalidArgument as e:
                got.add(field in str(e))
        results[field] = got

    threads = [threading.Thread(target=fail, args=(f, 200)) for f in ("n_pursuers", "n_evaders")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == {"n_pursuers": {True}, "n_evaders": {True}}


def test_python_side_mistakes_name_the_field():
    with pytest.raises(TypeError, match=r"'n_pursuer'.*did you mean 'n_pursuers'"):
        dener.World(n_pursuer=3)
    with pytest.raises(dener.InvalidArgument, match=r"protocol = 'knm' is not one of 'none', 'cr', 'knn'"):
        dener.World(protocol="knm")
    with pytest.raises(dener.InvalidArgument, match=r"n_pursuers = 4294967296 does not fit a signed 32-bit"):
        dener.WorldConfig(n_pursuers=2**32)  # ctypes alone would wrap it to 0
    with pytest.raises(dener.InvalidArgument, match="seed = -1 does not fit an unsigned 64-bit"):
        dener.WorldConfig(seed=-1)
    with pytest.raises(TypeError, match="n_pursuers must be an integer, not float"):
        dener.WorldConfig(n_pursuers=2.5)
    with pytest.raises(dener.InvalidArgument, match="np_weights must have 3 values, not 2"):
        dener.WorldConfig(np_weights=(1, 2))
    with pytest.raises(dener.InvalidArgument, match=r"actions has shape \(4,\), expected \(4, 2\)"):
        dener.World().step(np.zeros(4))
    # NaN passes the binding and is the library's to reject, naming the field.
    with pytest.raises(dener.InvalidArgument, match="dener_world_config_validate: .*d_cr"):
        dener.WorldConfig(d_cr=float("nan")).validate()
    cfg = dener.WorldConfig(protocol=7)  # a number the binding has no name for goes to C as it is
    assert cfg.protocol == 7
    with pytest.raises(dener.InvalidArgument, match="protocol"):
        cfg.validate()


def test_library_found_through_the_environment(tmp_path):
    path = os.environ["DENER_LIBRARY"]
    lib = _lib.load_dener({"DENER_LIBRARY": path})
    assert lib.path == path and lib.dener_abi_version() == dener.ABI_VERSION
    lib_dir = os.path.dirname(os.path.realpath(path))
    if os.path.exists(os.path.join(lib_dir, _lib.DENER_FILE)):
        assert _lib.load_dener({"DENER_LIB_DIR": lib_dir}).path == os.path.join(lib_dir, _lib.DENER_FILE)
    with pytest.raises(dener.LibraryError, match=r"\$DENER_LIBRARY: .*nowhere\.so does not exist"):
        _lib.load_dener({"DENER_LIBRARY": str(tmp_path / "nowhere.so")})
    with pytest.raises(dener.LibraryError, match=r"\$DENER_LIB_DIR: .*%s does not exist" % _lib.DENER_FILE):
        _lib.load_dener({"DENER_LIB_DIR": str(tmp_path)})
    (tmp_path / "junk.so").write_bytes(b"not an ELF file")
    with pytest.raises(dener.LibraryError, match=r"cannot load .*junk\.so"):
        _lib.load_dener({"DENER_LIBRARY": str(tmp_path / "junk.so")})
    with pytest.raises(dener.RenderUnavailable, match=r"rendering is unavailable: .*nowhere_render\.so"):
        _lib.load_render({"DENER_RENDER_LIBRARY": str(tmp_path / "nowhere_render.so")})


def test_a_library_of_another_abi_is_refused():
    fake = os.environ.get("DENER_TEST_FAKE_ABI_LIBRARY")
    other = os.environ.get("DENER_TEST_NOT_DENER_LIBRARY")
    if not fake or not other:
        pytest.skip("DENER_TEST_FAKE_ABI_LIBRARY / DENER_TEST_NOT_DENER_LIBRARY are not set (ctest sets them)")
    with pytest.raises(dener.AbiVersionError,
                       match=r"has ABI version 3 \(version 99\.0\.0-fake\), but this dener package was written "
                             r"for ABI version 2"):
        _lib.load_dener({"DENER_LIBRARY": fake})
    with pytest.raises(dener.LibraryError, match=r"is not libdener: it has no dener_abi_version\(\)"):
        _lib.load_dener({"DENER_LIBRARY": other})
