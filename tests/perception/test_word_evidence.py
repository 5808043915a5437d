"""Where on a view Local-HDP's answer comes from (:mod:`perception.word_evidence`):
the predictive word distributions of real trained models, and the evidence of
real scans' keypoints."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.special import logsumexp

from perception.agent import PerceptionAgent
from perception.bow import build_dictionary
from perception.features import DescriptorConfig, keypoint_spin_images, read_view
from perception.render import render_segmentations, word_leaning
from perception.word_evidence import NEUTRAL, WordEvidence, word_log_probs

GOOD = Path(__file__).resolve().parents[2] / "data" / "pointclouds" / "good"
TAUGHT = ("bowl", "plate", "vase")


@pytest.fixture(scope="module")
def agent() -> PerceptionAgent:
    views = {name: read_view(GOOD / f"{name}.pcd") for name in TAUGHT}
    config = DescriptorConfig()
    spins = [keypoint_spin_images(v.points, config, v.normals)[1] for v in views.values()]
    agent = PerceptionAgent.new(build_dictionary(spins, 30, 0))
    for name, view in views.items():
        agent.teach(view.points, name, view.normals)
    return agent


def test_each_models_word_distribution_sums_to_one(agent: PerceptionAgent) -> None:
    for model in agent.learner.models.values():
        lp = word_log_probs(model)
        assert lp.shape == (agent.dictionary.size,) and np.isfinite(lp).all()
        assert logsumexp(lp) == pytest.approx(0.0, abs=1e-9)


def test_explained_gives_the_answer_and_one_evidence_per_keypoint(
    agent: PerceptionAgent, tmp_path: Path
) -> None:
    view = read_view(GOOD / "bowl.pcd")
    answer, evidence = agent.explained(view.points, view.normals)
    assert answer == agent.answer(view.points, view.normals)
    assert evidence is not None and evidence.best == answer.label == "bowl"
    assert evidence.second == list(answer.scores)[1]
    n = int(agent.features(view.points, view.normals).bow.sum())
    assert evidence.keypoints.shape == (n, 3) and evidence.evidence.shape == (n,)
    # every keypoint is a point of the view
    assert (np.isin(evidence.keypoints, view.points).all(axis=1)).all()
    for_bowl, for_second = evidence.counts()
    assert for_bowl > for_second and evidence.per_keypoint > 0  # the taught scan itself
    drawn = render_segmentations([word_leaning(evidence, "bowl.pcd")], tmp_path / "e.png")
    assert drawn.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_one_category_has_no_runner_up_to_weigh_against(agent: PerceptionAgent) -> None:
    alone = PerceptionAgent.new(agent.dictionary)
    view = read_view(GOOD / "bowl.pcd")
    alone.teach(view.points, "bowl", view.normals)
    answer, evidence = alone.explained(view.points, view.normals)
    assert answer.label == "bowl" and evidence is None


@given(st.lists(st.floats(-3, 3), min_size=1, max_size=40))
def test_leaning_counts_and_text_follow_the_evidence(values: list[float]) -> None:
    e = np.array(values)
    ev = WordEvidence("mug", "cup", np.zeros((len(e), 3)), e)
    leaning = ev.leaning()
    assert ev.counts() == (leaning.count("like a mug"), leaning.count("like a cup"))
    neutral = [lean == "either" for lean in leaning]
    assert neutral == [abs(x) <= NEUTRAL for x in e]
    text = ev.text()
    assert text.startswith(f"of its {len(e)} keypoints, {ev.counts()[0]} have")
    assert ("yet mug wins on the view as a whole" in text) == (e.mean() < 0)
    assert ev.to_dict()["nats_per_keypoint"] == pytest.approx(e.mean())
