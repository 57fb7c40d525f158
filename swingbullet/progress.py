"""Progress bars on stderr (tqdm), silent when stderr is not a terminal unless forced."""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from typing import Iterator

from tqdm import tqdm


@contextmanager
def progress_bar(total: int, desc: str, unit: str = "it") -> Iterator[tqdm]:
    """A tqdm bar; shown on a terminal, or always when SWINGBULLET_PROGRESS=1."""
    force = os.environ.get("SWINGBULLET_PROGRESS") == "1"
    bar = tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, dynamic_ncols=True,
               disable=False if force else None, mininterval=0.5)
    try:
        yield bar
    finally:
        bar.close()
