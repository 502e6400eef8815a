"""The documentation site (``make docs``): built strictly once, then read as a reader would.

The site is built once per module, as ``make docs`` builds it
(``sphinx -W --keep-going -n -j auto``, in a subprocess), from a copy of ``docs/`` into a temporary
folder, its gallery from the session's quick runs of every notebook (the shared quick build of
``tests/conftest.py``) and the reproduction report built from them. Then:

- the build emits no warning (every warning, every unresolved reference, is an error);
- every public name of :mod:`resetlab` and :mod:`resetlab.paper` (walked here, independently of
  the pages' generator) is in the site's ``objects.inv``, each class and function on a page of
  its own;
- the API page of ``ResetLoop`` is reachable from the index by following links;
- every local link, image, script and style of every page names a file of the site;
- in headless Chromium (the ``browser`` fixture of ``tests/test_report.py``): every page but the
  API reference's, and a sample of the API pages, loads from ``file://`` with no console error
  and every image loaded; the search page finds
  ``ResetLoop`` offline; the gallery shows every notebook with at least as many images as the
  notebook has figure outputs, and no formula left as TeX;
- every ``python`` block of the pages runs (``test_the_python_blocks_of_a_page_run``).

The pages' python blocks follow two conventions, both HTML comments (so the site shows
neither): ``<!-- no-run: reason -->`` just before a block leaves it out (only for a block that
needs a file or hardware the reader has and the test has not; the reason says which), and
``<!-- setup: what it is`` ... ``-->`` holds hidden code run before the next block (data a block
reads, such as a measured FRF written from a model). The blocks of a page run in order in one
namespace, in a temporary working folder.
"""

from __future__ import annotations

import html.parser
import importlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
import warnings
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

import test_report
from resetlab.paper.results import find_root

ROOT = find_root()
DOCS = ROOT / "docs"
#: The folders conf.py writes into docs/ at every build (git-ignored): never copied.
GENERATED = ("_generated", "_notebooks", "_extra", "_build", "__pycache__")
STEMS = tuple(sorted(p.stem for p in (ROOT / "notebooks").glob("*.ipynb")))
RESET_LOOP_PAGE = "api/_generated/resetlab.loop.ResetLoop.html"

#: Headless Chromium: the fixture of test_report (through chromedriver, with a fresh profile,
#: skipped when missing), reused as it is.
browser = test_report.browser


# -- the python blocks of the pages -------------------------------------------------------------

_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
_SETUP = re.compile(r"<!--[ \t]*setup:[^\n]*\n(.*?)-->", re.S)
_NO_RUN = re.compile(r"<!--[ \t]*no-run:(.*?)-->\s*$", re.S)


@dataclass(frozen=True)
class Block:
    """A python block of a page: its first line, its code, its hidden setup, why it is left
    out (None: it runs)."""

    line: int
    code: str
    setup: str
    skip: str | None


def python_blocks(text: str) -> list[Block]:
    """The ``python`` blocks of a page's Markdown, in order, with their conventions."""
    blocks, start = [], 0
    for fence in _FENCE.finditer(text):
        before = text[start:fence.start()]
        setup = "\n".join(m.group(1) for m in _SETUP.finditer(before))
        skip = _NO_RUN.search(before)
        blocks.append(Block(text.count("\n", 0, fence.start(1)) + 1, fence.group(1), setup,
                            skip.group(1).strip() if skip else None))
        start = fence.end()
    return blocks


def _pages() -> list[Path]:
    return sorted(p for p in DOCS.rglob("*.md")
                  if not any(part in GENERATED for part in p.relative_to(DOCS).parts))


PAGES = _pages()


def test_the_pages_hold_python_blocks_and_say_why_one_is_left_out():
    found = {p.relative_to(DOCS).as_posix(): python_blocks(p.read_text(encoding="utf-8"))
             for p in PAGES}
    for page in ("getting-started.md", "guide/reset-elements.md", "guide/loops.md",
                 "guide/stability.md", "guide/plants.md", "guide/simulation.md",
                 "guide/design.md", "guide/sweeps.md"):
        assert any(b.skip is None for b in found[page]), f"{page}: no python block runs"
    for page, blocks in found.items():
        for b in blocks:
            assert b.skip is None or b.skip, f"{page}:{b.line}: no-run without a reason"
    # the conventions' own parsing
    text = ("<!-- setup: data\nx = 1\n-->\n\n```python\ny = x\n```\n\n"
            "<!-- no-run: needs the stage -->\n```python\nz = 1\n```\n")
    a, b = python_blocks(text)
    assert (a.code, a.setup.strip(), a.skip) == ("y = x\n", "x = 1", None)
    assert (b.code, b.setup, b.skip) == ("z = 1\n", "", "needs the stage")


