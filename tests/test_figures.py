"""Figures: every function of resetlab.paper.figures on small data, the generic helpers of
resetlab.plotting, and the notebooks' figure rules (figures shown inline, each followed by text)."""

import base64
import json
from types import SimpleNamespace

import matplotlib.pyplot as plt
import nbformat
import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.legend import Legend

import resetlab as rl
from resetlab import plotting
from resetlab.experiment import MeasuredResponse
from resetlab.paper import case_cglp, case_shaping, figures, load_stage, paper_case
from resetlab.paper.cases import paper_spec
from resetlab.paper.results import EXAMPLE_STEMS, find_root
from resetlab.units import hz_to_rad, rad_to_hz

F_HZ = np.geomspace(10.0, 2000.0, 40)
NOTEBOOKS = sorted((find_root() / "notebooks").glob("*.ipynb"))


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def loops():
    return {k: paper_case(k) for k in range(1, 8)}


def _lines(fig):
    return [len(ax.lines) for ax in fig.axes]


def _legends(ax):
    return [c for c in ax.get_children() if isinstance(c, Legend)]


# -- resetlab.plotting -----------------------------------------------------------------------

@pytest.mark.slow
def test_heatmap_labels_and_shape():
    fig, ax = plotting.heatmap(np.arange(6.0).reshape(2, 3), ["a", "b"], ["x", "y", "z"],
                               title="t", xlabel="cell", colorbar_label="c", vmin=-1, vmax=1)
    assert isinstance(fig, Figure) and len(fig.axes) == 2  # the map and its colour bar
    assert ax.images[0].get_array().shape == (2, 3)
    assert [t.get_text() for t in ax.get_yticklabels()] == ["a", "b"]
    assert ax.get_xlabel() == "cell" and ax.images[0].get_clim() == (-1, 1)
    with pytest.raises(ValueError, match="one row per row label"):
        plotting.heatmap(np.zeros((3, 3)), ["a", "b"], ["x", "y", "z"])


@pytest.mark.slow
def test_save_figure_writes_png_and_pdf_and_keeps_the_figure_open(tmp_path):
    fig, axes = plotting.bode_axes("t")
    paths = plotting.save_figure(fig, tmp_path, "stem", "name")
    assert [p.name for p in paths] == ["stem_name.png", "stem_name.pdf"]
    assert all(p.stat().st_size > 0 for p in paths)
    assert plt.fignum_exists(fig.number)  # shown inline afterwards
    plotting.save_figure(fig, tmp_path, "stem", "name", formats=("png",), close=True)
    assert not plt.fignum_exists(fig.number)


@pytest.mark.slow
def test_save_figure_draws_each_format_once_and_writes_savefig_s_bytes(tmp_path):
    def figure():
        fig, (ax_m, ax_p) = plotting.bode_axes("t")
        f = np.geomspace(1.0, 1e3, 50)
        ax_m.semilogx(f, 20 * np.log10(1 / f), label="1/f")
        ax_p.semilogx(f, -90 + 0 * f)
        ax_m.legend()
        return fig
    fig = figure()
    draws = []
    fig.canvas.mpl_connect("draw_event", draws.append)
    png, pdf = plotting.save_figure(fig, tmp_path, "stem", "name")
    assert len(draws) == 2  # tight_layout measures text without drawing; one draw per file
    ref = figure()  # the same figure saved by matplotlib alone, laid out the same way
    ref.tight_layout()
    ref.savefig(tmp_path / "ref.png", dpi=150, metadata={"Software": None})
    ref.savefig(tmp_path / "ref.pdf", dpi=150,
                metadata={"Creator": None, "Producer": None, "CreationDate": None})
    assert png.read_bytes() == (tmp_path / "ref.png").read_bytes()
    assert pdf.read_bytes() == (tmp_path / "ref.pdf").read_bytes()


# -- resetlab.paper.figures, one test per figure -----------------------------------------------

@pytest.mark.slow
def test_fig1b_plant():
    plant = load_stage()
    fig = figures.fig1b_plant(plant, F_HZ)
    n_zeros = len(set(np.round(rad_to_hz(np.abs(plant.zeros())), 3)))
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert _lines(fig) == [1 + len(plant.modes) + n_zeros, 1 + len(plant.modes)]
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["G(s)", "modes", "anti-resonances"]


