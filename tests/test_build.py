"""The build machinery: interrupted runs leave no stamp, reruns are byte-identical, every input
a notebook reads is a prerequisite of its stamp."""

from __future__ import annotations

import ast
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from resetlab.paper.results import find_root

ROOT = find_root()
STEMS = sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb"))
#: A small purpose-made checkout (one notebook, ``probe``, and its expected file): the runner
#: is tested on it, not on the paper's notebooks, whose physics the notebook tests check.
PROBE = Path(__file__).parent / "data" / "probe"


@pytest.fixture
def probe(tmp_path) -> dict[str, str]:
    """The environment of a throwaway checkout holding the probe notebook
    (``RESETLAB_ROOT`` names it)."""
    repo = tmp_path / "repo"
    shutil.copytree(PROBE, repo)
    return {**os.environ, "RESETLAB_ROOT": str(repo)}


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> dict[str, bytes]:
    """The results and figures of one clean run of the probe, which the other runs must give."""
    repo = tmp_path_factory.mktemp("probe-repo") / "repo"
    shutil.copytree(PROBE, repo)
    out = repo.parent / "clean"
    proc = _run(out, {**os.environ, "RESETLAB_ROOT": str(repo)})
    assert proc.returncode == 0, proc.stderr
    return _files(out)


def _args(out: Path, params: tuple[str, ...]) -> list[str]:
    return [sys.executable, "-m", "resetlab.paper.runner", "probe", "--out-dir", str(out),
            "-p", "quick", "True", *params]


def _runner(out: Path, env: dict, *params: str) -> subprocess.Popen:
    """The runner in a session of its own (so that SIGINT reaches its whole group), SIGINT at
    its default there: where these tests run with SIGINT ignored (a script's background job,
    ``make test &``), the runner would inherit that and never see the interrupt, whereas a
    Python handler in this process is reset to the default when the runner starts."""
    ignored = signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    if ignored:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return subprocess.Popen(_args(out, params), cwd=ROOT, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, start_new_session=True,
                                env=env)
    finally:
        if ignored:
            signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run(out: Path, env: dict, *params: str) -> subprocess.CompletedProcess:
    return subprocess.run(_args(out, params), cwd=ROOT, capture_output=True, text=True,
                          env=env, timeout=300)


def _holding(partial: Path) -> bool:
    """papermill's copy of the running notebook says the cell that holds is executing."""
    try:
        nb = json.loads(partial.read_text())
    except (OSError, ValueError):
        return False
    return any("time.sleep(hold_s)" in "".join(c["source"])
               and c["metadata"].get("papermill", {}).get("status") == "running"
               for c in nb["cells"])


def _files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.parent.name in ("results", "figures")}


def test_the_probe_is_a_notebook_of_the_suite_s_kind():
    """The probe keeps the rules of the suite's notebooks (one literal parameters cell with
    ``quick`` and ``out_dir``, a kernelspec, no outputs, an expected file), so that what the
    runner does with it is what it does with theirs."""
    nb = nbformat.read(PROBE / "notebooks" / "probe.ipynb", as_version=4)
    nbformat.validate(nb)
    assert nb.metadata.kernelspec.name == "python3"
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code")
    (params,) = [c for c in nb.cells if "parameters" in c.metadata.get("tags", [])]
    assert {"quick", "out_dir", "hold_s"} <= set(re.findall(r"^(\w+) =", params.source, re.M))
    assert "raise_on_mismatch" in nb.cells[-1].source
    assert (PROBE / "expected" / "probe.csv").is_file()


