"""The config classes come from the library's reflection (dener_config_field_info_get): their
fields, enum names, flags and docs are the library's, not a copy kept in this package."""
import ctypes as C
import math

import pytest

import dener
from dener import _structs as S


def test_a_field_no_python_code_names_is_there_with_its_enum_names():
    # `algorithm` appears nowhere in bindings/python: only the library knows it.
    t = dener.TrainerConfig()
    assert t.algorithm == "maddpg"
    names = [f["name"] for f in dener.TrainerConfig.describe()]
    assert "algorithm" in names and names[-1] == "ppo_share"  # MAPPO's fields follow it
    with pytest.raises(dener.InvalidArgument, match=r"algorithm = 'sac' is not one of 'maddpg', 'mappo'"):
        t.algorithm = "sac"
    t.algorithm = "mappo"
    assert t.algorithm == "mappo" and t.ppo_share is True and t.ppo_epochs == 10


def test_describe_lists_every_field_with_its_doc_range_and_default():
    rows = dener.WorldConfig.describe()
    assert [r["name"] for r in rows] == dener.WorldConfig.fields()
    by_name = {r["name"]: r for r in rows}
    assert all(r["doc"] for r in rows)
    assert by_name["protocol"]["names"] == ("none", "cr", "knn")
    assert by_name["n_pursuers"]["min"] == 1 and by_name["n_pursuers"]["max"] == 10000
    assert by_name["damping"]["max"] == 1
    assert by_name["dt"]["max"] == 1e3  # the physics is bounded (no step can overflow)
    assert math.isinf(by_name["sensing_range"]["max"])  # no upper bound
    assert by_name["np_weights"]["default"] == (1.0, 0.7, 0.4)
    # The defaults the table reports are the ones *_config_default writes.
    cfg = dener.WorldConfig()
    for r in rows:
        value = getattr(cfg, r["name"])
        if r["names"]:
            value = r["names"].index(value)
        assert value == r["default"], r["name"]


def test_flags_come_from_the_bool_fields():
    assert dener.TrainerConfig().share_pursuers is False
    assert dener.VecEnvConfig().auto_reset is True
    with pytest.raises(dener.InvalidArgument, match="auto_reset = 2 must be True or False"):
        dener.VecEnvConfig(auto_reset=2)


def test_the_ctypes_structs_match_the_library_byte_for_byte(raw):
    for name, kind in S.CONFIG_KINDS.items():
        size = C.c_size_t()
        cname = C.c_char_p()
        raw.dener_config_kind_get(kind, C.byref(cname), C.byref(size))
        assert C.sizeof(S.config_struct(name)) == size.value, name
        assert S.CONFIG_C_NAMES[name] == "dener_%s_config" % cname.value.decode()


def test_reflection_errors(raw):
    n = C.c_int32()
    with pytest.raises(dener.InvalidArgument, match="kind = 9 is not a dener_config_kind"):
        raw.dener_config_field_count(9, C.byref(n))
    raw.dener_config_field_count(0, C.byref(n))
    info = S.FieldInfo()
    info.struct_size = C.sizeof(info)
    with pytest.raises(dener.InvalidArgument, match="index = %d is outside" % n.value):
        raw.dener_config_field_info_get(0, n.value, C.byref(info))
    info.struct_size = 3
    with pytest.raises(dener.StructSizeError):
        raw.dener_config_field_info_get(0, 0, C.byref(info))
    with pytest.raises(dener.NullPointer):
        raw.dener_config_field_count(0, None)
