"""The paper's figures, in the paper's colours: one function per figure.

Colours follow the paper's MATLAB palette: Case 1 blue, 2 orange, 3 yellow,
4 purple, 5 green, 6 purple dotted, 7 green dotted; CgLp designs of 5, 10,
15, 20 deg take the colours of Cases 2-5. Generic axes and saving come from
:mod:`resetlab.plotting`.

Each function takes data a notebook has computed (frequency grids, loops,
CgLps, simulation and measurement results) and returns the
:class:`matplotlib.figure.Figure`; the notebook saves it with
:func:`resetlab.plotting.save_figure` and shows it inline. Nothing here
computes a result that is written to ``results/``: only responses to plot.

==============================  ===============================================  ==================
function                        paper figure                                     notebook
==============================  ===============================================  ==================
:func:`fig1b_plant`             Fig. 1b, the (calibrated) plant                  ``plant``
:func:`plant_sensitivity_map`   Table VI cells against plant parameters (extra)  ``plant``
:func:`fig3_cglp_hosidf`        Fig. 3, HOSIDF of the CgLp designs               ``cglp_hosidf``
:func:`fig4_open_loop`          Fig. 4 (tuned), Fig. 9 predicted (Table V)       ``open_loop``
:func:`fig5_sensitivity`        Fig. 5 (tuned), Fig. 11 predicted (Table V)      ``sensitivity``
:func:`fig6_multiple_resets`    Fig. 6, sine response at 80 Hz with its resets   ``multiple_reset``
:func:`resets_scan`             resets per period over frequency (extra)         ``multiple_reset``
:func:`fig7_shaping_filter`     Fig. 7, the shaping filter                       ``shaping_filter``
:func:`fractional_fit`          C_L and its rational fit (extra)                 ``shaping_filter``
:func:`fig8_shaped_hosidf`      Fig. 8, third harmonic with and without C_s      ``shaping_filter``
:func:`fig10_closed_loop`       Fig. 10 predicted (HOSIDF T_yr)                  ``closed_loop``
:func:`fig9_measured`           Fig. 9 measured (virtual experiment)             ``virtual_..``
:func:`fig10_measured`          Fig. 10 measured (virtual experiment)            ``virtual_..``
:func:`fig11_measured`          Fig. 11 measured (virtual experiment)            ``virtual_..``
:func:`fig12_tracking`          Fig. 12, triangular tracking at 50 and 100 Hz    ``tracking``
==============================  ===============================================  ==================
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter, ScalarFormatter
from numpy.typing import ArrayLike

from .. import plotting
from ..lti import evaluate
from ..units import hz_to_rad, mag_to_db, rad_to_hz
from .scorecard import check_cards
from .virtual_stage import TABLE_VII_HZ, growth_exponent

__all__ = [
    "COLORS",
    "scorecard_figure",
    "design_search",
    "design_front",
    "case_style",
    "lead_style",
    "fig1b_plant",
    "plant_sensitivity_map",
    "fig3_cglp_hosidf",
    "fig4_open_loop",
    "fig5_sensitivity",
    "fig6_multiple_resets",
    "resets_scan",
    "fig7_shaping_filter",
    "fractional_fit",
    "fig8_shaped_hosidf",
    "fig10_closed_loop",
    "fig9_measured",
    "fig10_measured",
    "fig11_measured",
    "fig12_tracking",
]

COLORS = {
    "blue": (0.0, 0.4470, 0.7410),
    "orange": (0.8500, 0.3250, 0.0980),
    "yellow": (0.9290, 0.6940, 0.1250),
    "purple": (0.4940, 0.1840, 0.5560),
    "green": (0.4660, 0.6740, 0.1880),
    "maroon": (0.6350, 0.0780, 0.1840),
    "gray": (0.4, 0.4, 0.4),
    "lightblue": (0.85, 0.92, 1.0),
}
_CASE = {1: ("blue", "-"), 2: ("orange", "-"), 3: ("yellow", "-"), 4: ("purple", "-"),
         5: ("green", "-"), 6: ("purple", ":"), 7: ("green", ":")}
_LEAD_CASE = {5: 2, 10: 3, 15: 4, 20: 5}
#: The unshaped twin of each shaped case (same CgLp and C_t, no C_s).
_TWIN = {6: 4, 7: 5}


def case_style(k: int) -> dict:
    """Line colour and style of Case ``k`` (1-7) as in the paper.

    Parameters
    ----------
    k : int
        Case number 1..7.

    Returns
    -------
    dict
        ``color``, ``linestyle`` and ``label`` for :meth:`matplotlib.axes.Axes.plot`.

    Raises
    ------
    ValueError
        If ``k`` is not a case 1..7.
    """
    if k not in _CASE:
        raise ValueError(f"k must be a case 1..7; got {k!r}")
    colour, ls = _CASE[k]
    return {"color": COLORS[colour], "linestyle": ls, "label": f"Case {k}"}


def lead_style(phi_l_deg: float) -> dict:
    """Style of the CgLp design with phase lead ``phi_l_deg`` (Fig. 3 colours).

    Parameters
    ----------
    phi_l_deg : float
        Phase lead [deg], 5, 10, 15 or 20 once rounded.

    Returns
    -------
    dict
        ``color`` (that of Cases 2-5), ``linestyle`` and ``label``.

    Raises
    ------
    ValueError
        If ``phi_l_deg`` does not round to 5, 10, 15 or 20.
    """
    key = int(round(phi_l_deg))
    if key not in _LEAD_CASE:
        raise ValueError(f"phi_l_deg must be one of 5, 10, 15, 20; got {phi_l_deg!r}")
    colour, _ = _CASE[_LEAD_CASE[key]]
    return {"color": COLORS[colour], "linestyle": "-", "label": f"{phi_l_deg:g} deg"}


# -- Sec. II: the plant ---------------------------------------------------------------------

def fig1b_plant(plant, f_hz: ArrayLike) -> Figure:
    """Fig. 1b: Bode plot of ``plant`` on ``f_hz`` with its modes and anti-resonances.

    ``plant`` is a :class:`resetlab.plant.ModalPlant` (called as ``plant(s)``,
    with ``.modes`` and ``.zeros()``). Modes: dashed maroon lines;
    anti-resonances: dotted grey lines on the magnitude.

    Parameters
    ----------
    plant : resetlab.plant.ModalPlant
        The plant.
    f_hz : array_like
        Frequencies [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    f = np.asarray(f_hz, dtype=float)
    fig, axes = plotting.bode_axes("Calibrated P-621.1CD model G(s) (Fig. 1b)")
    plotting.plot_bode(axes, f, plant(1j * hz_to_rad(f)), color="k", label="G(s)")
    for i, m in enumerate(plant.modes, 1):
        for ax in axes:
            ax.axvline(rad_to_hz(m.omega), color=COLORS["maroon"], lw=0.7, ls="--",
                       label=None if ax is axes[1] or i > 1 else "modes")
    zeros = sorted(set(np.round(rad_to_hz(np.abs(plant.zeros())), 3)))
    for i, z in enumerate(zeros):
        axes[0].axvline(z, color=COLORS["gray"], lw=0.7, ls=":",
                        label="anti-resonances" if i == 0 else None)
    axes[0].legend(loc="lower left")
    axes[1].set_ylim(-720, 30)
    return fig


def plant_sensitivity_map(sensitivity: Mapping[str, Mapping[tuple, float]],
                          targets: Mapping[tuple, tuple], factor: float) -> Figure:
    """Heat map: change of each Table VI cell per parameter step, in units of its tolerance.

    The colour scale is clipped at +-3 tolerances.

    Parameters
    ----------
    sensitivity : mapping
        Parameter -> {(quantity, case): change} (as
        :func:`resetlab.paper.calibration.parameter_sensitivity` returns it).
    targets : mapping
        (quantity, case) -> (value, tolerance, unit)
        (:func:`resetlab.paper.calibration.table_vi_targets`); every cell of it must be in
        each parameter's changes.
    factor : float
        The parameter step [-] (1.1: +10 %), for the title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    keys = sorted(targets, key=lambda t: (t[0], t[1]))
    params = list(sensitivity)
    matrix = np.array([[sensitivity[p][k] / targets[k][1] for k in keys] for p in params])
    fig, _ = plotting.heatmap(
        matrix, params, [f"{q} {c}" for q, c in keys],
        title=f"Change per +{100 * (factor - 1):.0f} % of each parameter, in units of the "
              "cell's tolerance",
        xlabel="Table VI cell", colorbar_label="change / tolerance", vmin=-3, vmax=3)
    return fig


# -- Sec. IV-A: CgLp and the open loop ------------------------------------------------------

def fig3_cglp_hosidf(designs: Mapping[float, object], f_hz: ArrayLike, paper: bool = True
                     ) -> Figure:
    """Fig. 3: first (solid) and third (dashed) HOSIDF of CgLp designs.

    Parameters
    ----------
    designs : mapping of float to CgLp
        Phase lead [deg] -> :class:`resetlab.cglp.CgLp`.
    f_hz : array_like
        Frequencies [Hz].
    paper : bool
        True: the 5/10/15/20 deg designs take the paper's colours (another lead raises);
        False: custom designs take matplotlib's colour cycle.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    ValueError
        If ``paper`` and a lead is not 5, 10, 15 or 20 deg.
    """
    f = np.asarray(f_hz, dtype=float)
    omega = hz_to_rad(f)
    fig, axes = plotting.bode_axes("CgLp HOSIDF (Fig. 3): H_1 solid, H_3 dashed")
    for phi, cg in designs.items():
        style = lead_style(phi) if paper else {"label": f"{phi:g} deg"}
        plotting.plot_bode(axes, f, cg.hosidf(omega, 1), **style)
        if "color" not in style:  # keep H_3 in the colour H_1 was drawn in
            style = {**style, "color": axes[0].lines[-1].get_color()}
        plotting.plot_bode(axes, f, cg.hosidf(omega, 3), **{**style, "linestyle": "--",
                                                            "label": None})
    axes[0].set_ylim(-60, 5)
    axes[1].set_ylim(-10, 100)
    axes[0].legend(loc="lower left")
    return fig


def fig4_open_loop(loops: Mapping[int, object], f_hz: ArrayLike,
                   title: str = "Open loop, tuned cases (Fig. 4)") -> Figure:
    """Fig. 4 (and the HOSIDF prediction of Fig. 9): ``L_1`` solid and ``L_3`` dashed.

    Cases 1-5 are drawn (``L_3`` for the reset Cases 2-5), with the 0 dB and -180 deg lines.

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> :class:`resetlab.loop.DualLoop`, Cases 1-5 at least.
    f_hz : array_like
        Frequencies [Hz].
    title : str
        Title of the figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case 1-5 is missing from ``loops``.
    """
    f = np.asarray(f_hz, dtype=float)
    w = hz_to_rad(f)
    fig, axes = plotting.bode_axes(title)
    for k in range(1, 6):
        style = case_style(k)
        plotting.plot_bode(axes, f, loops[k].open_loop(w, 1), **style)
        if k > 1:
            plotting.plot_bode(axes, f, loops[k].open_loop(w, 3),
                               **{**style, "linestyle": "--", "label": None})
    axes[0].axhline(0, color="k", lw=0.6)
    axes[1].axhline(-180, color="k", lw=0.6)
    axes[0].set_ylim(-80, 60)
    axes[1].set_ylim(-540, 90)
    axes[0].legend(loc="lower left", fontsize=8)
    return fig


# -- Sec. IV-B: sensitivity and multiple resets ---------------------------------------------

def fig5_sensitivity(loops: Mapping[int, object], pseudo: Mapping[int, object],
                     f_hz: ArrayLike, title: str = "Fig. 5: error sensitivity, tuned cases"
                     ) -> Figure:
    """Fig. 5 (and the prediction of Fig. 11): error sensitivity of Cases 1-7.

    Per case: the pseudo-sensitivity magnitude (``pseudo[k].magnitude``, thick),
    ``|S_er,1|`` (thin) and, for the reset cases, ``|S_er,3|`` (dashed). The
    grey band is 80-160 Hz; the light-blue bands are where the pseudo-sensitivity
    predicts more than two resets per period for Cases 4 and 5; the dotted line
    is the 6 dB peak constraint.

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> :class:`resetlab.loop.DualLoop` (each case drawn).
    pseudo : mapping of int to PseudoSensitivity
        Case -> its :class:`resetlab.loop.PseudoSensitivity` on ``f_hz``, the cases of
        ``loops`` at least.
    f_hz : array_like
        Frequencies [Hz].
    title : str
        First line of the title.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    f = np.asarray(f_hz, dtype=float)
    omega = hz_to_rad(f)
    fig, ax = plotting.magnitude_axes(f"{title}\ngrey: 80-160 Hz; light blue: > 2 resets per "
                                      "period predicted (Cases 4, 5)", figsize=(7.0, 4.6))
    for k in sorted(loops):
        style = case_style(k)
        ax.plot(f, mag_to_db(pseudo[k].magnitude), **style)
        ax.plot(f, mag_to_db(loops[k].sensitivity(omega, 1)), lw=0.6, **{**style, "label": None})
        if k > 1:
            ax.plot(f, mag_to_db(np.abs(loops[k].sensitivity(omega, 3))), lw=0.8,
                    **{**style, "linestyle": "--", "label": None})
        multi = pseudo[k].resets_per_period > 2
        if multi.any() and k in (4, 5):
            plotting.shade_band(ax, f[multi].min(), f[multi].max(), alpha=0.5)
    ax.axhline(6.0, color="k", lw=0.6, ls=":")
    ax.axvspan(80, 160, color="0.9", zorder=0)
    ax.set_ylim(-80, 10)
    ax.title.set_fontsize(9)
    cases = ax.legend(loc="lower right", fontsize=7, ncol=2)
    kinds = [ax.plot([], [], "k-", lw=1.5)[0], ax.plot([], [], "k-", lw=0.6)[0],
             ax.plot([], [], "k--", lw=0.8)[0], ax.plot([], [], "k:", lw=0.6)[0]]
    ax.legend(kinds, ["pseudo-sensitivity", "$S_{er,1}$", "$S_{er,3}$", "6 dB"],
              loc="upper left", fontsize=7)
    ax.add_artist(cases)
    return fig


def fig6_multiple_resets(runs: Mapping[int, object], loops: Mapping[int, object],
                         simulated: Mapping[int, float], predicted: Mapping[int, int],
                         f_ref_hz: float, plot_periods: int = 3) -> Figure:
    """Fig. 6: steady-state error ``e``, trigger ``e_s`` and reset instants at ``f_ref_hz``.

    ``runs`` maps case -> :class:`resetlab.sim.SimulationResult` (Cases 4-7);
    ``loops`` the same cases' loops (``e_s`` is drawn where a shaping filter
    is present); ``simulated``/``predicted`` the resets per period (simulated
    mean, pseudo-sensitivity ``N_r``) for the legend. Top: Cases 4 and 5
    (``e_s = e``); bottom: Cases 6 and 7. The last ``plot_periods`` periods.

    Parameters
    ----------
    runs : mapping of int to SimulationResult
        Case -> the run, Cases 4-7 (all on one time grid).
    loops : mapping of int to DualLoop
        Case -> its loop, Cases 4-7.
    simulated : mapping of int to float
        Case -> the simulated mean number of resets per period.
    predicted : mapping of int to int
        Case -> the pseudo-sensitivity's ``N_r``.
    f_ref_hz : float
        The sine's frequency [Hz].
    plot_periods : int
        Periods drawn, the last ones of the runs.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case 4-7 is missing from one of the mappings.
    """
    period = 1.0 / f_ref_hz
    t_ref = runs[min(runs)].t
    window = t_ref >= t_ref[-1] - plot_periods * period
    t0 = t_ref[window][0]
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.6))
    fig.suptitle(f"Sinusoidal response at {f_ref_hz:.1f} Hz, steady state (Fig. 6)")
    for ax, pair, title in ((axes[0], (4, 5), "without shaping filter ($e_s = e$)"),
                            (axes[1], (6, 7), "with shaping filter ($e_s = C_s e$)")):
        for k in pair:
            res, style = runs[k], case_style(k)
            style["linestyle"] = "-"
            tm = 1e3 * (res.t[window] - t0)
            ax.plot(tm, res.e[window], **{**style, "label": f"Case {k}: $e$"})
            if loops[k].shaping is not None:
                ax.plot(tm, res.e_s[window], lw=0.9, **{**style, "linestyle": "--",
                                                        "label": f"Case {k}: $e_s$"})
            idx = res.reset_indices[window[res.reset_indices]]
            ax.plot(1e3 * (res.t[idx] - t0), res.e_s[idx], "o", ms=4, mfc="none",
                    color=style["color"],
                    label=f"Case {k}: {simulated[k]:.0f} resets/period ($N_r$ = {predicted[k]})")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("Error [um]")
        ax.grid(True, alpha=0.3)
        ax.margins(y=0.5)
        ax.legend(loc="upper center", fontsize=7, ncol=2)
    axes[-1].set_xlabel("Time [ms]")
    return fig


