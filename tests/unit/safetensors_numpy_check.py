#!/usr/bin/env python3
"""Interop check of dener's safetensors files against an independent reader and writer that use
only the standard library and NumPy (no dener code, no `safetensors` package).

    safetensors_numpy_check.py UNIT_TESTS_EXE WORKDIR
        1. runs UNIT_TESTS_EXE --gtest_filter=SafetensorsInterop.WriteNumpyFixture, which writes
           WORKDIR/dener_written.safetensors; reads it here and checks every value, the layout
           (exact coverage, alignment) and the metadata;
        2. writes WORKDIR/numpy_written.safetensors here (tensors ordered by name only, unpadded
           header, metadata last: a different but valid layout) and runs
           SafetensorsInterop.ReadNumpyFixture, which checks the values in C++.
    safetensors_numpy_check.py --dump FILE
        prints the tensors of any safetensors file with the supported dtypes.

Exit status 0 on success, 1 on a mismatch, 77 when NumPy is not available (ctest
SKIP_RETURN_CODE).
"""
import json
import os
import struct
import subprocess
import sys

try:
    import numpy as np
except ImportError:
    print("numpy is not available for %s; skipping" % sys.executable)
    sys.exit(77)

DTYPES = {"F32": "<f4", "F64": "<f8", "I32": "<i4", "I64": "<i8", "U8": "u1", "U64": "<u8"}

# The fixture of tests/unit/test_safetensors.cpp (struct Fixture).
EXPECTED = {
    "actor.w": ("F32", [2, 3], [0.5, -1.25, 3.0, 2.0 ** -20, -0.0, float("inf")]),
    "step": ("I64", [], [-1234567890123]),
    "counts": ("U64", [3], [0, 1, 2 ** 64 - 1]),
    "idx": ("I32", [2, 2], [-1, 0, 2 ** 31 - 1, -(2 ** 31)]),
    "mask": ("U8", [5], [0, 1, 127, 128, 255]),
    "gamma": ("F64", [1], [0.95]),
    "empty": ("F32", [0, 4], []),
}
METADATA = {
    "format": "dener-interop-1",
    "quote": 'a"b\\c\nd\t/',
    "unicode": "\u0394\u2192\u2713 \u03c0",
}


class Mismatch(Exception):
    pass


def check(cond, msg):
    if not cond:
        raise Mismatch(msg)


def read_safetensors(path):
    """Parses a file; returns (header_len, metadata, {name: (dtype, shape, begin, end, array)})."""
    with open(path, "rb") as f:
        raw = f.read()
    check(len(raw) >= 8, "%s: shorter than 8 bytes" % path)
    (n,) = struct.unpack("<Q", raw[:8])
    check(8 + n <= len(raw), "%s: header length %d exceeds the file" % (path, n))
    header = json.loads(raw[8:8 + n].decode("utf-8"))
    check(isinstance(header, dict), "header is not an object")
    data = raw[8 + n:]
    metadata = header.pop("__metadata__", {})
    check(all(isinstance(v, str) for v in metadata.values()), "metadata values must be strings")
    tensors = {}
    spans = []
    for name, info in header.items():
        dtype, shape, (begin, end) = info["dtype"], info["shape"], info["data_offsets"]
        check(dtype in DTYPES, "%s: unsupported dtype %s" % (name, dtype))
        npdt = np.dtype(DTYPES[dtype])
        count = int(np.prod(shape, dtype=np.int64)) if shape else 1
        check(0 <= begin <= end <= len(data), "%s: offsets [%d, %d] outside the data" % (name, begin, end))
        check(end - begin == count * npdt.itemsize, "%s: size does not match dtype and shape" % name)
        arr = np.frombuffer(data, dtype=npdt, count=count, offset=begin).reshape(shape)
        tensors[name] = (dtype, shape, begin, end, arr)
        spans.append((begin, end, name))
    pos = 0
    for begin, end, name in sorted(spans):
        check(begin == pos, "%s: starts at %d, expected %d (overlap or hole)" % (name, begin, pos))
        pos = end
    check(pos == len(data), "the tensors cover %d of %d data bytes" % (pos, len(data)))
    return n, metadata, tensors