@pytest.mark.notebook
@pytest.mark.parametrize("when", ["while starting", "while the kernel runs"])
def test_ctrl_c_leaves_no_stamp_and_the_next_run_completes(tmp_path, probe, clean, when):
    """SIGINT to the whole process group, as Ctrl-C in a terminal sends it to make and its
    children. Whenever it arrives: no executed notebook (the stamp of make), no temporary
    file; the next run completes and its outputs equal a clean run's. Once the runner is up
    (the kernel runs) it exits 130 with one line instead of a traceback."""
    out = tmp_path / "interrupted"
    partial = out / "notebooks" / ".probe.partial.ipynb"
    # the kernel holds in its first cell until interrupted, so the run cannot end first
    proc = _runner(out, probe, "-p", "hold_s", "60.0")
    if when == "while starting":
        time.sleep(0.3)
    else:
        deadline = time.time() + 120
        while not _holding(partial) and time.time() < deadline and proc.poll() is None:
            time.sleep(0.05)
        assert _holding(partial), f"the kernel never reached the cell that holds ({proc.poll()=})"
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode != 0, "the run was not stopped by the interrupt"
    if when != "while starting":
        assert proc.returncode == 130, err
        assert len(err.strip().splitlines()) <= 2, err  # one line, not a traceback
        assert "interrupted" in err
    assert not (out / "notebooks" / "probe.ipynb").exists()
    leftovers = [p for p in out.rglob("*") if p.name.startswith(".")] if out.exists() else []
    assert not leftovers, leftovers  # no half-written notebook, result or figure
    again = _run(out, probe)
    assert again.returncode == 0, again.stderr
    assert _files(out) == clean


@pytest.mark.notebook
def test_two_runs_give_byte_identical_results_and_figures(tmp_path, probe, clean):
    """Results (CSV) and figures (PNG and PDF, no timestamps) are byte-identical run to run."""
    proc = _run(tmp_path / "b", probe, "-p", "hold_s", "0.0")
    assert proc.returncode == 0, proc.stderr
    # papermill's own reading of the parameters cell (a second "=" in an allowed(...) comment)
    # is silenced: the runner checked the values against the cell
    assert "Unable to parse" not in proc.stderr and "unknown parameter" not in proc.stderr
    fa, fb = clean, _files(tmp_path / "b")
    assert any(k.endswith(".png") for k in fa) and any(k.endswith(".pdf") for k in fa)
    assert any(k.endswith(".csv") for k in fa)
    assert fa.keys() == fb.keys()
    assert [k for k in fa if fa[k] != fb[k]] == []


@pytest.mark.notebook
def test_a_failing_notebook_prints_the_failing_rows_in_one_message(tmp_path, probe):
    """A comparison failure ends in one error line naming the row with the paper's and our
    values, and leaves no stamp (the executed copy is kept as <stem>.failed.ipynb)."""
    path = Path(probe["RESETLAB_ROOT"]) / "expected" / "probe.csv"
    text = path.read_text()
    assert ",1.6190," in text
    path.write_text(text.replace(",1.6190,", ",1.6290,"))
    proc = _run(tmp_path / "out", probe)
    err = proc.stderr
    assert proc.returncode == 1
    assert "clegg_gain" in err and "paper 1.629" in err and "reproduced 1.61899" in err, err
    assert "Traceback" not in err
    assert not (tmp_path / "out" / "notebooks" / "probe.ipynb").exists()
    assert (tmp_path / "out" / "notebooks" / "probe.failed.ipynb").exists()


def _paths_into_expected(code: str) -> list[str]:
    """String literals of ``code`` naming ``expected/``, prose aside (the text of a
    ``Markdown(...)`` display, or the folder named as code in backticks, may name it; a path
    may not)."""
    tree = ast.parse("\n".join(line for line in code.splitlines()
                               if not line.lstrip().startswith("%")))
    prose = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Markdown":
            prose |= {id(n) for n in ast.walk(node)}
    return [n.value for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and isinstance(n.value, str) and re.search(r"(?<!`)expected/", n.value)
            and id(n) not in prose]


def test_the_path_check_sees_paths_and_leaves_prose():
    assert _paths_into_expected('x = open("expected/plant.csv")') == ["expected/plant.csv"]
    assert _paths_into_expected('p = Path("../expected/") / "a.csv"') == ["../expected/"]
    assert _paths_into_expected('%matplotlib inline\ndisplay(Markdown(f"pinned in `expected/`"))'
                                ) == []
    assert _paths_into_expected('text = "known deviations of `expected/`"') == []