_ANY_FENCE = re.compile(r"^(```|:::|\$\$).*?^\1", re.S | re.M)


def myst_comments(text: str) -> list[int]:
    """The lines of a page's Markdown, outside fenced blocks, that MyST reads as comments (the
    first character that is not a blank is ``%``): a paragraph wrapped so that a line starts
    with a percent sign loses that line from the page, and the build says nothing."""
    text = _ANY_FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    return [i for i, line in enumerate(text.splitlines(), 1) if line.lstrip().startswith("%")]


def test_no_line_of_a_page_is_a_comment():
    found = {f"{p.relative_to(DOCS).as_posix()}:{i}": p.read_text(encoding="utf-8")
             .splitlines()[i - 1] for p in PAGES
             for i in myst_comments(p.read_text(encoding="utf-8"))}
    assert not found, found
    # the check's own reading: a wrapped "96 %" is found, a percent sign in a block is not
    assert myst_comments("busy: 96\n  % on average\n") == [2]
    assert myst_comments("```python\n% not a comment\n```\n$$\n% nor this\n$$\n50 % here\n") == []


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(DOCS).as_posix())
def test_the_python_blocks_of_a_page_run(page, tmp_path, monkeypatch, capsys):
    import matplotlib

    matplotlib.use("Agg")  # a block that draws draws into no window
    monkeypatch.chdir(tmp_path)
    scope: dict = {"__name__": "__docs__"}
    name = page.relative_to(DOCS).as_posix()
    with warnings.catch_warnings():  # a setup's warning filter stays with its page
        for block in python_blocks(page.read_text(encoding="utf-8")):
            if block.skip is not None:
                continue
            if block.setup:
                exec(compile(block.setup, f"{name}:{block.line} (setup)", "exec"), scope)
            exec(compile(block.code, f"{name}:{block.line}", "exec"), scope)
    capsys.readouterr()


# -- the build ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class Site:
    """A built site: its folder, the build's exit code and output, its time."""

    out: Path
    returncode: int
    log: str
    seconds: float


def _copy_sources(dst: Path) -> Path:
    shutil.copytree(DOCS, dst, ignore=shutil.ignore_patterns(*GENERATED))
    return dst


def _sphinx(src: Path, out: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-n", "-j",
                           "auto", "-b", "html", str(src), str(out)], env={**os.environ, **env},
                          capture_output=True, text=True, timeout=1800)


@pytest.fixture(scope="module")
def site(quick_build, tmp_path_factory) -> Site:
    """The site built as ``make docs`` builds it, its gallery the session's quick runs."""
    build = quick_build(*STEMS)
    report = quick_build.report()  # the session's, shared with test_report (read only)
    base = tmp_path_factory.mktemp("docs")
    src = _copy_sources(base / "src")
    out = base / "html"
    t0 = time.perf_counter()
    proc = _sphinx(src, out, {"RESETLAB_ROOT": str(ROOT),
                              "RESETLAB_DOCS_NOTEBOOKS": str(build / "notebooks"),
                              "RESETLAB_DOCS_REPORT": str(report)})
    seconds = time.perf_counter() - t0
    assert (out / "index.html").is_file(), f"no site was built:\n{proc.stdout}\n{proc.stderr}"
    return Site(out, proc.returncode, proc.stdout + proc.stderr, seconds)


def test_the_site_builds_without_a_warning(site):
    problems = [line for line in site.log.splitlines() if "WARNING" in line or "ERROR" in line]
    assert site.returncode == 0 and not problems, "\n".join(problems) or site.log[-3000:]


