"""The package layout: imports go one way (core -> paper never), and the wheel works alone."""

import ast
import email.parser
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import tomllib
import zipfile
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

import resetlab

LIB = Path(resetlab.__file__).resolve().parent
CHECKOUT = LIB.parent.parent
PAPER = "resetlab.paper"
#: The top-level modules of the extras (and of the test tools): ``pip install resetlab``
#: installs none of them, so no core module may load one when it is imported.
EXTRA_MODULES = ("papermill", "nbformat", "nbconvert", "nbclient", "ipykernel", "IPython",
                 "jupyter_client", "jupyter_core", "dask", "distributed", "latex2mathml",
                 "jsonschema", "filelock", "pymoo")
#: ``[project] dependencies``: what ``pip install resetlab`` installs.
CORE_DEPENDENCIES = {"numpy", "scipy", "control", "matplotlib", "numba"}


def _module_name(path: Path) -> tuple[str, str]:
    """(module, package) of a file under lib/resetlab."""
    parts = ("resetlab", *path.relative_to(LIB).with_suffix("").parts)
    if parts[-1] == "__init__":
        return ".".join(parts[:-1]), ".".join(parts[:-1])
    return ".".join(parts), ".".join(parts[:-1])


def imported_modules(source: str, package: str) -> set[str]:
    """Every module an import statement of ``source`` may bind, made absolute: ``import a.b``
    gives a.b; ``from X import y`` gives X and X.y (y may be a submodule); relative X
    resolved against ``package``."""
    out = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
    return out


def _is_paper(module: str) -> bool:
    return module == PAPER or module.startswith(PAPER + ".")


@pytest.mark.parametrize("source, package, bad", [
    ("import resetlab.paper.cases", "resetlab", True),
    ("from resetlab.paper import paper_case", "resetlab", True),
    ("from . import paper", "resetlab", True),
    ("from .paper import cases", "resetlab", True),
    ("from ..paper.results import claim", "resetlab.sim", True),
    ("from .. import paper", "resetlab.sim", True),
    ("from . import lti, margins", "resetlab", False),
    ("from ..loop import DualLoop", "resetlab.sim", False),
    ("from .papers import x", "resetlab", False),  # another name that starts with 'paper'
])
def test_the_import_checker_sees_every_form(source, package, bad):
    assert any(_is_paper(m) for m in imported_modules(source, package)) is bad


def _core_files():
    """Every module of lib/resetlab except lib/resetlab/paper/."""
    return sorted(p for p in LIB.rglob("*.py") if p.relative_to(LIB).parts[0] != "paper")


@pytest.mark.slow
def test_core_modules_do_not_import_the_paper_suite():
    files = _core_files()
    assert LIB / "margins.py" in files and LIB / "sim" / "run.py" in files
    assert not any(p.relative_to(LIB).parts[0] == "paper" for p in files)
    bad = {}
    for path in files:
        module, package = _module_name(path)
        hits = sorted(m for m in imported_modules(path.read_text(), package) if _is_paper(m))
        if hits:
            bad[str(path.relative_to(LIB))] = hits
    assert not bad, f"core modules import {PAPER}: {bad}"


# -- imports that show the design --------------------------------------------------------------
def _resolve(node: ast.ImportFrom, package: str) -> str:
    if not node.level:
        return node.module
    base = package.split(".")
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _library_modules() -> dict[str, tuple[Path, str]]:
    """``module -> (file, package)`` for every module of lib/resetlab."""
    out = {}
    for path in sorted(LIB.rglob("*.py")):
        module, package = _module_name(path)
        out[module] = (path, package)
    return out


