import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from perception.agent import Answer, PerceptionAgent
from perception.bow import build_dictionary
from perception.features import Features, view_spin_images
from perception.local_hdp import LocalHDP
from perception.synthetic import generate_dataset

CATS = ["mug", "bottle", "plate", "hammer"]


@pytest.fixture(scope="module")
def views():
    return generate_dataset(CATS, per_category=4, views=2, seed=11)


@pytest.fixture(scope="module")
def spins(views):
    return [view_spin_images(v.points) for v in views]


@pytest.fixture(scope="module")
def dictionary(spins):
    return build_dictionary(spins, 40, seed=0)


@pytest.fixture(scope="module")
def feats(spins, dictionary):
    return [Features(dictionary.encode(s), np.zeros(0)) for s in spins]


def taught(views, feats, instances: int) -> LocalHDP:
    """A learner taught the views of each category's first ``instances`` instances."""
    learner = LocalHDP(feats[0].bow.size)
    for v, f in zip(views, feats, strict=True):
        if v.instance < instances:
            learner.teach(f, v.category)
    return learner


def test_local_hdp_recognises_held_out_instances(views, feats):
    learner = taught(views, feats, 3)
    test = [(v, f) for v, f in zip(views, feats, strict=True) if v.instance == 3]
    acc = np.mean([learner.ask(f)[0] == v.category for v, f in test])
    assert acc >= 0.75
    assert set(learner.categories) == set(CATS)
    assert all(1 <= n <= learner.config.K for n in learner.n_topics().values())


def test_agent_open_ended_persist_and_kb(tmp_path, views, dictionary):
    from kb.store import KnowledgeBase

    agent = PerceptionAgent.new(dictionary)
    assert agent.ask(views[0].points) == (None, {})
    for v in views[:4]:  # mug instances 0–1
        agent.teach(v.points, v.category)
    assert agent.ask(views[5].points)[0] == "mug"  # only category known
    for v in views[8:12]:  # a new category at any time
        agent.teach(v.points, v.category)
    agent.correct(views[6].points, "mug")
    before = agent.ask(views[14].points)
    kb = KnowledgeBase(f"sqlite:///{tmp_path / 'kb.db'}")
    agent.save(tmp_path / "models", kb=kb)
    restored = PerceptionAgent.load(tmp_path / "models")
    after = restored.ask(views[14].points)
    assert before[0] == after[0]
    assert before[1] == pytest.approx(after[1], abs=0, rel=0)
    facts = {(f["subject"], f["predicate"]) for f in kb.facts()}
    assert ("category:mug", "local_hdp_model") in facts
    assert ("category:bottle", "taught_views") in facts
    conf = restored.record(kb, "object:1", restored.answer(views[14].points))
    assert 0 < conf <= 1 and any(f["subject"] == "object:1" for f in kb.facts())
    kb.close()


@given(st.lists(st.floats(-50, 0), min_size=1, max_size=6))
def test_answer_ranks_and_normalises_the_bounds(bounds):
    scores = {f"c{i}": b for i, b in enumerate(bounds)}
    answer = Answer(dict(sorted(scores.items(), key=lambda kv: -kv[1])))
    assert scores[answer.label] == max(bounds)
    assert sum(answer.confidences.values()) == pytest.approx(1.0)
    assert max(answer.confidences, key=answer.confidences.get) == answer.label
    if len(bounds) == 1:
        assert answer.margin is None and "only category taught" in answer.text("x", {"c0": 2})
    else:
        assert answer.margin == pytest.approx(sorted(bounds)[-1] - sorted(bounds)[-2])


def test_a_failed_save_leaves_the_saved_agent_and_no_staging(
    tmp_path, views, dictionary, monkeypatch
):
    agent = PerceptionAgent.new(dictionary)
    agent.teach(views[0].points, "mug")
    agent.save(tmp_path / "model")
    agent.teach(views[8].points, "bottle")

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("perception.agent.np.save", full_disk)
    with pytest.raises(OSError, match="No space left"):
        agent.save(tmp_path / "model")
    assert PerceptionAgent.load(tmp_path / "model").learner.views == {"mug": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["model"]


def test_forgetting_a_category_leaves_every_other_bound_exactly(views, feats):
    learner = taught(views, feats, 2)
    before = [learner.scores(f) for f in feats]
    assert learner.forget("plate") == 4
    assert learner.categories == ["mug", "bottle", "hammer"] and "plate" not in learner.views
    for f, was in zip(feats, before, strict=True):
        assert learner.scores(f) == {c: s for c, s in was.items() if c != "plate"}
    with pytest.raises(KeyError, match=r"'plate' taught \(known: mug, bottle, hammer\)"):
        learner.forget("plate")
