"""swingbullet: PyBullet simulation and neuroevolution of playground-swing pumping."""

__version__ = "0.1.0"

from .api import Run, evolve, load_run, replay, simulate  # noqa: E402  (the Python API)
from .recording import Recording  # noqa: E402

__all__ = ["Recording", "Run", "evolve", "load_run", "replay", "simulate", "__version__"]
