"""Fig. 6.9-style pictures: one colour per predicted part, wrong points red."""

from __future__ import annotations

import matplotlib.image as mpimg
import numpy as np

from perception.render import Drawn, render_segmentations
from perception.synthetic import generate_dataset


def _red_pixels(path) -> int:
    img = mpimg.imread(path)[..., :3]
    return int(np.sum((img[..., 0] > 0.8) & (img[..., 1] < 0.2) & (img[..., 2] < 0.2)))


def test_wrong_points_are_drawn_red_and_only_then(tmp_path):
    view = generate_dataset(["mug"], per_category=1, views=1, seed=0)[0]
    truth = [view.part_names[i] for i in view.parts]
    right = render_segmentations([Drawn(view.points, truth, truth, "right")], tmp_path / "a.png")
    wrong_labels = ["handle"] * len(truth)  # every body point is wrong
    wrong = render_segmentations(
        [Drawn(view.points, wrong_labels, truth, "wrong"), Drawn(view.points, truth)],
        tmp_path / "b.png",
    )
    assert _red_pixels(right) == 0
    assert _red_pixels(wrong) > 100
