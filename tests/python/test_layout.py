"""The ctypes mirrors are the headers' structs (names, order, offsets, sizes from a C program
compiled against them), and the binding declares every entry point of both headers."""
import ctypes as C
import json
import os
import re
import subprocess

import pytest

from conftest import SOURCE_DIR
from dener import _lib
from dener import _structs as S

HEADERS = {
    "dener": SOURCE_DIR / "capi" / "include" / "dener" / "dener.h",
    "render": SOURCE_DIR / "frontends" / "render" / "include" / "dener" / "render.h",
}


def header_text(name):
    text = HEADERS[name].read_text()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    return re.sub(r"^\s*#.*$", " ", text, flags=re.M)  # preprocessor lines


def header_structs(name):
    """{struct name: [field names in order]} of every struct with a body in the header."""
    out = {}
    for m in re.finditer(r"typedef\s+struct\s+(\w+)\s*\{(.*?)\}\s*\1\s*;", header_text(name), flags=re.S):
        fields = []
        for decl in m.group(2).split(";"):
            decl = " ".join(re.sub(r"\bconst\b", " ", decl).split())  # const char* const* names
            if not decl:
                continue
            t = re.match(r"^\w+\s*(.*)$", decl)
            for part in t.group(1).split(","):
                fields.append(re.match(r"^[*\s]*(\w+)", part.strip()).group(1))
        out[m.group(1)] = fields
    return out


def header_functions(name):
    macro = "DENER_API" if name == "dener" else "DENER_RENDER_API"
    return set(re.findall(r"\b%s\s+[\w\s\*]*?\b(dener_\w+)\s*\(" % macro, header_text(name)))


def test_every_struct_of_the_headers_is_mirrored_field_for_field():
    # The config structs are built from the library's reflection: this also checks that the
    # library describes every member dener.h has, in order.
    by_c_name = {v: k for k, v in S.c_names().items()}
    structs = {**header_structs("dener"), **header_structs("render")}
    assert len(structs) >= 13
    assert set(structs) == set(by_c_name), "structs in the headers without a mirror, or the reverse"
    for c_name, fields in structs.items():
        assert [f for f, _ in by_c_name[c_name]._fields_] == fields, c_name


def test_every_entry_point_is_declared():
    for name, table in (("dener", _lib.DENER_FUNCTIONS), ("render", _lib.RENDER_FUNCTIONS)):
        declared = header_functions(name)
        assert len(declared) > 15
        assert declared - set(table) == set(), "%s.h functions the binding does not declare" % name
        assert set(table) - declared == set(), "functions the binding declares that %s.h has not" % name


def test_offsets_and_sizes_match_the_c_compiler():
    program = os.environ.get("DENER_TEST_LAYOUT_PROGRAM")
    if not program:
        pytest.skip("DENER_TEST_LAYOUT_PROGRAM is not set (ctest sets it)")
    layout = json.loads(subprocess.check_output([program]))
    # The probe prints the written-out mirrors; the config structs and RenderOptions are checked
    # against the libraries' own offsets and sizes when they are built (_structs.config_struct),
    # and those are tied to the headers at compile time (DENER_TABLE_MATCHES).
    assert set(layout) == set(S.C_NAMES.values())
    for struct, c_name in S.C_NAMES.items():
        c = layout[c_name]
        assert C.sizeof(struct) == c["size"], c_name
        assert [f for f, _ in struct._fields_] == list(c["fields"]), c_name
        for f, _ in struct._fields_:
            assert getattr(struct, f).offset == c["fields"][f], "%s.%s" % (c_name, f)


def test_the_library_accepts_the_mirrors_sizes(raw, render_lib):
    # *_config_default rejects a struct_size it does not know (DENER_ERR_STRUCT_SIZE).
    for struct, fn, lib in ((S.WorldConfig, "dener_world_config_default", raw),
                            (S.VecEnvConfig, "dener_vecenv_config_default", raw),
                            (S.TrainerConfig, "dener_trainer_config_default", raw),
                            (S.EvalConfig, "dener_eval_config_default", raw),
                            (S.RunConfig, "dener_run_config_default", raw),
                            (S.DeployConfig, "dener_deploy_config_default", raw),
                            (S.RenderOptions, "dener_render_options_default", render_lib)):
        s = struct()
        getattr(lib, fn)(C.byref(s), C.sizeof(s))
        assert s.struct_size == C.sizeof(struct)
