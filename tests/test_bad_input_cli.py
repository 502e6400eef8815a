"""The suite's commands answer bad input in one line on stderr with exit code 2, never a traceback.

Each command (the runner, the comparison, the report, the scorecard) is called in this process
as ``main(argv)`` with each kind of bad argument: exit code 2, exactly one line on stderr naming
what is wrong, no traceback. The runner's parameters are checked against what each notebook's
parameters cell declares (``allowed(...)``) before a kernel starts: the table ``CASES`` (in the
format of ``tests/test_bad_input.py``) holds one row per kind of bad value, and a property test
gives ``check_parameters`` random names and values, which it accepts only within the declared
ranges, else refuses with a ``ParameterError``. No notebook is executed.
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

import nbformat
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from resetlab.paper import compare, report, runner, scorecard_cli
from resetlab.paper.results import find_root
from resetlab.paper.runner import (
    Allowed,
    ParameterError,
    allowed_values,
    check_parameters,
    declared_parameters,
    notebook_stems,
    parameter_rules,
    run_notebook,
)

ROOT = find_root()
STEMS = notebook_stems()
SPECS = ROOT / "lib" / "resetlab" / "paper" / "data" / "specs"


# -- the commands --------------------------------------------------------------------------------
def _spec(tmp: Path, name: str, edit=None, text: str | bytes | None = None) -> str:
    """A controller file in ``tmp``: Case 1's, edited, or the given text."""
    path = tmp / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    elif text is not None:
        path.write_text(text)
    else:
        data = json.loads((SPECS / "case1.json").read_text())
        if edit:
            edit(data)
        path.write_text(json.dumps(data))
    return str(path)


def _unknown_field(data):
    data["tracking"]["f_i_rad"] = data["tracking"].pop("f_i_hz")


def _unstable(data):
    data["tracking"]["k_p"] = -50.0


RUNNER, COMPARE, REPORT, SCORECARD = (runner.main, compare.main, report.main,
                                      scorecard_cli.main)

