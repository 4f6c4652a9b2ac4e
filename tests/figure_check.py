"""What a test can check of a figure written to disk: a real image with something drawn on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def assert_drawn_png(path: Path, min_pixels: int = 200_000) -> None:
    """``path`` is a PNG of at least ``min_pixels`` pixels on which more than the background is
    drawn: several colours, and at least 1 % of the pixels not the most common (background) one."""
    import matplotlib.image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    image = matplotlib.image.imread(path)[..., :3]
    pixels = image.reshape(-1, 3)
    assert pixels.shape[0] >= min_pixels, image.shape
    colours, counts = np.unique(np.round(pixels * 255).astype(np.uint8), axis=0, return_counts=True)
    assert len(colours) > 10 and counts.max() < 0.99 * pixels.shape[0], (len(colours), counts.max() / pixels.shape[0])
