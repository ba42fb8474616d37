"""Config objects: a ctypes struct filled by the library's *_config_default, with keyword
overrides, enums by name and bounds checks on integer fields (ctypes would silently wrap an
out-of-range integer).

    cfg = WorldConfig(n_pursuers=10, protocol="knn", knn_k=2)
    cfg.obs_mode = "local"
    cfg.validate()              # the library's own checks; the message names the field

Reading an enum field gives its name ("knn"), a flag field a bool, an array field a tuple.
`cfg.c` is the underlying ctypes struct, for passing to C.

The libdener configs (WorldConfig, VecEnvConfig, TrainerConfig, DeployConfig, RunConfig) and
RenderOptions take their fields, enum names, flags, strings and docs from the libraries'
reflection (dener_config_field_info_get, dener_render_options_field_info_get), so they always
match the loaded library; `WorldConfig.describe()` lists them.
"""
from __future__ import annotations

import ctypes as C
import difflib
import numbers
from typing import Any, Dict, List, Mapping, Optional, Tuple, Type, TypeVar, Union

from . import _lib
from . import _structs as S
from .errors import InvalidArgument

_C = TypeVar("_C", bound="_Config")

_INT_RANGES: Dict[Any, Tuple[int, int]] = {
    C.c_int32: (-2**31, 2**31 - 1),
    C.c_int64: (-2**63, 2**63 - 1),
    C.c_uint32: (0, 2**32 - 1),
    C.c_uint64: (0, 2**64 - 1),
    C.c_uint8: (0, 255),
}


def _suggest(name: str, names: List[str]) -> str:
    close = difflib.get_close_matches(name, names, n=1)
    return " (did you mean %r?)" % close[0] if close else ""


