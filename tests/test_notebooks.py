"""Notebook rules, parameter checks, and every notebook executed with quick=True."""

import csv
import json
from importlib import resources

import nbformat
import pytest

from resetlab.paper import results as ex
from resetlab.paper.results import find_root
from resetlab.paper.runner import (
    NotebookFailed,
    ParameterError,
    check_parameters,
    declared_parameters,
    run_notebook,
)

NOTEBOOKS = sorted((find_root() / "notebooks").glob("*.ipynb"))
STEMS = [p.stem for p in NOTEBOOKS]
#: Notebooks that read other notebooks' results from their output folder and cannot run
#: without them; what they read is the Makefile's prerequisites of their stamps.
NEEDS_INPUTS = ("scorecard",)


def test_there_are_notebooks():
    assert {"cglp_hosidf", "shaping_filter"} <= set(STEMS)


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=STEMS)
def test_notebook_rules(path):
    raw = json.loads(path.read_text())
    nb = nbformat.reads(path.read_text(), as_version=4)
    nbformat.validate(nb)
    assert raw["metadata"]["kernelspec"]["name"] == "python3"
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(not c.get("outputs") and c.get("execution_count") is None for c in code)
    tagged = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1 and tagged[0].cell_type == "code"
    params = declared_parameters(path.stem)  # literals only, or this raises
    assert {"quick", "out_dir"} <= set(params)
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("# ")
    assert (ex.expected_dir() / f"{path.stem}.csv").is_file()


def test_unknown_parameter_is_refused():
    with pytest.raises(ValueError, match="defines no parameter"):
        check_parameters("cglp_hosidf", {"qiuck": True})
    with pytest.raises(ParameterError, match="must be bool"):
        check_parameters("cglp_hosidf", {"quick": "yes"})
    with pytest.raises(ValueError, match="stem must name a notebook"):
        check_parameters("no_such_notebook", {})


@pytest.mark.notebook
@pytest.mark.parametrize("stem", STEMS)
def test_notebook_runs_quick_and_reproduces(stem, quick_build):
    """Every notebook runs to the end with quick=True (the session's shared quick run, its
    prerequisites first, as make orders them), writes its figures, and its results match."""
    out = quick_build(stem)
    assert (out / "notebooks" / f"{stem}.ipynb").is_file()
    assert list((out / "figures").glob(f"{stem}_*.png"))
    # the notebook's last cell already raised on a mismatch; check the written results too
    assert ex.compare_stem(stem, out).ok


@pytest.mark.notebook
def test_custom_parameters_run(tmp_path):
    """The README's example: a 12 deg CgLp with gamma = 0.2, through the runner."""
    run_notebook("cglp_hosidf", {"quick": True, "phi_l_deg": [12.0], "f_l_hz": [220.0],
                                 "f_c_hz": [300.0], "gamma": 0.2}, tmp_path)
    rows = {r.quantity: r.value for r in ex.read_results(tmp_path / "results" / "cglp_hosidf.csv")
            if r.artefact == "design"}
    assert rows["phi_l"] == 12.0 and rows["omega_f"] > 220.0


@pytest.mark.slow
def test_runner_cli_refuses_unknown_parameter(capsys):
    from resetlab.paper.runner import main

    assert main(["cglp_hosidf", "-p", "qiuck", "True"]) == 2
    assert "defines no parameter ['qiuck']" in capsys.readouterr().err


def test_notebooks_that_need_inputs_declare_them(notebook_prerequisites):
    assert set(NEEDS_INPUTS) <= set(notebook_prerequisites)
    assert set(notebook_prerequisites["scorecard"]) == {"design"}


#: The notebooks' parameters that are the settings of a recipe of resetlab.paper.measures.
RECIPE_PARAMETERS = {
    "open_loop": {"f_min_hz": ("MARGIN_GRID", "f_min_hz"), "f_max_hz": ("MARGIN_GRID", "f_max_hz"),
                  "n_points": ("MARGIN_GRID", "n_points")},
    "closed_loop": {"f_min_hz": ("BANDWIDTH_GRID", "f_min_hz"),
                    "f_max_hz": ("BANDWIDTH_GRID", "f_max_hz"),
                    "n_points": ("BANDWIDTH_GRID", "n_points")},
    "sensitivity": {"f_min_hz": ("SENSITIVITY_GRID", "f_min_hz"),
                    "f_max_hz": ("SENSITIVITY_GRID", "f_max_hz"),
                    "n_points": ("SENSITIVITY_GRID", "n_points"),
                    "n_harmonics": ("N_HARMONICS", None)},
    "multiple_reset": {"f_scan_min_hz": ("SCAN_GRID", "f_min_hz"),
                       "f_scan_max_hz": ("SCAN_GRID", "f_max_hz"),
                       "n_scan": ("SCAN_GRID", "n_points"),
                       "amplitude_um": ("SCAN_AMPLITUDE_UM", None),
                       "settle_s": ("SCAN_SETTLE_S", None)},
}