#: ``(id, main, argv (a function of the temporary folder), where to run ("checkout" or
#: "outside": a folder that is no checkout), a pattern the one line must hold)``.
COMMANDS = [
    # -- python -m resetlab.paper.runner ---------------------------------------------------------
    ("runner unknown stem", RUNNER, lambda t: ["no_such"], "checkout",
     r"stem must name a notebook .*'no_such'.*known: \[.*'closed_loop'"),
    ("runner stem ../", RUNNER, lambda t: ["../notebooks/closed_loop"], "checkout",
     r"stem must name a notebook .*'\.\./notebooks/closed_loop'.*known:"),
    ("runner stem absolute path", RUNNER, lambda t: [str(ROOT / "notebooks" / "plant.ipynb")],
     "checkout", r"stem must name a notebook .*plant\.ipynb'.*known:"),
    ("runner value out of range", RUNNER, lambda t: ["closed_loop", "-p", "n_points", "-5",
                                                     "--out-dir", str(t)], "checkout",
     r"parameter 'n_points' of 'closed_loop' must be an integer >= 2 and <= 100000.*got -5"),
    ("runner value of another type", RUNNER, lambda t: ["closed_loop", "-p", "quick", "yes"],
     "checkout", r"parameter 'quick' of 'closed_loop' must be bool.*got 'yes'"),
    ("runner unknown parameter", RUNNER, lambda t: ["closed_loop", "-p", "qiuck", "True"],
     "checkout", r"defines no parameter \['qiuck'\]"),
    ("runner parameter twice", RUNNER, lambda t: ["closed_loop", "-p", "n_points", "10", "-p",
                                                  "n_points", "20"], "checkout",
     r"a parameter is given twice: \['n_points'\]"),
    ("runner out_dir as a parameter", RUNNER, lambda t: ["closed_loop", "-p", "out_dir", str(t)],
     "checkout", r"give the output folder once"),
    ("runner out-dir in lib/", RUNNER, lambda t: ["closed_loop", "--out-dir",
                                                  str(ROOT / "lib" / "x")], "checkout",
     r"out_dir='.*lib/x' is inside the checkout's sources"),
    ("runner out-dir in notebooks/", RUNNER, lambda t: ["closed_loop", "--out-dir",
                                                        str(ROOT / "notebooks")], "checkout",
     r"out_dir=.* is inside the checkout's sources .*notebooks"),
    ("runner out-dir the checkout", RUNNER, lambda t: ["closed_loop", "--out-dir", str(ROOT)],
     "checkout", r"is the checkout .* itself"),
    ("runner out-dir a file", RUNNER, lambda t: ["closed_loop", "--out-dir",
                                                 str(ROOT / "README.md")], "checkout",
     r"out_dir=.*README\.md' is a file"),
    ("runner empty out-dir", RUNNER, lambda t: ["closed_loop", "--out-dir", ""], "checkout",
     r"out_dir must name a folder"),
    ("runner bad option", RUNNER, lambda t: ["closed_loop", "--bogus"], "checkout",
     r"unrecognized arguments: --bogus"),
    ("runner no stem", RUNNER, lambda t: [], "checkout", r"the following arguments are required"),
    ("runner outside a checkout", RUNNER, lambda t: ["closed_loop"], "outside",
     r"no resetlab checkout"),
    # -- python -m resetlab.paper.compare --------------------------------------------------------
    ("compare unknown stem", COMPARE, lambda t: ["no_such"], "checkout",
     r"no expected/<stem>\.csv for \['no_such'\]; the stems are \[.*'plant'"),
    ("compare stem ../", COMPARE, lambda t: ["../expected/plant"], "checkout",
     r"no expected/<stem>\.csv for \['\.\./expected/plant'\]"),
    ("compare --build missing", COMPARE, lambda t: ["--build", str(t / "nope")], "checkout",
     r"--build '.*nope' is not a folder"),
    ("compare --build a file", COMPARE, lambda t: ["--build", str(ROOT / "README.md")],
     "checkout", r"--build '.*README\.md' is not a folder"),
    ("compare bad option", COMPARE, lambda t: ["--bogus"], "checkout",
     r"unrecognized arguments: --bogus"),
    ("compare outside a checkout", COMPARE, lambda t: [], "outside", r"no resetlab checkout"),
    # -- python -m resetlab.paper.report ---------------------------------------------------------
    ("report --build missing", REPORT, lambda t: ["--build", str(t / "nope")], "checkout",
     r"--build '.*nope' is not a folder"),
    ("report --expected missing", REPORT, lambda t: ["--expected", str(t / "nope")], "checkout",
     r"--expected '.*nope' is not a folder"),
    ("report --expected empty", REPORT, lambda t: ["--expected", str(t)], "checkout",
     r"--expected '.*' holds no expected file"),
    ("report --out a file", REPORT, lambda t: ["--out", str(ROOT / "README.md")], "checkout",
     r"--out '.*README\.md' must name a folder"),
    ("report bad option", REPORT, lambda t: ["--bogus"], "checkout",
     r"unrecognized arguments: --bogus"),
    ("report outside a checkout", REPORT, lambda t: [], "outside", r"no resetlab checkout"),
    # -- python -m resetlab.paper.scorecard ------------------------------------------------------
    ("scorecard missing file", SCORECARD, lambda t: [str(t / "nope.json")], "checkout",
     r"no controller spec at .*nope\.json"),
    ("scorecard a folder", SCORECARD, lambda t: [str(t)], "checkout", r"no controller spec at"),
    ("scorecard not JSON", SCORECARD, lambda t: [_spec(t, "bad.json", text='{"schema": ')],
     "checkout", r"bad\.json: not valid JSON"),
    ("scorecard not UTF-8", SCORECARD, lambda t: [_spec(t, "bin.json", text=b"\xff\xfe{")],
     "checkout", r"bin\.json.*(?i:utf-8)"),
    ("scorecard unknown field", SCORECARD, lambda t: [_spec(t, "field.json", _unknown_field)],
     "checkout", r"tracking\.f_i_rad: unknown field \(did you mean 'f_i_hz'\?"),
    ("scorecard unstable controller", SCORECARD, lambda t: [_spec(t, "unst.json", _unstable)],
     "checkout", r"unst\.json .*unstable"),
    ("scorecard bad address", SCORECARD, lambda t: ["--scheduler", "not an address", "--quick"],
     "checkout", r"--scheduler: scheduler must be a Dask scheduler address.*'not an address'"),
    ("scorecard unknown scheme", SCORECARD, lambda t: ["--scheduler", "foo://x:1"], "checkout",
     r"--scheduler: .*unknown address scheme 'foo'"),
    ("scorecard --workers 0", SCORECARD, lambda t: ["--workers", "0"], "checkout",
     r"--workers must be >= 1; got 0"),
    ("scorecard --workers x", SCORECARD, lambda t: ["--workers", "x"], "checkout",
     r"argument --workers: invalid int value: 'x'"),
    ("scorecard --workers and --scheduler", SCORECARD,
     lambda t: ["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "checkout",
     r"give --workers .* or --scheduler .*, not both"),
    ("scorecard --out a file", SCORECARD, lambda t: ["--out", str(ROOT / "README.md")],
     "checkout", r"--out '.*README\.md' must name a folder"),
    ("scorecard --out inside a file", SCORECARD, lambda t: ["--out", str(ROOT / "README.md" / "x")],
     "checkout", r"--out '.*README\.md/x' must name a folder \(not a file, nor inside one\)"),
    ("scorecard bad option", SCORECARD, lambda t: ["--bogus"], "checkout",
     r"unrecognized arguments: --bogus"),
    ("scorecard outside a checkout", SCORECARD, lambda t: [], "outside",
     r"no resetlab checkout"),
]

PROGS = {RUNNER: runner.PROG, COMPARE: compare.PROG, REPORT: report.PROG,
         SCORECARD: scorecard_cli.PROG}


def _call(main, argv, capsys) -> tuple[int, str, str]:
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("main, argv, where, pattern", [c[1:] for c in COMMANDS],
                         ids=[c[0] for c in COMMANDS])
def test_a_command_answers_bad_input_in_one_line(main, argv, where, pattern, tmp_path,
                                                 monkeypatch, capsys):
    if where == "outside":
        monkeypatch.delenv("RESETLAB_ROOT", raising=False)
        monkeypatch.chdir(tmp_path)
    else:
        monkeypatch.chdir(ROOT)
    args = argv(tmp_path)
    before = sorted(tmp_path.iterdir())
    code, out, err = _call(main, args, capsys)
    lines = err.splitlines()
    assert code == 2, (code, out, err)
    assert len(lines) == 1, err
    assert "Traceback" not in err + out
    assert lines[0].startswith(f"{PROGS[main]}: error: "), lines[0]
    assert re.search(pattern, lines[0]), (pattern, lines[0])
    assert sorted(tmp_path.iterdir()) == before  # nothing written
    assert not (ROOT / "lib" / "x").exists()


def test_the_commands_are_all_covered():
    """Every command has its bad options, a missing input and the outside-a-checkout case."""
    for main in PROGS:
        ids = [c[0] for c in COMMANDS if c[1] is main]
        assert any("outside" in i for i in ids) and any("bad option" in i for i in ids)


def test_a_bug_keeps_its_traceback(capsys):
    """An exception that is no user error propagates from run_command, traceback and all."""
    def body(argv):
        raise KeyError("a bug")

    with pytest.raises(KeyError, match="a bug"):
        runner.run_command("prog", body, [])
    with pytest.raises(ConnectionError):  # an OSError naming no path is not a user's
        runner.run_command("prog", lambda argv: (_ for _ in ()).throw(ConnectionError()), [])
    assert capsys.readouterr().err == ""


def test_a_user_error_of_several_lines_is_printed_in_one(capsys):
    def body(argv):
        raise runner.UsageError("first\n  second\n")

    assert runner.run_command("prog", body, []) == 2
    assert capsys.readouterr().err == "prog: error: first; second\n"


def test_checking_arguments_turns_value_and_type_errors_into_usage_errors():
    with pytest.raises(runner.UsageError, match="^--x: bad$"):
        with runner.checking_arguments("--x"):
            raise ValueError("bad")
    with pytest.raises(runner.UsageError, match="^wrong$"):
        with runner.checking_arguments():
            raise TypeError("wrong")
    with pytest.raises(KeyError):
        with runner.checking_arguments("--x"):
            raise KeyError("not an argument's")


def test_run_notebook_refuses_an_out_dir_in_the_sources_before_anything_runs(tmp_path):
    target = ROOT / "designs" / "never_written"
    with pytest.raises(ParameterError, match="inside the checkout's sources"):
        run_notebook("closed_loop", {"quick": True}, target)
    assert not target.exists()
    assert runner.check_out_dir(ROOT / "build" / "runs" / "x") == ROOT / "build" / "runs" / "x"
    assert runner.check_out_dir(tmp_path / "a") == (tmp_path / "a").resolve()


# -- the runner's parameters: one row per kind of bad value --------------------------------------
CL, SF, VE = "closed_loop", "shaping_filter", "virtual_experiment"
CUSTOM = {"f_l_hz": [220.0], "f_c_hz": [300.0]}

CASES = [
    # -- integers -------------------------------------------------------------------------------
    ("runner negative count", lambda: check_parameters(CL, {"n_points": -5}), ParameterError,
     r"'n_points' of 'closed_loop' must be an integer >= 2 and <= 100000 .*got -5"),
    ("runner zero periods", lambda: check_parameters("multiple_reset", {"count_periods": 0}),
     ParameterError, r"'count_periods' .* integer >= 1 .*got 0"),
    ("runner count above its range", lambda: check_parameters(CL, {"n_points": 10**9}),
     ParameterError, r"<= 100000 .*got 1000000000"),
    ("runner negative seed", lambda: check_parameters("plant", {"seed": -1}), ParameterError,
     r"'seed' .* integer >= 0 and <= 4294967295 .*got -1"),
    ("runner order above its range", lambda: check_parameters(SF, {"fit_order": 9}),
     ParameterError, r"'fit_order' .* integer >= 1 and <= 8 .*got 9"),
    ("runner bool for an int", lambda: check_parameters(CL, {"n_points": True}),
     ParameterError, r"'n_points' .* must be int .*got True"),
    ("runner float for an int", lambda: check_parameters(CL, {"n_points": 2000.0}),
     ParameterError, r"'n_points' .* must be int .*got 2000\.0"),
    # -- floats ---------------------------------------------------------------------------------
    ("runner infinite frequency", lambda: check_parameters(CL, {"f_min_hz": math.inf}),
     ParameterError, r"'f_min_hz' .* must be a finite number > 0 .*got inf"),
    ("runner -inf", lambda: check_parameters(CL, {"f_max_hz": -math.inf}), ParameterError,
     r"'f_max_hz' .* finite number .*got -inf"),
    ("runner NaN", lambda: check_parameters("multiple_reset", {"settle_s": math.nan}),
     ParameterError,
     r"'settle_s' .* finite number >= 0 and <= 10 .*got nan"),
    ("runner an int too large for a float", lambda: check_parameters(CL, {"f_min_hz": 10**400}),
     ParameterError, r"'f_min_hz' .* finite number .*got 1000000.*\.\.\.$"),
    ("runner zero frequency", lambda: check_parameters(CL, {"f_min_hz": 0.0}), ParameterError,
     r"'f_min_hz' .* > 0 .*got 0\.0"),
    ("runner exclusive upper bound", lambda: check_parameters(VE, {"refine_span": 1.0}),
     ParameterError, r"'refine_span' .* > 0 and < 1 .*got 1\.0"),
    ("runner gamma = -1", lambda: check_parameters("toolbox_example", {"gamma": -1.0}),
     ParameterError, r"'gamma' .* > -1 and <= 1 .*got -1\.0"),
    ("runner f_max below f_min", lambda: check_parameters(CL, {"f_min_hz": 100.0,
                                                             "f_max_hz": 50.0}),
     ParameterError, r"'f_max_hz' .* > f_min_hz \(100\) .*got 50\.0"),
    ("runner f_min above the default f_max", lambda: check_parameters(CL, {"f_min_hz": 1e4}),
     ParameterError, r"'f_max_hz' .* > f_min_hz \(10000\).*its default 5000\.0 is not: give "
                     r"f_max_hz too"),
    ("runner a string for a float", lambda: check_parameters(CL, {"f_min_hz": "1.0"}),
     ParameterError, r"'f_min_hz' .* must be float .*got '1\.0'"),
    # -- lists ----------------------------------------------------------------------------------
    ("runner empty case list", lambda: check_parameters(SF, {"cases": []}), ParameterError,
     r"'cases' .* a list of 1 to 2 items, distinct, each one of 6, 7 .*got \[\] \(it has 0\)"),
    ("runner case list too long", lambda: check_parameters(SF, {"cases": [6, 7, 6]}),
     ParameterError, r"'cases' .*got \[6, 7, 6\] \(it has 3\)"),
    ("runner repeated case", lambda: check_parameters(SF, {"cases": [7, 7]}), ParameterError,
     r"'cases' .*got \[7, 7\] \(an item repeats\)"),
    ("runner case without a shaping filter", lambda: check_parameters(SF, {"cases": [5]}),
     ParameterError, r"'cases' .*got \[5\] \(item 0 is 5\)"),
    ("runner NaN in a list", lambda: check_parameters(SF, {"lam": [math.nan, -0.9]}),
     ParameterError, r"'lam' .* each a finite number >= -2 and <= 2 .*\(item 0 is nan\)"),
    ("runner list item out of range", lambda: check_parameters(
        "cglp_hosidf", {"phi_l_deg": [95.0], **CUSTOM}), ParameterError,
     r"'phi_l_deg' .* each a finite number > 0 and < 90 .*\(item 0 is 95\.0\)"),
    ("runner negative list item", lambda: check_parameters(
        "toolbox_example", {"f_sim_hz": [10.0, -5.0]}), ParameterError,
     r"'f_sim_hz' .*\(item 1 is -5\.0\)"),
    ("runner band of one frequency", lambda: check_parameters(VE, {"noise_band_hz": [250.0]}),
     ParameterError, r"'noise_band_hz' .* a list of 2 items, increasing, .*\(it has 1\)"),
    ("runner decreasing band", lambda: check_parameters(VE, {"noise_band_hz": [380.0, 250.0]}),
     ParameterError, r"'noise_band_hz' .*\(its items are not increasing\)"),
    ("runner nested band too short", lambda: check_parameters(
        VE, {"dense_bands_hz": [[200.0, 400.0], [700.0]]}), ParameterError,
     r"'dense_bands_hz' .* each a list of 2 items, increasing.*\(item 1 is \[700\.0\], where "
     r"it has 1\)"),
    ("runner nested band decreasing", lambda: check_parameters(
        VE, {"dense_bands_hz": [[400.0, 200.0]]}), ParameterError,
     r"\(item 0 is \[400\.0, 200\.0\], where its items are not increasing\)"),
    ("runner no dense band", lambda: check_parameters(VE, {"dense_bands_hz": []}),
     ParameterError, r"'dense_bands_hz' .*\(it has 0\)"),
    ("runner list of another type", lambda: check_parameters(SF, {"cases": [6.0]}),
     ParameterError, r"'cases' .* must be list\[int\] .*got \[6\.0\]"),
    # -- strings --------------------------------------------------------------------------------
    ("runner unknown stage model", lambda: check_parameters("tracking", {"stage_model": "lin"}),
     ParameterError, r"'stage_model' .* must be one of 'hysteresis', 'linear' .*got 'lin'"),
    ("runner stage model of another case", lambda: check_parameters(
        "tracking", {"stage_model": "Linear"}), ParameterError, r"got 'Linear'"),
    ("runner scheduler not an address", lambda: check_parameters(
        "scorecard", {"scheduler": "not an address"}), ParameterError,
     r"'scheduler' .* must be '' or a Dask scheduler's address .*got 'not an address'"),
    ("runner path with a NUL", lambda: check_parameters("scorecard", {"spec_path": "a\x00b"}),
     ParameterError, r"'spec_path' .* '' or an existing file \(a relative path from the "
                     r"checkout\) .*got 'a\\x00b'$"),
    ("runner missing input file", lambda: check_parameters("scorecard", {"spec_path": "no.json"}),
     ParameterError, r"'spec_path' of 'scorecard' must be '' or an existing file .*got "
                     r"'no.json' \(no such file .*/no.json, relative to .*\)$"),
    ("runner folder for a file", lambda: check_parameters("scorecard", {"spec_path": "designs"}),
     ParameterError, r"'spec_path' .*got 'designs' \(no such file .*designs, relative to"),
    ("runner missing input folder", lambda: check_parameters(
        "design", {"designs_dir": str(ROOT / "no_such_folder")}), ParameterError,
     r"'designs_dir' of 'design' must be '' or an existing folder .*\(no such folder "
     r".*no_such_folder\)$"),
    ("runner file for a folder", lambda: check_parameters("scorecard", {"inputs_dir": "README.md"}),
     ParameterError, r"'inputs_dir' .*got 'README.md' \(no such folder .*README.md, relative"),
    # -- names, stems and folders ---------------------------------------------------------------
    ("runner unknown name", lambda: check_parameters(CL, {"n_point": 10}), ParameterError,
     r"defines no parameter \['n_point'\]"),
    ("runner stem ../", lambda: check_parameters("../notebooks/closed_loop", {}),
     ParameterError, r"stem must name a notebook .*known: \["),
    ("runner stem not a string", lambda: check_parameters(None, {}), ParameterError,
     r"stem must name a notebook .*got None"),
    ("runner parameters not a mapping", lambda: check_parameters(CL, [("n_points", 10)]),
     ParameterError, r"parameters of 'closed_loop' must be a mapping"),
    ("runner out_dir in the sources", lambda: run_notebook(CL, {}, ROOT / "tests" / "x"),
     ParameterError, r"out_dir=.*tests/x' is inside the checkout's sources"),
]


@pytest.mark.parametrize("call, exc, pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_runner_parameters_are_refused_clearly(call, exc, pattern):
    with pytest.raises(exc, match=pattern):
        call()


def test_the_table_is_long_enough():
    assert len(CASES) >= 20


# -- the declarations ----------------------------------------------------------------------------
#: Values the Makefile, the tests, the README and the notebooks themselves run with.
USED = [
    ("cglp_hosidf", {"quick": False}),  # the Makefile
    ("cglp_hosidf", {"quick": True, "phi_l_deg": [12.0], "f_l_hz": [220.0], "f_c_hz": [300.0],
                     "gamma": 0.2}),  # the README, tests/test_notebooks.py
    ("cglp_hosidf", {"phi_l_deg": [12.0, 14.0], "f_l_hz": [220.0, 230.0],
                     "f_c_hz": [300.0, 310.0], "gamma": 0.9}),
    ("scorecard", {"quick": True, "spec_path": str(SPECS / "case3.json"), "inputs_dir": "/tmp"}),
    ("scorecard", {"spec_path": "lib/resetlab/paper/data/specs/case3.json",
                   "inputs_dir": "designs", "workers": 2}),
    ("scorecard", {"scheduler": "tcp://host:8786"}),  # the README
    ("tracking", {"quick": True, "stage_model": "linear"}),
    ("closed_loop", {"f_min_hz": 1, "f_max_hz": 5000}),  # ints for floats
]


@pytest.mark.parametrize("stem, parameters", USED)
def test_the_values_in_use_are_accepted(stem, parameters):
    assert check_parameters(stem, parameters) == parameters


@pytest.mark.parametrize("stem", STEMS)
def test_every_parameter_declares_what_it_allows(stem):
    """Each parameter of each notebook but a bool declares its range (numbers: both bounds;
    lists: a length that excludes the empty list, and what each item allows, down to the
    numbers; strings: choices, a pattern or a path), and its default is within it."""
    defaults = declared_parameters(stem)
    allowed = allowed_values(stem)
    undeclared = [n for n, v in defaults.items() if n not in allowed and not isinstance(v, bool)]
    assert not undeclared, f"{stem}: no allowed(...) for {undeclared}"
    for name, a in allowed.items():
        default, kinds, _ = runner._declared(stem)[name]
        _assert_complete(a, runner._base(kinds), f"{stem}.{name}")
    for name, default in defaults.items():  # each default alone (gamma needs a custom design)
        given = {name: default}
        for group in parameter_rules(stem)["together"]:
            given |= {g: defaults[g] for g in group} if name in group else {}
        if name not in parameter_rules(stem)["requires"]:
            assert check_parameters(stem, given) == given


def _assert_complete(a: Allowed, base, where):
    kind, inner = base
    if kind in (int, float):
        assert a.bounded() or a.choices, f"{where}: a number needs both bounds or choices"
    elif kind is str:
        assert a.choices or a.pattern or a.path or a.file or a.folder, \
            f"{where}: choices, pattern, path, file or folder"
    elif kind is list:
        assert a.length is not None and a.length[0] >= 1, f"{where}: a length, not empty"
        assert a.item is not None or _base(inner)[0] is bool, f"{where}: what each item allows"
        if a.item is not None:
            _assert_complete(a.item, _base(inner), f"{where}[item]")


def _base(kinds):
    return runner._base(kinds)


def _checkout(tmp: Path, source: str) -> dict:
    """A throwaway checkout holding one notebook ``nb`` with the given parameters cell."""
    (tmp / "expected").mkdir()
    (tmp / "notebooks").mkdir()
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell("# nb"),
                nbformat.v4.new_code_cell(source, metadata={"tags": ["parameters"]})]
    nbformat.write(nb, tmp / "notebooks" / "nb.ipynb")
    return {"RESETLAB_ROOT": str(tmp)}


def test_the_declaration_may_stand_above_its_line(tmp_path, monkeypatch):
    env = _checkout(tmp_path, "# a long note\n# allowed(min=1, max=3)\nn = 2  # a count\n"
                              "x = 1.0  # a value; allowed(above=0, below='n')\nflag = True\n")
    monkeypatch.setenv("RESETLAB_ROOT", env["RESETLAB_ROOT"])
    assert allowed_values("nb") == {"n": Allowed(min=1, max=3), "x": Allowed(above=0, below="n")}
    assert check_parameters("nb", {"n": 3, "x": 2.5}) == {"n": 3, "x": 2.5}
    with pytest.raises(ParameterError, match=r"'x' of 'nb' must be .*> 0 and < n \(3\).*got 3"):
        check_parameters("nb", {"n": 3, "x": 3})
    with pytest.raises(ParameterError, match=r"'n' of 'nb' .* <= 3 .*got 4"):
        check_parameters("nb", {"n": 4})


@pytest.mark.parametrize("source, pattern", [
    ("n = 2  # allowed(mni=1)\n", r"allowed\(\) takes .*got 'mni'"),
    ("n = 2  # allowed(min=one)\n", r"allowed\(min=\.\.\.\) must be a literal"),
    ("n = 2  # allowed(min=1\n", r"holds no complete allowed"),
    ("n = 2  # allowed(length=2)\n", r"gives length, unique, increasing or item, which a int"),
    ("s = 'a'  # allowed(min=1)\n", r"gives bounds, which a str"),
    ("s = 'a'  # allowed(pattern='(')\n", r"not a regular expression"),
    ("# allowed(min=0)\nn = 2  # allowed(max=3)\n", r"has 2 allowed\(\.\.\.\) comments"),
    ("n = 2  # allowed(min='m')\n", r"names 'm', which is not a number parameter"),
    ("v = [1.0]  # allowed(length=(3, 1))\n", r"length=\.\.\.\) must be n or \(lo, hi\)"),
    ("v = [1.0]  # allowed(item=3)\n", r"expected allowed\(keyword=literal"),
    ("n = 2  # allowed(min=float('nan'))\n", r"must be a literal"),
    ("n = 2  # allowed(file=True)\n", r"gives pattern, what, path, file or folder, which a int"),
    ("s = ''  # allowed(file=True, folder=True)\n", r"gives file and folder; a path is one"),
    ("s = ''  # allowed(folder=1)\n", r"allowed\(folder=\.\.\.\) must be True or False"),
])
def test_a_malformed_declaration_is_named(tmp_path, monkeypatch, source, pattern):
    monkeypatch.setenv("RESETLAB_ROOT", _checkout(tmp_path, source)["RESETLAB_ROOT"])
    with pytest.raises(ValueError, match=pattern):
        declared_parameters("nb")


# -- the property: accepted within the declared range, else a ParameterError ---------------------
NAMES = sorted({n for s in STEMS for n in declared_parameters(s)} | {"qiuck", ""})
_SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 3), st.integers(-10**6, 10**7), st.integers(),
    st.floats(), st.floats(-10.0, 1e4), st.text(max_size=8),
    st.sampled_from(["hysteresis", "linear", "", "tcp://host:8786", "a\x00b", "x:1", {}, (1,),
                     {"a": 1}, b"x", 1j, 6, 7, 200.0, 400.0, 0.5, 12.0, 220.0, 300.0]),
)
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=3), max_leaves=5)