def private_imports(source: str, package: str) -> list[str]:
    """``module.name`` of each underscore name imported from a resetlab module (dunder names
    aside): a helper shared between modules is public in an underscore module."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            mod = _resolve(node, package)
            if mod == "resetlab" or mod.startswith("resetlab."):
                out += [f"{mod}.{a.name}" for a in node.names
                        if a.name.startswith("_") and not a.name.startswith("__")]
    return out


def function_imports(source: str, package: str) -> list[str]:
    """resetlab modules imported inside a function body (what a cycle is dodged with)."""
    out = []
    for fn in ast.walk(ast.parse(source)):
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            for node in ast.walk(fn):
                if isinstance(node, ast.ImportFrom):
                    mod = _resolve(node, package)
                    if mod == "resetlab" or mod.startswith("resetlab."):
                        out.append(f"{fn.name}: {mod}")
                elif isinstance(node, ast.Import):
                    out += [f"{fn.name}: {a.name}" for a in node.names
                            if a.name.split(".")[0] == "resetlab"]
    return out


def module_graph(modules: dict[str, tuple[Path, str]]) -> dict[str, set[str]]:
    """``module -> modules of the library it imports when it is imported``: the imports at
    its top level (``if TYPE_CHECKING`` blocks and ``if __name__ == "__main__"`` left out);
    ``from X import y`` is an edge to ``X.y`` when that is a module, else to ``X``."""
    graph = {}
    for module, (path, package) in modules.items():
        edges = set()
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.Import):
                edges |= {a.name for a in node.names if a.name in modules}
            elif isinstance(node, ast.ImportFrom):
                mod = _resolve(node, package)
                for a in node.names:
                    target = f"{mod}.{a.name}" if f"{mod}.{a.name}" in modules else mod
                    if target in modules and target != module:
                        edges.add(target)
        graph[module] = edges
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` (its modules in order, the first repeated), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state:
                found = visit(n)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


@pytest.mark.parametrize("source, package, private, inner", [
    ("from .sim.run import _as_discrete, simulate", "resetlab", ["resetlab.sim.run._as_discrete"],
     []),
    ("from ..loop import __version__, DualLoop", "resetlab.sim", [], []),
    ("def f():\n    from .stage import load_stage\n", "resetlab.paper", [],
     ["f: resetlab.paper.stage"]),
    ("def f():\n    import resetlab.plant\n    import argparse\n", "resetlab", [],
     ["f: resetlab.plant"]),
    ("def f():\n    from numpy import sin\n", "resetlab", [], []),
    # an optional dependency (an extra) is imported where it is used: allowed
    ("def f():\n    from distributed import Client\n    import nbformat\n", "resetlab", [],
     []),
])
def test_the_import_rules_see_every_form(source, package, private, inner):
    assert private_imports(source, package) == private
    assert function_imports(source, package) == inner


def test_the_cycle_finder_finds_a_cycle():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


@pytest.mark.slow
def test_no_private_name_is_imported_across_modules():
    bad = {m: private_imports(path.read_text(), package)
           for m, (path, package) in _library_modules().items()}
    assert not {m: v for m, v in bad.items() if v}


@pytest.mark.slow
def test_no_library_import_inside_a_function():
    bad = {m: function_imports(path.read_text(), package)
           for m, (path, package) in _library_modules().items()}
    assert not {m: v for m, v in bad.items() if v}


@pytest.mark.slow
def test_the_modules_import_each_other_without_a_cycle():
    modules = _library_modules()
    graph = module_graph(modules)
    assert "resetlab.paper.figures" in graph["resetlab.paper.scorecard_cli"]
    assert find_cycle(graph) is None


@pytest.mark.slow
def test_importing_the_core_does_not_load_the_paper_suite():
    """In a fresh interpreter: ``resetlab``, every core module and every lazy name of the
    package imported, neither resetlab.paper nor a module of an extra (papermill, Dask,
    nbformat, ...) is loaded: ``pip install resetlab`` (no extra) imports all of the core."""
    core = sorted(_module_name(p)[0] for p in _core_files())
    code = textwrap.dedent(f"""
        import importlib, sys
        import resetlab
        for m in {core!r}:
            importlib.import_module(m)
        for name in resetlab.__all__:  # the lazy loader's names
            getattr(resetlab, name)
        print(sorted(k for k in sys.modules if k.startswith({PAPER!r})))
        print(sorted(k for k in sys.modules if k.split(".")[0] in {EXTRA_MODULES!r}
                     or k.startswith("jupyter")))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert out.stdout.split("\n")[:2] == ["[]", "[]"], out.stdout
    assert "resetlab.plotting" in core and "resetlab.sim.kernel" in core
    assert "resetlab.sweep" in core and "resetlab.sim.run" in core


