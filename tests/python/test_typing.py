"""Every public name of the package is typed and documented: each module has a docstring, and
every public class, function, method and property it defines has a docstring and annotations
on all its parameters and its return. (python.mypy checks that the annotations are right,
when Debian's python3-mypy is installed.) The package ships py.typed, so type checkers use them.

SKIP lists the modules not typed yet; it only ever shrinks, and it must be the same list as the
mypy overrides in bindings/python/pyproject.toml."""
import importlib
import inspect
import pkgutil

import pytest

import dener
from conftest import SOURCE_DIR

PACKAGE_DIR = SOURCE_DIR / "bindings" / "python" / "dener"

# module -> why it is not checked yet
SKIP: dict = {}


def modules():
    names = ["dener"] + ["dener." + m.name for m in pkgutil.iter_modules(dener.__path__)]
    return [n for n in names if n not in SKIP]


def public_members(module):
    """(qualified name, object) of the public classes and functions `module` defines, and of
    the public methods and properties of those classes, inherited ones included."""
    out = []
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj):
            out.append((name, obj))
        elif inspect.isclass(obj):
            out.append((name, obj))
            seen = set()
            # Its own members and those it inherits from the package's classes (_Config's
            # update, copy, ... are WorldConfig's public API).
            for klass in obj.__mro__:
                if not klass.__module__.startswith("dener"):
                    continue
                for attr, member in vars(klass).items():
                    if attr.startswith("_") or attr in seen:
                        continue
                    seen.add(attr)
                    if isinstance(member, (classmethod, staticmethod)):
                        member = member.__func__
                    if inspect.isfunction(member) or isinstance(member, property):
                        out.append(("%s.%s" % (name, attr), member))
    return out


def missing_annotations(func, is_method):
    sig = inspect.signature(func)
    params = list(sig.parameters.values())
    if is_method and params and params[0].name in ("self", "cls"):
        params = params[1:]
    missing = [p.name for p in params if p.annotation is inspect.Parameter.empty]
    if sig.return_annotation is inspect.Signature.empty:
        missing.append("return")
    return missing


@pytest.mark.parametrize("module_name", modules())
def test_public_names_have_docstrings_and_annotations(module_name):
    module = importlib.import_module(module_name)
    problems = []
    if not (module.__doc__ or "").strip():
        problems.append("%s: no module docstring" % module_name)
    for qualname, obj in public_members(module):
        if inspect.isclass(obj):
            doc = obj.__dict__.get("__doc__")  # its own, not a base class's
        else:
            doc = inspect.getdoc(obj)  # a method may share the docstring of the one it overrides
        if not (doc or "").strip():
            problems.append("%s.%s: no docstring" % (module_name, qualname))
        if inspect.isclass(obj):
            continue
        func = obj.fget if isinstance(obj, property) else obj
        missing = missing_annotations(func, "." in qualname)
        if missing:
            problems.append("%s.%s: not annotated: %s" % (module_name, qualname, ", ".join(missing)))
    assert not problems, "\n".join(problems)


def test_every_module_is_checked_or_listed():
    on_disk = {"dener." + p.stem for p in PACKAGE_DIR.glob("*.py") if p.stem != "__init__"} | {"dener"}
    assert set(modules()) | set(SKIP) == on_disk
    assert set(SKIP) <= on_disk, "SKIP names a module that is gone: drop it"


def test_skip_list_matches_the_mypy_overrides():
    tomllib = pytest.importorskip("tomllib")
    with open(SOURCE_DIR / "bindings" / "python" / "pyproject.toml", "rb") as f:
        mypy = tomllib.load(f)["tool"]["mypy"]
    ignored = set()
    for override in mypy.get("overrides", []):
        if override.get("ignore_errors"):
            mods = override["module"]
            ignored |= {mods} if isinstance(mods, str) else set(mods)
    assert ignored == set(SKIP)


def test_py_typed_is_in_the_package():
    # (python.pip_install and python.installed check that both installs carry it.)
    assert (PACKAGE_DIR / "py.typed").is_file()