def _near(a: Allowed | None, base) -> st.SearchStrategy:
    """Values of the declared type, mostly within the declared range, some just outside."""
    kind, inner = base
    a = a or Allowed()
    if kind is bool:
        return st.booleans()
    if kind in (int, float):
        if a.choices:
            return st.sampled_from([*a.choices, -1, 0, 8])
        lo = next((b for b in (a.min, a.above) if not isinstance(b, str | None)), -1e3)
        hi = next((b for b in (a.max, a.below) if not isinstance(b, str | None)), 1e6)
        if kind is int:
            return st.integers(int(lo) - 2, int(hi) + 2)
        return st.one_of(st.floats(lo - 1.0, hi + 1.0), st.floats(lo, min(hi, lo + 10.0)),
                         st.sampled_from([lo, hi, math.nan, math.inf]))
    if kind is str:
        if a.choices:
            return st.sampled_from([*a.choices, "x", ""])
        if a.pattern is not None:
            return st.sampled_from(["", "tcp://host:8786", "host:1", "not an address", "x"])
        return st.one_of(st.text(max_size=8), st.just("a\x00b"))
    if kind is list:
        lo, hi = a.length or (0, 4)
        items = _near(a.item, runner._base(inner or ((float, None),)))
        lists = st.lists(items, min_size=max(0, lo - 1), max_size=min(hi + 1, 5))
        return st.one_of(lists, lists.map(sorted)) if a.increasing else lists
    return st.nothing()


