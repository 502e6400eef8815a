"""Notebook rules, parameter checks, and every notebook executed with quick=True."""

import csv
import json
import re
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
    """A missing file is refused before the kernel starts (the notebook's own message for it,
    resolve_spec's, is test_scorecard's); a missing default, in the output folder the run
    writes, only the notebook can see."""
    with pytest.raises(ParameterError, match=r"'spec_path' of 'scorecard' must be '' or an "
                                             r"existing file .*no such file .*no/such.json"):
        run_notebook("scorecard", {"quick": True, "spec_path": "no/such.json"}, tmp_path)
    assert not tmp_path.joinpath("notebooks").exists()  # nothing ran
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


# -- a number in a notebook's prose is an output ---------------------------------------------------
#: A quantity with its unit, and a run of them ("60.3-62.4 deg", "62.2/61.7 deg", "310.5 and
#: 313.3 Hz").
_QUANTITY = r"[-+]?\d+(?:\.\d+)?(?:\s*(?:%|Hz|kHz|deg|dB|um|nm|us))?"
_QUANTITIES = _QUANTITY + r"(?:\s*(?:-|/|,|and|against|to)\s*" + _QUANTITY + r")*"
#: What a number in a markdown cell may be. Anything else is a result of the notebook's
#: computation and belongs in a code cell that formats it from the computed values (STYLE.md,
#: "Reproduction suite"), or nowhere. The matches are blanked, in this order, before numbers
#: are looked for.
PROSE_ALLOWED = (
    # the paper's bounds as it states them (before the formulas: "PM $\geq$ 60 deg")
    r"(?:>=|<=|≥|≤|\$[^$]*\\[gl]eq\s*\$)\s*(?:60 deg|6 dB)|\b6 dB peak\s+constraint\b",
    r"\$\\omega_[LH]\$\s*=\s*\d+ Hz",  # Table IV's corners, named
    r"`[^`]*`",  # code: names, paths, parameters
    # a formula without a decimal number: its constants and indices
    r"\$\$(?:[^$\d]|\d(?!\.\d))*\$\$|\$(?:[^$\d]|\d(?!\.\d))*\$",
    r'"[^"]*"',  # quoted words: the paper's
    # the paper's (and a reference's) sections, equations, figures; this notebook's sections
    r"\b(?:Secs?|Eqs?|Figs?|[Ss]ection|[Cc]hapter)\.?\s*\(?\d+[a-z]?\)?"
    r"(?:\s*(?:-|,|and)\s*\(?\d+[a-z]?\)?)*",
    r"\bCases?\s+\d+(?:\s*(?:-|,|/|and|or)\s*\d+)*",  # case numbers
    r"\bP-621\.1CD\b",  # the stage
    r"^\s*\d+\.\s|^#+\s+\d+\.",  # numbered lists and headings
    r"\b(?:19|20)\d\d\b(?!\s*(?:Hz|%|deg|dB|us|um|nm))",  # years of references
    # a value named as the paper's: "the paper's 6 dB bound", "the paper measured 325.1 Hz"
    r"\bpaper(?:'s)?(?:\s+[^\s\d]+){0,5}?\s+" + _QUANTITIES,
    r"\b80-160 Hz\b",  # the paper's band (Sec. IV-B)
    # the paper's phase leads (Table II): "the 15 and 20 deg CgLp"
    r"\b(?:\d+(?:,\s*|\s+and\s+))*\d+\s+deg(?=\s(?:CgLps?|designs?|one'?s?|of phase lead))",
    r"\b0 dB\b|±3 dB",  # definitions: a 0 dB crossing, the paper's ±3 dB bandwidth
)
#: Paper inputs a notebook's prose quotes where no pattern above can tell them from a result:
#: per notebook, the exact phrase and why it is an input.
PROSE_INPUTS = {
    "plant": {"710 Hz": "Sec. II: the stage's first resonance",
              "1150 Hz": "Sec. II: its second mode",
              "2000 Hz": "Sec. II: its higher modes, at and above"},
    "multiple_reset": {"response at 80 Hz": "Fig. 6: the paper's excitation frequency"},
    "tracking": {"at 1-300 Hz": "Table VII: the paper's triangle frequencies",
                 "at 50 and 100 Hz": "Fig. 12: the paper's two frequencies",
                 "(a) 50 Hz and (b) 100 Hz": "Fig. 12: its two panels"},
    "design": {"at least 10 % above Case 7": "the notebook's own target, expected/design.csv",
               "5-300 Hz": "the tracking objective's band, Table VII's frequencies from 5 Hz "
                           "(resetlab.paper.pareto.TRACKING_HZ)",
               "from 5 to 300 Hz": "the same band",
               "below 1 means": "the tracking ratio's definition (1: the best paper case)",
               "at least 5 dB": "Case 9's bound on the worst GM, a target of the design "
                                "(resetlab.paper.pareto.GM_WORST_MIN_DB)",
               "at least 30 designs": "the front's target, expected/design.csv"},
}


