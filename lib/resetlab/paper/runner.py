"""Run a notebook of the suite with papermill, checking its parameters first.

``python -m resetlab.paper.runner STEM [-p NAME VALUE ...] [--out-dir DIR]``
executes ``notebooks/STEM.ipynb`` into ``DIR/notebooks/STEM.ipynb``, with
``out_dir`` set to ``DIR`` so that the notebook's results and figures land
beside it. ``DIR`` defaults to ``build/runs/STEM``: a run with other
parameters never writes into the results that ``make all`` compares.

What papermill does not do, the runner does:

- **Parameters are checked** before the kernel starts: a name the notebook
  does not define, a value of another type than the declared one (the type of
  the default, or the annotation ``name: list[float] | None = None`` for a
  parameter whose default is None), lists that must have equal lengths, and a
  parameter that has no effect with the others given (``-p gamma 0.9`` without
  a custom design) are refused with one line saying why. These rules are
  declared in the notebook's metadata, ``metadata.resetlab.parameters``:
  ``{"together": [[names...]], "same_length": [[names...]], "requires": {name:
  [names...]}}`` (all or none of a group, lists of one length; the lists of a
  ``same_length`` group that are given (or default) must have one length; a
  name only acts when its requirements are given).
- **An interrupted or failed run leaves no executed notebook.** The notebook
  is executed into a hidden temporary file beside the target and renamed only
  when every cell ran; so the executed notebook, the stamp of ``make all``,
  means "this notebook ran to the end". A failed run is kept as
  ``STEM.failed.ipynb`` for reading, and the error is printed in one line
  (for a mismatch with the paper: the failing rows with the paper's and our
  values). Ctrl-C ends the run with one line and exit code 130.
- **The kernel talks over IPC** (a socket file in a temporary folder), not
  TCP: nothing is exposed on the network, and the kernel's "running over
  TCP without encryption" warning does not appear.
"""

from __future__ import annotations

import ast
import os
import shutil
import sys
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .results import build_dir, find_root

__all__ = ["ParameterError", "NotebookFailed", "notebook_path", "declared_parameters",
           "parameter_rules", "check_parameters", "run_notebook", "main"]


class ParameterError(ValueError):
    """A notebook parameter is unknown, of the wrong type, or inconsistent with the others."""


class NotebookFailed(RuntimeError):
    """A cell of the notebook raised; ``kept`` is the partly executed copy kept for reading.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    ename : str
        The name of the exception the cell raised.
    evalue : str
        Its message.
    kept : pathlib.Path or None
        The partly executed copy (None if none was written).
    """

    def __init__(self, stem: str, ename: str, evalue: str, kept: Path | None) -> None:
        self.stem, self.ename, self.evalue, self.kept = stem, ename, evalue, kept
        where = f" (executed copy: {kept})" if kept else ""
        super().__init__(f"notebook {stem!r} failed: {ename}: {evalue}{where}")


def notebook_path(stem: str, root: Path | str | None = None) -> Path:
    """``<root>/notebooks/<stem>.ipynb``; raises if there is no such notebook.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    root : pathlib.Path or str, optional
        The checkout (default: :func:`~resetlab.paper.results.find_root`'s).

    Returns
    -------
    pathlib.Path
        The notebook's file.

    Raises
    ------
    ParameterError
        If ``stem`` is not a string naming a notebook of ``notebooks/`` (the message lists
        the known stems).
    FileNotFoundError
        If no checkout is found.
    """
    folder = find_root(root) / "notebooks"
    path = folder / f"{stem}.ipynb"
    if not isinstance(stem, str) or not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.ipynb"))
        raise ParameterError(f"stem must name a notebook in {folder}; got {stem!r}; "
                             f"known: {known}")
    return path


def _read(stem: str):
    import nbformat

    return nbformat.read(notebook_path(stem), as_version=4)


_TYPES: dict[str, Any] = {"float": float, "int": int, "bool": bool, "str": str, "list": list,
                          "None": type(None)}


