"""Pictures of segmented objects in the style of thesis Fig. 6.9.

Each object is drawn in its PCA reference frame (:func:`perception.reference_frame.to_frame`)
as a 3D scatter, one colour per predicted part; when the true part of every point
is known, the wrongly segmented points are drawn in red.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from learners.plots import pyplot
from perception.reference_frame import to_frame

PALETTE = ("tab:blue", "tab:green", "tab:orange", "tab:purple", "tab:cyan", "tab:olive")


@dataclass(frozen=True)
class Drawn:
    """One object to draw: its points, the predicted part of each point, and
    optionally the true part of each point, a title and fixed colours."""

    points: np.ndarray
    predicted: Sequence[str]
    truth: Sequence[str] | None = None
    title: str = ""
    colours: Mapping[str, str] | None = None
    """A fixed colour per label (and legend order); else the palette, in order of
    appearance."""


def recognised(points: np.ndarray, seen, name: str) -> Drawn:
    """A :class:`perception.recognise.Seen` as a drawing: each point labelled
    ``<part> like a <category>``, titled ``<name>: <category>``."""
    parts = [f"{part} like a {category}" for category, part in seen.segmentation.point_parts()]
    return Drawn(points, parts, None, f"{name}: {seen.category or 'unknown'}")


def word_leaning(evidence, name: str) -> Drawn:
    """A :class:`perception.word_evidence.WordEvidence` as a drawing: the view's
    keypoints coloured by the category their visual word leans to, titled with the
    answer."""
    colours = dict(zip(evidence.names, ("tab:blue", "tab:orange", "silver"), strict=True))
    title = f"{name}: {evidence.best}"
    return Drawn(evidence.keypoints, evidence.leaning(), None, title, colours)


def render_segmentations(objects: Sequence[Drawn], path: str | Path, columns: int = 5) -> Path:
    """Draw ``objects`` side by side into the PNG ``path`` and return it."""
    cols = max(1, min(columns, len(objects)))
    rows = -(-len(objects) // cols)
    plt = pyplot()
    fig = plt.figure(figsize=(3.2 * cols, 3.4 * rows))
    for k, obj in enumerate(objects):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        local = to_frame(obj.points)
        predicted = np.asarray(obj.predicted, dtype=object)
        wrong = (
            np.zeros(len(predicted), bool)
            if obj.truth is None
            else predicted != np.asarray(obj.truth, dtype=object)
        )
        names = dict.fromkeys(predicted.tolist())
        colours = obj.colours or {n: PALETTE[i % len(PALETTE)] for i, n in enumerate(names)}
        for name, colour in colours.items():
            sel = (predicted == name) & ~wrong
            if sel.any():
                ax.scatter(*local[sel].T, s=1.5, c=colour, label=name)
        if wrong.any():
            ax.scatter(*local[wrong].T, s=2.5, c="red", label="wrong")
        ax.set_title(obj.title, fontsize=9)
        ax.set_axis_off()
        ax.legend(fontsize=6, loc="lower left", markerscale=4)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
