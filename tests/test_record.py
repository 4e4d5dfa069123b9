"""``gaitc._record.record`` behaves as ``@dataclass(frozen=True)``: the dataclass made from the same
class body is the oracle, for made-up bodies (every feature a record takes) and for every record class
in gaitc (its twin made by ``dataclass`` from the record's own fields and methods)."""

from __future__ import annotations

import copy
import dataclasses
import importlib
import inspect
import pickle
import pkgutil
import re
from dataclasses import MISSING, dataclass, field, fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import gaitc
from gaitc import _record
from gaitc._record import record

BODIES = {
    "defaults and factories": '''
class C:
    """A record."""
    a: int
    b: str = "x"
    c: list = field(default_factory=list, compare=False)
    d: float | None = field(default=None, repr=False)
    e: tuple = field(default=(), hash=False)
''',
    "post init": '''
class C:
    """Checks and normalises in __post_init__."""
    a: int
    b: tuple = ()
    def __post_init__(self):
        if self.a < 0:
            raise ValueError(f"a must be >= 0, not {self.a}")
        object.__setattr__(self, "b", tuple(self.b))
''',
    "no docstring": '''
class C:
    a: int
    b: dict = field(default_factory=dict)
''',
    "one field": '''
class C:
    """One field: compared as a one-tuple."""
    a: object
''',
    "no fields": '''
class C:
    """Nothing in it."""
''',
    "own eq": '''
class C:
    """Its own __eq__ (so Python set __hash__ to None in the body)."""
    a: int
    b: int = 0
    def __eq__(self, other):
        return isinstance(other, C) and self.a == other.a
''',
    "own hash and repr": '''
class C:
    """Its own __hash__ and __repr__."""
    a: int
    b: int = 0
    def __hash__(self):
        return 7
    def __repr__(self):
        return "mine"
''',
    "properties and a class attribute": '''
class C:
    """Methods, a property, an unannotated class attribute."""
    a: float
    b: float = 2.0
    unit = "m"
    @property
    def total(self):
        return self.a + self.b
''',
}

FLAGS = [{}, {"eq": False}, {"repr": False}, {"eq": False, "repr": False}]


def _made(body: str, decorator) -> type:
    space = {"field": field, "DECORATOR": decorator}
    exec(compile("from __future__ import annotations\n@DECORATOR\n" + body.strip() + "\n", "<body>", "exec"), space)
    return space["C"]


def _pair(body: str, flags: dict) -> tuple[type, type]:
    """The dataclass (the oracle) and the record of the same class body."""
    return (_made(body, dataclass(frozen=True, **flags)),
            _made(body, record(**flags) if flags else record))


def _outcome(call, *args, **kwargs):
    """What ``call(*args, **kwargs)`` gives: ("ok", value) or ("raised", exception type, message)."""
    try:
        return ("ok", call(*args, **kwargs))
    except Exception as exc:
        return ("raised", type(exc), str(exc))


def _class_facts(cls: type) -> dict:
    return {
        "signature": str(inspect.signature(cls)),
        "doc": cls.__doc__,
        "match_args": cls.__match_args__,
        "fields": [(f.name, f.type, f.default, f.default_factory is MISSING, f.repr, f.compare, f.hash, f.init)
                   for f in fields(cls)],
        "class defaults": {f.name: cls.__dict__.get(f.name, "absent") for f in fields(cls)},
        "hashable": cls.__hash__ is not None,
        "own": sorted(k for k in ("__init__", "__repr__", "__eq__", "__setattr__", "__delattr__")
                      if k in cls.__dict__),
        "qualnames": [getattr(cls.__dict__.get(k), "__qualname__", None) for k in ("__init__", "__repr__", "__eq__")],
        "is_dataclass": dataclasses.is_dataclass(cls),
    }


def _shown(obj) -> str:
    """repr without the addresses of objects shown by identity."""
    return re.sub(r" at 0x[0-9a-f]+", " at ADDRESS", repr(obj))


def _instance_facts(obj) -> dict:
    facts = {"repr": _shown(obj), "vars": vars(obj), "eq self": obj == obj, "eq copy": obj == copy.copy(obj),
             "eq other type": obj == object(), "deepcopy": _shown(copy.deepcopy(obj)),
             "replace": _shown(dataclasses.replace(obj)), "asdict": _outcome(lambda: dataclasses.asdict(obj)),
             "astuple": _outcome(lambda: dataclasses.astuple(obj))}
    if type(obj).__hash__ is not None:
        facts["hash"] = _outcome(lambda: "by identity" if hash(obj) == object.__hash__(obj) else hash(obj))
    for name in [f.name for f in fields(obj)] + ["other"]:
        facts[f"set {name}"] = _outcome(lambda name=name: setattr(obj, name, 1))
        facts[f"del {name}"] = _outcome(lambda name=name: delattr(obj, name))
    return facts