def test_plant_sensitivity_map():
    targets = {("omega_b", 1): (270.0, 8.0, "Hz"), ("pm", 1): (60.0, 2.0, "deg"),
               ("gm", 2): (6.3, 0.5, "dB")}
    sens = {"gain": {("omega_b", 1): 16.0, ("pm", 1): -1.0, ("gm", 2): 0.25},
            "delay": {("omega_b", 1): -4.0, ("pm", 1): 0.0, ("gm", 2): 0.0}}
    fig = figures.plant_sensitivity_map(sens, targets, 1.1)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    image = fig.axes[0].images[0].get_array()
    # columns sorted by (quantity, case): gm 2, omega_b 1, pm 1; values in tolerances
    assert np.allclose(image, [[0.5, 2.0, -0.5], [0.0, -0.5, 0.0]])
    assert "+10 %" in fig.axes[0].get_title()


@pytest.mark.slow
def test_fig3_cglp_hosidf():
    designs = {float(p): case_cglp(k) for p, k in ((5, 2), (10, 3), (15, 4), (20, 5))}
    fig = figures.fig3_cglp_hosidf(designs, F_HZ)
    assert isinstance(fig, Figure) and _lines(fig) == [8, 8]
    assert len(fig.axes[0].get_legend().get_texts()) == 4
    custom = figures.fig3_cglp_hosidf({12.0: designs[15.0]}, F_HZ, paper=False)
    h1, h3 = custom.axes[0].lines
    assert h1.get_color() == h3.get_color() and h3.get_linestyle() == "--"


@pytest.mark.slow
def test_fig4_open_loop(loops):
    fig = figures.fig4_open_loop(loops, F_HZ, title="Fig. 9")
    assert isinstance(fig, Figure) and _lines(fig) == [5 + 4 + 1, 5 + 4 + 1]  # L_1, L_3, 0 dB
    assert fig.axes[0].get_title() == "Fig. 9" and fig.axes[0].get_ylim() == (-80, 60)
    assert len(fig.axes[0].get_legend().get_texts()) == 5


@pytest.mark.slow
def test_fig5_sensitivity(loops):
    pseudo = {k: lp.pseudo_sensitivity(hz_to_rad(F_HZ)) for k, lp in loops.items()}
    fig = figures.fig5_sensitivity(loops, pseudo, F_HZ, title="Fig. 5")
    ax = fig.axes[0]
    assert isinstance(fig, Figure) and len(fig.axes) == 1
    assert len(ax.lines) == 7 + 7 + 6 + 1 + 4  # pseudo, S_1, S_3, 6 dB, legend keys
    assert len(_legends(ax)) == 2  # the cases, and what the line kinds mean
    assert ax.get_title().startswith("Fig. 5") and ax.get_ylim() == (-80, 10)


def _run(t, phase, shaped):
    e = np.sin(2 * np.pi * 80.0 * t + phase)
    e_s = np.sin(2 * np.pi * 80.0 * t + phase - 0.3) if shaped else e
    crossings = np.flatnonzero(np.diff(np.sign(e_s)) != 0) + 1
    return SimpleNamespace(t=t, e=e, e_s=e_s, reset_indices=crossings)


def test_fig6_multiple_resets():
    t = np.arange(0.0, 0.1, 3e-5)
    runs = {k: _run(t, 0.1 * k, k > 5) for k in (4, 5, 6, 7)}
    loops = {k: SimpleNamespace(shaping=object() if k > 5 else None) for k in runs}
    fig = figures.fig6_multiple_resets(runs, loops, {4: 6.0, 5: 6.0, 6: 2.0, 7: 2.0},
                                       {4: 2, 5: 6, 6: 2, 7: 2}, 80.0, plot_periods=3)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert _lines(fig) == [2 * 2 + 1, 2 * 3 + 1]  # (e, resets) or (e, e_s, resets), zero line
    assert "80.0 Hz" in fig.get_suptitle()
    x = fig.axes[0].lines[0].get_xdata()
    assert x[0] == 0.0 and x[-1] == pytest.approx(3e3 / 80.0, rel=0.01)  # three periods [ms]