@pytest.mark.slow  # a Sphinx run (seconds)
def test_a_missing_build_stops_the_build_in_one_line(tmp_path):
    src = _copy_sources(tmp_path / "src")
    proc = _sphinx(src, tmp_path / "html", {"RESETLAB_ROOT": str(ROOT),
                                            "RESETLAB_DOCS_NOTEBOOKS": str(tmp_path / "none")})
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("docs: error:"), proc.stderr
    assert "run make all first" in lines[0] and str(tmp_path / "none") in lines[0]
    assert not (src / "api" / "_generated").exists()  # nothing written before the check


@pytest.mark.slow  # a Sphinx run (seconds)
def test_a_build_with_warnings_fails_again_when_run_again(tmp_path):
    """An incremental build rereads only what changed, which would hide the warnings of the
    documents it does not reread: after a build with warnings, every document is read again
    (docs/_ext/resetlab_strict.py); after a clean one, builds are incremental again."""
    src = tmp_path / "src"
    src.mkdir()
    (src / "conf.py").write_text(f"import sys\nsys.path.insert(0, {str(DOCS / '_ext')!r})\n"
                                 "extensions = ['resetlab_strict']\n")
    (src / "index.rst").write_text("Index\n=====\n\n.. toctree::\n\n   other\n\n"
                                   "See :py:func:`nowhere`.\n")
    (src / "other.rst").write_text("Other\n=====\n\nText.\n")
    out = tmp_path / "html"
    first, again = _sphinx(src, out, {}), _sphinx(src, out, {})
    assert first.returncode == again.returncode == 1 and "nowhere" in again.stderr
    (src / "index.rst").write_text("Index\n=====\n\n.. toctree::\n\n   other\n")
    assert _sphinx(src, out, {}).returncode == 0
    (src / "other.rst").write_text("Other\n=====\n\nMore text.\n")
    assert "0 added, 1 changed, 0 removed" in _sphinx(src, out, {}).stdout


def test_make_docs_is_the_strict_build():
    text = (ROOT / "Makefile").read_text()
    recipe = re.search(r"^docs: (.*)\n\t(.*)$", text, re.M)
    assert recipe, "no docs target"
    assert "$(STAMP)" in recipe.group(1)
    assert recipe.group(2) == ("$(PY) -m sphinx -W --keep-going -n -j auto -b html "
                               "$(ROOT)/docs $(BUILD)/docs")
    assert re.search(r"^\.PHONY:.*\bdocs\b", text, re.M)


@pytest.mark.slow  # every public docstring rendered four times (seconds)
def test_numpydoc_with_its_template_kept_renders_as_numpydoc(monkeypatch):
    """docs/_ext/resetlab_numpydoc.py: numpydoc's get_doc_object with the template compiled
    once gives numpydoc's own text for every public class and function of resetlab, called as
    numpydoc's signature handler calls it and as its docstring handler does (with the
    docstring's lines), and compiles the template once."""
    import inspect

    from numpydoc import docscrape_sphinx as ds

    import resetlab

    monkeypatch.syspath_prepend(str(DOCS / "_ext"))
    kept = importlib.import_module("resetlab_numpydoc")
    objects = [getattr(resetlab, n) for n in resetlab.__all__]
    objects = [o for o in objects if inspect.isclass(o) or inspect.isfunction(o)]
    assert len(objects) > 50
    for obj in objects:
        what = "class" if inspect.isclass(obj) else "function"
        doc = inspect.getdoc(obj) or ""
        for args, config in (((obj,), {"show_class_members": False}),
                             ((obj, what, doc), {"show_class_members": True})):
            assert (str(kept.get_doc_object(*args, config=dict(config)))
                    == str(ds.get_doc_object(*args, config=dict(config)))), obj
    assert kept.template() is kept.template()


# -- every public name has a page ---------------------------------------------------------------

def _public_modules() -> list[str]:
    import pkgutil

    import resetlab

    found = ["resetlab"] + [m.name for m in pkgutil.walk_packages(resetlab.__path__, "resetlab.")]
    return [m for m in found if not any(p.startswith("_") for p in m.split("."))]


def _inventory(site: Site) -> dict[str, tuple[str, str]]:
    """``name -> (role, uri)`` of the site's Python objects."""
    from sphinx.util.inventory import InventoryFile

    with (site.out / "objects.inv").open("rb") as fh:
        inv = InventoryFile.load(fh, "", lambda base, uri: uri)
    return {name: (role, item.uri) for role, items in inv.items() if role.startswith("py:")
            for name, item in items.items()}