def _to_int(field: str, value: Any, ctype: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError("%s must be an integer, not %s" % (field, type(value).__name__))
    lo, hi = _INT_RANGES[ctype]
    if not lo <= int(value) <= hi:
        raise InvalidArgument("%s = %d does not fit a%s %d-bit integer (the C field's type)"
                              % (field, value, "n unsigned" if lo == 0 else " signed", C.sizeof(ctype) * 8))
    return int(value)


def _to_float(field: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError("%s must be a number, not %s" % (field, type(value).__name__))
    return float(value)  # NaN and Inf pass: the library rejects them with its own message


class _LibraryStruct:
    """The class attributes _struct, _enums, _flags, _strings and _docs of a config the
    libraries describe, read from the reflection on first use (the library is loaded then, not
    at import)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.attr = name

    def __get__(self, obj: Any, owner: Type[_Config]) -> Any:
        meta = owner.__dict__.get("_meta_cache")
        if meta is None:
            infos = S.field_infos(owner._struct_name)
            meta = {
                "_struct": S.config_struct(owner._struct_name),
                "_enums": {f["name"]: {n: v for v, n in enumerate(f["names"])}
                           for f in infos if f["type"] == S.FIELD_ENUM},
                "_flags": frozenset(f["name"] for f in infos if f["type"] == S.FIELD_BOOL),
                "_strings": frozenset(f["name"] for f in infos if f["type"] == S.FIELD_STRING),
                "_docs": {f["name"]: f for f in infos},
            }
            setattr(owner, "_meta_cache", meta)
        return meta[self.attr]


class _Config:
    """Base of the config wrappers. Subclasses set _struct, _default (the C function),
    _enums, _flags, _strings and _render (which library); the configs the libraries describe set
    _struct_name and take the rest from the reflection (_LibraryStruct)."""

    _struct_name: str  # set by the configs the libraries describe
    _struct: Any = None
    _default: str = ""
    _validate: Optional[str] = None
    _enums: Any = {}
    _flags: Any = frozenset()
    _strings: Any = frozenset()
    _docs: Any = {}
    _render = False
    _c: Any
    _keep: Dict[str, bytes]

    def __init__(self, _c: Optional[C.Structure] = None, **overrides: Any) -> None:
        object.__setattr__(self, "_keep", {})
        if _c is None:
            c = self._struct()
            lib = _lib.render_lib() if self._render else _lib.dener_lib()
            getattr(lib, self._default)(C.byref(c), C.sizeof(c))
        else:
            c = self._struct()
            C.memmove(C.byref(c), C.byref(_c), C.sizeof(c))
        object.__setattr__(self, "_c", c)
        self.update(**overrides)

    @classmethod
    def fields(cls) -> List[str]:
        """The field names, in the C struct's order (struct_size excluded)."""
        return [f for f, _ in cls._struct._fields_ if f != "struct_size"]

    @classmethod
    def describe(cls) -> List[Dict[str, Any]]:
        """The library's description of every field (name, doc, type, range, default, enum
        names), as dicts in the struct's order."""
        if "_struct_name" not in cls.__dict__:
            raise NotImplementedError("%s is not described by the libraries' reflection" % cls.__name__)
        return [dict(cls._docs[f]) for f in cls.fields()]

    @property
    def c(self) -> Any:
        """The ctypes struct (struct_size set), to pass to C functions."""
        return self._c

    def _ctype(self, name: str) -> Any:
        for f, t in self._struct._fields_:
            if f == name and f != "struct_size":
                return t
        raise AttributeError("%s has no field %r%s" % (type(self).__name__, name, _suggest(name, self.fields())))

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_"):
            raise AttributeError(name)
        self._ctype(name)
        raw = getattr(self._c, name)
        if name in self._enums:
            for k, v in self._enums[name].items():
                if v == raw:
                    return k
            return raw  # a value this package has no name for: keep it visible
        if name in self._flags:
            return bool(raw)
        if name in self._strings:
            return None if raw is None else raw.decode("utf-8", "replace")
        if isinstance(raw, C.Array):
            return tuple(raw)
        return raw

    def __setattr__(self, name: str, value: Any) -> None:
        if name.startswith("_"):
            raise AttributeError("cannot set %r" % name)
        ctype = self._ctype(name)
        if name in self._enums:
            choices = self._enums[name]
            if isinstance(value, str):
                if value not in choices:
                    raise InvalidArgument("%s = %r is not one of %s"
                                          % (name, value, ", ".join(repr(k) for k in choices)))
                value = choices[value]
            else:
                value = _to_int(name, value, ctype)  # an unknown number is the library's to reject
        elif name in self._flags:
            if not isinstance(value, (bool, numbers.Integral)) or value not in (0, 1):
                raise InvalidArgument("%s = %r must be True or False" % (name, value))
            value = int(value)
        elif name in self._strings:
            if value is None:
                self._keep.pop(name, None)
            else:
                if not isinstance(value, str):
                    raise TypeError("%s must be a str or None, not %s" % (name, type(value).__name__))
                if "\0" in value:
                    raise InvalidArgument("%s contains a NUL character" % name)
                value = value.encode("utf-8")
                self._keep[name] = value  # the struct holds a pointer to these bytes
        elif issubclass(ctype, C.Array):
            try:
                items = list(value)
            except TypeError:
                raise TypeError("%s must be a sequence of %d values" % (name, ctype._length_)) from None
            if len(items) != ctype._length_:
                raise InvalidArgument("%s must have %d values, not %d" % (name, ctype._length_, len(items)))
            conv = (lambda v: _to_float(name, v)) if ctype._type_ is C.c_double else \
                (lambda v: _to_int(name, v, ctype._type_))
            value = ctype(*[conv(v) for v in items])
        elif ctype is C.c_double:
            value = _to_float(name, value)
        else:
            value = _to_int(name, value, ctype)
        setattr(self._c, name, value)

    def update(self: _C, **overrides: Any) -> _C:
        """Set several fields; returns self. An unknown name is a TypeError, as for a function's
        unexpected keyword argument."""
        for k, v in overrides.items():
            if k.startswith("_") or k not in self.fields():
                raise TypeError("unexpected keyword argument %r: %s has no field of that name%s"
                                % (k, type(self).__name__, _suggest(k, self.fields())))
            setattr(self, k, v)
        return self

    def copy(self: _C, **overrides: Any) -> _C:
        """An independent copy, with overrides applied."""
        other = type(self)(_c=self._c)
        for name, value in self._keep.items():
            setattr(other, name, value.decode("utf-8"))
        return other.update(**overrides)

    def as_dict(self) -> Dict[str, Any]:
        """Every field by name, as reading it gives it (enum names, bools, tuples, str)."""
        return {f: getattr(self, f) for f in self.fields()}

    def validate(self: _C) -> _C:
        """The library's checks without making anything; raises InvalidArgument naming the first
        offending field. Returns self."""
        if self._validate is None:
            raise NotImplementedError("%s has no validate function in the C ABI" % type(self).__name__)
        lib = _lib.render_lib() if self._render else _lib.dener_lib()
        getattr(lib, self._validate)(C.byref(self._c))
        return self

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Config) and type(other) is type(self) and self.as_dict() == other.as_dict()

    def __repr__(self) -> str:
        return "%s(%s)" % (type(self).__name__, ", ".join("%s=%r" % kv for kv in self.as_dict().items()))

    @classmethod
    def _coerce(cls: Type[_C], value: Union[_C, Dict[str, Any], None], overrides: Mapping[str, Any]) -> _C:
        """cls from None, an instance (copied) or a dict, with overrides applied."""
        if value is None:
            return cls(**overrides)
        if isinstance(value, cls):
            return value.copy(**overrides)
        if isinstance(value, dict):
            return cls(**{**value, **overrides})
        raise TypeError("expected a %s or a dict, not %s" % (cls.__name__, type(value).__name__))


class _LibraryConfig(_Config):
    """A config the libraries describe: its struct, enums, flags, strings and docs come from the
    reflection."""
    _struct = _LibraryStruct()
    _enums = _LibraryStruct()
    _flags = _LibraryStruct()
    _strings = _LibraryStruct()
    _docs = _LibraryStruct()


class WorldConfig(_LibraryConfig):
    """dener_world_config (see dener.h for every field and its default)."""
    _struct_name = "WorldConfig"
    _default = "dener_world_config_default"
    _validate = "dener_world_config_validate"


class VecEnvConfig(_LibraryConfig):
    """dener_vecenv_config: n_worlds, n_threads, auto_reset (checked when a VecEnv is made)."""
    _struct_name = "VecEnvConfig"
    _default = "dener_vecenv_config_default"


class TrainerConfig(_LibraryConfig):
    """dener_trainer_config (see dener.h for every field and its default)."""
    _struct_name = "TrainerConfig"
    _default = "dener_trainer_config_default"
    _validate = "dener_trainer_config_validate"


class RunConfig(_LibraryConfig):
    """dener_run_config: a run's episodes, checkpoint_every, eval_episodes and eval_seed (see
    dener.h; config files call the eval_* fields eval.episodes and eval.seed)."""
    _struct_name = "RunConfig"
    _default = "dener_run_config_default"
    _validate = "dener_run_config_validate"


class RenderOptions(_LibraryConfig):
    """dener_render_options (see render.h); colours are (r, g, b) tuples, title a str. Its fields
    come from libdener_render's reflection (dener_render_options_field_info_get)."""
    _struct_name = "RenderOptions"
    _default = "dener_render_options_default"
    _validate = "dener_render_options_validate"
    _render = True
