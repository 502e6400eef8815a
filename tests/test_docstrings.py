"""The docstrings: numpydoc layout, every parameter documented, examples that run.

In the spirit of python-control's ``doc/test_docstrings.py``: every public callable of
the core modules, of :mod:`resetlab.plotting` and of the reproduction suite
:mod:`resetlab.paper` (the names in each module's ``__all__`` and the public methods of
the classes there) has a docstring that starts with a one-line summary, a ``Parameters``
section naming every parameter of its signature (``self``/``cls`` and ``*args``/``**kwargs``
aside) and a ``Returns`` section unless it returns None; the main public functions have an
``Examples`` section; and every example of these modules runs as a doctest.

numpydoc is not a dependency: the sections are found by plain parsing (a title line
underlined with dashes).
"""

from __future__ import annotations

import ast
import dataclasses
import doctest
import importlib
import inspect
import textwrap
import types
from pathlib import Path

import pytest

CORE_MODULES = (
    "resetlab",
    "resetlab.units",
    "resetlab.warnings",
    "resetlab._validate",
    "resetlab._lazy",
    "resetlab._fingerprint",
    "resetlab._crossings",
    "resetlab._brent",
    "resetlab._extras",
    "resetlab._files",
    "resetlab.lti",
    "resetlab.reset",
    "resetlab.cglp",
    "resetlab.hosidf",
    "resetlab.margins",
    "resetlab.signals",
    "resetlab.plant",
    "resetlab.loop",
    "resetlab.loopfile",
    "resetlab.stability",
    "resetlab.reliability",
    "resetlab.hysteresis",
    "resetlab.noise",
    "resetlab.frf",
    "resetlab.design",
    "resetlab.sweep",
    "resetlab.experiment",
    "resetlab.sim",
    "resetlab.sim.discrete",
    "resetlab.sim.kernel",
    "resetlab.sim.run",
)
#: The plotting helpers and the reproduction suite, checked as the core is.
SUITE_MODULES = (
    "resetlab.plotting",
    "resetlab.paper",
    "resetlab.paper.autodesign",
    "resetlab.paper.pareto",
    "resetlab.paper.constraints",
    "resetlab.paper.design_space",
    "resetlab.paper._spec_fields",
    "resetlab.paper.calibration",
    "resetlab.paper.cases",
    "resetlab.paper.claims",
    "resetlab.paper.compare",
    "resetlab.paper.designs",
    "resetlab.paper.figures",
    "resetlab.paper.measures",
    "resetlab.paper.report",
    "resetlab.paper.report_environment",
    "resetlab.paper.report_math",
    "resetlab.paper.report_notebooks",
    "resetlab.paper.report_scorecard",
    "resetlab.paper.report_structure",
    "resetlab.paper.report_view",
    "resetlab.paper.results",
    "resetlab.paper._formats",
    "resetlab.paper.prose",
    "resetlab.paper.runner",
    "resetlab.paper.scorecard",
    "resetlab.paper.scorecard_cli",
    "resetlab.paper.spec",
    "resetlab.paper.stage",
    "resetlab.paper.tuning",
    "resetlab.paper.virtual_stage",
)
MODULES = CORE_MODULES + SUITE_MODULES