def resets_scan(f_dense_hz: ArrayLike, predicted: Mapping[int, ArrayLike],
                scan: Mapping[int, object], f_ref_hz: float) -> Figure:
    """Resets per period over frequency: predicted ``N_r`` (lines) and simulated (markers).

    ``predicted`` maps case -> ``N_r`` on ``f_dense_hz``; ``scan`` maps case ->
    a measurement (``.omega`` [rad/s], ``.resets_per_period``), e.g. a
    :class:`resetlab.experiment.MeasuredResponse`. Top: Cases 4 and 5; bottom:
    Cases 6 and 7; the dotted line marks ``f_ref_hz``.

    Parameters
    ----------
    f_dense_hz : array_like
        Increasing frequencies of the predictions [Hz].
    predicted : mapping of int to array_like
        Case -> ``N_r`` on ``f_dense_hz``, Cases 4-7.
    scan : mapping of int to MeasuredResponse
        Case -> the simulated scan, Cases 4-7.
    f_ref_hz : float
        The frequency marked [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case 4-7 is missing from ``predicted`` or ``scan``.
    """
    f_dense = np.asarray(f_dense_hz, dtype=float)
    fig, axes = plt.subplots(2, 1, sharex=True, sharey=True, figsize=(7.0, 5.2))
    fig.suptitle("Resets per period: simulated (markers), predicted $N_r$ (lines)")
    for ax, pair in ((axes[0], (4, 5)), (axes[1], (6, 7))):
        for k in pair:
            style = case_style(k)
            ax.plot(f_dense, predicted[k], drawstyle="steps-mid", lw=1.0,
                    **{**style, "label": f"Case {k} predicted"})
            ax.plot(rad_to_hz(scan[k].omega), scan[k].resets_per_period, "o", ms=4, mfc="none",
                    color=style["color"], label=f"Case {k} simulated")
        ax.axvline(f_ref_hz, color="k", lw=0.6, ls=":")
        ax.text(f_ref_hz, 0.3, f" {f_ref_hz:g} Hz", fontsize=7)
        ax.axhline(2.0, color="k", lw=0.5)
        ax.set_xscale("log")
        ax.set_ylabel("Resets per period")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="upper right", fontsize=7)
    axes[-1].set_ylim(0, 7)
    axes[-1].set_xticks([t for t in (20, 30, 50, 80, 100, 150, 200, 300)
                         if f_dense[0] <= t <= f_dense[-1]])
    axes[-1].xaxis.set_major_formatter(ScalarFormatter())
    axes[-1].xaxis.set_minor_formatter(NullFormatter())
    axes[-1].set_xlabel("Frequency [Hz]")
    return fig


