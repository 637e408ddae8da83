"""HDF5 project store: save and load FRFs and result objects losslessly.

Values are stored as HDF5 groups and datasets with a small ``__kind__``
attribute on each node, so nested dicts (any str/int/float keys), lists,
tuples, numpy arrays (complex, NaN, unicode), Python scalars, ``None`` and
objects with ``to_dict()`` / ``from_dict()`` come back exactly as saved.

Objects are tagged with ``"module:qualname"`` of their class.  On loading a
tag is resolved through an explicit allow-list: classes registered with
:func:`register_type`, and classes defined in ``ematk`` modules that provide
``from_dict``.  Nothing is unpickled or evaluated.

Writes are atomic (temporary file in the same folder, then rename), refuse
to replace an existing file unless ``overwrite=True``, and always refuse to
replace a file the data were read from (``inputs=`` or an FRF's
``metadata["source"]``).
"""

from __future__ import annotations

import importlib
import os
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ..errors import DataError, FormatError
from ._atomic import atomic_path, check_not_input

__all__ = ["save_store", "load_store", "register_type", "registered_types", "save", "load"]

_REGISTRY: dict[str, type] = {}
_FORMAT = "ematk-store"
_VERSION = 1


def _tag(cls: type) -> str:
    return f"{cls.__module__}:{cls.__qualname__}"


def register_type(cls: type) -> type:
    """Allow ``cls`` (with ``to_dict()`` and classmethod ``from_dict()``) in the store.

    Can be used as a class decorator.  Classes defined in ``ematk`` modules
    are allowed without registration.
    """
    if not (callable(getattr(cls, "to_dict", None)) and callable(getattr(cls, "from_dict", None))):
        raise DataError(f"{cls!r} needs to_dict() and from_dict() to be stored")
    _REGISTRY[_tag(cls)] = cls
    return cls


def registered_types() -> dict[str, type]:
    """Tags and classes registered explicitly."""
    return dict(_REGISTRY)


def _resolve(tag: str, path: str) -> type:
    if tag in _REGISTRY:
        return _REGISTRY[tag]
    module, _, qual = tag.partition(":")
    if not (module == "ematk" or module.startswith("ematk.")) or not qual or "." in qual:
        raise FormatError(f"object type {tag!r} is not in the store's allow-list", path=path)
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise FormatError(f"object type {tag!r}: module cannot be imported ({exc})", path=path) from exc
    cls = getattr(mod, qual, None)
    if not isinstance(cls, type) or not callable(getattr(cls, "from_dict", None)):
        raise FormatError(f"object type {tag!r} is not a storable ematk class", path=path)
    return cls


# ------------------------------------------------------------------ encoding
def _write(group, name: str, value: Any, key_attr: Any = None) -> None:
    import h5py

    def mark(obj, kind: str):
        obj.attrs["__kind__"] = kind
        if key_attr is not None:
            k, kt = key_attr
            obj.attrs["__key__"] = k
            obj.attrs["__keytype__"] = kt

    if value is None:
        mark(group.create_dataset(name, data=h5py.Empty("f")), "none")
    elif isinstance(value, bool | np.bool_):
        mark(group.create_dataset(name, data=np.bool_(value)), "bool")
    elif isinstance(value, int) and not isinstance(value, bool):
        if -(2**63) <= value < 2**63:
            mark(group.create_dataset(name, data=np.int64(value)), "int")
        else:
            mark(group.create_dataset(name, data=str(value), dtype=h5py.string_dtype()), "bigint")
    elif isinstance(value, float):
        mark(group.create_dataset(name, data=np.float64(value)), "float")
    elif isinstance(value, complex):
        mark(group.create_dataset(name, data=np.complex128(value)), "complex")
    elif isinstance(value, str):
        mark(group.create_dataset(name, data=value, dtype=h5py.string_dtype("utf-8")), "str")
    elif isinstance(value, bytes):
        mark(group.create_dataset(name, data=np.void(value)), "bytes")
    elif isinstance(value, np.generic):
        mark(group.create_dataset(name, data=np.asarray(value)), "npscalar")
    elif isinstance(value, np.ndarray):
        if value.dtype.kind == "U":
            ds = group.create_dataset(
                name, data=value.reshape(-1).astype(object), dtype=h5py.string_dtype("utf-8")
            )
            ds.attrs["__shape__"] = np.asarray(value.shape, dtype=np.int64)
            mark(ds, "str_array")
        elif value.dtype.kind in "biufcS":
            mark(group.create_dataset(name, data=value), "array")
        else:
            raise DataError(f"cannot store numpy arrays of dtype {value.dtype} (key {name!r})")
    elif isinstance(value, Mapping):
        g = group.create_group(name, track_order=True)
        mark(g, "dict")
        _write_mapping(g, value)
    elif isinstance(value, list | tuple):
        g = group.create_group(name, track_order=True)
        mark(g, "list" if isinstance(value, list) else "tuple")
        for i, v in enumerate(value):
            _write(g, str(i), v)
    elif callable(getattr(value, "to_dict", None)):
        cls = type(value)
        tag = _tag(cls)
        if tag not in _REGISTRY and not cls.__module__.startswith("ematk"):
            raise DataError(f"class {tag} is not registered with ematk.io.register_type")
        d = value.to_dict()
        if not isinstance(d, Mapping):
            raise DataError(f"{tag}.to_dict() did not return a dict")
        g = group.create_group(name, track_order=True)
        mark(g, "object")
        g.attrs["__type__"] = tag
        _write_mapping(g, d)
    else:
        raise DataError(f"cannot store a value of type {type(value).__name__} (key {name!r})")