CALLS = [((1,), {}), ((1, "y"), {}), ((), {"a": 2}), ((3,), {"b": "z"}), ((1, "y", [1], 0.5, (2,)), {}),
         ((), {}), ((1, 2, 3, 4, 5, 6), {}), ((1,), {"a": 1}), ((1,), {"zz": 1}), ((-1,), {}),
         ((), {"b": "q"}), ((1.5, 2.5), {})]


@pytest.mark.parametrize("flags", FLAGS, ids=str)
@pytest.mark.parametrize("body", BODIES, ids=str)
def test_a_record_is_the_frozen_dataclass_of_its_body(body, flags):
    oracle, made = _pair(BODIES[body], flags)
    assert _class_facts(made) == _class_facts(oracle)
    for args, kwargs in CALLS:
        want, got = _outcome(oracle, *args, **kwargs), _outcome(made, *args, **kwargs)
        if want[0] == "raised":
            assert got == want, (args, kwargs)
            continue
        assert got[0] == "ok", (args, kwargs, got)
        assert _instance_facts(got[1]) == _instance_facts(want[1]), (args, kwargs)
        again = (made(*args, **kwargs), oracle(*args, **kwargs))
        assert (got[1] == again[0]) == (want[1] == again[1])
        if type(got[1]).__hash__ is not None:
            same = [_outcome(lambda one=one, two=two: hash(one) == hash(two))[:2]
                    for one, two in ((got[1], again[0]), (want[1], again[1]))]
            assert same[0] == same[1]


@settings(max_examples=60, deadline=None)
@given(args=st.lists(st.integers(-3, 3) | st.text(max_size=2), max_size=6),
       kwargs=st.dictionaries(st.sampled_from(["a", "b", "c", "d", "e", "f"]), st.integers(-3, 3), max_size=4))
def test_any_call_binds_or_fails_as_the_dataclass_does(args, kwargs):
    oracle, made = _pair(BODIES["defaults and factories"], {})
    want, got = _outcome(oracle, *args, **kwargs), _outcome(made, *args, **kwargs)
    if want[0] == "raised":
        assert got == want
    else:
        assert got[0] == "ok" and repr(got[1]) == repr(want[1]) and vars(got[1]) == vars(want[1])


def test_equality_of_array_fields_is_the_dataclasses_tuple_comparison():
    oracle, made = _pair(BODIES["one field"], {})
    a, b = np.arange(3.0), np.arange(3.0)
    assert made(a) == made(a) and oracle(a) == oracle(a)  # the same array: identity, no elementwise ==
    assert _outcome(lambda: made(a) == made(b))[:2] == _outcome(lambda: oracle(a) == oracle(b))[:2]


def test_a_recursive_repr_is_cut_as_the_dataclasses_one():
    oracle, made = _pair(BODIES["defaults and factories"], {})
    shown = []
    for cls in (oracle, made):
        obj = cls(1)
        obj.c.append(obj)
        shown.append(repr(obj))
    assert shown[0] == shown[1] == "C(a=1, b='x', c=[...], e=())"


def test_a_subclass_record_extends_its_base_as_a_dataclass_does():
    facts = []
    for decorate in (dataclass(frozen=True), record):
        base = _made(BODIES["post init"], decorate)
        sub = decorate(type("D", (base,), {"__annotations__": {"c": "int"}, "c": 5, "__doc__": "Sub."}))
        facts.append((str(inspect.signature(sub)), repr(sub(1, [2], 3)), sub(1) == sub(1), sub(1) == base(1),
                      _outcome(lambda sub=sub: sub(-1))))
    assert facts[0] == facts[1]


def test_a_field_over_a_data_descriptor_is_set_through_it():
    """object.__setattr__ (what a frozen dataclass's __init__ calls) goes through a base's property."""
    seen: list = []

    class Base:
        @property
        def a(self):
            return self.__dict__["_a"]

        @a.setter
        def a(self, value):
            seen.append(value)
            self.__dict__["_a"] = value * 2

    facts = []
    for decorate in (dataclass(frozen=True), record):
        seen.clear()
        cls = decorate(type("C", (Base,), {"__annotations__": {"a": "int", "b": "int"}, "b": 1, "__doc__": "C."}))
        obj = cls(5)
        facts.append((obj.a, obj.b, vars(obj), list(seen)))
    assert facts[0] == facts[1] == (10, 1, {"_a": 10, "b": 1}, [5])