@pytest.mark.slow
def test_the_core_package_does_not_reach_the_paper_suite():
    """In a fresh interpreter: ``resetlab``'s lazy attributes do not include the suite (no
    ``resetlab.paper`` before it is imported), and ``import resetlab.paper`` binds it as the
    import system binds any subpackage; a lazy export and a submodule load on first use."""
    code = textwrap.dedent("""
        import sys
        import resetlab
        print(hasattr(resetlab, "paper"), "paper" in dir(resetlab), "paper" in resetlab.__all__)
        print(callable(resetlab.hosidf), type(resetlab.margins).__name__)
        import resetlab.paper
        print(resetlab.paper is sys.modules["resetlab.paper"], callable(resetlab.hosidf))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "MPLBACKEND": "Agg"})
    assert out.stdout.split("\n")[:3] == ["False False False", "True module", "True True"]


# -- the wheel, installed alone ------------------------------------------------------------------
_WHEEL_SCRIPT = """
import json, os, sys
import numpy as np
import resetlab
from resetlab.units import hz_to_rad

out = {"file": resetlab.__file__, "paper_loaded_by_core": "resetlab.paper" in sys.modules}
import resetlab.paper  # noqa: E402 (after the check above)
cg = resetlab.design_cglp(np.deg2rad(15), hz_to_rad(316.2), hz_to_rad(205.548), gamma=0.0)
out["phase_deg"] = float(np.rad2deg(np.angle(cg.hosidf(np.array([hz_to_rad(316.2)]))[0])))
loop = resetlab.paper.paper_case(7)
dt = resetlab.paper.SAMPLE_TIME
t, r = resetlab.sine_reference(hz_to_rad(100.0), 1.0, 0.05, dt)
res = resetlab.simulate(loop, r, dt)
out["finite"] = bool(np.all(np.isfinite(res.y)))
out["resets"] = int(res.reset_indices.size)
out["paper_file"] = resetlab.paper.__file__
out["stage"] = resetlab.paper.load_stage().to_dict()
try:
    resetlab.paper.results.find_root()
    out["find_root"] = None
except FileNotFoundError as exc:
    out["find_root"] = str(exc)
print(json.dumps(out))
"""


def _copy_source(dst: Path) -> Path:
    """The files the wheel is built from, copied: a build in the checkout would write
    build/lib/ and build/bdist.*/ into the checkout's build/ (make all's output folder)."""
    dst.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(CHECKOUT / name, dst / name)
    shutil.copytree(CHECKOUT / "lib", dst / "lib",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "*.pyc"))
    return dst


def _build_isolation_flags() -> list[str]:
    """``--no-build-isolation`` when this venv satisfies [build-system] requires, else []
    (pip then installs the build requirements into a temporary environment from the index).

    As set up by ``make venv`` the venv has setuptools 65.5, and pyproject.toml requires
    setuptools>=77 (its PEP 639 ``license = "MIT"`` string fails validation in older ones)."""
    from importlib.metadata import PackageNotFoundError, version

    from packaging.requirements import Requirement

    requires = tomllib.loads((CHECKOUT / "pyproject.toml").read_text())["build-system"]
    for text in requires["requires"]:
        req = Requirement(text)
        try:
            if not req.specifier.contains(version(req.name), prereleases=True):
                return []
        except PackageNotFoundError:
            return []
    return ["--no-build-isolation"]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """resetlab's wheel (``pip wheel --no-deps``) built from a copy of the sources, once for
    the tests of this module that install it."""
    tmp = tmp_path_factory.mktemp("wheel")
    assert not tmp.resolve().is_relative_to(CHECKOUT)
    src = _copy_source(tmp / "src")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    *_build_isolation_flags(), "-q", "-w", str(tmp / "dist"), str(src)],
                   check=True, cwd=tmp)
    (built,) = (tmp / "dist").glob("resetlab-*.whl")
    return built


def _venv_with(wheel: Path, venv: Path) -> tuple[Path, Path]:
    """A venv at ``venv`` without pip and without system site packages, ``wheel`` installed
    in it (without its dependencies) by the main venv's pip: ``(python, site-packages)``."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps",
                    "-q", str(wheel)], check=True, cwd=venv.parent)
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; "
                                "print(sysconfig.get_paths()['purelib'])"],
                               capture_output=True, text=True, check=True).stdout.strip())
    return py, site


