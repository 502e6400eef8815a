"""Figures in the paper's style. The only module that imports matplotlib.

Colours follow the paper's MATLAB palette: Case 1 blue, 2 orange, 3 yellow,
4 purple, 5 green, 6 purple dotted, 7 green dotted; CgLp designs of 5, 10,
15, 20 deg take the colours of Cases 2-5.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from numpy.typing import ArrayLike  # noqa: E402

from .units import mag_to_db, rad_to_deg  # noqa: E402

__all__ = ["COLORS", "case_style", "lead_style", "bode_axes", "magnitude_axes", "plot_bode",
           "plot_measured", "save_figure", "shade_band"]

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


def case_style(k: int) -> dict:
    """Line colour and style of Case ``k`` (1-7) as in the paper."""
    colour, ls = _CASE[k]
    return {"color": COLORS[colour], "linestyle": ls, "label": f"Case {k}"}


def lead_style(phi_l_deg: float) -> dict:
    """Style of the CgLp design with phase lead ``phi_l_deg`` (Fig. 3 colours)."""
    colour, _ = _CASE[_LEAD_CASE[int(round(phi_l_deg))]]
    return {"color": COLORS[colour], "linestyle": "-", "label": f"{phi_l_deg:g} deg"}


def bode_axes(title: str | None = None, figsize=(6.4, 5.2)):
    """A magnitude/phase figure with a shared log Hz axis."""
    fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=figsize)
    ax_m.set_ylabel("Magnitude [dB]")
    ax_p.set_ylabel("Phase [deg]")
    ax_p.set_xlabel("Frequency [Hz]")
    for ax in (ax_m, ax_p):
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)
    if title:
        ax_m.set_title(title)
    fig.align_ylabels((ax_m, ax_p))
    return fig, (ax_m, ax_p)


def magnitude_axes(title: str | None = None, ylabel: str = "Magnitude [dB]",
                   figsize=(6.4, 3.4), xlog: bool = True):
    """A single axes with a Hz axis (log by default)."""
    fig, ax = plt.subplots(figsize=figsize)
    ax.set_xlabel("Frequency [Hz]")
    ax.set_ylabel(ylabel)
    if xlog:
        ax.set_xscale("log")
    ax.grid(True, which="both", alpha=0.3)
    if title:
        ax.set_title(title)
    return fig, ax


def plot_bode(axes, f_hz: ArrayLike, response: ArrayLike, unwrap: bool = True,
              phase: bool = True, **style) -> None:
    """Add one complex response to Bode axes (Hz axis, dB, deg)."""
    ax_m, ax_p = axes
    h = np.asarray(response)
    ax_m.plot(f_hz, mag_to_db(h), **style)
    if phase:
        ph = np.unwrap(np.angle(h)) if unwrap else np.angle(h)
        style = {k: v for k, v in style.items() if k != "label"}
        ax_p.plot(f_hz, rad_to_deg(ph), **style)


def plot_measured(axes, f_hz: ArrayLike, response: ArrayLike, flagged: ArrayLike | None = None,
                  phase: bool = True, marker: str = "o", **style) -> None:
    """Add measured points of one complex response to Bode axes (markers, no line).

    Points where ``flagged`` is True (e.g. more than two resets per period) are
    drawn as crosses, the others as open ``marker`` symbols; ``axes`` is
    ``(ax_mag, ax_phase)`` (``ax_phase`` unused when ``phase`` is False). The
    phase is unwrapped.
    """
    ax_m, ax_p = axes
    f, h = np.asarray(f_hz), np.asarray(response)
    bad = np.zeros(f.shape, bool) if flagged is None else np.asarray(flagged, bool)
    colour = style.get("color")
    values = [(ax_m, mag_to_db(h))]
    if phase:
        values.append((ax_p, rad_to_deg(np.unwrap(np.angle(h)))))
    for ax, v in values:
        ax.plot(f[~bad], v[~bad], marker, linestyle="none", ms=2.5, mfc="none", color=colour)
        ax.plot(f[bad], v[bad], "x", ms=4, color=colour)


def shade_band(ax, f_lo_hz: float, f_hi_hz: float, **kw) -> None:
    """Shade a frequency band (the paper's light-blue regions)."""
    ax.axvspan(f_lo_hz, f_hi_hz, color=kw.pop("color", COLORS["lightblue"]), zorder=0, **kw)


def save_figure(fig, out_dir: str | Path, stem: str, name: str,
                formats: Sequence[str] = ("png",)) -> list[Path]:
    """Save ``fig`` as ``<out_dir>/figures/<stem>_<name>.<fmt>`` and close it."""
    folder = Path(out_dir) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    fig.tight_layout()
    for fmt in formats:
        p = folder / f"{stem}_{name}.{fmt}"
        fig.savefig(p, dpi=150)
        paths.append(p)
    plt.close(fig)
    return paths