def test_what_a_record_cannot_be_is_refused():
    for body in ('class C:\n    """kw only."""\n    a: int = field(default=1, kw_only=True)\n',
                 'class C:\n    """not in init."""\n    a: int = field(default=1, init=False)\n',
                 'class C:\n    """ordering."""\n    a: int = 1\n    b: int\n'):
        with pytest.raises(TypeError):
            _made(body, record)


def test_a_record_pickles_and_copies():
    from gaitc.types import Finding

    finding = Finding("torque", "error", "too much", joint=2, links=(1, 3), value=1.5)
    assert pickle.loads(pickle.dumps(finding)) == finding
    assert copy.deepcopy(finding) == finding and dataclasses.replace(finding, joint=3).joint == 3


def _records() -> list[type]:
    """Every record class in gaitc (its __repr__/__init__ made in gaitc/_record.py)."""
    found = []
    for info in pkgutil.walk_packages(gaitc.__path__, "gaitc."):
        if info.name == "gaitc.__main__" or info.name.startswith(("gaitc.sim", "gaitc.plot")):  # extras
            continue
        module = importlib.import_module(info.name)
        for value in vars(module).values():
            if (isinstance(value, type) and value.__module__ == info.name
                    and isinstance(value.__dict__.get("__signature__"), _record._Signature)):
                found.append(value)
    return found


RECORDS = _records()
MADE = {"__init__", "__repr__", "__eq__", "__hash__", "__setattr__", "__delattr__", "__signature__",
        "__dataclass_fields__", "__dataclass_params__", "__match_args__", "__dict__", "__weakref__"}


def _flags(cls: type) -> dict:
    """The repr/eq flags a record class was made with (which of its methods the record made)."""
    def made(name: str) -> bool:
        code = getattr(cls.__dict__.get(name), "__code__", None)
        return code is not None and code.co_filename == _record.__file__
    return {"repr": "__repr__" in cls.__dict__, "eq": made("__eq__") or made("__hash__")}


def _twin(cls: type) -> type:
    """The frozen dataclass of a record's own body: its annotations, defaults, methods and flags."""
    space = {k: v for k, v in cls.__dict__.items() if k not in MADE}
    for f in fields(cls):
        space[f.name] = field(default=f.default, default_factory=f.default_factory, repr=f.repr,
                              compare=f.compare, hash=f.hash, metadata=f.metadata)
    twin = type(cls.__name__, cls.__bases__, space)
    twin.__qualname__ = cls.__qualname__
    return dataclass(frozen=True, **_flags(cls))(twin)


def test_the_check_path_is_made_of_records():
    names = {f"{cls.__module__}.{cls.__qualname__}" for cls in RECORDS}
    assert {"gaitc.types.Report", "gaitc.types.Trajectory", "gaitc.types.Profile", "gaitc.errors.Location",
            "gaitc.check.limits.Motion", "gaitc.cli.common.GaitOptions"} <= names


@pytest.mark.parametrize("cls", RECORDS, ids=lambda c: f"{c.__module__}.{c.__qualname__}")
def test_every_record_class_is_its_dataclass_twin(cls):
    twin = _twin(cls)
    facts, want = _class_facts(cls), _class_facts(twin)
    assert facts == want


def _instances() -> list:
    """Records as the check makes them: the profile, the trajectory, the plan, the report."""
    from gaitc.check import run_checks
    from gaitc.gait.compiler import compile_gait
    from gaitc.kinds import KINDS
    from gaitc.targets import TARGETS

    traj, profile = compile_gait("sim16-wave")
    report = run_checks(traj, profile)
    found = [traj, traj.provenance, *traj.joints, profile, profile.controller, *profile.links, *profile.joints,
             *(j.servo for j in profile.joints), report, *report.findings, *report.joints,
             KINDS.get("traveling-wave"), TARGETS.get("csv")]
    return found + ([report.clearance] if report.clearance is not None else [])


def test_the_checks_records_repr_compare_and_hash_as_their_twins():
    for obj in _instances():
        twin = _twin(type(obj))(*[getattr(obj, f.name) for f in fields(obj)])
        assert repr(obj) == repr(twin)
        equal = [_outcome(lambda x=x: x == dataclasses.replace(x))[:2] for x in (obj, twin)]
        assert equal[0] == equal[1] and obj == obj
        if type(obj).__hash__ is not None:
            assert _outcome(hash, obj) == _outcome(hash, twin)