def _annotation(node: ast.expr, stem: str, name: str) -> tuple:
    """``(type, element type)`` alternatives of a parameter annotation (a small subset)."""
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.BitOr):
        return _annotation(node.left, stem, name) + _annotation(node.right, stem, name)
    if isinstance(node, ast.Constant) and node.value is None:
        return ((type(None), None),)
    if isinstance(node, ast.Name) and node.id in _TYPES:
        return ((_TYPES[node.id], None),)
    if (isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name)
            and node.value.id == "list"):
        inner = _annotation(node.slice, stem, name)
        return ((list, inner),)
    raise ParameterError(f"notebook {stem!r}: parameter {name!r} has an annotation the runner "
                         f"does not read: {ast.unparse(node)!r}")


def declared_parameters(stem: str) -> dict[str, Any]:
    """Names and default values of the notebook's ``parameters`` cell.

    Parameters
    ----------
    stem : str
        The notebook's stem.

    Returns
    -------
    dict
        ``{name: default}`` in the cell's order.

    Raises
    ------
    ParameterError
        If there is no such notebook, or an annotation is one the runner does not read.
    ValueError
        If the notebook has not exactly one ``parameters`` cell, the cell holds anything but
        plain (optionally annotated) assignments of literals, or a parameter defaults to None
        without an annotation.
    """
    return {k: v for k, (v, _) in _declared(stem).items()}