def check_fixture(path):
    n, metadata, tensors = read_safetensors(path)
    check(metadata == METADATA, "metadata %r != %r" % (metadata, METADATA))
    check(sorted(tensors) == sorted(EXPECTED), "tensors %s" % sorted(tensors))
    for name, (dtype, shape, values) in EXPECTED.items():
        got_dtype, got_shape, _, _, arr = tensors[name]
        check(got_dtype == dtype, "%s: dtype %s, expected %s" % (name, got_dtype, dtype))
        check(got_shape == shape and list(arr.shape) == shape, "%s: shape %s, expected %s" % (name, got_shape, shape))
        want = np.array(values, dtype=DTYPES[dtype]).reshape(shape)
        # Bitwise, so -0.0 and inf count.
        check(arr.tobytes() == want.tobytes(), "%s: values %s, expected %s" % (name, arr.tolist(), want.tolist()))
    return n, tensors


def check_dener_layout(path, n, tensors):
    """dener writes like the reference: padded header, every tensor aligned, dtype-major order."""
    with open(path, "rb") as f:
        raw = f.read()
    check(n % 8 == 0, "header length %d is not a multiple of 8" % n)
    text = raw[8:8 + n].decode("utf-8")
    check(text.rstrip(" ").endswith("}") and len(text) - len(text.rstrip(" ")) < 8,
          "the header is not JSON padded with fewer than 8 spaces")
    check(text.startswith('{"__metadata__":'), "metadata is not first in the header")
    for name, (dtype, _, begin, _, _) in tensors.items():
        size = np.dtype(DTYPES[dtype]).itemsize
        check((8 + n + begin) % size == 0, "%s is not aligned in the file" % name)
    rank = {"U64": 0, "I64": 1, "F64": 2, "F32": 3, "I32": 4, "U8": 5}
    by_offset = [nm for _, _, nm in sorted((t[2], t[3], nm) for nm, t in tensors.items())]
    expected = sorted(tensors, key=lambda nm: (rank[tensors[nm][0]], nm))
    check(by_offset == expected, "tensor order %s, expected %s" % (by_offset, expected))


def write_numpy_file(path):
    """An independent writer: name order only (so some tensors are unaligned), no padding,
    metadata last."""
    header = {}
    blobs = []
    offset = 0
    for name in sorted(EXPECTED):
        dtype, shape, values = EXPECTED[name]
        blob = np.array(values, dtype=DTYPES[dtype]).reshape(shape).tobytes()
        header[name] = {"dtype": dtype, "shape": shape, "data_offsets": [offset, offset + len(blob)]}
        offset += len(blob)
        blobs.append(blob)
    header["__metadata__"] = METADATA
    text = json.dumps(header, ensure_ascii=False).encode("utf-8")
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(text)))
        f.write(text)
        for blob in blobs:
            f.write(blob)
    check(header["step"]["data_offsets"][0] % 8 != 0, "the numpy file should have an unaligned tensor")


def run_gtest(exe, test, env_name, env_value):
    env = dict(os.environ)
    env[env_name] = env_value
    proc = subprocess.run([exe, "--gtest_filter=" + test], env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, universal_newlines=True, timeout=120)
    out = proc.stdout
    check(proc.returncode == 0, "%s failed (exit %d):\n%s" % (test, proc.returncode, out))
    check("[  PASSED  ] 1 test." in out and "SKIPPED" not in out, "%s did not run and pass:\n%s" % (test, out))


def main(argv):
    if len(argv) == 3 and argv[1] == "--dump":
        n, metadata, tensors = read_safetensors(argv[2])
        print("header %d bytes, metadata %s" % (n, json.dumps(metadata, ensure_ascii=False)))
        for name, (dtype, shape, begin, end, arr) in sorted(tensors.items()):
            print("%s %s %s [%d, %d] %s" % (name, dtype, shape, begin, end, arr.tolist()))
        return 0
    if len(argv) != 3:
        print(__doc__)
        return 2
    exe, workdir = argv[1], argv[2]
    os.makedirs(workdir, exist_ok=True)

    dener_file = os.path.join(workdir, "dener_written.safetensors")
    if os.path.exists(dener_file):
        os.remove(dener_file)
    run_gtest(exe, "SafetensorsInterop.WriteNumpyFixture", "DENER_SAFETENSORS_FIXTURE_OUT", dener_file)
    n, tensors = check_fixture(dener_file)
    check_dener_layout(dener_file, n, tensors)
    print("numpy reads %s: %d tensors, metadata and values match" % (dener_file, len(tensors)))

    numpy_file = os.path.join(workdir, "numpy_written.safetensors")
    write_numpy_file(numpy_file)
    check_fixture(numpy_file)  # our own writer agrees with our own reader
    run_gtest(exe, "SafetensorsInterop.ReadNumpyFixture", "DENER_SAFETENSORS_NUMPY_FILE", numpy_file)
    print("dener reads %s: values match" % numpy_file)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except Mismatch as e:
        print("MISMATCH: %s" % e)
        sys.exit(1)