def test_every_public_name_has_a_page(site):
    import importlib
    import inspect

    inventory = _inventory(site)
    data = {}  # a constant's entries: any module's name for the same object
    for name, (role, _) in inventory.items():
        if role == "py:data":
            module, _, attr = name.rpartition(".")
            data.setdefault(attr, []).append(module)
    missing, shared_pages = [], []
    for modname in _public_modules():
        assert inventory.get(modname, ("",))[0] == "py:module", f"{modname} has no page"
        module = importlib.import_module(modname)
        names = getattr(module, "__all__", None)
        if names is None:
            names = [n for n, v in vars(module).items()
                     if not n.startswith("_") and getattr(v, "__module__", None) == modname]
        for name in names:
            obj = getattr(module, name)
            if inspect.ismodule(obj):
                continue
            if inspect.isclass(obj) or inspect.isroutine(obj) or hasattr(obj, "py_func"):
                home = obj.__module__
                qual = getattr(getattr(obj, "py_func", obj), "__qualname__", name)
                where = (f"{modname}.{name}" if any(p.startswith("_") for p in home.split("."))
                         else f"{home}.{qual}")
                entry = inventory.get(where)
                if entry is None:
                    missing.append(f"{modname}.{name} (as {where})")
                elif not entry[1].split("#")[0].endswith(f"{where}.html"):
                    shared_pages.append(f"{where}: {entry[1]}")
            elif not any(getattr(importlib.import_module(m), name, None) is obj
                         for m in data.get(name, ())):
                missing.append(f"{modname}.{name} (a constant)")
    assert not missing, f"public names without a page: {missing}"
    assert not shared_pages, f"classes and functions not on a page of their own: {shared_pages}"
    import resetlab

    assert len(resetlab.__all__) > 80 and all(
        n in inventory or any(k.endswith(f".{n}") for k in inventory) for n in resetlab.__all__)


# -- links --------------------------------------------------------------------------------------

class _Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.hrefs: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "a":
            self.hrefs += [v for k, v in attrs if k == "href" and v]


def _local_links(page: Path) -> list[Path]:
    parser = _Links()
    parser.feed(page.read_text(encoding="utf-8"))
    out = []
    for href in parser.hrefs:
        parts = urlsplit(href)
        if parts.scheme or parts.netloc or not parts.path:
            continue
        target = (page.parent / unquote(parts.path)).resolve()
        if target.suffix == ".html" and target.is_file():
            out.append(target)
    return out


def test_the_api_page_of_resetloop_is_reachable_from_the_index(site):
    start, goal = (site.out / "index.html").resolve(), (site.out / RESET_LOOP_PAGE).resolve()
    assert goal.is_file()
    seen, queue = {start: 0}, deque([start])
    while queue and goal not in seen:
        page = queue.popleft()
        for target in _local_links(page):
            if target not in seen and target.is_relative_to(site.out.resolve()):
                seen[target] = seen[page] + 1
                queue.append(target)
    assert goal in seen, "the ResetLoop page is not reachable from the index"
    assert seen[goal] <= 3, f"the ResetLoop page is {seen[goal]} clicks from the index"


# -- in the browser -----------------------------------------------------------------------------

