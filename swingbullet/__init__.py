"""swingbullet: PyBullet simulation and neuroevolution of playground-swing pumping."""

__version__ = "0.1.0"
