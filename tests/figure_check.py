"""What a test can check of a figure written to disk: a real image with something drawn on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def assert_drawn_png(path: Path, min_pixels: int = 200_000) -> None:
    """``path`` is a PNG of at least ``min_pixels`` pixels on which more than the background is
    drawn: several colours, and at least 1 % of the pixels not the most common (background) one."""
    import matplotlib.image

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    image = matplotlib.image.imread(path)
    assert image.shape[0] * image.shape[1] >= min_pixels, image.shape
    rgb = (image[::2, ::2, :3].reshape(-1, 3) * 255).astype(np.int64)  # every fourth pixel is enough to tell
    colours, counts = np.unique((rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2], return_counts=True)
    assert len(colours) > 10 and counts.max() < 0.99 * rgb.shape[0], (len(colours), counts.max() / rgb.shape[0])
