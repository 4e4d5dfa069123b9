"""``record``: a frozen dataclass that costs ~0.05 ms to create instead of ~1 ms.

``@dataclass(frozen=True)`` compiles six methods per class from source (``exec``), ~1 ms each class
on a busy machine; the check path defines ~60 of them, a sixth of the process. A record gets the
same fields (the dataclasses module makes them: ``fields``, ``asdict``, ``replace``, ``is_dataclass``
work), and the same ``__init__`` (signature included), ``__repr__``, ``__eq__``, ``__hash__`` and
frozen ``__setattr__``/``__delattr__`` as generic functions made once here instead of compiled per
class. What it does not support (keyword-only or ``init=False`` fields, ``InitVar``, ordering,
slots) it refuses. The behaviour is held to ``@dataclass(frozen=True)``'s by tests/test_record.py.
"""

from __future__ import annotations

import dataclasses
import inspect
from _thread import get_ident
from collections.abc import Callable
from operator import attrgetter
from typing import TYPE_CHECKING, Any, TypeVar, overload

if TYPE_CHECKING:
    from typing_extensions import dataclass_transform
else:
    def dataclass_transform(**_: object) -> Callable[[Any], Any]:
        return lambda f: f

C = TypeVar("C", bound=type)


class _Factory:
    """The default shown in a signature for a field with a default factory (as dataclasses shows)."""

    def __repr__(self) -> str:
        return "<factory>"


_FACTORY = _Factory()
_MISSING = dataclasses.MISSING


@overload
def record(cls: C, /) -> C: ...


@overload
def record(*, repr: bool = True, eq: bool = True) -> Callable[[C], C]: ...


@dataclass_transform(frozen_default=True, field_specifiers=(dataclasses.field, dataclasses.Field))
def record(cls: Any = None, /, *, repr: bool = True, eq: bool = True) -> Any:
    """``@dataclass(frozen=True, repr=repr, eq=eq)``, made without compiling code."""
    if cls is None:
        return lambda c: _make(c, repr, eq)
    return _make(cls, repr, eq)


def _make(cls: C, repr_: bool, eq: bool) -> C:
    doc = cls.__dict__.get("__doc__")
    if not doc:
        cls.__doc__ = "-"  # else dataclasses would describe the __init__ it sees now (object's)
    explicit_hash = cls.__dict__.get("__hash__", _MISSING)
    explicit_hash = not (explicit_hash is _MISSING or (explicit_hash is None and "__eq__" in cls.__dict__))
    own_init = "__init__" in cls.__dict__
    dataclasses.dataclass(init=False, repr=False, eq=False)(cls)  # the fields only: nothing compiled
    fields = dataclasses.fields(cls)
    for f in cls.__dict__["__dataclass_fields__"].values():
        if f not in fields or not f.init or f.kw_only:
            raise TypeError(f"record {cls.__qualname__}: {f.name!r} is not a plain field (a dataclass, then)")
    names = tuple(f.name for f in fields)
    required = 0
    for i, f in enumerate(fields):
        if f.default is _MISSING and f.default_factory is _MISSING:
            if required != i:
                raise TypeError(f"non-default argument {f.name!r} follows default argument")
            required += 1
    if not own_init:
        _set(cls, "__init__", _init(cls, fields, required))
        _put(cls, "__signature__", _Signature(fields))
    if repr_:
        _set(cls, "__repr__", _repr(tuple(f.name for f in fields if f.repr)))
    if eq:
        _set(cls, "__eq__", _eq(_key(tuple(f.name for f in fields if f.compare))))
        if not explicit_hash:
            hashed = tuple(f.name for f in fields if (f.compare if f.hash is None else f.hash))
            _put(cls, "__hash__", _named(cls, "__hash__", _hash(_key(hashed))))
    for name, fn in _frozen(cls, frozenset(names)):
        if name in cls.__dict__:
            raise TypeError(f"Cannot overwrite attribute {name} in class {cls.__name__}")
        _set(cls, name, fn)
    if not doc:
        cls.__doc__ = cls.__name__ + str(inspect.signature(cls)).replace(" -> None", "")
    return cls