@pytest.mark.slow
def test_resets_scan():
    f_dense = np.geomspace(20.0, 300.0, 50)
    predicted = {k: np.where(f_dense < 80.0, 6 if k == 5 else 2, 2) for k in (4, 5, 6, 7)}
    scan = {k: SimpleNamespace(omega=hz_to_rad(F_HZ[:10]), resets_per_period=np.full(10, 2.0))
            for k in (4, 5, 6, 7)}
    fig = figures.resets_scan(f_dense, predicted, scan, 80.0)
    assert isinstance(fig, Figure) and _lines(fig) == [2 * 2 + 2, 2 * 2 + 2]
    assert fig.axes[1].get_ylim() == (0, 7)


@pytest.mark.slow
def test_fig7_and_fig8_shaping_filter():
    shaping = {k: case_shaping(k) for k in (6, 7)}
    fig = figures.fig7_shaping_filter(shaping, F_HZ, 200.0)
    assert isinstance(fig, Figure) and _lines(fig) == [2, 2]
    assert all(len(ax.patches) == 1 for ax in fig.axes)  # the light-blue band
    fig8 = figures.fig8_shaped_hosidf({k: case_cglp(k) for k in (6, 7)}, shaping, F_HZ)
    assert isinstance(fig8, Figure) and _lines(fig8) == [4]
    assert {t.get_text() for t in fig8.axes[0].get_legend().get_texts()} == {
        "Case 4", "Case 5", "Case 6", "Case 7"}


def test_fractional_fit():
    fractional = {k: rl.fractional_lead_lag(hz_to_rad(s.f_L_hz), hz_to_rad(s.f_H_hz), s.lam)
                  for k, s in ((k, paper_spec(k).shaping) for k in (6, 7))}
    fits = {k: c.fit(order=2, n_points=60) for k, c in fractional.items()}
    fig = figures.fractional_fit(fractional, fits, F_HZ, order=2)
    assert isinstance(fig, Figure) and _lines(fig) == [3 * 2, 2 * 2]
    assert "order-2 fit" in [t.get_text() for t in fig.axes[0].get_legend().get_texts()]


def test_fig10_closed_loop(loops):
    fig = figures.fig10_closed_loop(loops, F_HZ)
    assert isinstance(fig, Figure) and _lines(fig) == [5 + 4 + 2, 5]  # T_1, |T_3|, +-3 dB


def _measured(loop, omega, multiple=()):
    """A MeasuredResponse equal to the HOSIDF prediction (R_1 = 1)."""
    s = loop.sensitivity(omega, 1)
    resets = np.full(omega.size, 2.0)
    resets[list(multiple)] = 6.0
    return MeasuredResponse(omega, np.ones(omega.size, complex), s, 1.0 - s, resets,
                            np.abs(s), np.full(omega.size, 4), loop.reset is not None)


@pytest.mark.slow
def test_fig9_fig10_fig11_measured(loops):
    omega = hz_to_rad(F_HZ[::4])
    meas = {k: _measured(lp, omega, (0, 1) if k in (4, 5) else ()) for k, lp in loops.items()}
    fig9 = figures.fig9_measured(loops, meas, F_HZ)
    fig10 = figures.fig10_measured(loops, meas, F_HZ)
    # per case a line and two marker sets (two resets, more); three legend keys; 0 dB / +-3 dB
    assert _lines(fig9) == [5 * 3 + 3 + 1, 5 * 3 + 1]
    assert _lines(fig10) == [5 * 3 + 3 + 2, 5 * 3]
    assert "Fig. 9" in fig9.axes[0].get_title() and "Fig. 10" in fig10.axes[0].get_title()
    fig11 = figures.fig11_measured(loops, meas, meas, F_HZ)
    assert isinstance(fig11, Figure) and _lines(fig11) == [7 * 3 + 4, 6 * 3 + 1]
    assert fig11.axes[1].get_ylim() == (-6, 4)