@pytest.mark.parametrize("stem", sorted(RECIPE_PARAMETERS))
def test_notebook_defaults_are_the_recipes_settings(stem):
    """A notebook's default parameters are the settings the scorecard measures with (one
    recipe per measure, resetlab.paper.measures): a notebook run with its defaults and a card
    hold the same numbers."""
    from resetlab.paper import measures

    declared = declared_parameters(stem)
    for name, (const, field) in RECIPE_PARAMETERS[stem].items():
        value = getattr(measures, const)
        value = value if field is None else getattr(value, field)
        assert declared[name] == value and type(declared[name]) is type(value), (stem, name)


@pytest.mark.notebook
def test_scorecard_scores_another_spec(tmp_path, quick_build):
    """A shipped paper spec as spec_path, design's results read from inputs_dir: scored beside
    Cases 1-7 (its card the same as Case 3's, the same controller), the constraints written
    for it and not compared, Case 8's targets not written, and nothing written into
    inputs_dir."""
    spec = resources.files("resetlab.paper") / "data" / "specs" / "case3.json"  # shipped
    inputs = quick_build("scorecard")
    before = sorted(p.name for p in (inputs / "results").iterdir())
    run_notebook("scorecard", {"quick": True, "spec_path": str(spec),
                               "inputs_dir": str(inputs)}, tmp_path)
    assert sorted(p.name for p in (inputs / "results").iterdir()) == before
    rows = ex.read_results(tmp_path / "results" / "scorecard.csv")
    assert {r.artefact for r in rows} == {"Case 3 (case3.json)"}
    assert {r.unit for r in rows} == {"verdict"} and len(rows) == 5
    with (tmp_path / "results" / "scorecard_cards.csv").open(newline="") as fh:
        cards = list(csv.DictReader(fh))
    assert {r["controller"] for r in cards} == ({f"Case {k}" for k in range(1, 8)}
                                                | {"Case 3 (case3.json)"})
    mine, case3 = ({r["quantity"]: r["value"] for r in cards if r["controller"] == c}
                   for c in ("Case 3 (case3.json)", "Case 3"))
    assert mine == case3
    assert (tmp_path / "figures" / "scorecard_cards.png").is_file()


@pytest.mark.notebook
def test_scorecard_names_a_missing_spec(tmp_path):
    with pytest.raises(NotebookFailed, match=r"FileNotFoundError: spec_path='no/such.json': "
                                             r"no such file .*no/such.json"):
        run_notebook("scorecard", {"quick": True, "spec_path": "no/such.json"}, tmp_path)
    with pytest.raises(NotebookFailed, match=r"spec_path='' \(the default\) scores Case 8 "
                                             r"from .*design_case8.json"):
        run_notebook("scorecard", {"quick": True}, tmp_path / "empty")


@pytest.mark.notebook
def test_tracking_on_the_linear_stage(tmp_path, quick_build):
    """stage_model="linear" selects the linear stage: its Table VII rows are what the default
    run (the session's quick run) writes as the linear stage's (one route per mode, the same
    numbers), the comparison is printed rather than enforced, and the calibration rows follow
    the selected model."""
    lin, default = tmp_path / "linear", quick_build("tracking")
    run_notebook("tracking", {"quick": True, "stage_model": "linear"}, lin)
    a = {r.key: r.value for r in ex.read_results(lin / "results" / "tracking.csv")}
    b = {r.key: r.value for r in ex.read_results(default / "results" / "tracking.csv")}
    cells = [k for k in a if k[0] == "Table VII"]
    assert len(cells) == 63
    assert all(a[k] == b[("linear stage", k[1], k[2])] for k in cells)
    assert all(b[k] == a[("hysteresis stage", k[1], k[2])] for k in cells)
    assert a[("calibration", 1, "hysteresis_width_ratio")] == 0.0
    assert b[("calibration", 1, "hysteresis_width_ratio")] > 0.01
    assert not ex.compare_stem("tracking", lin).ok  # the pins are the default stage's
