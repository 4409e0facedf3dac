"""A text label that changes every frame, drawn as cached glyph outlines.

A matplotlib ``Text`` lays out and rasterises its glyphs with FreeType on every draw:
about 10 ms for a 35-character label at 640x640, more than everything else in a blitted
frame together. ``GlyphLabel`` converts each character to an outline path once
(``TextPath``, monospace so every advance is equal) and draws a label as one
``PathCollection`` of those paths at fixed pixel offsets, which Agg fills in well under a
millisecond. The look is the same font, unhinted.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import PathCollection
from matplotlib.font_manager import FontProperties
from matplotlib.path import Path
from matplotlib.textpath import TextPath
from matplotlib.transforms import Affine2D, IdentityTransform

__all__ = ["GlyphLabel"]


class GlyphLabel(PathCollection):
    """A one-line monospace label at pixel position ``xy`` (left, baseline) of a figure.

    Parameters
    ----------
    xy : (x, y) of the baseline start in display pixels (origin bottom left).
    fontsize : [points].
    dpi : the figure's dots per inch (points -> pixels).
    color : fill colour of the glyphs.
    """

    def __init__(self, xy: tuple[float, float], fontsize: float, dpi: float,
                 color: str = "black") -> None:
        super().__init__([], facecolors=color, edgecolors="none", linewidths=0,
                         offsets=np.zeros((0, 2)), offset_transform=IdentityTransform())
        self.set_transform(IdentityTransform())
        self._prop = FontProperties(family="monospace", size=fontsize)
        self._scale = dpi / 72.0
        self._xy = np.asarray(xy, dtype=float)
        self._glyphs: dict[str, Path] = {}
        one, eleven = (TextPath((0, 0), "0" * k, prop=self._prop).get_extents().width
                       for k in (1, 11))
        self._advance = (eleven - one) / 10 * self._scale
        self._text = ""

    def _glyph(self, ch: str) -> Path:
        if ch not in self._glyphs:
            path = TextPath((0, 0), ch, prop=self._prop)
            self._glyphs[ch] = Affine2D().scale(self._scale).transform_path(path)
        return self._glyphs[ch]

    def set_text(self, text: str) -> None:
        """Show ``text`` (spaces take an advance and draw nothing)."""
        if text == self._text:
            return
        self._text = text
        keep = [(i, ch) for i, ch in enumerate(text) if not ch.isspace()]
        self.set_paths([self._glyph(ch) for _, ch in keep])
        index = np.array([i for i, _ in keep], dtype=float)
        self.set_offsets(self._xy + np.column_stack([index * self._advance,
                                                     np.zeros_like(index)]))

    def get_text(self) -> str:
        return self._text

    @property
    def advance(self) -> float:
        """The width of one character [pixels] (monospace)."""
        return float(self._advance)