def _write_mapping(g, mapping: Mapping) -> None:
    for i, (k, v) in enumerate(mapping.items()):
        if isinstance(k, bool) or not isinstance(k, str | int | float):
            raise DataError(f"dict keys must be str, int or float, got {k!r}")
        kt = "str" if isinstance(k, str) else "int" if isinstance(k, int) else "float"
        _write(g, f"i{i}", v, key_attr=(str(k) if kt != "float" else repr(k), kt))


def _read(obj, path: str) -> Any:
    import h5py

    kind = obj.attrs.get("__kind__")
    if isinstance(kind, bytes):
        kind = kind.decode()
    if kind is None:
        raise FormatError(f"store node {obj.name!r} has no type attribute", path=path)
    if isinstance(obj, h5py.Group):
        if kind in ("dict", "object"):
            d = {}
            for name in obj:
                child = obj[name]
                kt = child.attrs.get("__keytype__", "str")
                k = child.attrs.get("__key__", name)
                k = k.decode() if isinstance(k, bytes) else str(k)
                kt = kt.decode() if isinstance(kt, bytes) else kt
                key = int(k) if kt == "int" else float(k) if kt == "float" else k
                d[key] = _read(child, path)
            if kind == "object":
                tag = obj.attrs["__type__"]
                tag = tag.decode() if isinstance(tag, bytes) else str(tag)
                return _resolve(tag, path).from_dict(d)
            return d
        if kind in ("list", "tuple"):
            items = [_read(obj[str(i)], path) for i in range(len(obj))]
            return items if kind == "list" else tuple(items)
        raise FormatError(f"store group {obj.name!r} has unknown kind {kind!r}", path=path)
    if kind == "none":
        return None
    if kind == "str_array":
        raw = obj.asstr("utf-8")[()]
        shape = tuple(int(s) for s in obj.attrs["__shape__"])
        return np.array(raw, dtype=str).reshape(shape) if shape else np.array(str(raw))
    if kind == "str":
        return obj.asstr("utf-8")[()]
    if kind == "bigint":
        return int(obj.asstr()[()])
    value = obj[()]
    if kind == "bool":
        return bool(value)
    if kind == "int":
        return int(value)
    if kind == "float":
        return float(value)
    if kind == "complex":
        return complex(value)
    if kind == "bytes":
        return bytes(value.tobytes())
    if kind == "npscalar":
        return np.asarray(value)[()]
    if kind == "array":
        return np.asarray(value)
    raise FormatError(f"store dataset {obj.name!r} has unknown kind {kind!r}", path=path)


# ---------------------------------------------------------------------- API
def _sources(value: Any) -> Iterable[str]:
    meta = getattr(value, "metadata", None)
    if isinstance(meta, Mapping) and isinstance(meta.get("source"), str):
        yield meta["source"]
    if isinstance(value, Mapping):
        for v in value.values():
            yield from _sources(v)


def save_store(
    path: str | os.PathLike,
    items: Mapping[str, Any],
    *,
    overwrite: bool = False,
    inputs: Iterable[str | os.PathLike] = (),
) -> None:
    """Save named objects to an HDF5 project file, atomically.

    Parameters
    ----------
    path : path-like
        Output ``.h5`` file.
    items : mapping of str to object
        Values to store: FRFs, objects with ``to_dict()``/``from_dict()``,
        nested dicts / lists of arrays, numbers and strings.
    overwrite : bool
        Replace an existing file (default False: an existing file raises
        :class:`DataError`).
    inputs : iterable of path-like
        Files the data were read from; ``path`` may never be one of them
        (also checked against FRFs' ``metadata["source"]``).
    """
    import h5py

    if not isinstance(items, Mapping):
        raise DataError("items must be a mapping of names to objects")
    check_not_input(path, list(inputs) + [s for s in _sources(items) if os.path.exists(s)])
    with atomic_path(path, overwrite=overwrite) as tmp:
        with h5py.File(tmp, "w", track_order=True) as h5:
            h5.attrs["format"] = _FORMAT
            h5.attrs["version"] = _VERSION
            root = h5.create_group("items", track_order=True)
            root.attrs["__kind__"] = "dict"
            _write_mapping(root, items)


def load_store(path: str | os.PathLike) -> dict[str, Any]:
    """Load every object of an HDF5 project file written by :func:`save_store`."""
    import h5py

    path_s = os.fspath(path)
    try:
        h5 = h5py.File(path_s, "r")
    except OSError as exc:
        raise FormatError(f"not a readable HDF5 file: {exc}", path=path_s) from exc
    with h5:
        fmt = h5.attrs.get("format")
        fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
        if fmt != _FORMAT or "items" not in h5:
            raise FormatError("HDF5 file is not an ematk project store", path=path_s)
        try:
            return _read(h5["items"], path_s)
        except (KeyError, ValueError, TypeError, OSError, RuntimeError) as exc:
            raise FormatError(f"corrupt project store: {exc}", path=path_s) from exc


def save(path: str | os.PathLike, obj: Any, *, name: str = "item", overwrite: bool = False, inputs=()) -> None:
    """Save one object under ``name`` (see :func:`save_store`)."""
    save_store(path, {name: obj}, overwrite=overwrite, inputs=inputs)


def load(path: str | os.PathLike, name: str | None = None) -> Any:
    """Load one object: ``name`` or the only item of the store."""
    items = load_store(path)
    if name is None:
        if len(items) != 1:
            raise DataError(f"store holds {len(items)} items {sorted(items)}; pass name=")
        return next(iter(items.values()))
    if name not in items:
        raise DataError(f"store has no item {name!r} (have {sorted(items)})")
    return items[name]