def _declared(stem: str) -> dict[str, tuple[Any, tuple]]:
    nb = _read(stem)
    cells = [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(cells) != 1:
        raise ValueError(f"notebook {stem!r} must have exactly one 'parameters' cell")
    out: dict[str, tuple[Any, tuple]] = {}
    for node in ast.parse(cells[0].source).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(
                node.targets[0], ast.Name):
            name, default = node.targets[0].id, ast.literal_eval(node.value)
            kinds = None
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and node.value:
            name, default = node.target.id, ast.literal_eval(node.value)
            kinds = _annotation(node.annotation, stem, node.target.id)
        else:
            raise ValueError(f"notebook {stem!r}: parameters cell must hold plain assignments")
        if kinds is None:
            if default is None:
                raise ValueError(f"notebook {stem!r}: parameter {name!r} defaults to None and "
                                 "needs an annotation saying what it takes")
            kinds = ((type(default), _element(default)),)
        out[name] = (default, kinds)
    return out


def _element(default: Any) -> tuple | None:
    if isinstance(default, list) and default:
        return ((type(default[0]), _element(default[0])),)
    return None


def parameter_rules(stem: str) -> dict[str, Any]:
    """The notebook's declared rules between parameters (``metadata.resetlab.parameters``).

    Parameters
    ----------
    stem : str
        The notebook's stem.

    Returns
    -------
    dict
        ``"together"`` (groups of parameters given all or none), ``"same_length"`` (groups
        of list parameters of one length) and ``"requires"`` (``{name: [names it needs]}``);
        empty when the notebook declares none.

    Raises
    ------
    ParameterError
        If there is no such notebook.
    """
    rules = _read(stem).metadata.get("resetlab", {}).get("parameters", {})
    return {"together": [list(g) for g in rules.get("together", [])],
            "same_length": [list(g) for g in rules.get("same_length", [])],
            "requires": {k: list(v) for k, v in rules.get("requires", {}).items()}}


def _matches(value: Any, kinds: tuple) -> bool:
    for kind, inner in kinds:
        if kind is type(None):
            if value is None:
                return True
        elif kind is bool:
            if isinstance(value, bool):
                return True
        elif kind is float:
            if isinstance(value, int | float) and not isinstance(value, bool):
                return True
        elif kind is int:
            if isinstance(value, int) and not isinstance(value, bool):
                return True
        elif kind is list:
            if isinstance(value, list) and (inner is None or all(_matches(v, inner)
                                                                 for v in value)):
                return True
        elif isinstance(value, kind):
            return True
    return False


def _describe_kinds(kinds: tuple) -> str:
    def one(kind, inner):
        name = "None" if kind is type(None) else kind.__name__
        return f"list[{_describe_kinds(inner)}]" if kind is list and inner else name
    return " | ".join(one(k, i) for k, i in kinds)


def check_parameters(stem: str, parameters: Mapping[str, Any]) -> dict[str, Any]:
    """Refuse unknown names, values of another type, and inconsistent combinations.

    Parameters
    ----------
    stem : str
        The notebook's stem.
    parameters : mapping
        ``{name: value}`` to run it with.

    Returns
    -------
    dict
        A copy of ``parameters``.

    Raises
    ------
    ParameterError
        With one line naming the parameter, its value and what is allowed.
    ValueError
        If the notebook's ``parameters`` cell is malformed (:func:`declared_parameters`).
    """
    declared = _declared(stem)
    unknown = sorted(set(parameters) - set(declared))
    if unknown:
        raise ParameterError(f"notebook {stem!r} defines no parameter {unknown}; "
                             f"it defines {sorted(declared)}")
    for name, value in parameters.items():
        default, kinds = declared[name]
        if not _matches(value, kinds):
            raise ParameterError(f"parameter {name!r} of {stem!r} must be "
                                 f"{_describe_kinds(kinds)} (default {default!r}); got {value!r}")
    rules = parameter_rules(stem)
    given = {k for k, v in parameters.items() if v is not None}
    for group in rules["together"]:
        have = [g for g in group if g in given]
        if have and len(have) != len(group):
            missing = [g for g in group if g not in given]
            raise ParameterError(f"parameters {group} of {stem!r} go together: {have} given "
                                 f"without {missing}")
        lists = [parameters[g] for g in have if isinstance(parameters[g], list)]
        if len({len(v) for v in lists}) > 1:
            raise ParameterError(f"parameters {group} of {stem!r} must be lists of one length; "
                                 f"got lengths {[len(v) for v in lists]}")
    for group in rules["same_length"]:
        values = {g: parameters.get(g, declared[g][0]) for g in group}
        lists = {g: v for g, v in values.items() if isinstance(v, list)}
        if len({len(v) for v in lists.values()}) > 1:
            raise ParameterError(f"parameters {group} of {stem!r} must be lists of one length "
                                 "(one entry per case); got lengths "
                                 f"{ {g: len(v) for g, v in lists.items()} }")
    for name, needs in rules["requires"].items():
        if name in parameters and not all(n in given for n in needs):
            raise ParameterError(f"parameter {name!r} of {stem!r} has no effect without {needs} "
                                 f"(it applies to custom designs only); give them or drop it")
    return dict(parameters)


def _out_dir(out_dir: Path | str | None, stem: str) -> Path:
    out = Path(out_dir) if out_dir else build_dir() / "runs" / stem
    if out.exists() and not out.is_dir():
        raise ParameterError(f"out_dir={str(out)!r} is a file, not a folder")
    try:
        (out / "notebooks").mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ParameterError(f"out_dir={str(out)!r} cannot be written: {exc.strerror}") from None
    if not os.access(out, os.W_OK):
        raise ParameterError(f"out_dir={str(out)!r} is not writable")
    return out.resolve()


def run_notebook(stem: str, parameters: Mapping[str, Any] | None = None,
                 out_dir: Path | str | None = None, kernel_name: str = "python3") -> Path:
    """Execute ``notebooks/<stem>.ipynb`` with papermill; return the executed notebook's path.

    ``out_dir`` (default ``build/runs/<stem>``) receives ``notebooks/<stem>.ipynb``
    and whatever the notebook writes under its ``out_dir`` parameter, which is
    set to the same folder (passing ``out_dir`` also as a parameter is refused).

    Parameters
    ----------
    stem : str
        The notebook's stem.
    parameters : mapping, optional
        ``{name: value}`` for the notebook's ``parameters`` cell (checked by
        :func:`check_parameters`).
    out_dir : pathlib.Path or str, optional
        Output folder (created if missing).
    kernel_name : str
        The Jupyter kernel to run the notebook in.

    Returns
    -------
    pathlib.Path
        ``<out_dir>/notebooks/<stem>.ipynb``, the executed notebook.

    Raises
    ------
    ParameterError
        For a bad parameter or output folder (before anything runs).
    NotebookFailed
        If a cell raised; the partly executed copy is kept as ``<stem>.failed.ipynb``.
    KeyboardInterrupt
        On Ctrl-C (no executed notebook is written).
    """
    import papermill as pm
    from traitlets.config import Config

    params = dict(parameters or {})
    if "out_dir" in params:
        raise ParameterError("give the output folder once, as out_dir= (--out-dir), not also "
                             "as the notebook parameter out_dir")
    check_parameters(stem, params)
    source = notebook_path(stem)
    out = _out_dir(out_dir, stem)
    params["out_dir"] = str(out)
    target = out / "notebooks" / f"{stem}.ipynb"
    failed = target.with_name(f"{stem}.failed.ipynb")
    sockets = tempfile.mkdtemp(prefix="resetlab-kernel-")
    partial = target.with_name(f".{stem}.partial.ipynb")
    ipc = Config({"KernelManager": {"transport": "ipc", "ip": os.path.join(sockets, "k")}})
    try:
        # The kernel runs in a session of its own (jupyter_client's launcher on POSIX): Ctrl-C,
        # SIGINT to the terminal's process group, reaches the runner alone, which kills the
        # kernel (shutdown_kernel="immediate": a busy kernel would answer a shutdown request
        # only when its cell ends), and the kernel ends with the runner (JPY_PARENT_PID).
        # nbclient's asynchronous kernel manager, so that nothing waits for a busy kernel's
        # reply while the run is ended.
        pm.execute_notebook(str(source), str(partial), parameters=params, kernel_name=kernel_name,
                            config=ipc, cwd=str(find_root()), progress_bar=False,
                            shutdown_kernel="immediate")
        partial.replace(target)  # the commit point: the notebook ran to the end
        failed.unlink(missing_ok=True)
    except pm.PapermillExecutionError as exc:
        if exc.ename == "KeyboardInterrupt":  # Ctrl-C reached the kernel first
            raise KeyboardInterrupt from None
        if partial.exists():
            partial.replace(failed)
        raise NotebookFailed(stem, exc.ename, exc.evalue,
                             failed if failed.exists() else None) from None
    finally:
        shutil.rmtree(sockets, ignore_errors=True)
        partial.unlink(missing_ok=True)  # interrupted: no executed notebook, no stamp
    return target


def _value(text: str) -> Any:
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def main(argv: Sequence[str] | None = None) -> int:
    """CLI: run one notebook; exit 0 on success, 1 if it failed, 2 for bad arguments.

    Ctrl-C ends the run with status 130.

    Parameters
    ----------
    argv : sequence of str, optional
        ``STEM [-p NAME VALUE ...] [--out-dir DIR]`` (each VALUE a Python literal, else a
        string); default ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit status: 0, 1 (a cell raised), 2 (a bad or repeated parameter) or 130
        (interrupted).

    Raises
    ------
    SystemExit
        With status 2 for arguments argparse refuses, and 0 for ``--help``.
    """
    import argparse

    p = argparse.ArgumentParser(prog="python -m resetlab.paper.runner", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("stem")
    p.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                   metavar=("NAME", "VALUE"), help="a parameter (Python literal)")
    p.add_argument("--out-dir", default=None, help="output folder (default build/runs/STEM)")
    args = p.parse_args(argv)
    names = [k for k, _ in args.parameter]
    if len(set(names)) != len(names):
        twice = sorted({n for n in names if names.count(n) > 1})
        print(f"error: a parameter is given twice: {twice}", file=sys.stderr)
        return 2
    params = {k: _value(v) for k, v in args.parameter}
    try:
        path = run_notebook(args.stem, params, args.out_dir)
    except ParameterError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except NotebookFailed as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"interrupted: {args.stem} did not finish; no executed notebook was written",
              file=sys.stderr)
        return 130
    print(f"executed {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