def _clean_env() -> dict[str, str]:
    """This process's environment without what would point a run at the checkout."""
    env = {k: v for k, v in os.environ.items() if k not in ("RESETLAB_ROOT", "PYTHONPATH")}
    return {**env, "MPLBACKEND": "Agg"}


@pytest.mark.slow
def test_wheel_works_outside_the_checkout(wheel, tmp_path):
    assert not tmp_path.resolve().is_relative_to(CHECKOUT)
    # the dependencies come from the main venv's site-packages through a .pth file, which
    # site appends AFTER the venv's own site-packages (where the wheel is); the main venv's
    # editable-install .pth is not processed there (site reads .pth files of site dirs only)
    py, site = _venv_with(wheel, tmp_path / "venv")
    (site / "zz_resetlab_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    run = subprocess.run([str(py), "-c", _WHEEL_SCRIPT], capture_output=True, text=True,
                         cwd=tmp_path, env=_clean_env())
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    # the wheel was imported, not the checkout
    for key in ("file", "paper_file"):
        where = Path(out[key]).resolve()
        assert where.is_relative_to(site.resolve()), out[key]
        assert not where.is_relative_to(CHECKOUT), out[key]
    assert not out["paper_loaded_by_core"]
    assert out["phase_deg"] == pytest.approx(15.0, abs=1e-9)  # the design's closed form
    assert out["finite"] and out["resets"] > 0
    # the package data (the calibrated stage) is in the wheel and equals the checkout's
    from resetlab.paper import load_stage

    assert out["stage"] == json.loads(json.dumps(load_stage().to_dict()))
    # no checkout above the working directory and no RESETLAB_ROOT: a message saying what to do
    assert out["find_root"] is not None and "set RESETLAB_ROOT" in out["find_root"]
    assert "no resetlab checkout" in out["find_root"]


# -- the wheel without its extras ----------------------------------------------------------------
#: The line of README.md above its library example (the first ```python block after it).
LIBRARY_EXAMPLE = "<!-- library-example -->"


def library_example(readme: str) -> str:
    """The code of the README's library example: the first fenced ``python`` block after the
    line :data:`LIBRARY_EXAMPLE`, which must occur once."""
    lines = [line.strip() for line in readme.splitlines()]
    if lines.count(LIBRARY_EXAMPLE) != 1:
        raise ValueError(f"README.md must hold the line {LIBRARY_EXAMPLE!r} once, above the "
                         f"library example's ```python block; found it "
                         f"{lines.count(LIBRARY_EXAMPLE)} times")
    start = lines.index(LIBRARY_EXAMPLE)
    try:
        fence = lines.index("```python", start + 1)
        end = lines.index("```", fence + 1)
    except ValueError:
        raise ValueError(f"README.md has no complete ```python block after the line "
                         f"{LIBRARY_EXAMPLE!r}") from None
    return "\n".join(readme.splitlines()[fence + 1:end]) + "\n"