#: Per notebook: values of each name's type (mostly in its range), or of any type.
_STRATEGIES = {stem: {n: st.one_of(*[_near(a, runner._base(kinds))] * 5, _VALUES)
                      for n, (_, kinds, a) in runner._declared(stem).items()} for stem in STEMS}
_ANY = {n: _VALUES for n in NAMES}


@st.composite
def _parameter_sets(draw):
    stem = draw(st.sampled_from([*STEMS * 4, "no_such", "../x", "", "closed_loop.ipynb"]))
    strategies = {**_ANY, **_STRATEGIES.get(stem, {})}
    mine = sorted(_STRATEGIES.get(stem, {})) or NAMES
    names = draw(st.lists(st.sampled_from(mine), max_size=4, unique=True))
    if draw(st.sampled_from([False] * 4 + [True])):  # now and then another notebook's name
        names.append(draw(st.sampled_from(NAMES)))
    return stem, {n: draw(strategies[n]) for n in names}


def _within(value, a: Allowed | None, base, refs) -> bool:
    """An independent reading of allowed(...): whether ``value`` is within it."""
    kind, inner = base
    a = a or Allowed()
    if value is None:
        return True
    if kind is float:
        try:
            if not math.isfinite(float(value)):
                return False
        except OverflowError:
            return False
    if kind in (int, float):
        for b, ok in ((a.min, lambda v, x: v >= x), (a.above, lambda v, x: v > x),
                      (a.max, lambda v, x: v <= x), (a.below, lambda v, x: v < x)):
            b = refs.get(b) if isinstance(b, str) else b
            if b is not None and not ok(value, b):
                return False
    if a.choices is not None and value not in a.choices:
        return False
    if (a.path or a.file or a.folder) and "\x00" in value:
        return False
    if (a.file or a.folder) and value:  # an input of the run, from the kernel's folder
        where = os.path.join(ROOT, value)
        if not (os.path.isfile(where) if a.file else os.path.isdir(where)):
            return False
    if a.pattern is not None and not re.fullmatch(a.pattern, value):
        return False
    if kind is list:
        if a.length is not None and not a.length[0] <= len(value) <= a.length[1]:
            return False
        if a.unique and len({repr(v) for v in value}) < len(value):
            return False
        if a.increasing and sorted(set(value)) != list(value):
            return False
        return all(_within(v, a.item, _base(inner or ((type(None), None),)), refs)
                   for v in value)
    return True


@pytest.mark.slow
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_parameter_sets())
def test_check_parameters_accepts_within_the_range_or_raises_a_parameter_error(case):
    stem, values = case
    try:
        accepted = check_parameters(stem, values)
    except ParameterError:
        return
    assert accepted == values
    declared = runner._declared(stem)
    refs = {k: values.get(k, d) for k, (d, _, _) in declared.items()}
    for name, value in values.items():
        default, kinds, allowed = declared[name]
        assert runner._matches(value, kinds), (name, value)
        assert _within(value, allowed, _base(kinds), refs), (name, value, allowed)
