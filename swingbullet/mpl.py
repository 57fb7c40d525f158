"""matplotlib for writing image files: the one place the Agg backend is chosen (no display needed).

Plot code calls :func:`pyplot` instead of importing ``matplotlib.pyplot`` itself.
"""

from __future__ import annotations

from typing import Any


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the Agg backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