# -- Sec. IV-C: the shaping filter ----------------------------------------------------------

def fig7_shaping_filter(shaping: Mapping[int, object], f_hz: ArrayLike, f_L_hz: float
                        ) -> Figure:
    """Fig. 7: Bode plot of the shaping filter ``C_s`` of each case (black; first solid).

    The light-blue band runs from the grid's start to ``f_L_hz`` (omega_L), where C_s adds
    lag.

    Parameters
    ----------
    shaping : mapping of int to control.LTI
        Case -> ``C_s``; the lowest case is drawn solid, the others dashed.
    f_hz : array_like
        Frequencies [Hz].
    f_L_hz : float
        The shaping filter's lower corner [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    f = np.asarray(f_hz, dtype=float)
    omega = hz_to_rad(f)
    first = min(shaping)
    fig, axes = plotting.bode_axes("Shaping filter C_s (Fig. 7)")
    for k, cs in shaping.items():
        style = {"color": "k", "linestyle": "-" if k == first else "--", "label": f"C_s, Case {k}"}
        plotting.plot_bode(axes, f, evaluate(cs, omega), **style)
    for ax in axes:
        plotting.shade_band(ax, f[0], f_L_hz)
    axes[0].legend(loc="lower left")
    return fig


def fractional_fit(fractional: Mapping[int, object], fits: Mapping[int, object],
                   f_hz: ArrayLike, order: int = 2) -> Figure:
    """The fractional lead-lag ``C_L`` (solid), its rational fit (dashed) and the fit's error.

    ``fractional`` maps case -> :class:`resetlab.lti.FractionalLeadLag` (called
    as ``C_L(s)``); ``fits`` maps case -> its :class:`resetlab.lti.RationalFit`
    (``.sys``) of order ``order``. The relative error ``|fit/C_L - 1|`` is drawn dotted
    on the magnitude axes, in dB.

    Parameters
    ----------
    fractional : mapping of int to FractionalLeadLag
        Case -> ``C_L`` (Cases 1-7: each takes its case's colour).
    fits : mapping of int to RationalFit
        Case -> its fit, the cases of ``fractional`` at least.
    f_hz : array_like
        Frequencies [Hz].
    order : int
        The fits' order, for the legend.

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    f = np.asarray(f_hz, dtype=float)
    omega = hz_to_rad(f)
    fig, axes = plotting.bode_axes("Fractional lead-lag C_L and its rational fit")
    for k in fractional:
        c = case_style(k)["color"]
        exact, fitted = fractional[k](1j * omega), evaluate(fits[k].sys, omega)
        plotting.plot_bode(axes, f, exact, color=c, label=f"C_L, Case {k}")
        plotting.plot_bode(axes, f, fitted, color=c, linestyle="--",
                           label=f"order-{order} fit")
        err = np.abs(fitted / exact - 1)
        axes[0].plot(f, 20 * np.log10(err), color=c, linestyle=":", label="relative error")
    axes[0].legend(loc="lower left", fontsize=8)
    return fig


def fig8_shaped_hosidf(cglp: Mapping[int, object], shaping: Mapping[int, object],
                       f_hz: ArrayLike, band_hz: float = 200.0) -> Figure:
    """Fig. 8: ``|H_3|`` without C_s (dashed, the unshaped twin) and with C_s (dash-dot).

    ``cglp`` and ``shaping`` map a shaped case (6, 7) -> its CgLp and ``C_s``;
    the unshaped curve is drawn in the colour of its twin (6 -> 4, 7 -> 5).
    The light-blue band is below ``band_hz``.

    Parameters
    ----------
    cglp : mapping of int to CgLp
        Shaped case -> its CgLp.
    shaping : mapping of int to control.LTI
        The same cases -> their ``C_s``.
    f_hz : array_like
        Frequencies [Hz].
    band_hz : float
        Upper edge of the shaded band [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    f = np.asarray(f_hz, dtype=float)
    omega = hz_to_rad(f)
    fig, ax = plotting.magnitude_axes("Third HOSIDF of CgLp (Fig. 8): without C_s (dashed), "
                                      "with C_s (dash-dot)")
    ax.title.set_fontsize(10)
    for k in cglp:
        unshaped = _TWIN.get(k, k)
        ax.plot(f, mag_to_db(cglp[k].hosidf(omega, 3)), linestyle="--",
                color=case_style(unshaped)["color"], label=f"Case {unshaped}")
        ax.plot(f, mag_to_db(cglp[k].hosidf(omega, 3, shaping[k])), linestyle="-.",
                color=case_style(k)["color"], label=f"Case {k}")
    plotting.shade_band(ax, f[0], band_hz)
    ax.set_ylim(-60, -5)
    ax.legend(loc="lower right")
    return fig


# -- Sec. V-A: closed loop, predicted and measured ------------------------------------------

def fig10_closed_loop(loops: Mapping[int, object], f_hz: ArrayLike) -> Figure:
    """Fig. 10 predicted: ``T_yr,1`` (Bode, solid) and ``|T_yr,3|`` (dashed), Cases 1-5.

    The dotted lines are the +-3 dB band that defines omega_c.

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> :class:`resetlab.loop.DualLoop`, Cases 1-5 at least.
    f_hz : array_like
        Frequencies [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case 1-5 is missing from ``loops``.
    """
    f = np.asarray(f_hz, dtype=float)
    w = hz_to_rad(f)
    fig, axes = plotting.bode_axes("Closed loop T_yr, Table V controllers (Fig. 10)")
    for k in range(1, 6):
        style = case_style(k)
        plotting.plot_bode(axes, f, loops[k].complementary(w, 1), **style)
        if k > 1:
            axes[0].plot(f, mag_to_db(loops[k].complementary(w, 3)),
                         **{**style, "linestyle": "--", "label": None})
    for level in (-3, 3):
        axes[0].axhline(level, color="k", lw=0.6, ls=":")
    axes[0].set_ylim(-60, 10)
    axes[1].set_ylim(-720, 30)
    axes[0].legend(loc="lower left", fontsize=8)
    return fig


def _measured_bode(loops, meas, f_hz, what: str, title: str) -> Figure:
    f = np.asarray(f_hz, dtype=float)
    w = hz_to_rad(f)
    fig, axes = plotting.bode_axes(title)
    for k in range(1, 6):
        lp, style = loops[k], case_style(k)
        hosidf = lp.open_loop(w, 1) if what == "L" else lp.complementary(w, 1)
        plotting.plot_bode(axes, f, hosidf, lw=0.7, **style)
        plotting.plot_measured(axes, rad_to_hz(meas[k].omega), getattr(meas[k], what),
                               meas[k].multiple_resets, color=style["color"])
    axes[0].plot([], [], "ko", ms=2.5, mfc="none", label="measured")
    axes[0].plot([], [], "kx", ms=4, label="measured, > 2 resets/period")
    axes[0].plot([], [], "k-", lw=0.7, label="HOSIDF prediction")
    if what == "L":
        axes[0].axhline(0, color="k", lw=0.6)
        axes[1].axhline(-180, color="k", lw=0.6)
        axes[0].set_ylim(-40, 50)
        axes[1].set_ylim(-450, -45)
    else:
        for level in (-3, 3):
            axes[0].axhline(level, color="k", lw=0.6, ls=":")
        axes[0].set_ylim(-40, 10)
        axes[1].set_ylim(-450, 30)
    axes[0].legend(loc="lower left", fontsize=7, ncol=2)
    return fig


def fig9_measured(loops: Mapping[int, object], meas: Mapping[int, object], f_hz: ArrayLike
                  ) -> Figure:
    """Fig. 9 measured: ``L = Y_1/E_1`` of Cases 1-5 (markers) over the HOSIDF ``L_1`` (lines).

    ``meas`` maps case -> :class:`resetlab.experiment.MeasuredResponse`; points
    with more than two resets per period are crosses; the lines are drawn on
    ``f_hz``.

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> :class:`resetlab.loop.DualLoop`, Cases 1-5 at least.
    meas : mapping of int to MeasuredResponse
        Case -> its measurement, Cases 1-5 at least.
    f_hz : array_like
        Frequencies of the lines [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case 1-5 is missing from ``loops`` or ``meas``.
    """
    return _measured_bode(loops, meas, f_hz, "L", "Measured open loop L = Y1/E1 (Fig. 9)")


def fig10_measured(loops: Mapping[int, object], meas: Mapping[int, object], f_hz: ArrayLike
                   ) -> Figure:
    """Fig. 10 measured: ``T_yr = Y_1/R_1`` of Cases 1-5 (markers) over the HOSIDF ``T_yr,1``.

    Points with more than two resets per period are crosses.

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> :class:`resetlab.loop.DualLoop`, Cases 1-5 at least.
    meas : mapping of int to MeasuredResponse
        Case -> its measurement, Cases 1-5 at least.
    f_hz : array_like
        Frequencies of the lines [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case 1-5 is missing from ``loops`` or ``meas``.
    """
    return _measured_bode(loops, meas, f_hz, "T", "Measured closed loop T_yr = Y1/R1 (Fig. 10)")


def fig11_measured(loops: Mapping[int, object], meas: Mapping[int, object],
                   first: Mapping[int, object], f_hz: ArrayLike) -> Figure:
    """Fig. 11 measured: ``|S_er| = |E_1/R_1|`` (top) and the peak error re Case 1 (bottom).

    Top: measured ``|S_er|`` of Cases 1-7 (markers; squares for the shaped
    Cases 6-7, crosses where more than two resets per period occurred) over the
    HOSIDF ``|S_er,1|`` (lines). Bottom: the measured peak error per unit
    amplitude of ``first`` (the first measurement pass, one common grid)
    relative to Case 1's, over the pseudo-sensitivity relative to Case 1's.
    Grey: 80-160 Hz.

    Parameters
    ----------
    loops : mapping of int to DualLoop
        Case -> :class:`resetlab.loop.DualLoop`, Case 1 included (each case drawn).
    meas : mapping of int to MeasuredResponse
        Case -> its measurement, the cases of ``loops`` at least.
    first : mapping of int to MeasuredResponse
        Case -> its first measurement pass, on one grid for every case (its
        ``peak_error`` is compared with Case 1's).
    f_hz : array_like
        Frequencies of the lines [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        The figure.

    Raises
    ------
    KeyError
        If a case of ``loops`` (or Case 1) is missing from ``meas`` or ``first``.
    """
    f = np.asarray(f_hz, dtype=float)
    w = hz_to_rad(f)
    f_first = rad_to_hz(first[1].omega)
    fig, axes = plotting.bode_axes("Measured error sensitivity (Fig. 11)")
    ps_1 = loops[1].pseudo_sensitivity(w).magnitude
    for k in sorted(loops):
        style = case_style(k)
        plotting.plot_bode(axes, f, loops[k].sensitivity(w, 1), phase=False, lw=0.7, **style)
        mark = "s" if k in (6, 7) else "o"  # the shaped cases: squares
        plotting.plot_measured(axes, rad_to_hz(meas[k].omega), meas[k].S,
                               meas[k].multiple_resets, phase=False, marker=mark,
                               color=style["color"])
        if k > 1:  # peak error relative to Case 1: measured, and pseudo-sensitivity predicted
            rel = loops[k].pseudo_sensitivity(w).magnitude / ps_1
            axes[1].plot(f, mag_to_db(rel), lw=0.7, **{**style, "label": None})
            plotting.plot_measured((axes[1], None), f_first,
                                   first[k].peak_error / first[1].peak_error,
                                   first[k].multiple_resets, phase=False, marker=mark,
                                   color=style["color"])
    axes[0].plot([], [], "ko", ms=2.5, mfc="none", label="measured |E1/R1|")
    axes[0].plot([], [], "ks", ms=2.5, mfc="none", label="measured, Cases 6-7")
    axes[0].plot([], [], "kx", ms=4, label="measured, > 2 resets/period")
    axes[0].plot([], [], "k-", lw=0.7, label="HOSIDF $S_{er,1}$")
    axes[0].set_ylabel("$|S_{er}|$ [dB]")
    axes[1].set_ylabel("peak $|e|$ re Case 1 [dB]")
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[0].set_ylim(-40, 10)
    axes[1].set_ylim(-6, 4)
    for ax in axes:
        ax.axvspan(80, 160, color="0.9", zorder=0)
    axes[0].legend(loc="lower right", fontsize=7, ncol=3)
    axes[1].text(11, 2.8, "measured peak error (markers) and pseudo-sensitivity (lines), "
                 "relative to Case 1", fontsize=7)
    return fig


# -- Sec. V-B: tracking ---------------------------------------------------------------------

def fig12_tracking(traces: Mapping[float, Mapping[int, object]], amplitude: float,
                   noise_std: float, periods: int = 2,
                   panels: Sequence[str] = ("a", "b")) -> Figure:
    """Fig. 12: triangular tracking output (top) and error (bottom), one column per frequency.

    ``traces`` maps the reference frequency [Hz] -> {case: run}, each run with
    ``.t``, ``.r`` and ``.e`` (e.g. :func:`resetlab.experiment.tracking_run`'s
    result); the last ``periods`` periods are drawn, the reference dashed
    black.

    Parameters
    ----------
    traces : mapping
        Reference frequency [Hz] -> {case: run}, the runs of one frequency on one time
        grid.
    amplitude : float
        The triangle's peak [um] (the title; the output axis spans -1.25 to 1.75 of it).
    noise_std : float
        The sensor noise [um], for the title.
    periods : int
        Periods drawn, the last ones of the runs.
    panels : sequence of str
        The panels' letters, one per frequency (the column of a frequency beyond them stays
        empty).

    Returns
    -------
    matplotlib.figure.Figure
        The figure.
    """
    cols = list(traces)
    fig, axes = plt.subplots(2, len(cols), sharex="col", figsize=(5.0 * len(cols), 5.6),
                             squeeze=False)
    for col, (f, tag) in enumerate(zip(cols, panels, strict=False)):
        ax_y, ax_e = axes[0, col], axes[1, col]
        for i, (k, res) in enumerate(traces[f].items()):
            keep = res.t >= res.t[-1] - periods / f
            tm = 1e3 * (res.t[keep] - res.t[keep][0])
            if i == 0:
                ax_y.plot(tm, res.r[keep], color="k", lw=0.8, ls="--", label="reference")
            ax_y.plot(tm, (res.r - res.e)[keep], lw=1.0, **case_style(k))
            ax_e.plot(tm, 1e3 * res.e[keep], lw=0.8, **case_style(k))
        ax_y.set_ylim(-1.25 * amplitude, 1.75 * amplitude)  # room for the legend
        ax_y.set_title(f"({tag}) {f:g} Hz", fontsize=10)
        ax_y.set_ylabel("Output $y_m$ [um]")
        ax_e.set_ylabel("Error $e$ [nm]")
        ax_e.set_xlabel("Time [ms]")
        for ax in (ax_y, ax_e):
            ax.grid(True, alpha=0.3)
    for ax in axes[0]:
        ax.legend(loc="upper center", fontsize=7, ncol=3)
    fig.suptitle(f"Triangular tracking without delay compensation (Fig. 12); A = {amplitude:.4f}"
                 f" um, sigma = {1e3 * noise_std:.2f} nm", fontsize=10)
    return fig


def table7_growth(f_hz: Sequence[float], paper: Mapping[int, ArrayLike],
                  models: Mapping[str, Mapping[int, ArrayLike]], *,
                  calibration: Mapping[str, Sequence[tuple[int, float]]] | None = None
                  ) -> Figure:
    """Table VII's growth with frequency, per case: the paper beside each virtual stage.

    One log-log panel per case (RMS [nm] against the triangle's frequency [Hz]): the paper's
    values black, each model of ``models`` (name -> {case: RMS [um] at ``f_hz``}) in its own
    colour, the 15 % tolerance band of the paper's values shaded, and the calibration cells of
    each model (``calibration``: name -> (case, f_hz) cells) ringed. The panel's title gives
    the growth exponents over 5-50 Hz (:func:`resetlab.paper.virtual_stage.growth_exponent`).
    """
    f = np.asarray(f_hz, dtype=float)
    cases = sorted(paper)
    ncol = 4
    nrow = math.ceil(len(cases) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(13.0, 3.3 * nrow), sharex=True, squeeze=False)
    colours = ("C0", "C3", "C2", "C4")  # the first model (the reference) blue dashed
    styles = ("--", "-", "-.", ":")
    for ax, k in zip(axes.flat, cases, strict=False):
        p = 1e3 * np.asarray(paper[k], dtype=float)
        ax.fill_between(f, p * 0.85 - 0.05, p * 1.15 + 0.05, color="0.85", lw=0)
        ax.plot(f, p, "ko-", ms=3.5, lw=1.0, label="paper (Table VII)")
        exps = [f"paper {growth_exponent(f, p):.2f}"]
        for i, (name, tab) in enumerate(models.items()):
            y = 1e3 * np.asarray(tab[k], dtype=float)
            ax.plot(f, y, color=colours[i % 4], ls=styles[i % 4], marker="s", ms=2.5, lw=1.2,
                    label=f"{name} stage")
            exps.append(f"{name} {growth_exponent(f, y):.2f}")
            for kk, fc in (calibration or {}).get(name, ()):
                if kk == k and fc in f_hz:
                    j = list(f_hz).index(fc)
                    ax.plot(f[j], y[j], "o", mfc="none", mec=colours[i % 4], ms=9, mew=1.2)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"Case {k}: exponent 5-50 Hz\n" + ", ".join(exps), fontsize=8.5)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("Triangle frequency [Hz]")
    for ax in axes[:, 0]:
        ax.set_ylabel("RMS error [nm]")
    spare = list(axes.flat)[len(cases):]
    handles, labels = axes.flat[0].get_legend_handles_labels()
    handles.append(plt.Rectangle((0, 0), 1, 1, color="0.85"))
    labels.append("paper +-15 % (+-0.05 nm)")
    handles.append(plt.Line2D([], [], marker="o", mfc="none", mec="k", ls="", ms=9))
    labels.append("calibration cell")
    if spare:
        for ax in spare:
            ax.axis("off")
        spare[0].legend(handles, labels, loc="center", fontsize=9, frameon=False)
    else:
        fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    fig.suptitle("Table VII: RMS tracking error against frequency, the paper beside the "
                 "virtual stages", fontsize=10)
    fig.tight_layout()
    return fig


# -- the scorecard (resetlab.paper.scorecard) ---------------------------------------------
#: Panels of :func:`scorecard_figure`: (quantity, title, reference line or None).
_SCORE_PANELS = (
    ("omega_b", "omega_b [Hz]", None), ("pm", "PM [deg]", 60.0), ("gm", "GM [dB]", 6.0),
    ("omega_c", "omega_c [Hz]", None), ("peak_s_er1", "peak |S_er,1| [dB]", 6.0),
    ("band_peak_pseudo_sensitivity", "pseudo-sensitivity peak, 80-160 Hz [dB]", None),
    ("robust_worst_pm", "worst PM over plant variations [deg]", 60.0),
    ("robust_worst_gm", "worst GM over plant variations [dB]", 6.0))


#: Colours of the cards that are not paper cases, in turn: grey, cyan, black, pink, brown, each
#: far from every paper case's colour (tests/test_scorecard.py measures how far).
_OTHER_CARDS = ("C7", "C9", "k", "C6", "C5")


def _paper_case_of(name: str) -> int | None:
    """The paper case a card's name names ("case 3", "Case 3", "3"), else None."""
    digits = name.lower().removeprefix("case").strip()
    return int(digits) if digits.isdigit() and 1 <= int(digits) <= 7 else None


def _score_styles(names: Sequence[str]) -> list[dict]:
    """Marker style of each card: a card named like a paper case takes its colour and a
    circle (Cases 6 and 7, the shaped ones, hollow), any other a diamond of the next colour of
    :data:`_OTHER_CARDS`, so that the controllers scored beside the paper's stand out, however
    many paper cases are scored."""
    styles, others = [], 0
    for name in names:
        k = _paper_case_of(name)
        if k is None:
            colour = _OTHER_CARDS[others % len(_OTHER_CARDS)]
            others += 1
            styles.append({"color": colour, "mfc": colour, "marker": "D"})
        else:
            colour = case_style(k)["color"]
            styles.append({"color": colour, "mfc": "none" if k in (6, 7) else colour,
                           "marker": "o"})
    return styles


def scorecard_figure(cards: Mapping[str, object]):
    """The headline measures of the cards side by side, and Table VII against the first card.

    Nine panels, one marker per card: omega_b, PM, GM, omega_c, peak ``|S_er,1|``, the
    80-160 Hz pseudo-sensitivity peak, the worst PM and GM over plant variations (no marker
    where a card has none), each with the paper's bound where it has one (PM 60 deg, GM and
    peak 6 dB, dashed); and the Table VII RMS of each card divided by the first card's, over
    frequency. Cards named like a paper case take its colour and a circle (Cases 6, 7
    hollow); any other card a diamond.

    Parameters
    ----------
    cards : mapping of str to Scorecard
        Controller name -> its card; the first is the reference of the last panel.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    TypeError
        If ``cards`` is not a mapping of str to Scorecard.
    ValueError
        If ``cards`` is empty.
    """
    cards = check_cards(cards)
    names = list(cards)
    styles = _score_styles(names)
    rows = {n: {r.quantity: r.value for r in c.rows()} for n, c in cards.items()}
    fig, axes = plt.subplots(3, 3, figsize=(11.0, 8.5))
    for ax, (q, title, bound) in zip(axes.flat, _SCORE_PANELS, strict=False):
        for i, (n, st) in enumerate(zip(names, styles, strict=True)):
            ax.plot(i, rows[n].get(q, math.nan), linestyle="none", markersize=7, **st)
        if bound is not None:
            ax.axhline(bound, color="0.4", linestyle="--", linewidth=0.8)
        ax.set_title(title, fontsize="medium")
        ax.set_xticks(np.arange(len(names)), names, rotation=45, ha="right", fontsize="small")
        ax.set_xlim(-0.5, len(names) - 0.5)
        ax.grid(axis="y", alpha=0.3)
    _rms_panel(axes.flat[8], cards, styles)
    fig.tight_layout()
    return fig


def design_search(best_omega_b_hz: Sequence[float], outcomes: Mapping[str, int],
                  references_hz: Mapping[str, float], case8_hz: float) -> Figure:
    """What the automatic design's search did: its best omega_b per generation, its outcomes.

    The left panel shows the best feasible crossover after each generation; the right one,
    the evaluations by outcome.

    Parameters
    ----------
    best_omega_b_hz : sequence of float
        The best feasible omega_b after each generation [Hz] (nan before the first).
    outcomes : mapping of str to int
        Evaluations by outcome (``"feasible"`` and each rejection reason).
    references_hz : mapping of str to float
        Crossovers drawn as dashed lines for comparison (e.g. Case 7's) [Hz].
    case8_hz : float
        The confirmed design's omega_b [Hz] (after the search's polish and the measured
        margins), drawn at the right end.

    Returns
    -------
    matplotlib.figure.Figure
    """
    best = np.asarray(best_omega_b_hz, dtype=float)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11.0, 3.6),
                                 gridspec_kw={"width_ratios": (1.6, 1.0)})
    gen = np.arange(1, best.size + 1)
    ax.step(gen, best, where="post", color=COLORS["gray"], lw=1.5,
            label="best feasible point of the search")
    ax.plot(gen[-1], case8_hz, "D", color="k", ms=6, label="Case 8, confirmed")
    for (name, f), ls in zip(references_hz.items(), ("--", ":", "-."), strict=False):
        ax.axhline(f, color=COLORS["green"], ls=ls, lw=1.0, label=f"{name} ({f:.1f} Hz)")
    ax.set_xlabel("Generation")
    ax.set_ylabel(r"$\omega_b$ [Hz]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="center right")
    names = sorted(outcomes, key=lambda k: (k != "feasible", -outcomes[k]))
    bx.barh(np.arange(len(names)), [outcomes[n] for n in names],
            color=[COLORS["green"] if n == "feasible" else COLORS["gray"] for n in names])
    bx.set_yticks(np.arange(len(names)), names)
    bx.invert_yaxis()
    bx.set_xlabel("Evaluations")
    bx.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    return fig


def _rms_panel(ax, cards: dict, styles: list) -> None:
    ref = np.asarray(next(iter(cards.values())).rms_um)
    for (name, card), st in zip(cards.items(), styles, strict=True):
        ax.semilogx(TABLE_VII_HZ, np.asarray(card.rms_um) / ref, "-", label=name,
                    markersize=3.5, **st)
    ax.set_title(f"Table VII RMS / {next(iter(cards))}", fontsize="medium")
    ax.set_xlabel("triangle frequency [Hz]")
    ax.grid(alpha=0.3)
    # the legend in a band of its own below the curves, so that it hides none of them
    ncol = 4 if max(len(n) for n in cards) <= 8 else 2
    rows = -(-len(cards) // ncol)
    share = 0.085 * rows + 0.05  # of the axis height
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo - (hi - lo) * share / (1 - share), hi)
    ax.legend(fontsize="x-small", ncol=ncol, loc="lower left", columnspacing=0.8,
              handlelength=1.5, borderaxespad=0.3)


def design_front(front: Sequence[Mapping[str, float]], marked: Mapping[str, Mapping[str, float]],
                 *, bound_gm_db: float | None = None) -> Figure:
    """The trade-off of the multi-objective design: tracking error against worst-case GM.

    Each design of the front is a dot at its worst GM over the plant grid (x) and its
    tracking ratio (y: the worst, over Table VII's 5-300 Hz, of its RMS error over the best
    paper case's), coloured by its omega_b; the designs of ``marked`` (the paper's cases,
    circles in their colours, and the named designs, other markers with a black edge) are
    drawn over them and labelled. Below 1 on the y axis a design tracks better than every
    paper case at every one of those frequencies. The left panel shows the whole front, the
    right one the region of the marked designs (framed on the left).

    Parameters
    ----------
    front : sequence of mapping
        The front's designs, each with ``tracking_ratio``, ``worst_gm_db`` and
        ``omega_b_hz`` (``front.json``'s points).
    marked : mapping of str to mapping
        Named designs with the same keys, e.g. ``{"Case 7": {...}, "Case 9": {...}}``;
        a paper case's name ("Case 1" ... "Case 7") takes its colour.
    bound_gm_db : float, optional
        The worst GM a named design had to reach, drawn as a vertical line [dB].

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If ``front`` or ``marked`` is empty or a design lacks one of the three keys.
    """
    keys = ("tracking_ratio", "worst_gm_db", "omega_b_hz")
    if not front or not marked:
        raise ValueError("front and marked must each hold at least one design")
    for where, d in [("front", p) for p in front] + [(f"marked[{n!r}]", d)
                                                      for n, d in marked.items()]:
        missing = [k for k in keys if k not in d]
        if missing:
            raise ValueError(f"{where}: a design needs {', '.join(keys)}; missing "
                             f"{', '.join(missing)}")
    gm = np.array([p["worst_gm_db"] for p in front])
    tr = np.array([p["tracking_ratio"] for p in front])
    wb = np.array([p["omega_b_hz"] for p in front])
    m_gm = np.array([d["worst_gm_db"] for d in marked.values()])
    m_tr = np.array([d["tracking_ratio"] for d in marked.values()])
    m_wb = np.array([d["omega_b_hz"] for d in marked.values()])
    lo, hi = float(min(wb.min(), m_wb.min())), float(max(wb.max(), m_wb.max()))
    colour = {"cmap": "viridis", "vmin": lo, "vmax": hi}
    box_x = (float(m_gm.min()) - 0.6, float(m_gm.max()) + 0.9)
    box_y = (float(min(m_tr.min(), 1.0)) - 0.03, float(m_tr.max()) + 0.08)
    fig, (ax, zx) = plt.subplots(1, 2, figsize=(12.0, 4.8),
                                 gridspec_kw={"width_ratios": (1.0, 1.25)})
    others = iter(("D", "*", "P", "X", "s"))
    styles = {}
    for name in marked:
        k = _paper_case_of(name)
        if k is not None:
            styles[name] = {"marker": "o", "edgecolors": [case_style(k)["color"]],
                            "s": 60}
        else:
            mk = next(others, "D")
            styles[name] = {"marker": mk, "edgecolors": ["k"], "s": 150 if mk == "*" else 75}
    for a in (ax, zx):
        dots = a.scatter(gm, tr, c=wb, s=14 if a is ax else 22, alpha=0.85, edgecolors="none",
                         label=f"front ({len(front)} designs)", **colour)
        for d, st in zip(marked.values(), styles.values(), strict=True):
            a.scatter([d["worst_gm_db"]], [d["tracking_ratio"]], c=[d["omega_b_hz"]],
                      linewidths=1.6, zorder=3, **st, **colour)
        a.axhline(1.0, color=COLORS["gray"], ls="--", lw=1.0,
                  label="the best paper case at every frequency")
        if bound_gm_db is not None:
            a.axvline(bound_gm_db, color=COLORS["maroon"], ls=":", lw=1.2,
                      label=f"Case 9's bound on the worst GM ({bound_gm_db:.2f} dB)")
        a.set_xlabel("worst GM over the plant grid [dB]")
        a.grid(alpha=0.3)
    ax.set_ylabel("worst RMS error / best paper case's, 5-300 Hz")
    ax.add_patch(plt.Rectangle((box_x[0], box_y[0]), box_x[1] - box_x[0], box_y[1] - box_y[0],
                               fill=False, ec="k", lw=0.8))
    ax.set_title("the front", fontsize="medium")
    ax.legend(fontsize="small", loc="upper left")
    zx.set_xlim(*box_x)
    zx.set_ylim(*box_y)
    zx.set_title("the marked designs (the frame on the left)", fontsize="medium")
    placed: list[tuple[float, float]] = []
    for name, d in marked.items():  # labels nudged apart where designs sit close together
        x, y = d["worst_gm_db"], d["tracking_ratio"]
        near = sum(abs(x - px) < 0.25 * (box_x[1] - box_x[0]) / 3
                   and abs(y - py) < 0.05 * (box_y[1] - box_y[0]) * 3 for px, py in placed)
        placed.append((x, y))
        zx.annotate(name, (x, y), textcoords="offset points", xytext=(8, 5 - 11 * near),
                    fontsize="small", color=styles[name]["edgecolors"][0])
    fig.colorbar(dots, ax=zx, label=r"$\omega_b$ [Hz]", pad=0.02)
    fig.tight_layout()
    return fig
