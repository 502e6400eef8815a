"""The reproduction report (resetlab.paper.report), opened in a real browser.

The report is built from the session's quick runs of the notebooks it shows (the shared quick
build of ``tests/conftest.py``), or from the folder ``RESETLAB_REPORT_BUILD`` names (a full
build: ``RESETLAB_REPORT_BUILD=build`` after ``make all``), into a folder of the test's. Headless
Chromium (Debian's ``chromium`` and ``chromium-driver``, driven by selenium) then checks what a
reader would see: every image loaded, one comparison cell per row of expected/, every table and
figure of the paper present in the paper's order, the section beyond the paper (the scorecard),
no console error, nothing loaded from the network, every link and anchor resolving, and a print
layout that keeps tables and figures within an A4 page. A report with a figure removed fails
those checks, and a build with a missing result or figure makes the CLI fail.

Without Chromium the browser tests are skipped with a message saying how to install it (CI
installs it in .ci/run and fails instead of skipping).
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import tomllib
from fnmatch import fnmatch
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from resetlab.paper import report as rp
from resetlab.paper.report_structure import BEYOND_CAPTIONS, section_of
from resetlab.paper.report_view import merge_texts, split_claim
from resetlab.paper.results import Summary, compare_stem, find_root, load_expected

ROOT = find_root()

#: The notebooks, in the order make all runs them.
STEMS = ("plant", "cglp_hosidf", "shaping_filter", "open_loop", "closed_loop", "sensitivity",
         "multiple_reset", "tracking", "virtual_experiment")
#: Beyond the paper, the report's last section: the scorecard (after the notebooks it reads)
#: and design (whose Case 8 it scores), rendered too.
BEYOND = ("design", "scorecard")

#: The paper's tables and figures in the order they appear in it (from its LaTeX source).
PAPER_ORDER = ("Fig. 1b", "Fig. 3", "Fig. 4", "Table II", "Table III", "Fig. 5", "Fig. 6",
               "Fig. 7", "Fig. 8", "Table IV", "Table V", "Fig. 9", "Fig. 10", "Fig. 11",
               "Table VI", "Fig. 12", "Table VII")

INSTALL = "apt-get install chromium chromium-driver"
CHROME_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                "--disable-background-networking", "--disable-component-update",
                "--disable-sync", "--window-size=1280,800")
#: A4 less the report's 12 mm print margins, in CSS pixels (96 per inch).
PRINT_WIDTH, PRINT_HEIGHT = round(186 / 25.4 * 96), round(273 / 25.4 * 96)


def _chromium() -> tuple[str | None, str | None]:
    browser = shutil.which("chromium") or next(
        (p for p in ("/usr/bin/chromium", "/usr/lib/chromium/chromium") if os.path.exists(p)),
        None)
    driver = shutil.which("chromedriver") or next(
        (p for p in ("/usr/bin/chromedriver", "/usr/lib/chromium/chromedriver")
         if os.path.exists(p)), None)
    return browser, driver


def _expected_keys(stems=STEMS) -> set[str]:
    return {f"{stem}|{e.artefact}|{e.case}|{e.quantity}"
            for stem in stems for e in load_expected(stem)}


def _complete(build: Path) -> bool:
    return all((build / "results" / f"{s}.csv").is_file()
               and (build / "notebooks" / f"{s}.ipynb").is_file() for s in STEMS + BEYOND) \
        and (build / "results" / "scorecard_cards.csv").is_file()


def _png_size(data: bytes) -> tuple[int, int]:
    return struct.unpack(">II", data[16:24])


# -- fixtures -------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def build(request) -> Path:
    """``$RESETLAB_REPORT_BUILD`` if set (it must hold every shown notebook's results), else
    the session's quick runs of the shown notebooks."""
    named = os.environ.get("RESETLAB_REPORT_BUILD")
    if named:
        here = Path(named).resolve()
        assert _complete(here), f"RESETLAB_REPORT_BUILD={named!r} lacks a shown notebook's results"
        return here
    return request.getfixturevalue("quick_build")(*STEMS, *BEYOND)


@pytest.fixture(scope="module")
def built_report(build, request, tmp_path_factory) -> Path:
    """The report of ``build`` as the report command builds it (its function): the session's
    report of the quick runs (built once, shared with the documentation's tests; read only),
    or built from ``$RESETLAB_REPORT_BUILD`` into a folder of this module's."""
    if not os.environ.get("RESETLAB_REPORT_BUILD"):
        return request.getfixturevalue("quick_build").report()
    out = tmp_path_factory.mktemp("built-report")
    assert rp.main(["--build", str(build), "--out", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def report(built_report, tmp_path_factory) -> Path:
    """A copy of ``built_report`` of this module's: the browser tests write their screenshots
    into it."""
    out = tmp_path_factory.mktemp("report") / "report"
    shutil.copytree(built_report, out)
    return out


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium through chromedriver, with a fresh profile; skipped when missing."""
    chromium, chromedriver = _chromium()
    if chromium is None or chromedriver is None:
        missing = "chromium" if chromium is None else "chromedriver"
        message = (f"{missing} is not installed; install the browser and its driver with "
                   f"`{INSTALL}` (as root), then run the tests again")
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the browser tests: {message} (.ci/run does it)")
        pytest.skip(message)
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("selenium is not installed: pip install -e '.[dev]'")
    profile = tempfile.mkdtemp(prefix="resetlab-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in (*CHROME_FLAGS, f"--user-data-dir={profile}"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=Service(chromedriver))
    driver.set_page_load_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def _screen(driver, width: int = 1280, height: int = 800, media: str = "screen") -> None:
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": width, "height": height, "deviceScaleFactor": 1,
                            "mobile": False})
    driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": media})


# -- what the browser checks ----------------------------------------------------------------------

def open_page(driver, uri: str, timeout: float = 60.0) -> None:
    """Load ``uri`` and wait until it is the browser's document and has loaded, its images
    included: chromedriver's ``get`` can return while the new document is still being parsed
    (seen on a busy machine: readyState ``loading`` with 4 of the report's 20 images in the
    document), and a check run then would read half a page."""
    from selenium.webdriver.support.ui import WebDriverWait

    driver.get(uri)
    WebDriverWait(driver, timeout).until(
        lambda d: d.execute_script(
            "return document.readyState === 'complete' && document.URL === arguments[0]", uri),
        message=f"{uri} did not finish loading within {timeout} s")


_LINKS_JS = """
return Array.from(document.querySelectorAll('[href], [src]'))
  .map(e => e.getAttribute('href') ?? e.getAttribute('src'));
"""


def page_problems(driver, site: Path, page: str = "index.html") -> list[str]:
    """Open ``site/page`` from file:// and list what a reader would find broken: an image that
    did not load, a console error, a resource not loaded from the file system, a link or
    anchor that does not resolve to a file under ``site`` or an element of its page."""
    site = site.resolve()
    path = site / page
    open_page(driver, path.as_uri())
    problems = []
    broken = driver.execute_script(
        "return Array.from(document.images)"
        ".filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src'))")
    problems += [f"{page}: image not loaded (naturalWidth 0): {src}" for src in broken]
    for entry in driver.get_log("browser"):
        if entry["level"] == "SEVERE":
            problems.append(f"{page}: console error: {entry['message']}")
    remote = driver.execute_script(
        "return performance.getEntriesByType('resource').map(e => e.name)"
        ".filter(n => !n.startsWith('file:') && !n.startsWith('data:'))")
    problems += [f"{page}: loaded from the network: {url}" for url in remote]
    ids = set(driver.execute_script(
        "return Array.from(document.querySelectorAll('[id]')).map(e => e.id)"))
    for ref in driver.execute_script(_LINKS_JS):
        parts = urlsplit(ref)
        if parts.scheme == "data":
            continue  # embedded (the notebooks' figures)
        if parts.scheme or parts.netloc:
            problems.append(f"{page}: link outside the report: {ref}")
            continue
        if not parts.path:
            if parts.fragment not in ids:
                problems.append(f"{page}: anchor without a target: {ref}")
            continue
        target = (path.parent / unquote(parts.path)).resolve()
        if not target.is_relative_to(site) or not target.is_file():
            problems.append(f"{page}: link to a missing file: {ref}")
        elif parts.fragment and f'id="{parts.fragment}"' not in target.read_text(
                encoding="utf-8", errors="replace"):
            problems.append(f"{page}: anchor without a target in {target.name}: {ref}")
    return problems


def _artefacts(driver) -> list[dict]:
    return driver.execute_script("""
return Array.from(document.querySelectorAll('[data-artefact]')).map(e => ({
  label: e.dataset.artefact, heading: e.querySelector('h3').textContent.trim(),
  images: e.querySelectorAll('img').length,
  cells: e.querySelectorAll('[data-comparison]').length}));
""")


# -- the report in the browser --------------------------------------------------------------------

@pytest.mark.notebook
def test_report_reads_right_in_the_browser(report, browser, build):
    _screen(browser)
    assert page_problems(browser, report) == []
    # one comparison cell per row of expected/, each row once: the paper's in its sections,
    # the scorecard's own targets in the section beyond the paper
    cells = browser.execute_script(
        "return Array.from(document.querySelectorAll('main > .paper-section:not(.beyond) "
        "[data-comparison]')).map(e => e.dataset.comparison)")
    assert len(cells) == len(_expected_keys()) == sum(len(load_expected(s)) for s in STEMS)
    assert set(cells) == _expected_keys()
    beyond = browser.execute_script(
        "return Array.from(document.querySelectorAll('#beyond-the-paper [data-comparison]'))"
        ".map(e => e.dataset.comparison)")
    assert sorted(beyond) == sorted(_expected_keys(("scorecard",)))
    assert browser.execute_script(
        "return document.querySelectorAll('[data-comparison]').length") == len(cells) + len(beyond)
    # every table and figure of the paper, in the paper's order, figures with our images and
    # tables with their cells
    arts = _artefacts(browser)
    assert [a["label"] for a in arts] == list(PAPER_ORDER)
    for a in arts:
        assert a["heading"].startswith(a["label"])
        if a["label"].startswith("Fig."):
            assert a["images"] >= 1, a
        else:
            assert a["cells"] >= 1, a
    # the header gives the comparison's counts by kind
    total = sum((compare_stem(s, build).summary() for s in STEMS), Summary())
    shown = browser.execute_script(
        "return document.querySelector('[data-summary]').dataset.summary")
    assert shown == total.line()
    tiles = browser.execute_script(
        "return Array.from(document.querySelectorAll('[data-tally]'))"
        ".map(e => [e.dataset.tally, e.querySelector('.count').textContent])")
    assert [(k, re.sub(r"\s+", " ", t).strip()) for k, t in tiles] == [
        (k, f"{total.passed(k)} of {total.total(k)}") for k in ("reproduced", "input",
                                                                "known deviation")]
    header = browser.execute_script("return document.getElementById('run').innerText")
    for word in ("commit", "date", "machine", "numpy", "scipy", "control", "numba", "matplotlib",
                 "papermill", "resetlab"):
        assert word in header
    # the screenshot of the page's top, 1280x800 (also for the README on request)
    browser.execute_script("window.scrollTo(0, 0)")
    png = browser.get_screenshot_as_png()
    assert _png_size(png) == (1280, 800)
    (report / "screenshot.png").write_bytes(png)
    if os.environ.get("RESETLAB_DOCS_SCREENSHOT"):
        (ROOT / "docs").mkdir(exist_ok=True)
        (ROOT / "docs" / "report.png").write_bytes(png)


def _cards(build: Path) -> dict[str, dict[str, tuple[float, str]]]:
    import csv

    out: dict[str, dict[str, tuple[float, str]]] = {}
    with (build / "results" / "scorecard_cards.csv").open(newline="") as fh:
        for r in csv.DictReader(fh):
            out.setdefault(r["controller"], {})[r["quantity"]] = (float(r["value"]), r["unit"])
    return out


@pytest.mark.notebook
def test_the_scorecard_section_reads_right(report, browser, build):
    """Beyond the paper, after its sections: the cards of Cases 1-7 and the controllers (Cases
    8 and 9) in tables with the units in the column names, the scorecard's figure and the
    design front loaded, the scorecard notebook's targets with their verdicts, and the
    rendered notebooks linked."""
    _screen(browser)
    open_page(browser, (report / "index.html").resolve().as_uri())
    sections = browser.execute_script(
        "return Array.from(document.querySelectorAll('main > section[data-section]'))"
        ".map(e => e.dataset.section)")
    assert sections[-1] == "beyond" and sections.count("beyond") == 1
    heading = browser.execute_script(
        "return document.querySelector('#beyond-the-paper h2').textContent")
    assert "Beyond the paper" in heading and "controller benchmark" in heading
    cards = _cards(build)
    names = list(cards)
    assert names == [f"Case {k}" for k in range(1, 10)]
    tables = browser.execute_script("""
return Array.from(document.querySelectorAll('#beyond-the-paper table.scorecard')).map(t => ({
  header: Array.from(t.querySelectorAll('thead th')).map(h => h.textContent),
  rows: Array.from(t.querySelectorAll('tbody tr')).map(r => [r.dataset.controller,
    r.classList.contains('controller'),
    Array.from(r.querySelectorAll('td')).map(d => d.textContent)])}));
""")
    assert len(tables) >= 5
    for t in tables:  # every table: Cases 1-7, then the controllers, shaded
        assert [r[0] for r in t["rows"]] == names
        assert [r[1] for r in t["rows"]] == [False] * 7 + [True, True]
    margins = tables[0]
    assert margins["header"] == ["controller", "ωb (Hz)", "PM (deg)", "GM (dB)", "ωc (Hz)"]
    shown = {r[0]: r[2] for r in margins["rows"]}
    for name in names:  # the cards' values, as the scorecard's table prints them
        assert shown[name][0] == f"{cards[name]['omega_b'][0]:.1f}"
        assert shown[name][2] == f"{cards[name]['gm'][0]:.2f}"
    # the figures, loaded from the report's figures/
    img = browser.execute_script("""
return Array.from(document.querySelectorAll('#beyond-the-paper figure img')).map(i =>
  [i.getAttribute('src'), i.complete && i.naturalWidth > 0]);""")
    assert img == [["figures/scorecard_cards.png", True], ["figures/design_front.png", True]]
    # the targets: Case 8's rows, every row's verdict, kind-coloured
    targets = browser.execute_script("""
return Array.from(document.querySelectorAll('#beyond-the-paper [data-comparison]')).map(e =>
  [e.dataset.comparison, e.dataset.verdict, e.classList.contains('kind-reproduced')]);""")
    keys = _expected_keys(("scorecard",))
    assert {k for k, _, _ in targets} == keys
    expected = {f"scorecard|{r.expected.artefact}|{r.expected.case}|{r.expected.quantity}":
                r.verdict for r in compare_stem("scorecard", build).rows}
    assert {k: v for k, v, _ in targets} == expected
    assert all(kind for _, v, kind in targets if v == "pass")
    assert browser.execute_script(  # no grid of the paper cases: their cards need no target
        "return document.querySelectorAll('#beyond-the-paper table.grid').length") == 0
    links = browser.execute_script(
        "return Array.from(document.querySelectorAll('#beyond-the-paper a'))"
        ".map(e => e.getAttribute('href'))")
    assert "notebooks/scorecard.html" in links and "notebooks/design.html" in links
    # in the contents and the notebooks' table, apart from the paper's
    assert browser.execute_script(
        "return !!document.querySelector('nav.toc a[href=\"#beyond-the-paper\"]')")
    assert browser.execute_script(
        "return Array.from(document.querySelectorAll('[data-beyond-notebook]'))"
        ".map(e => e.dataset.beyondNotebook)") == ["scorecard", "design"]
    browser.execute_script("document.getElementById('beyond-the-paper').scrollIntoView()")
    (report / "scorecard_screenshot.png").write_bytes(browser.get_screenshot_as_png())


@pytest.mark.notebook
def test_each_executed_notebook_page_works_offline(report, browser):
    _screen(browser)
    pages = sorted(p.name for p in (report / "notebooks").glob("*.html"))
    assert pages == sorted(f"{s}.html" for s in STEMS + BEYOND)  # not toolbox_example
    for name in pages:
        assert page_problems(browser, report, f"notebooks/{name}") == []
        n_images = browser.execute_script("return document.images.length")
        assert n_images >= 1, f"{name}: no figure embedded"
        back = browser.execute_script(
            "return document.querySelector('.resetlab-back a').getAttribute('href')")
        assert back.startswith("../index.html")
        # no MathJax is loaded: the markdown's formulas must arrive as HTML, not as TeX
        # (the markdown cells', and the markdown a cell displays: display(Markdown(...)))
        markdown = ('.jp-MarkdownCell, '
                    '.jp-OutputArea-output[data-mime-type="text/markdown"]')
        text = browser.execute_script(
            f"return Array.from(document.querySelectorAll('{markdown}'))"
            ".map(e => e.innerText).join('\\n')")
        assert text.strip(), name
        assert not re.search(r"\$[^$\n]*[\\_^][^$\n]*\$", text), (name, text)
        # ... but as MathML, which Chromium lays out itself
        shown = browser.execute_script(
            "return Array.from(document.querySelectorAll("
            "'.jp-MarkdownCell math, .jp-OutputArea-output math'))"
            ".map(m => getComputedStyle(m).display)")
        assert shown and set(shown) <= {"math", "block math"}, (name, set(shown))


@pytest.mark.notebook
def test_report_prints_on_a4_with_tables_and_figures_whole(report, browser):
    _screen(browser, PRINT_WIDTH, PRINT_HEIGHT, media="print")
    try:
        open_page(browser, (report / "index.html").resolve().as_uri())
        over = browser.execute_script(f"""
const out = [];
if (document.documentElement.scrollWidth > {PRINT_WIDTH})
  out.push('page ' + document.documentElement.scrollWidth);
for (const t of document.querySelectorAll('table, figure, img')) {{
  const r = t.getBoundingClientRect();
  // every table within the page's width; the paper's tables and the figures within one page
  const whole = t.matches('table.grid, figure, img');
  if (r.right > {PRINT_WIDTH} + 1 || (whole && r.height > {PRINT_HEIGHT}))
    out.push(t.tagName + ' ' + (t.closest('[id]') || {{}}).id + ' ' + r.width + 'x' + r.height);
}}
for (const c of document.querySelectorAll('td, th'))
  if (c.scrollWidth > c.clientWidth + 1) out.push('cell ' + (c.id || c.textContent.slice(0, 30)));
return out;
""")
        assert over == []
        pdf = browser.execute_cdp_cmd("Page.printToPDF", {"preferCSSPageSize": True,
                                                          "printBackground": True})
        assert len(pdf["data"]) > 10_000
    finally:
        _screen(browser)


@pytest.mark.notebook
def test_a_missing_figure_fails_the_browser_checks(report, browser, tmp_path):
    site = tmp_path / "report"
    shutil.copytree(report, site)
    (site / "figures" / "tracking_fig12.png").unlink()
    problems = page_problems(browser, site)
    assert any("image not loaded" in p and "tracking_fig12.png" in p for p in problems)
    assert any("missing file" in p and "tracking_fig12.png" in p for p in problems)
    assert any("console error" in p for p in problems)


@pytest.mark.notebook
def test_a_broken_anchor_or_an_outside_link_fails_the_checks(report, browser, tmp_path):
    site = tmp_path / "report"
    shutil.copytree(report, site)
    index = site / "index.html"
    html = index.read_text(encoding="utf-8")
    html = html.replace('href="#table-vi"', 'href="#table-vi-gone"', 1)
    html = html.replace("</footer>", '<a href="https://example.org/x">x</a></footer>', 1)
    index.write_text(html, encoding="utf-8")
    problems = page_problems(browser, site)
    assert any("#table-vi-gone" in p for p in problems)
    assert any("outside the report" in p for p in problems)


# -- the CLI, the files, determinism ----------------------------------------------------------

def _copy_build(build: Path, dst: Path) -> Path:
    for part in ("results", "notebooks", "figures"):
        shutil.copytree(build / part, dst / part)
    return dst


def _cli(build: Path) -> subprocess.CompletedProcess:
    """``python -m resetlab.paper.report --build BUILD`` as a process of its own."""
    return subprocess.run([sys.executable, "-m", "resetlab.paper.report", "--build", str(build)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)


def _main(build: Path, capsys) -> subprocess.CompletedProcess:
    """The command line's function in this process (what ``_cli`` runs, without starting
    Python again): its exit code and standard error."""
    capsys.readouterr()
    code = rp.main(["--build", str(build)])
    return subprocess.CompletedProcess([], code, "", capsys.readouterr().err)


@pytest.mark.notebook
@pytest.mark.parametrize("missing, stem", [
    ("results/tracking.csv", "tracking"), ("figures/tracking_fig12.png", "tracking"),
    ("notebooks/plant.ipynb", "plant"),
    # the section beyond the paper: the scorecard's results, cards, figure and notebook, and
    # the design notebook rendered beside it
    ("results/scorecard_cards.csv", "scorecard"), ("results/scorecard.csv", "scorecard"),
    ("figures/scorecard_cards.png", "scorecard"), ("notebooks/scorecard.ipynb", "scorecard"),
    ("notebooks/design.ipynb", "design"),
])
def test_a_missing_input_makes_the_cli_fail(build, tmp_path, missing, stem, capsys):
    copy = _copy_build(build, tmp_path / "build")
    (copy / missing).unlink()
    run = _main(copy, capsys)
    assert run.returncode == 1
    assert "error: cannot build the report" in run.stderr
    assert f"{stem}: " in run.stderr and missing.split("/")[1] in run.stderr
    assert f"make nb-{stem}" in run.stderr
    assert not (copy / "report").exists()


@pytest.mark.notebook
def test_a_malformed_scorecard_csv_is_named(build, tmp_path, capsys):
    copy = _copy_build(build, tmp_path / "build")
    path = copy / "results" / "scorecard_cards.csv"
    path.write_text(path.read_text().replace(",omega_b,", ",omega_b,x", 1))
    run = _main(copy, capsys)
    assert run.returncode == 1
    assert "scorecard: " in run.stderr and "scorecard_cards.csv:2: value is not a number" \
        in run.stderr
    assert not (copy / "report").exists()


@pytest.mark.slow
def test_the_cli_names_every_stem_without_results(tmp_path):
    run = _cli(tmp_path)
    assert run.returncode == 1
    for stem in STEMS + BEYOND:
        assert f"{stem}: no results at" in run.stderr
    assert not (tmp_path / "report").exists()


def _without_volatile(html: str) -> str:
    pattern = re.escape(rp.VOLATILE_START) + ".*?" + re.escape(rp.VOLATILE_END)
    return re.sub(pattern, "", html, flags=re.S)


@pytest.mark.notebook
def test_the_report_is_deterministic_but_for_its_header(build, built_report, tmp_path):
    a = built_report
    env = rp.collect_environment()
    env["date"] = "2000-01-01 00:00:00 UTC"
    b = rp.build_report(build, tmp_path / "b", environment=env).parent
    files_a = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files_a == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    for rel in files_a:
        if rel.name == "index.html":
            text_a, text_b = ((d / rel).read_text(encoding="utf-8") for d in (a, b))
            assert text_a != text_b  # the dates differ ...
            assert _without_volatile(text_a) == _without_volatile(text_b)  # ... nothing else
            assert "2000-01-01" not in _without_volatile(text_b)
        else:
            assert (a / rel).read_bytes() == (b / rel).read_bytes(), rel


@pytest.mark.notebook
def test_every_figure_has_a_pdf_beside_its_png(build):
    pngs = sorted((build / "figures").glob("*.png"))
    assert pngs
    assert [p.name for p in pngs if not p.with_suffix(".pdf").is_file()] == []


def test_the_templates_are_package_data():
    globs = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]["resetlab"]
    package = ROOT / "lib" / "resetlab"
    files = [p.relative_to(package).as_posix() for p in rp.templates_dir().rglob("*")
             if p.is_file() and "__pycache__" not in p.parts]
    assert {"paper/templates/report.html.j2", "paper/templates/report.css",
            "paper/templates/resetlab_notebook/index.html.j2",
            "paper/templates/resetlab_notebook/conf.json"} <= set(files)

    def covered(path: str, glob: str) -> bool:  # setuptools' glob: '*' stays within a folder
        parts, pattern = path.split("/"), glob.split("/")
        return len(parts) == len(pattern) and all(map(fnmatch, parts, pattern))

    assert [f for f in files if not any(covered(f, g) for g in globs)] == []


def test_a_known_deviation_claim_splits_into_statement_and_reason():
    assert split_claim("known deviation: Sec. IV-B (simulation, Fig. 5): all cases satisfy "
                         "the 6 dB constraint (peak; bound); the tuning ends on the bounds") == \
        ("all cases satisfy the 6 dB constraint (peak; bound)", "the tuning ends on the bounds")
    assert split_claim("Sec. IV-A: gain fluctuations; a larger lead") == \
        ("gain fluctuations; a larger lead", "")


def test_formulas_of_the_notebooks_become_mathml():
    assert rp.tex_to_html(r"C_s = \mathcal{R}_{bl}/(N_{s1} C_L)") == (
        '<math display="inline"><mrow><msub><mi>C</mi><mi>s</mi></msub><mo>=</mo>'
        "<msub><mi>ℛ</mi><mrow><mi>b</mi><mi>l</mi></mrow></msub><mo>/</mo>"
        '<mo stretchy="false">(</mo><msub><mi>N</mi><mrow><mi>s</mi><mn>1</mn></mrow></msub>'
        '<msub><mi>C</mi><mi>L</mi></msub><mo stretchy="false">)</mo></mrow></math>')
    assert rp.tex_to_html(r"180^\circ + \angle L_1") == (
        '<math display="inline"><mrow><msup><mn>180</mn><mo>∘</mo></msup><mo>+</mo><mo>∠</mo>'
        "<msub><mi>L</mi><mn>1</mn></msub></mrow></math>")
    assert rp.math_to_html("<p>$e^{-s\\tau}$ and <code>$x$</code></p>") == (
        '<p><math display="inline"><mrow><msup><mi>e</mi><mrow><mo>\u2212</mo><mi>s</mi>'
        "<mi>\u03c4</mi></mrow></msup></mrow></math> and <code>$x$</code></p>")
    assert rp.math_to_html("<p>$$a &lt; b$$</p>") == (
        '<p><math display="block"><mrow><mi>a</mi><mo>&lt;</mo><mi>b</mi></mrow></math></p>')
    # a heading's id repeats its text, formula included: the attribute stays as it is (an
    # element inside it would end the attribute and print the rest of the id as the heading)
    assert rp.math_to_html('<h3 id="term-$C_L$-fit">The term $C_L$</h3>') == (
        '<h3 id="term-$C_L$-fit">The term <math display="inline"><mrow><msub><mi>C</mi>'
        "<mi>L</mi></msub></mrow></math></h3>")
    # a command the converter does not know would reach the page as raw TeX: an error instead
    with pytest.raises(ValueError, match=r"\\nosuchcommand"):
        rp.math_to_html("<p>$x \\nosuchcommand$</p>")


def test_near_identical_reasons_merge_into_one():
    assert merge_texts(["kept PM 60.3 deg, GM 6.3 dB", "kept PM 61.6 deg, GM 6.3 dB"]) == \
        "kept PM 60.3/61.6 deg, GM 6.3 dB"
    assert merge_texts(["same", "same"]) == "same"


@pytest.mark.parametrize("source, section", [
    ("Sec. IV-A: gain fluctuations", "IV-A"),
    ("Abstract, Sec. V-A: improvement of about 34 Hz", "V-A"),
    ("known deviation: Table VI: the crossover grows", "V-A"),
    ("known deviation: Sec. IV-B (simulation, Fig. 5): all cases", "IV-B"),
    ("Sec. II: pole-zero interlacing", "II"),
    ("this project: the calibration regenerates", "project"),
    ("Conclusion: about 55 Hz", "other"),
])
def test_claims_go_to_the_section_their_source_names(source, section):
    assert section_of(source) == section


def test_the_scorecard_section_follows_the_scorecards_targets():
    """The section's captions name the artefacts the scorecard notebook compares
    (resetlab.paper.scorecard), so that no target falls out of it unnoticed."""
    from resetlab.paper import scorecard

    assert set(BEYOND_CAPTIONS) == {scorecard.DEFAULT_SPEC_ARTEFACT}
    assert {e.artefact for e in load_expected("scorecard")} == set(BEYOND_CAPTIONS)


def test_a_swap_that_fails_midway_puts_the_old_report_back(tmp_path, monkeypatch):
    """The report is moved into place folder by folder; when the second rename fails, the
    first folder moved is put back: the old report stays whole (no half of the new one)."""
    out, partial, previous = (tmp_path / n for n in ("out", "partial", "previous"))

    def report(folder, tag):
        for name in ("figures", "notebooks"):
            (folder / name).mkdir(parents=True)
            (folder / name / "f.txt").write_text(tag)
        (folder / "index.html").write_text(tag)

    report(out, "old")
    report(partial, "new")
    previous.mkdir()
    rename = Path.rename

    def failing(self, target):
        if self == partial / "notebooks":
            raise OSError("disk full")
        return rename(self, target)

    monkeypatch.setattr(Path, "rename", failing)
    with pytest.raises(OSError, match="disk full"):
        rp._swap_in(partial, out, previous)
    monkeypatch.undo()
    assert {n: (out / n / "f.txt").read_text() for n in ("figures", "notebooks")} == {
        "figures": "old", "notebooks": "old"}
    assert (out / "index.html").read_text() == "old"
    shutil.rmtree(partial)
    report(partial, "new")
    rp._swap_in(partial, out, previous)  # and without a failure, the new one whole
    assert [(out / n / "f.txt").read_text() for n in ("figures", "notebooks")] == ["new"] * 2
    assert (out / "index.html").read_text() == "new"