def test_fig12_tracking():
    def trace(f):
        t = np.arange(0.0, 4.0 / f, 3e-5)
        r = 0.1 * (2 / np.pi) * np.arcsin(np.sin(2 * np.pi * f * t))
        return SimpleNamespace(t=t, r=r, e=0.02 * r)

    traces = {f: {k: trace(f) for k in range(1, 6)} for f in (50.0, 100.0)}
    fig = figures.fig12_tracking(traces, 0.1, 1e-3, periods=2)
    assert isinstance(fig, Figure) and len(fig.axes) == 4
    assert _lines(fig) == [1 + 5, 1 + 5, 5, 5]  # output row (reference + cases), error row
    assert [fig.axes[i].get_title() for i in (0, 1)] == ["(a) 50 Hz", "(b) 100 Hz"]
    assert "sigma = 1.00 nm" in fig.get_suptitle()


@pytest.mark.slow
def test_design_search_draws_the_search_and_its_outcomes():
    best = [float("nan"), 340.0, 395.5, 395.5, 429.0]
    fig = figures.design_search(best, {"feasible": 30, "cglp": 5, "no gain": 12},
                                {"Case 7 (table_v)": 305.9, "Case 7 (tuned)": 356.3}, 409.4)
    ax, bx = fig.axes
    step = ax.lines[0]
    np.testing.assert_array_equal(step.get_ydata(), best)  # one step per generation
    assert ax.lines[1].get_ydata()[0] == 409.4  # Case 8 at the last generation
    assert [ln.get_ydata()[0] for ln in ax.lines[2:]] == [305.9, 356.3]
    # feasible first, then the rejections by count
    assert [t.get_text() for t in bx.get_yticklabels()] == ["feasible", "no gain", "cglp"]
    assert [p.get_width() for p in bx.patches] == [30, 12, 5]


@pytest.mark.slow
def test_design_front_draws_the_front_and_the_named_designs():
    front = [{"tracking_ratio": 1.0 + 0.1 * i, "worst_gm_db": 4.0 + i, "omega_b_hz": 300.0 - i}
             for i in range(5)]
    marked = {"Case 7": {"tracking_ratio": 1.07, "worst_gm_db": 4.4, "omega_b_hz": 306.0},
              "Case 9": {"tracking_ratio": 1.12, "worst_gm_db": 5.3, "omega_b_hz": 290.0}}
    fig = figures.design_front(front, marked, bound_gm_db=5.0)
    ax, zx, bar = fig.axes  # the whole front, the marked designs' region, the colour bar
    for a in (ax, zx):
        dots, *named = a.collections
        np.testing.assert_array_equal(dots.get_offsets(), [[4.0 + i, 1.0 + 0.1 * i]
                                                           for i in range(5)])
        assert [tuple(c.get_offsets()[0]) for c in named] == [(4.4, 1.07), (5.3, 1.12)]
        assert dots.get_clim() == (290.0, 306.0)  # the colours span the named designs too
        assert [ln.get_xdata()[0] for ln in a.lines if ln.get_linestyle() == ":"] == [5.0]
        assert a.lines[0].get_ydata()[0] == 1.0  # the best paper case at every frequency
    assert [t.get_text() for t in zx.texts] == ["Case 7", "Case 9"]
    lo, hi = zx.get_xlim()  # the region holds every marked design and the line at 1
    assert lo < 4.4 and hi > 5.3 and zx.get_ylim()[0] < 1.0 < 1.12 < zx.get_ylim()[1]
    assert bar.get_ylabel() == r"$\omega_b$ [Hz]"
    with pytest.raises(ValueError, match="front and marked must each hold at least one design"):
        figures.design_front([], marked)
    with pytest.raises(ValueError, match=r"marked\['Case 9'\]: a design needs .*; missing "
                                         "omega_b_hz"):
        figures.design_front(front, {"Case 9": {"tracking_ratio": 1.0, "worst_gm_db": 5.0}})
    plt.close(fig)