@pytest.mark.parametrize("readme, code", [
    (f"# x\n{LIBRARY_EXAMPLE}\nSome words.\n\n```python\nprint(1)\n\nprint(2)\n```\n"
     "```python\nprint(3)\n```\n", "print(1)\n\nprint(2)\n"),
    ("```python\nprint(0)\n```\n" f"{LIBRARY_EXAMPLE}\n```python\nprint(1)\n```\n",
     "print(1)\n"),
    (f"{LIBRARY_EXAMPLE}\n```python\nprint(1)\n", None),  # not closed
    ("```python\nprint(1)\n```\n", None),  # no marker
    (f"{LIBRARY_EXAMPLE}\n```python\nprint(1)\n```\n{LIBRARY_EXAMPLE}\n", None),  # twice
])
def test_the_library_example_is_read_from_the_readme(readme, code):
    if code is None:
        with pytest.raises(ValueError, match="library-example"):
            library_example(readme)
    else:
        assert library_example(readme) == code


def _requires_dist(wheel: Path) -> list[Requirement]:
    """The ``Requires-Dist`` lines of the wheel's METADATA."""
    with zipfile.ZipFile(wheel) as zf:
        (name,) = [n for n in zf.namelist() if n.endswith(".dist-info/METADATA")]
        meta = email.parser.BytesHeaderParser().parsebytes(zf.read(name))
    return [Requirement(text) for text in meta.get_all("Requires-Dist") or ()]


def _core_requirements(requirements: list[Requirement]) -> list[Requirement]:
    """Those without an ``extra == ...`` marker: what ``pip install resetlab`` installs."""
    return [r for r in requirements if r.marker is None or "extra" not in str(r.marker)]


def _closure(requirements: list[Requirement]) -> dict[str, metadata.Distribution]:
    """``name -> distribution`` of this venv for ``requirements`` and, recursively, theirs
    (those whose marker is false here left out, the extras a requirement names followed)."""
    found: dict[str, metadata.Distribution] = {}
    done: set[tuple[str, str]] = set()
    todo = list(requirements)
    while todo:
        req = todo.pop()
        name = canonicalize_name(req.name)
        if name not in found:
            found[name] = metadata.distribution(req.name)
        for extra in ("", *sorted(req.extras)):
            if (name, extra) not in done:
                done.add((name, extra))
                subs = [Requirement(t) for t in found[name].requires or ()]
                todo += [r for r in subs if r.marker is None
                         or r.marker.evaluate({"extra": extra})]
    return found


def _expose(distributions: dict[str, metadata.Distribution], folder: Path) -> list[str]:
    """A folder of symlinks to the distributions' top-level packages, modules, vendored
    ``*.libs`` folders and ``.dist-info`` folders (from their RECORDs); the names linked."""
    folder.mkdir()
    for name, dist in sorted(distributions.items()):
        assert dist.files, f"{name} has no RECORD: its files are unknown"
        site = Path(dist.locate_file(""))
        tops = {Path(f).parts[0] for f in dist.files}
        for top in sorted(tops - {"..", "__pycache__"}):
            if not top.endswith(".pth") and not (folder / top).exists():
                (folder / top).symlink_to(site / top)
    return sorted(p.name for p in folder.iterdir())


