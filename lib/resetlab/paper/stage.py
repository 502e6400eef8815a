"""The calibrated P-621.1CD stage: the paper suite's plant model, shipped as package data.

The paper gives no model of its stage; :mod:`resetlab.paper.calibration`
fits a :class:`~resetlab.plant.ModalPlant` to the paper's Table VI, and the
``plant`` notebook stores it in ``resetlab/paper/data/plant_p621.json`` with
its provenance. :func:`load_stage` reads it through :mod:`importlib.resources`,
so it works from an installed wheel as from a checkout.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ..plant import ModalPlant, load_plant, plant_from_json

__all__ = ["STAGE_RESOURCE", "load_stage", "stage_source_path"]

#: The data file inside the package.
STAGE_RESOURCE = "data/plant_p621.json"


def load_stage(path: Path | str | None = None) -> ModalPlant:
    """The calibrated P-621.1CD model shipped with the package (or the plant file ``path``).

    Parameters
    ----------
    path : pathlib.Path or str, optional
        A plant file (:func:`resetlab.plant.save_plant`'s JSON) to read instead of the
        package data.

    Returns
    -------
    resetlab.plant.ModalPlant
        The stage model.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If the file is not a valid plant file.

    Examples
    --------
    >>> from resetlab.paper import load_stage
    >>> g = load_stage()
    >>> len(g.modes), g.delay > 0
    (3, True)
    """
    if path is not None:
        return load_plant(path)
    res = resources.files(__package__).joinpath(STAGE_RESOURCE)
    return plant_from_json(res.read_text(), f"package data resetlab.paper/{STAGE_RESOURCE}")


def stage_source_path(root: Path | str) -> Path:
    """Where the ``plant`` notebook writes a recalibrated model in the checkout at ``root``.

    Parameters
    ----------
    root : pathlib.Path or str
        The checkout's top folder.

    Returns
    -------
    pathlib.Path
        ``root/lib/resetlab/paper/data/plant_p621.json`` (whether or not it exists).
    """
    return Path(root) / "lib" / "resetlab" / "paper" / STAGE_RESOURCE