def _named(cls: type, name: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    fn.__name__ = name
    fn.__qualname__ = f"{cls.__qualname__}.{name}"
    return fn


def _set(cls: type, name: str, fn: Callable[..., Any]) -> None:
    """Give ``cls`` the method ``name`` unless its body defines one (as dataclasses does)."""
    if name not in cls.__dict__:
        _put(cls, name, _named(cls, name, fn))


def _put(cls: type, name: str, value: object) -> None:
    setattr(cls, name, value)  # by name: what a record adds is not declared on the class


def _init(cls: type, fields: tuple[dataclasses.Field, ...], required: int) -> Callable[..., None]:
    """``__init__(self, field, ..., field=default, ...)``: each field set in order, then ``__post_init__``."""
    names = tuple(f.name for f in fields)
    position = {name: i for i, name in enumerate(names)}
    count = len(names)
    #: the fields with a default, in order: (default or factory, whether it is a factory)
    tail: tuple[tuple[Any, bool], ...] = tuple(
        (f.default_factory, True) if f.default_factory is not _MISSING else (f.default, False)
        for f in fields[required:])
    post_init = hasattr(cls, "__post_init__")
    put = object.__setattr__
    where = f"{cls.__qualname__}.__init__()"

    def bound(args: tuple, kwargs: dict[str, Any]) -> tuple:
        """The fields' values, in order, from positional and keyword arguments (TypeError as Python's)."""
        given = len(args)
        for name in kwargs:  # in the order CPython reports: keywords, then too many, then missing
            if name not in position:
                raise TypeError(f"{where} got an unexpected keyword argument {name!r}")
            if position[name] < given:
                raise TypeError(f"{where} got multiple values for argument {name!r}")
        if given > count:
            takes = f"from {required + 1} to {count + 1} positional arguments" if tail else (
                f"{count + 1} positional argument" + ("s" if count else ""))
            raise TypeError(f"{where} takes {takes} but {given + 1} were given")
        missing = [repr(name) for name in names[given:required] if name not in kwargs]
        if missing:
            listed = " and ".join(missing) if len(missing) < 3 else ", ".join(missing[:-1]) + ", and " + missing[-1]
            plural = "argument" if len(missing) == 1 else "arguments"
            raise TypeError(f"{where} missing {len(missing)} required positional {plural}: {listed}")
        values = list(args)
        for i in range(given, count):
            name = names[i]
            if name in kwargs:
                values.append(kwargs[name])
            else:
                default, factory = tail[i - required]
                values.append(default() if factory else default)
        return tuple(values)

    #: without factories, the defaults a call of n positional arguments leaves to fill in
    pads = None if any(factory for _, factory in tail) else {
        n: tuple(default for default, _ in tail[n - required:]) for n in range(required, count)}

    def values(args: tuple, kwargs: dict[str, Any]) -> tuple:
        """Every field's value, in order (a call that is not one positional argument per field)."""
        if not kwargs:
            if pads is not None:
                pad = pads.get(len(args))
                if pad is not None:
                    return args + pad
            elif required <= len(args) < count:
                return args + tuple([default() if factory else default for default, factory in
                                     tail[len(args) - required:]])
        elif not args and len(kwargs) == count and all(name in kwargs for name in names):
            return tuple([kwargs[name] for name in names])  # every field by keyword (dataclasses.replace)
        return bound(args, kwargs)

    if _plain_attributes(cls, names):
        def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
            if kwargs or len(args) != count:
                args = values(args, kwargs)
            self.__dict__.update(zip(names, args, strict=False))  # as object.__setattr__ of each (lengths equal)
            if post_init:
                self.__post_init__()
    else:
        def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
            if kwargs or len(args) != count:
                args = values(args, kwargs)
            for name, value in zip(names, args, strict=False):
                put(self, name, value)
            if post_init:
                self.__post_init__()

    return __init__


def _plain_attributes(cls: type, names: tuple[str, ...]) -> bool:
    """Whether setting each field is putting it into the instance's ``__dict__``: no slots, and no
    field's name a data descriptor (a property, a slot) of the class or a base."""
    if any("__slots__" in base.__dict__ for base in cls.__mro__):
        return False
    for name in names:
        for base in cls.__mro__:
            if name in base.__dict__:
                kind = type(base.__dict__[name])
                if hasattr(kind, "__set__") or hasattr(kind, "__delete__"):
                    return False
                break
    return True


class _Signature:
    """A record class's ``__signature__`` (what ``inspect.signature(cls)`` reads), made when first
    asked for: the parameters and annotations of the ``__init__`` dataclasses would compile."""

    def __init__(self, fields: tuple[dataclasses.Field, ...]) -> None:
        self._fields = fields
        self._made: inspect.Signature | None = None

    def __get__(self, instance: object, owner: type | None = None) -> inspect.Signature:
        if self._made is None:
            P = inspect.Parameter
            self._made = inspect.Signature(
                [P(f.name, P.POSITIONAL_OR_KEYWORD, annotation=f.type,
                   default=_FACTORY if f.default_factory is not _MISSING else
                   (P.empty if f.default is _MISSING else f.default)) for f in self._fields],
                return_annotation=None)
        return self._made


def _repr(names: tuple[str, ...]) -> Callable[[Any], str]:
    """``Name(field=value, ...)``; ``...`` for an instance met again inside its own repr."""
    running: set[tuple[int, int]] = set()

    def __repr__(self: Any) -> str:
        key = id(self), get_ident()
        if key in running:
            return "..."
        running.add(key)
        try:
            return self.__class__.__qualname__ + "(" + ", ".join(
                [f"{name}={getattr(self, name)!r}" for name in names]) + ")"
        finally:
            running.discard(key)

    return __repr__


def _key(names: tuple[str, ...]) -> Callable[[Any], tuple]:
    """self -> the tuple of those fields' values (a tuple also for one field, as dataclasses compares)."""
    if len(names) == 1:
        name = names[0]
        return lambda self: (getattr(self, name),)
    if not names:
        return lambda self: ()
    return attrgetter(*names)


def _eq(key: Callable[[Any], tuple]) -> Callable[[Any, Any], Any]:
    def __eq__(self: Any, other: Any) -> Any:
        if other.__class__ is self.__class__:
            return key(self) == key(other)
        return NotImplemented

    return __eq__


def _hash(key: Callable[[Any], tuple]) -> Callable[[Any], int]:
    def __hash__(self: Any) -> int:
        return hash(key(self))

    return __hash__


def _frozen(cls: type[Any], names: frozenset[str]) -> tuple[tuple[str, Callable[..., None]], ...]:
    """The frozen ``__setattr__`` and ``__delattr__``: fields (and anything on the class itself) refused."""
    def __setattr__(self: Any, name: str, value: Any) -> None:
        if type(self) is cls or name in names:
            raise dataclasses.FrozenInstanceError(f"cannot assign to field {name!r}")
        super(cls, self).__setattr__(name, value)

    def __delattr__(self: Any, name: str) -> None:
        if type(self) is cls or name in names:
            raise dataclasses.FrozenInstanceError(f"cannot delete field {name!r}")
        super(cls, self).__delattr__(name)

    return ("__setattr__", __setattr__), ("__delattr__", __delattr__)
