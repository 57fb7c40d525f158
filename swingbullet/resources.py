"""Files shipped with the package: the evolution configs and the default-parameter URDFs.

The sources live at the top of the repository (``neat_configs/``, ``urdf/``); ``swingbullet/data/``
holds links to them, and a built wheel carries copies, so an installed package finds them through
:mod:`importlib.resources` wherever it is run from.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def data_dir(name: str) -> Path:
    """The shipped directory ``name`` (``"neat_configs"`` or ``"urdf"``) as a file-system path."""
    return Path(str(resources.files("swingbullet") / "data" / name))


__all__ = ["data_dir"]