def test_every_figure_function_is_tested():
    tested = {"fig1b_plant", "plant_sensitivity_map", "fig3_cglp_hosidf", "fig4_open_loop",
              "fig5_sensitivity", "fig6_multiple_resets", "resets_scan", "fig7_shaping_filter",
              "fractional_fit", "fig8_shaped_hosidf", "fig10_closed_loop", "fig9_measured",
              "fig10_measured", "fig11_measured", "fig12_tracking", "design_search",
              "design_front", "scorecard_figure"}  # tested in test_scorecard.py
    assert set(figures.__all__) - {"COLORS", "case_style", "lead_style"} == tested


# -- the notebooks ----------------------------------------------------------------------------

def _figure_cells(nb):
    return [i for i, c in enumerate(nb.cells)
            if c.cell_type == "code" and "save_figure(" in c.source]


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_figures_come_from_the_library_and_are_explained(path):
    """Figure cells call resetlab.paper.figures (the library's examples: resetlab.plotting) and
    are followed by their explanation (a markdown cell, or a cell that displays markdown
    formatted from the results); no claim is built inline (claims live in
    resetlab.paper.claims)."""
    nb = nbformat.read(path, as_version=4)
    cells = _figure_cells(nb)
    assert cells, "a notebook of the suite saves at least one figure"
    library = "plotting." if path.stem in EXAMPLE_STEMS else "figures."
    for i in cells:
        assert library in nb.cells[i].source
        assert "plt.subplots" not in nb.cells[i].source
        assert i + 1 < len(nb.cells)
        after = nb.cells[i + 1]
        assert after.cell_type == "markdown" or "display(Markdown(" in after.source, (
            f"cell {i}: no explanation after the figure")
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    assert "claim(" not in code.replace("claims.", ""), "a claim defined inline"


@pytest.mark.notebook
def test_executed_notebook_shows_its_figures_inline(quick_build):
    """Each figure cell of an executed notebook (the session's quick run) holds exactly one
    image/png output, and that image is the PNG file the cell saved (save_figure shows the
    file under the inline backend instead of letting the backend draw the figure again)."""
    build = quick_build("shaping_filter")
    executed = build / "notebooks" / "shaping_filter.ipynb"
    nb = nbformat.read(executed, as_version=4)
    cells = _figure_cells(nb)
    images = {i: [base64.b64decode(o["data"]["image/png"]) for o in c.get("outputs", [])
                  if "image/png" in o.get("data", {})]
              for i, c in enumerate(nb.cells) if c.cell_type == "code"}
    assert [i for i, shown in images.items() if shown] == cells
    assert all(len(images[i]) == 1 for i in cells)
    saved = sorted((build / "figures").glob("shaping_filter_*.png"))
    assert len(saved) == len(cells)
    assert sorted(images[i][0] for i in cells) == sorted(p.read_bytes() for p in saved)
    assert json.loads(executed.read_text())["metadata"]["kernelspec"]["name"] == "python3"


def test_reliability_and_prediction_figures_draw_what_they_are_given():
    f = np.geomspace(1.0, 1000.0, 50)
    ps = SimpleNamespace(resets_per_period=np.full(50, 2), sigma_t=np.linspace(0, 0.2, 50),
                         sigma_d=np.linspace(0, 1.2, 50), S=np.ones((3, 50), complex) * 0.5)
    fig, axs = plotting.reliability_figure(f, {"a": ps, "b": ps})
    assert [len(ax.get_lines()) for ax in axs] == [2, 2, 3]  # sigma_d: the 100 % line too
    assert axs[2].get_lines()[0].get_ydata().max() == pytest.approx(120.0)  # percent
    m = MeasuredResponse(hz_to_rad(np.array([10.0, 100.0])), np.ones(2, complex),
                         np.full(2, 0.5 + 0j), np.full(2, 0.5 + 0j), np.array([2.0, 6.0]),
                         np.ones(2), np.array([4, 4]), True)
    fig2, axs2 = plotting.prediction_figure(f, {"a": ps}, {"a": m})
    circles = axs2[1].get_lines()[1]
    assert circles.get_xdata().tolist() == pytest.approx([10.0, 100.0])  # Hz, from rad/s
    assert circles.get_ydata().tolist() == [2.0, 6.0]
    assert axs2[0].get_lines()[1].get_ydata() == pytest.approx(rl.units.mag_to_db(0.5))  # E1/R1
    plt.close(fig)
    plt.close(fig2)