#: Callables that must show an Examples section (qualified by their defining module).
NEED_EXAMPLES = (
    "resetlab.reset.ResetElement",
    "resetlab.reset.clegg",
    "resetlab.reset.gfore",
    "resetlab.reset.pfore",
    "resetlab.hosidf.hosidf",
    "resetlab.cglp.CgLp",
    "resetlab.cglp.design_cglp",
    "resetlab.cglp.cglp_omega_r",
    "resetlab.loop.DualLoop",
    "resetlab.loop.ResetLoop",
    "resetlab.loop.ResetLoop.open_loop",
    "resetlab.loop.ResetLoop.sensitivity",
    "resetlab.loop.ResetLoop.complementary",
    "resetlab.loop.ResetLoop.margins",
    "resetlab.loop.ResetLoop.bandwidth",
    "resetlab.loop.ResetLoop.pseudo_sensitivity",
    "resetlab.loop.ResetLoop.reset_stability",
    "resetlab.stability.theta_n",
    "resetlab.stability.reset_stability",
    "resetlab.reliability.trigger_reliability",
    "resetlab.hysteresis.PrandtlIshlinskii",
    "resetlab.hysteresis.PrandtlIshlinskii.apply",
    "resetlab.hysteresis.PrandtlIshlinskii.virgin",
    "resetlab.hysteresis.PrandtlIshlinskii.major_loop",
    "resetlab.hysteresis.PrandtlIshlinskii.width_ratio",
    "resetlab.hysteresis.PrandtlIshlinskii.first_harmonic",
    "resetlab.hysteresis.PrandtlIshlinskii.uniform",
    "resetlab.noise.noise_from_psd",
    "resetlab.noise.NoiseSpectrum",
    "resetlab.noise.NoiseSpectrum.rms",
    "resetlab.frf.load_frf",
    "resetlab.frf.save_frf",
    "resetlab.frf.as_frd",
    "resetlab.frf.fit_plant",
    "resetlab.frf.estimate_delay",
    "resetlab.design.design_shaping_max_phase",
    "resetlab.design.shaping_constraints",
    "resetlab.design.tune_loop",
    "resetlab.sweep.sweep",
    "resetlab.sweep.executor",
    "resetlab.sweep.plant_grid",
    "resetlab.margins.loop_margins",
    "resetlab.margins.bandwidth",
    "resetlab.margins.max_admissible_gain",
    "resetlab.lti.evaluate",
    "resetlab.lti.pi_controller",
    "resetlab.lti.notch",
    "resetlab.lti.nrc",
    "resetlab.lti.shaping_filter",
    "resetlab.lti.fit_rational",
    "resetlab.plant.ModalPlant",
    "resetlab.sim.discrete.discretise",
    "resetlab.sim.run.simulate",
    "resetlab.sim.run.simulate_many",
    "resetlab.sim.run.simulate_reset_element",
    "resetlab.signals.sine_reference",
    "resetlab.signals.harmonic",
    "resetlab.signals.mean_resets_per_period",
    "resetlab.experiment.measure_responses",
    "resetlab.experiment.tracking_rms",
    "resetlab.signals.rms",
    "resetlab.signals.fourier_coefficient",
    "resetlab.paper.cases.paper_case",
    "resetlab.paper.stage.load_stage",
    "resetlab.paper.spec.ControllerSpec",
    "resetlab.paper.spec.load_spec",
    "resetlab.paper.cases.paper_spec",
    "resetlab.paper.autodesign.design_case8",
    "resetlab.paper.pareto.nsga2",
    "resetlab.paper.pareto.objectives",
    "resetlab.paper.virtual_stage.VirtualStage",
    "resetlab.paper.virtual_stage.growth_exponent",
    "resetlab.paper.measures.margins",
    "resetlab.signals.log_widths",
    "resetlab.signals.log_share",
)

# -- collecting the public callables ------------------------------------------------------------
def _is_ours(obj: object) -> bool:
    mod = getattr(obj, "__module__", None) or ""
    return mod.startswith("resetlab")


def _members(cls: type) -> list[tuple[str, object]]:
    """Public methods and properties defined on ``cls`` itself (plus ``__call__``)."""
    out = []
    for name, attr in vars(cls).items():
        if name.startswith("_") and name != "__call__":
            continue
        if isinstance(attr, property | classmethod | staticmethod | types.FunctionType):
            out.append((name, attr))
    return out


def _public_callables() -> dict[str, tuple[object, str]]:
    """``qualified name -> (object, kind)`` with kind in function, class, method, property."""
    found: dict[str, tuple[object, str]] = {}
    for modname in MODULES:
        module = importlib.import_module(modname)
        for name in getattr(module, "__all__", ()):  # resetlab.paper.compare has none
            obj = getattr(module, name)
            if inspect.ismodule(obj) or not callable(obj) or not _is_ours(obj):
                continue
            qual = f"{obj.__module__}.{obj.__qualname__}"
            if qual in found:
                continue
            if inspect.isclass(obj):
                found[qual] = (obj, "class")
                for mname, attr in _members(obj):
                    kind = "property" if isinstance(attr, property) else "method"
                    found[f"{qual}.{mname}"] = (attr, kind)
            else:
                found[qual] = (obj, "function")
    return found


PUBLIC = _public_callables()


# -- parsing numpydoc -----------------------------------------------------------------------------
def _docstring(obj: object) -> str:
    if isinstance(obj, classmethod | staticmethod):
        obj = obj.__func__
    doc = obj.__doc__
    return inspect.cleandoc(doc) if doc else ""


def _sections(doc: str) -> dict[str, list[str]]:
    """Section title -> its lines (a title is a line underlined by dashes of its length)."""
    lines = doc.splitlines()
    out: dict[str, list[str]] = {}
    current = None
    i = 0
    while i < len(lines):
        line = lines[i]
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        title = line.strip()
        if title and set(nxt.strip()) == {"-"} and len(nxt.strip()) == len(title):
            current = title
            out[current] = []
            i += 2
            continue
        if current is not None:
            out[current].append(line)
        i += 1
    return out


def _documented_names(section: list[str]) -> set[str]:
    """Names of the entries (unindented lines ``name : type`` or ``a, b : type``)."""
    names: set[str] = set()
    for line in section:
        if not line.strip() or line[0].isspace():
            continue
        head = line.split(" : ", 1)[0]
        names.update(n.strip().lstrip("*") for n in head.split(","))
    return names


