#!/usr/bin/env python3
"""Checks that the structs of a current ABI dump (abidw XML) keep the layout of a baseline.

Usage: struct_layout.py BASELINE.abi CURRENT.abi

For every struct defined in the baseline (opaque, declaration-only handles aside), the current
dump must define a struct of that name whose data members begin with the baseline's, in the
same order, with the same names, offsets and types (type ids: abidw --type-id-style hash makes
them stable across dumps). Members may follow them only in a struct whose first member is
struct_size (dener's append-only rule: the library reads only the bytes the caller's struct_size
covers), and only at offsets past the baseline's size; any other struct keeps its size exactly
(e.g. dener_deploy_setpoint, an array element). Prints each violation; exit status 1 if any.

Why: abidiff is the primary check (tests/abi/abi.sh), but the libabigail suppression that lets
appended fields through (abi/dener.abignore) also hides reordered, renamed or retyped members
of the same structs; this closes that gap. Standard library only.
"""
import sys
import xml.etree.ElementTree as ET


def load(path):
    root = ET.parse(path).getroot()
    types = {}
    for el in root.iter():
        if "id" in el.attrib:
            types.setdefault(el.attrib["id"], el)
    structs = {}
    for el in root.iter("class-decl"):
        if el.get("is-declaration-only") == "yes" or "name" not in el.attrib:
            continue
        members = []
        for dm in el.findall("data-member"):
            var = dm.find("var-decl")
            members.append((var.get("name"), int(dm.get("layout-offset-in-bits", "0")), var.get("type-id")))
        structs.setdefault(el.get("name"), (int(el.get("size-in-bits", "0")), members))
    return types, structs


def type_name(types, tid, depth=0):
    """A readable name for a type id ('const char*', 'double[3]', 'int32_t')."""
    el = types.get(tid)
    if el is None or depth > 20:
        return tid
    tag = el.tag
    if tag in ("type-decl", "typedef-decl", "class-decl", "enum-decl", "union-decl"):
        return el.get("name", tid)
    inner = type_name(types, el.get("type-id"), depth + 1)
    if tag == "pointer-type-def":
        return inner + "*"
    if tag == "qualified-type-def":
        return ("const " if el.get("const") == "yes" else "") + ("volatile " if el.get("volatile") == "yes" else "") + inner
    if tag == "array-type-def":
        sub = el.find("subrange")
        return f"{inner}[{sub.get('length') if sub is not None else '?'}]"
    return f"{tag}:{inner}"


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    btypes, base = load(sys.argv[1])
    ctypes, cur = load(sys.argv[2])
    problems = []
    for name, (bsize, bmembers) in sorted(base.items()):
        if name not in cur:
            problems.append(f"struct {name}: no longer defined")
            continue
        csize, cmembers = cur[name]
        for i, (bm, cm) in enumerate(zip(bmembers, cmembers)):
            if bm[0] != cm[0] or bm[1] != cm[1] or bm[2] != cm[2]:
                problems.append(
                    f"struct {name}: member {i} was '{type_name(btypes, bm[2])} {bm[0]}' at bit {bm[1]}, "
                    f"is '{type_name(ctypes, cm[2])} {cm[0]}' at bit {cm[1]}")
                break
        else:
            if len(cmembers) < len(bmembers):
                problems.append(f"struct {name}: members removed ({len(bmembers)} -> {len(cmembers)})")
            elif len(cmembers) > len(bmembers):
                added = cmembers[len(bmembers):]
                if not bmembers or bmembers[0][0] != "struct_size":
                    problems.append(f"struct {name}: gained members {[m[0] for m in added]} but does not begin "
                                    "with struct_size, so callers' copies are too small")
                elif min(m[1] for m in added) < bsize:
                    problems.append(f"struct {name}: members {[m[0] for m in added]} start inside the old size")
            elif csize != bsize:
                problems.append(f"struct {name}: size changed from {bsize} to {csize} bits with the same members")
    for p in problems:
        print("struct_layout: " + p)
    if not problems:
        print(f"struct_layout: {len(base)} structs keep their baseline layout")
    return 1 if problems else 0


sys.exit(main())
