"""Checks that a figure shows what it claims: data drawn inside every panel.

A PNG's byte spread or a Figure's list of axes passes for a blank figure. These helpers
render instead:

- :func:`assert_drawn` renders the figure (Agg, RGBA), hides its data artists (lines,
  collections, patches, images), renders again, and requires that in every Axes the data
  change at least `min_pixels` pixels inside that Axes' box, and that each Axes holds
  at least one data artist with something finite to draw. A figure whose curves are
  empty, NaN, or off the view limits fails; so does a blank image.
- :func:`ink_fraction` is the share of pixels of a PNG (a browser's screenshot) that
  differ from its background colour, for checks on rendered pages.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import Collection
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

__all__ = ["assert_drawn", "data_artists", "ink_fraction", "render"]


def render(fig: Figure) -> np.ndarray:
    """The figure as an (height, width, 4) uint8 RGBA array."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).copy()


def data_artists(ax: Axes) -> list[Artist]:
    """What an Axes draws from data: lines, collections (contours, scatter, meshes),
    patches (bars, spans) and images; not its background, grid, ticks or legend."""
    return [*ax.lines, *ax.collections, *ax.patches, *ax.images]


def _has_finite_data(artist: Artist) -> bool:
    if isinstance(artist, Line2D):
        x, y = (np.asarray(v, dtype=float) for v in artist.get_data())
        return bool(np.isfinite(x).any() and np.isfinite(y).any())
    if isinstance(artist, AxesImage):
        return bool(np.isfinite(np.asarray(artist.get_array(), dtype=float)).any())
    if isinstance(artist, Collection):
        array = artist.get_array()
        if array is not None and np.asarray(array).size:
            return bool(np.isfinite(np.ma.filled(np.ma.asarray(array, dtype=float), np.nan)).any())
        offsets = np.asarray(artist.get_offsets(), dtype=float)
        paths = artist.get_paths()
        return bool(len(paths) and any(len(p.vertices) for p in paths)) or bool(
            offsets.size and np.isfinite(offsets).any()
        )
    if isinstance(artist, Rectangle):
        return artist.get_width() != 0 and artist.get_height() != 0
    if isinstance(artist, Patch):
        return len(artist.get_path().vertices) > 0
    return True


def _boxes(fig: Figure, image: np.ndarray) -> Iterator[tuple[Axes, tuple[slice, slice]]]:
    height = image.shape[0]
    for ax in fig.axes:
        box = ax.get_window_extent()
        rows = slice(max(int(height - box.y1) + 2, 0), max(int(height - box.y0) - 2, 0))
        cols = slice(max(int(box.x0) + 2, 0), max(int(box.x1) - 2, 0))
        yield ax, (rows, cols)


def assert_drawn(fig: Figure, *, min_pixels: int = 100) -> None:
    """Fail unless every Axes of `fig` has data artists that change at least
    `min_pixels` pixels inside it (see the module docs)."""
    assert isinstance(fig, Figure), f"not a matplotlib Figure: {fig!r}"
    assert fig.axes, "the figure has no Axes"
    for k, ax in enumerate(fig.axes):
        artists = data_artists(ax)
        assert artists, f"axes {k} ({ax.get_title()!r}) has no data artists"
        assert any(_has_finite_data(a) for a in artists), (
            f"axes {k} ({ax.get_title()!r}): its artists have no finite data"
        )
    with_data = render(fig)
    hidden = [a for ax in fig.axes for a in data_artists(ax) if a.get_visible()]
    for a in hidden:
        a.set_visible(False)
    try:
        without = render(fig)
    finally:
        for a in hidden:
            a.set_visible(True)
    for k, (ax, (rows, cols)) in enumerate(_boxes(fig, with_data)):
        changed = np.any(with_data[rows, cols] != without[rows, cols], axis=-1)
        assert changed.sum() >= min_pixels, (
            f"axes {k} ({ax.get_title()!r}): its data change {int(changed.sum())} pixels "
            f"inside it (< {min_pixels}): blank, or drawn outside the view"
        )


def ink_fraction(
    png: str | Path | np.ndarray, background: tuple[int, int, int] | None = None
) -> float:
    """The share of pixels of a PNG (a path, or an RGB(A) array) that differ from the
    background colour (default: the most common colour of the image)."""
    from matplotlib.image import imread

    image = imread(str(png)) if not isinstance(png, np.ndarray) else png
    rgb = np.asarray(image)[..., :3]
    if rgb.dtype != np.uint8:
        rgb = np.round(np.clip(rgb, 0.0, 1.0) * 255).astype(np.uint8)
    flat = rgb.reshape(-1, 3).astype(np.uint32)
    packed = flat[:, 0] << 16 | flat[:, 1] << 8 | flat[:, 2]
    if background is None:
        colours, counts = np.unique(packed, return_counts=True)
        bg = colours[np.argmax(counts)]
    else:
        r, g, b = background
        bg = np.uint32(r << 16 | g << 8 | b)
    return float((packed != bg).mean())