@pytest.mark.slow
def test_each_notebook_reads_only_its_declared_inputs():
    """The Makefile's stamp rule lists notebooks/<stem>.ipynb, expected/<stem>.csv and the
    library: a notebook may read no other file of expected/ (the transcribed tables it needs
    come from resetlab.paper.cases, which is library), and no file outside its out_dir."""
    for stem in STEMS:
        nb = nbformat.read(ROOT / "notebooks" / f"{stem}.ipynb", as_version=4)
        code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
        reads = set(re.findall(r"load_expected\(([^)]*)\)", code))
        assert reads <= {"STEM"}, (stem, reads)
        assert not _paths_into_expected(code) and "open(" not in code, stem
    makefile = (ROOT / "Makefile").read_text()
    assert "$(ROOT)/notebooks/%.ipynb $(ROOT)/expected/%.csv $(LIB)" in makefile
    # the cross-notebook inputs: sensitivity reads open_loop's tuned controllers; scorecard
    # scores design's Case 8 and compares with design's results
    assert "$(BUILD)/notebooks/sensitivity.ipynb: $(BUILD)/notebooks/open_loop.ipynb" in makefile


def test_the_scorecard_stamp_follows_what_it_reads(notebook_prerequisites):
    """The scorecard notebook reads design's Case 8 and results (and no other notebook's) from
    its output folder: design's executed notebook is the one prerequisite of its stamp."""
    assert set(notebook_prerequisites["scorecard"]) == {"design"}
    nb = nbformat.read(ROOT / "notebooks" / "scorecard.ipynb", as_version=4)
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    for call in ("default_spec_rows(", "resolve_spec("):
        assert call in code


@pytest.mark.slow
def test_editing_an_input_makes_its_notebook_out_of_date(tmp_path):
    """make's own view, on a copy of the repository with fresh stamps (a dry run): touching the
    expected file, the notebook or a library source of one stem reruns exactly what reads it."""

    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    repo = tmp_path / "repo"
    for name in ("notebooks", "expected", "lib", "designs"):
        shutil.copytree(ROOT / name, repo / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("Makefile", "pyproject.toml"):
        shutil.copy(ROOT / name, repo / name)
    (repo / ".venv" / "bin").mkdir(parents=True)
    stamps = [repo / ".venv" / ".installed"]
    (repo / "build" / "notebooks").mkdir(parents=True)
    stamps += [repo / "build" / "notebooks" / f"{stem}.ipynb" for stem in STEMS]
    past, now = time.time() - 3600, time.time()
    for p in repo.rglob("*"):
        if p.is_file():
            os.utime(p, (past, past))
    for p in stamps:
        p.write_text("{}")
        os.utime(p, (now, now))

    def stale(rel: str) -> set[str]:
        p = repo / rel
        os.utime(p, (now + 60, now + 60))
        out = subprocess.run(["make", "-n", "all"], cwd=repo, capture_output=True,
                             text=True).stdout
        os.utime(p, (past, past))
        return set(re.findall(r"resetlab\.paper\.runner (\w+)", out))

    assert stale("expected/cglp_hosidf.csv") == {"cglp_hosidf"}
    assert stale("expected/open_loop.csv") == {"open_loop", "sensitivity"}
    assert stale("notebooks/tracking.ipynb") == {"tracking"}
    assert stale("notebooks/design.ipynb") == {"design", "scorecard"}
    for name in ("case8.json", "case7_constrained.json", "search.json", "front.json",
                 "case9.json"):  # make design's
        assert stale(f"designs/{name}") == {"design", "scorecard"}
    assert stale("designs/quick/case8.json") == set()  # the tests' reference only
    assert stale("expected/tracking.csv") == {"tracking", "design", "scorecard"}
    assert stale("expected/scorecard.csv") == {"scorecard"}
    assert stale("lib/resetlab/hosidf.py") == set(STEMS)
    assert stale("lib/resetlab/paper/data/plant_p621.json") == set(STEMS)
    assert stale("lib/resetlab/paper/report.py") == set()  # runs after the notebooks
    assert stale("lib/resetlab/paper/report_math.py") == set()