#: A markdown cell tagged so is a dated record of a past study (its numbers were measured then,
#: by scripts no longer in the tree, and are not outputs of the notebook): exempt from the rule
#: above, provided it states the date the study was run.
STUDY_RECORD = "study-record"
_DATE = r"\b20\d\d-\d\d-\d\d\b"


def is_study_record(cell) -> bool:
    return STUDY_RECORD in cell.get("metadata", {}).get("tags", [])


def undated_study_records(cells) -> list[int]:
    """The indices of cells tagged as a study record that are not a markdown cell stating a
    date (so that the exemption cannot be taken silently)."""
    return [i for i, c in enumerate(cells) if is_study_record(c)
            and (c.cell_type != "markdown" or not re.search(_DATE, c.source))]


def prose_numbers(source: str, inputs=()) -> list[str]:
    """The numbers of a markdown text that no allowed form explains, with some context."""
    text = source
    for phrase in inputs:
        text = text.replace(phrase, " " * len(phrase))
    for pattern in PROSE_ALLOWED:
        text = re.sub(pattern, lambda m: " " * len(m.group()), text, flags=re.M)
    return [source[max(0, m.start() - 30):m.end() + 10].replace("\n", " ")
            for m in re.finditer(r"\d+(?:\.\d+)?", text)]


def test_prose_numbers_rules():
    """The allowed forms on sentences the notebooks had before their numbers were bound."""
    assert prose_numbers("Its open loop crosses 0 dB at 409 Hz: 31 % above the fastest paper "
                         "case (Case 6, 312 Hz)") != []
    assert len(prose_numbers("Cases 5 and 7 fall to 4.4 dB of GM; $f^{1.2-1.3}$")) == 3
    assert prose_numbers("the paper's 6 dB bound; Table VII at Case 1, Cases 1-4 and 6, Eq. (13)-"
                         "(21), Sec. IV-B, Figs. 9-11, the 80-160 Hz band, PM $\\geq$ 60 deg, "
                         "\"improves by about 34 Hz\", `plant_p621.json`, $S_{er,3}$, "
                         "$T_{yr,3} = L_3 S_{bl}(3j\\omega)$, where the paper reports 325.1 Hz "
                         "against 310.5 and 313.3 Hz, the 15 and 20 deg CgLp, (2025)") == []
    assert prose_numbers("first resonance 710 Hz", {"710 Hz": "Sec. II"}) == []
    record = {"metadata": {"tags": [STUDY_RECORD]}}
    cells = [nbformat.v4.new_markdown_cell("A study run on 2026-12-15: 51 of 61", **record),
             nbformat.v4.new_markdown_cell("A study: 51 of 61", **record),
             nbformat.v4.new_code_cell("# run on 2026-12-15", **record),
             nbformat.v4.new_markdown_cell("51 of 61 on 2026-12-15")]
    assert undated_study_records(cells) == [1, 2]
    assert [is_study_record(c) for c in cells] == [True, True, True, False]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=STEMS)
def test_prose_numbers_are_outputs(path):
    """No markdown cell carries a number that is a result: results are formatted in code cells
    from the computed values, so that the prose cannot go stale (STYLE.md). A dated study
    record (STUDY_RECORD) is exempt, and must state its date."""
    nb = nbformat.reads(path.read_text(), as_version=4)
    undated = undated_study_records(nb.cells)
    assert not undated, (f"{path.stem}: cells {undated} are tagged {STUDY_RECORD!r} but are not "
                         "markdown stating the date the study was run (YYYY-MM-DD)")
    prose = [(i, c) for i, c in enumerate(nb.cells)
             if c.cell_type == "markdown" and not is_study_record(c)]
    inputs = PROSE_INPUTS.get(path.stem, {})
    unused = [p for p in inputs if not any(p in c.source for _, c in prose)]
    assert not unused, f"{path.stem}: PROSE_INPUTS lists phrases no longer in its prose: {unused}"
    found = [f"cell {i}: ...{ctx}..." for i, c in prose
             for ctx in prose_numbers(c.source, inputs)]
    assert not found, (f"{path.stem}: numbers in markdown that are not an allowed form (a result "
                       "belongs in a code cell that formats it):\n" + "\n".join(found))