def _severe(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


def _broken_images(driver) -> list[str]:
    return driver.execute_script(
        "return Array.from(document.images)"
        ".filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.getAttribute('src'))")


def _site_pages(site: Site) -> list[Path]:
    return sorted(p for p in site.out.rglob("*.html")
                  if p.relative_to(site.out).parts[0] not in ("report", "_static", "_sources"))


class _Targets(html.parser.HTMLParser):
    """Every local target of a page: its links' files and its images', scripts' and styles'."""

    def __init__(self):
        super().__init__()
        self.targets: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        key = {"a": "href", "link": "href", "img": "src", "script": "src"}.get(tag)
        if key and a.get(key):
            self.targets.append(a[key])


def test_every_local_link_and_image_of_every_page_exists(site):
    """Each page's links, images, scripts and styles that stay on the site name a file that is
    there (read from the HTML of every page; the browser test below loads a sample)."""
    pages = _site_pages(site)
    assert len(pages) > 300
    missing = []
    for page in pages:
        parser = _Targets()
        parser.feed(page.read_text(encoding="utf-8"))
        for ref in parser.targets:
            parts = urlsplit(ref)
            if parts.scheme or parts.netloc or not parts.path:
                continue
            if not (page.parent / unquote(parts.path)).exists():
                missing.append(f"{page.relative_to(site.out).as_posix()}: {ref}")
    assert not missing, "\n".join(missing[:50])


#: API pages loaded in the browser besides ResetLoop's: one in this many (sorted by name). The
#: API pages come from a few templates (a module, a class, a function or an exception), which
#: a sample covers; every other page is loaded. Loading all 400-odd API pages took minutes.
API_SAMPLE_STEP = 20


def test_every_page_loads_without_a_console_error(site, browser):
    """Every page but the API reference's, and a sample of the API pages (ResetLoop's, a
    module's, and one in API_SAMPLE_STEP), load from file:// with no console error and every
    image loaded."""
    pages = _site_pages(site)
    api = [p for p in pages if p.relative_to(site.out).as_posix().startswith("api/_generated/")]
    chosen = ([p for p in pages if p not in api] + api[::API_SAMPLE_STEP]
              + [site.out / RESET_LOOP_PAGE, site.out / "api/_generated/resetlab.loop.html"])
    assert len(api) > 300 and all(p.is_file() for p in chosen)
    _severe(browser)  # what an earlier test left
    problems = []
    for page in dict.fromkeys(chosen):
        test_report.open_page(browser, page.as_uri())
        name = page.relative_to(site.out).as_posix()
        problems += [f"{name}: console error: {m}" for m in _severe(browser)]
        problems += [f"{name}: image not loaded: {s}" for s in _broken_images(browser)]
    assert not problems, "\n".join(problems)


def test_the_search_page_works_offline(site, browser):
    from selenium.webdriver.support.ui import WebDriverWait

    _severe(browser)
    test_report.open_page(browser, (site.out / "search.html").as_uri() + "?q=ResetLoop")
    links = WebDriverWait(browser, 30).until(lambda d: d.execute_script(
        "return Array.from(document.querySelectorAll('#search-results a'))"
        ".map(a => a.href)") or False)
    pages = {urlsplit(h).path for h in links}
    assert any(p.endswith("/" + RESET_LOOP_PAGE) for p in pages), links
    assert not _severe(browser)


def _figure_outputs(notebook: Path) -> int:
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    return sum(1 for cell in nb["cells"] for out in cell.get("outputs", ())
               if any(k.startswith("image/") for k in out.get("data", {})))


def test_the_gallery_shows_every_notebook_with_its_figures(site, browser, quick_build):
    _severe(browser)
    test_report.open_page(browser, (site.out / "gallery" / "index.html").as_uri())
    linked = {urlsplit(h).path for h in browser.execute_script(
        "return Array.from(document.querySelectorAll('main a')).map(a => a.href)")}
    for stem in STEMS:
        assert any(p.endswith(f"/gallery/_notebooks/{stem}.html") for p in linked), stem
    report = (site.out / "report" / "index.html").resolve()
    assert report.is_file() and any(Path(unquote(p)) == report for p in linked), "no report"
    notebooks = quick_build(*STEMS) / "notebooks"
    for stem in STEMS:
        test_report.open_page(browser,
                              (site.out / "gallery" / "_notebooks" / f"{stem}.html").as_uri())
        shown = browser.execute_script(
            "return Array.from(document.querySelectorAll('main img'))"
            ".filter(i => i.complete && i.naturalWidth > 0).length")
        figures = _figure_outputs(notebooks / f"{stem}.ipynb")
        assert figures >= 1 and shown >= figures, f"{stem}: {shown} images, {figures} figures"
        text = browser.execute_script(  # the prose: markdown cells and markdown outputs
            "const main = document.querySelector('main').cloneNode(true);"
            "main.querySelectorAll('.cell_input, pre').forEach(e => e.remove());"
            "return main.innerText")
        assert not re.search(r"\$[^$\n]*[\\_^][^$\n]*\$", text), f"{stem}: TeX left as text"
        assert not _severe(browser), stem