_LEAN_SCRIPT = """
import contextlib, io, json, pathlib, sys

extras, example = json.loads(sys.argv[1]), sys.argv[2]
out = {"importable": []}
for name in extras:
    try:
        __import__(name)
        out["importable"].append(name)
    except ImportError:
        pass
printed = io.StringIO()
with contextlib.redirect_stdout(printed):
    exec(compile(example, "README.md (library example)", "exec"), {"__name__": "__main__"})
out["example"] = printed.getvalue()

import resetlab, resetlab.sweep
out["file"] = resetlab.__file__
out["loaded"] = sorted(m for m in sys.modules if m.split(".")[0] in extras)


def error(call):
    try:
        call()
    except ImportError as exc:
        return str(exc)
    return None


def local_cluster():
    with resetlab.sweep.executor(workers=2):
        pass


out["executor"] = error(local_cluster)
out["sweep"] = error(lambda: resetlab.sweep.sweep(abs, [-1.0], workers=None))
out["serial"] = resetlab.sweep.sweep(abs, [-1.0, 2.0], workers=1)
# the suite: its package data without the extra; its notebooks' tools say what they need
import resetlab.paper, resetlab.paper.report_math, resetlab.paper.report_notebooks
out["stage"] = resetlab.paper.load_stage().to_dict()
out["math"] = error(lambda: resetlab.paper.report_math.tex_to_html("x"))
out["nbformat"] = error(lambda: resetlab.paper.report_notebooks.notebook_info(
    pathlib.Path("run.ipynb")))
import resetlab.paper.pareto
out["pymoo"] = error(lambda: resetlab.paper.pareto.nsga2(
    lambda x: ((x[0],), 0.0), [0.0], [1.0], n_objectives=1, pop_size=4, generations=1))
print(json.dumps(out))
"""


@pytest.mark.slow
def test_wheel_without_extras_runs_the_library_example(wheel, tmp_path):
    """``pip install resetlab``, nothing else: the wheel in a venv of its own that sees the
    core's dependencies (``Requires-Dist`` without an extra, and theirs) and nothing else
    of the main venv; the README's library example runs there, the extras are absent, and
    what needs one says which in one line."""
    assert not tmp_path.resolve().is_relative_to(CHECKOUT)
    example = library_example((CHECKOUT / "README.md").read_text(encoding="utf-8"))
    requires = _requires_dist(wheel)
    core = _core_requirements(requires)
    assert {canonicalize_name(r.name) for r in core} == CORE_DEPENDENCIES  # pip show's
    assert all(r.marker is None or r.marker.evaluate() for r in core)
    assert len(core) < len(requires)  # the extras are declared, as extras
    py, site = _venv_with(wheel, tmp_path / "venv")
    closure = _closure(core)
    linked = _expose(closure, tmp_path / "core-dependencies")
    assert {"numpy", "scipy", "control", "matplotlib", "numba", "llvmlite"} <= set(linked)
    assert any(n.endswith(".libs") for n in linked)  # numpy's, scipy's, pillow's vendored
    (site / "zz_resetlab_core_dependencies.pth").write_text(f"{tmp_path / 'core-dependencies'}\n")
    run = subprocess.run([str(py), "-c", _LEAN_SCRIPT, json.dumps(EXTRA_MODULES), example],
                         capture_output=True, text=True, cwd=tmp_path, env=_clean_env())
    assert run.returncode == 0, run.stderr
    out = json.loads(run.stdout)
    assert out["importable"] == [], f"the lean venv sees extras: {out['importable']}"
    assert "crossover" in out["example"], out["example"]
    where = Path(out["file"]).resolve()
    assert where.is_relative_to(site.resolve()) and not where.is_relative_to(CHECKOUT)
    assert out["loaded"] == []
    for key, call in (("executor", "resetlab.sweep.executor(workers=2)"),
                      ("sweep", "resetlab.sweep.sweep()")):
        assert out[key] is not None and "\n" not in out[key], out[key]
        assert out[key].startswith(f"{call} runs on ") and "resetlab[dask]" in out[key]
    assert out["serial"] == [1.0, 2.0]
    from resetlab.paper import load_stage  # the checkout's, to compare with

    assert out["stage"] == json.loads(json.dumps(load_stage().to_dict()))
    for key in ("math", "nbformat"):
        assert out[key] is not None and "\n" not in out[key], out[key]
        assert "needs the paper extra: pip install 'resetlab[paper]'" in out[key]
    assert out["pymoo"] is not None and "\n" not in out["pymoo"], out["pymoo"]
    assert out["pymoo"].startswith("resetlab.paper.pareto.nsga2 runs pymoo's NSGA-II, which "
                                   "needs the design extra: pip install 'resetlab[design]'")