def _function(obj: object):
    """The plain function behind a method, classmethod, staticmethod or numba dispatcher."""
    if isinstance(obj, classmethod | staticmethod):
        obj = obj.__func__
    return getattr(obj, "py_func", obj)


def _signature_params(obj: object, kind: str, variadic: bool = False) -> list[str]:
    """Parameter names of the signature (``*args``/``**kwargs`` only with ``variadic``)."""
    func = obj if kind == "class" else _function(obj)
    try:
        sig = inspect.signature(func)
    except (TypeError, ValueError):  # builtins without a signature
        return []
    skip = () if variadic else (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    return [p.name for p in sig.parameters.values()
            if p.kind not in skip and p.name not in ("self", "cls")]


def _returns_none(obj: object) -> bool:
    """True if the annotation says None or (unannotated) no ``return`` gives a value."""
    func = _function(obj)
    ann = inspect.signature(func).return_annotation
    if ann is not inspect.Signature.empty:
        return ann in (None, "None")
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    body = tree.body[0]

    def values(node):  # return statements with a value, nested functions excluded
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                continue
            if isinstance(child, ast.Return) and child.value is not None:
                yield child
            yield from values(child)

    return not any(values(body))


def _dataclass_fields(obj: object) -> set[str]:
    return {f.name for f in dataclasses.fields(obj)} if dataclasses.is_dataclass(obj) else set()


# -- tests ------------------------------------------------------------------------------------
def test_every_module_of_the_library_is_checked():
    lib = Path(importlib.import_module("resetlab").__file__).resolve().parent
    found = set()
    for path in lib.rglob("*.py"):
        parts = ("resetlab", *path.relative_to(lib).with_suffix("").parts)
        found.add(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    assert found - set(MODULES) == set(), "modules the docstring test does not walk"


def test_the_walk_finds_the_core_and_the_suite():
    assert len(PUBLIC) > 100
    assert "resetlab.loop.ResetLoop.pseudo_sensitivity" in PUBLIC
    for modname in SUITE_MODULES:  # the package and compare define no callables of their own
        if modname not in ("resetlab.paper", "resetlab.paper.compare"):
            assert [q for q in PUBLIC if q.startswith(f"{modname}.")], f"nothing of {modname}"
    missing = [q for q in NEED_EXAMPLES if q not in PUBLIC]
    assert not missing, f"not found among the public callables: {missing}"


@pytest.mark.parametrize("qual", sorted(PUBLIC))
def test_docstring_layout(qual):
    obj, kind = PUBLIC[qual]
    doc = _docstring(obj)
    assert doc, f"{qual} has no docstring"
    lines = doc.splitlines()
    assert lines[0].strip() and lines[0] == lines[0].lstrip(), f"{qual}: no summary line"
    assert len(lines) == 1 or not lines[1].strip(), (
        f"{qual}: the summary must be one line followed by a blank line; got {lines[:2]}")
    assert lines[0].rstrip().endswith("."), f"{qual}: the summary must end with a period"
    if kind == "property":
        return  # described as an attribute: no parameters, no Returns section
    sections = _sections(doc)
    params = _signature_params(obj, kind)
    if params:
        documented = _documented_names(sections.get("Parameters", []))
        if kind == "class":  # a dataclass may document its fields as Attributes
            documented |= _documented_names(sections.get("Attributes", [])) & _dataclass_fields(
                obj)
        undocumented = [p for p in params if p not in documented]
        assert "Parameters" in sections or kind == "class", f"{qual}: no Parameters section"
        assert not undocumented, f"{qual}: parameters not documented: {undocumented}"
    if "Parameters" in sections:  # and none documented that the signature lacks
        known = set(_signature_params(obj, kind, variadic=True))
        extra = sorted(_documented_names(sections["Parameters"]) - known)
        assert not extra, f"{qual}: documented parameters not in the signature: {extra}"
    if kind != "class" and not _returns_none(obj):
        assert "Returns" in sections or "Yields" in sections, f"{qual}: no Returns section"


@pytest.mark.parametrize("qual", NEED_EXAMPLES)
def test_examples_exist(qual):
    obj, _ = PUBLIC[qual]
    examples = _sections(_docstring(obj)).get("Examples", [])
    assert any(line.lstrip().startswith(">>>") for line in examples), (
        f"{qual}: no Examples section with a doctest")


@pytest.mark.slow
@pytest.mark.parametrize("modname", MODULES)
def test_doctests(modname, capsys):
    module = importlib.import_module(modname)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             report=True)
    report = capsys.readouterr().out
    assert result.failed == 0, f"{result.failed} doctest(s) of {modname} failed:\n{report}"
