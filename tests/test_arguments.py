"""Every public function of the library checks its arguments before any work (issue 20, class 2).

The functions are collected from the packages (every module of wheelhop.model, wheelhop.ocp and
wheelhop.analysis.studies: their module-level public functions, and the public methods of the
classes wheelhop.model exports and the README's and the docs' examples import), not listed by hand. Each is called with one argument at a time set
to values its rule refuses (a wrong type, and values out of range where the rule is a range); the
call must raise ParameterError naming that argument, before any work (the other arguments are not
even given). Then the issue's own examples, as regressions.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
from collections.abc import Callable, Iterator

import numpy as np
import pytest
from doc_sources import doc_texts

import wheelhop.analysis.studies
import wheelhop.model
import wheelhop.ocp
from wheelhop.model.arguments import FREQUENCIES, WRONG, Either, FieldRule, checked, field_rule, instance_of, one_of, optional
from wheelhop.model.errors import ParameterError

# Functions left unchecked on purpose, each with its reason. Everything else public must be checked.
EXCLUDED = {
    # the rules themselves: the fields' declarations and checkers (model/arguments.py builds on them)
    "wheelhop.model.fields.quantity": "declares a field (a dataclass default), checked by the class that uses it",
    "wheelhop.model.fields.integer": "declares a field",
    "wheelhop.model.fields.choice": "declares a field",
    "wheelhop.model.fields.check_value": "is the rule checker",
    "wheelhop.model.fields.parse_text": "is the rule checker's parser",
    "wheelhop.model.fields.checked_fields": "introspects a dataclass (a class, by construction)",
    "wheelhop.model.fields.parse_assignments": "parses NAME=VALUE strings and names each one itself",
    "wheelhop.model.fields.parse_toml": "parses text, naming the source itself",
    "wheelhop.model.arguments.shown": "formats any value for a message",
    "wheelhop.model.arguments.refuse": "builds the error",
    "wheelhop.model.arguments.check": "is the check",
    "wheelhop.model.arguments.checked": "is the decorator",
    "wheelhop.model.arguments.real": "builds a rule",
    "wheelhop.model.arguments.integer_in": "builds a rule",
    "wheelhop.model.arguments.field_rule": "builds a rule (raises ParameterError for a field without one)",
    "wheelhop.model.arguments.instance_of": "builds a rule",
    "wheelhop.model.arguments.one_of": "builds a rule",
    "wheelhop.model.arguments.either": "builds a rule",
    "wheelhop.model.arguments.by": "builds a rule",
    "wheelhop.model.arguments.optional": "builds a rule",
    "wheelhop.model.arguments.rule_from_hint": "builds a rule",
    # inner numerical kernels, called once per step or per quadrature point by checked callers: a
    # check would cost as much as the work
    "wheelhop.model.solvers.rk4.rk4": "kernel, per step",
    "wheelhop.model.solvers.exponential.etdrk4_step": "kernel, per step",
    "wheelhop.model.physics.crossing.harmonics": "kernel, per quadrature point",
    # symbolic building blocks of a contact law: called by the library on the model's expressions or on a
    # duck-typed view of them (a vehicle's contact output), never on a user's value
    "wheelhop.model.physics.contact.ContactLaw.guard": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.ContactLaw.contact_guard": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.ContactLaw.flight_guard": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.ContactLaw.smooth_state": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.Unilateral.flight_guard": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.Unilateral.smooth_state": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.PaperRule.flight_guard": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.PaperRule.smooth_state": "CasADi expressions of the model",
    "wheelhop.model.physics.contact.Bonded.smooth_state": "CasADi expressions of the model",
    # symbolic building blocks of a road profile: their arguments are CasADi symbols the library makes
    "wheelhop.model.physics.profile.RoadProfile.symbolic": "abstract; CasADi symbols only",
    "wheelhop.model.physics.profile.TabularProfile.symbolic": "CasADi symbols only",
}

# Public methods found unchecked when the walk began reading the docs' imports as well as the README's
# (the user guide's sweep example imports Config and RunSetup): a known gap, expected to fail until the
# library checks them (strict: the test then passes and says to remove the entry).
UNCHECKED: dict[str, str] = {}  # public functions known not to check their arguments (none)

PACKAGES = (wheelhop.model, wheelhop.ocp, wheelhop.analysis.studies)


def _modules() -> Iterator[object]:
    for pkg in PACKAGES:
        for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + "."):
            yield importlib.import_module(info.name)


def _own(fn: Callable[..., object]) -> bool:
    """Written in the source (not a dataclass's generated __init__)."""
    code = getattr(inspect.unwrap(fn), "__code__", None)
    return code is not None and not code.co_filename.startswith("<")


def _readme_names() -> Iterator[object]:
    """The names the examples of the README and of the docs' pages import (``from wheelhop.X import a, b``,
    also as an indented doctest line)."""
    for text in doc_texts().values():
        for module, names in re.findall(r"^[ \t]*(?:>>> )?from (wheelhop[\w.]*) import ([\w, ]+)$", text, re.M):
            for name in names.split(","):
                yield getattr(importlib.import_module(module), name.strip())


def _exported_classes() -> list[type]:
    """The classes wheelhop.model exports and the README's and the docs' examples import (errors aside)."""
    found = [getattr(wheelhop.model, name) for name in wheelhop.model.__all__] + list(_readme_names())
    return list(dict.fromkeys(c for c in found if inspect.isclass(c) and not issubclass(c, BaseException)))


def public_functions() -> dict[str, tuple[Callable[..., object], bool]]:
    """{qualified name: (function, is a method)} of every public function and method."""
    found: dict[str, tuple[Callable[..., object], bool]] = {}
    for module in _modules():
        for name, obj in vars(module).items():
            if not name.startswith("_") and inspect.isfunction(obj) and obj.__module__ == module.__name__:
                found[f"{module.__name__}.{name}"] = (obj, False)
    for cls in _exported_classes():
        for name, obj in vars(cls).items():
            fn = obj.__func__ if isinstance(obj, (classmethod, staticmethod)) else obj
            if (not name.startswith("_") or name == "__init__") and inspect.isfunction(fn) and _own(fn):
                found[f"{cls.__module__}.{cls.__qualname__}.{name}"] = (fn, not isinstance(obj, staticmethod))
    return found


def _parameters(fn: Callable[..., object]) -> list[inspect.Parameter]:
    return [p for name, p in inspect.signature(fn).parameters.items()
            if name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]  # fmt: skip


FUNCTIONS = public_functions()
CHECKED = {k: v for k, v in FUNCTIONS.items() if k not in EXCLUDED and _parameters(v[0])}


def test_the_walk_finds_the_library() -> None:
    """The collection is not empty by accident: it holds the README's functions and methods."""
    for name in ("wheelhop.model.physics.parameters.from_kmh", "wheelhop.analysis.studies.frequency.frequency_response",
                 "wheelhop.analysis.studies.random_road.rms_lyapunov", "wheelhop.ocp.optimal.preview.solve_full_preview",
                 "wheelhop.model.solvers.result.SimulationResult.rms", "wheelhop.model.physics.profile.TabularProfile.__init__"):  # fmt: skip
        assert name in CHECKED
    assert len(CHECKED) > 200
    assert set(EXCLUDED) <= set(FUNCTIONS), "an exclusion names no function: remove it"
    assert set(UNCHECKED) <= set(CHECKED), "a known gap names no collected function: remove it"


@pytest.mark.parametrize(
    "qualname",
    [pytest.param(name, marks=pytest.mark.xfail(strict=True, reason=UNCHECKED[name])) if name in UNCHECKED else name for name in sorted(CHECKED)],
)
def test_every_argument_is_checked(qualname: str) -> None:
    fn, method = CHECKED[qualname]
    rules = getattr(fn, "__rules__", None)
    assert rules is not None, f"{qualname} is public but not @checked"
    probes = 0
    for p in _parameters(fn):
        if p.name not in rules:  # no rule: the hint is Any, object or a type variable, or missing (any value is valid)
            assert p.annotation in ("Any", "object", "T", inspect.Parameter.empty), f"{qualname}({p.name}: {p.annotation}) has no rule"
            continue
        for bad in rules[p.name].bad_values():
            args = (None,) if method else ()  # self is never checked, and the body never runs
            with pytest.raises(ParameterError) as err:
                fn(*args, **{p.name: bad})
            assert err.value.field == p.name, f"{qualname}({p.name}={bad!r}) blamed {err.value.field}"
            assert p.name in str(err.value)
            probes += 1
    assert probes or not rules


# -- the mechanism ----------------------------------------------------------------------------------


def test_field_rules_are_the_fields_own() -> None:
    from wheelhop.model import Scenario
    from wheelhop.model.scenario import SPEED

    assert SPEED.meta == field_rule(Scenario, "V").meta
    with pytest.raises(ParameterError) as arg:
        SPEED.check("V", -1.0)
    with pytest.raises(ParameterError) as fld:
        Scenario(V=-1.0)
    assert str(arg.value) == str(fld.value) == "V = -1.0: must be > 0"


def test_only_given_arguments_are_checked_and_defaults_stay() -> None:
    calls = []

    @checked(n=FieldRule({"kind": "int", "unit": "-", "lower": 1, "upper": None, "hint": ""}), f=optional(FREQUENCIES))
    def fn(n: int, f: np.ndarray | None = None, name: str = "x") -> int:
        calls.append((n, f, name))
        return n

    assert fn(3) == 3 and fn(2, None) == 2 and fn(1, [1.0, 2.0], name="y") == 1
    assert len(calls) == 3
    for bad, rule in ((0, "must be an integer >= 1"), (True, "must be an integer >= 1"), ("3", "must be an integer >= 1")):
        with pytest.raises(ParameterError, match=f"^n = {bad!r}: {rule}$"):
            fn(bad)
    with pytest.raises(ParameterError, match=r"^f = \[0.0\]: every value must be > 0$"):
        fn(1, [0.0])
    with pytest.raises(ParameterError, match=r"^name = 3: must be a string \(got int\)$"):
        fn(1, name=3)
    with pytest.raises(TypeError):  # a call that does not fit is Python's own error
        fn(1, 2, 3, 4)
    assert len(calls) == 3  # nothing ran for a refused call


def test_long_values_are_shortened_and_choices_come_from_a_registry() -> None:
    from wheelhop.model.solvers.base import SOLVERS

    rule = one_of(SOLVERS)
    rule.check("method", "idas")
    with pytest.raises(ParameterError, match="^method = 'euler': must be one of auto, idas"):
        rule.check("method", "euler")
    with pytest.raises(ParameterError) as err:
        FREQUENCIES.check("f_hz", -np.arange(1.0, 10_000.0))
    assert len(str(err.value)) < 150 and "every value must be > 0" in str(err.value)
    assert isinstance(optional(instance_of("Parameters")), Either)
    with pytest.raises(ParameterError, match="must be a Parameters"):
        instance_of("Parameters").check("params", WRONG)


# -- the examples ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sys():  # noqa: ANN201 - a control.StateSpace
    from wheelhop.model import Parameters, Structure
    from wheelhop.model.linearise import linearise

    return linearise(Parameters(), Structure(N=2))


def test_silently_wrong_before(sys) -> None:  # noqa: ANN001
    from wheelhop.analysis.studies.frequency import frequency_response
    from wheelhop.analysis.studies.random_road import RoadSpectrum, rms_lyapunov
    from wheelhop.model import from_kmh

    with pytest.raises(ParameterError, match="^speed = -5: must be > 0$"):
        rms_lyapunov(sys, RoadSpectrum("C", -5))
    with pytest.raises(ParameterError, match="^f_hz = None: must be an array of real numbers$"):
        frequency_response(sys, None)
    with pytest.raises(ParameterError, match=r"^f_hz = \[-1.0\]: every value must be > 0$"):
        frequency_response(sys, [-1.0])
    with pytest.raises(ParameterError, match="^speed_kmh = '20': must be a real number$"):
        from_kmh("20")
    with pytest.raises(ParameterError, match="^speed_kmh = -5: must be > 0$"):
        from_kmh(-5)
    with pytest.raises(ParameterError, match="^speed = None: must be a real number$"):
        RoadSpectrum("C", None)
    assert from_kmh(36) == 10.0  # a valid call is unchanged


def test_raw_errors_before(sys) -> None:  # noqa: ANN001
    from wheelhop.analysis.studies.iri import iri
    from wheelhop.analysis.studies.modes import modes
    from wheelhop.analysis.studies.random_road import rms_lyapunov
    from wheelhop.model import Parameters, Scenario, Structure, TabularProfile, simulate
    from wheelhop.ocp.optimal.preview import solve_full_preview

    with pytest.raises(ParameterError, match=r"^sys = None: must be a StateSpace \(got NoneType\)$"):
        modes(None, Parameters())
    with pytest.raises(ParameterError, match=r"^road = 'C': must be a RoadSpectrum \(got str\)$"):
        rms_lyapunov(sys, "C")
    with pytest.raises(ParameterError, match=r"^case = 'x': must be a ControlCase \(got str\)$"):
        solve_full_preview("x")
    with pytest.raises(ParameterError, match="^distance = 'abc': must be an array of real numbers$"):
        TabularProfile("abc", "def")
    with pytest.raises(ParameterError, match="^segment = 'x': must be a real number$"):
        iri(np.arange(10.0), np.zeros(10), segment="x")
    with pytest.raises(ParameterError, match=r"^segment = -1.0: must be a length > 0 \[m\]$"):
        iri(np.arange(10.0), np.zeros(10), segment=-1.0)
    result = simulate(Parameters(), Scenario(tmax=0.02), structure=Structure(N=1))
    with pytest.raises(ParameterError, match="^t_from = 'a': must be a real number$"):
        result.rms("acc", "a", "b")
    with pytest.raises(ParameterError, match="^points = -1: must be an integer >= 2$"):
        result.beam_field(points=-1)
    assert result.beam_field(points=5)[0].shape == (5,)  # and a valid call still works


def test_dataclass_constructors_are_covered_by_their_fields() -> None:
    """The exported classes without their own __init__ are dataclasses whose fields carry the rules."""
    from wheelhop.model.fields import Checked

    for cls in _exported_classes():
        if dataclasses.is_dataclass(cls) and "__init__" in vars(cls) and not _own(vars(cls)["__init__"]):
            if any("kind" in f.metadata for f in dataclasses.fields(cls)):
                assert issubclass(cls, Checked), cls
