"""The Local-HDP model and the KB in step: ``kb undo`` of a teach or forget takes the
model directory along; a model's fact is not retracted on its own."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from kb.errors import IntegrityError
from perception.agent import MODEL_FACTS, PerceptionAgent
from perception.model_sync import (
    SEGMENTER,
    facts_of_model,
    forgotten,
    model_changes,
    retract_fact,
    undo,
)
from perception.parts import PartSegmenter
from perception.recognise import Recogniser
from perception.synthetic import generate_dataset
from ui.cli import app


@pytest.fixture(scope="module")
def views():
    return generate_dataset(["mug", "bottle", "plate"], per_category=2, views=2, seed=11)


def of(views, category):
    return [(v.points, None) for v in views if v.category == category]


def teach(where, views, category, kb, dictionary, n=None):
    chosen = of(views, category)[:n]
    PerceptionAgent.teach_saved(where, category, chosen, kb, lambda: dictionary)
    return kb.transactions()[-1].txid


def facts_of(kb, where: Path) -> dict[str, dict]:
    """The live model facts of ``where``'s categories: label → {predicate: fact}; a
    category's facts are those written with its blob fact, in one transaction."""
    live = [f for f in kb.facts(retracted=True) if f["retracted_tx"] is None]
    blobs = {(f["subject"], f["created_tx"]) for f in live if f["predicate"] == MODEL_FACTS[0]
             and Path(f["object"]).parent == where.resolve()}  # fmt: skip
    rows: dict[str, dict] = {}
    for f in live:
        if (f["subject"], f["created_tx"]) in blobs and f["predicate"] in MODEL_FACTS:
            rows.setdefault(f["subject"].removeprefix("category:"), {})[f["predicate"]] = f
    return rows


def agrees(kb, where: Path) -> dict[str, int]:
    """Check that the KB's facts describe the saved model; returns label → views."""
    learner = PerceptionAgent.load(where).learner
    rows = facts_of(kb, where)
    assert set(rows) == set(learner.views)
    for label, row in rows.items():
        assert (Path(row["local_hdp_model"]["object"])).is_file()
        assert row["taught_views"]["object"] == str(learner.views[label])
    return dict(learner.views)


def test_undoing_a_forget_brings_the_category_back_as_it_answered(tmp_path, views, kb, dictionary):
    where = tmp_path / "model"
    for category in ("mug", "bottle", "plate"):
        teach(where, views, category, kb, dictionary)
    probe = views[-1].points
    before = PerceptionAgent.load(where).answer(probe).scores
    mug_facts = facts_of(kb, where)["mug"]
    PerceptionAgent.forget_saved(where, "bottle", kb, "dr-typo")
    forgot = kb.transactions()[-1].txid
    assert agrees(kb, where) == {"mug": 4, "plate": 4}
    # blobs are named after their state: forgetting bottle leaves mug's facts alone
    assert facts_of(kb, where)["mug"] == mug_facts

    assert forgotten(kb, where) == {"bottle": forgot}

    redo = undo(kb, forgot, actor="alice", note="bottle was right")
    assert agrees(kb, where) == {"mug": 4, "plate": 4, "bottle": 4}
    assert forgotten(kb, where) == {}
    assert PerceptionAgent.load(where).answer(probe).scores == before
    assert kb.transactions()[-1].actor == "alice"

    undo(kb, redo)  # the undo is itself undoable: bottle is forgotten again
    assert agrees(kb, where) == {"mug": 4, "plate": 4}


def test_undoing_a_teach_takes_the_category_back_to_its_views(tmp_path, views, kb, dictionary):
    where = tmp_path / "model"
    teach(where, views, "mug", kb, dictionary, n=2)
    first = teach(where, views, "plate", kb, dictionary)
    probe = views[0].points
    before = PerceptionAgent.load(where).answer(probe).scores
    more = teach(where, views, "mug", kb, dictionary, n=1)
    assert agrees(kb, where) == {"mug": 3, "plate": 4}
    assert PerceptionAgent.load(where).answer(probe).scores != before

    undo(kb, more)
    assert agrees(kb, where) == {"mug": 2, "plate": 4}
    assert PerceptionAgent.load(where).answer(probe).scores == before
    count = len(kb.transactions())
    undone = undo(kb, first)  # plate's first teach: the category goes
    assert agrees(kb, where) == {"mug": 2}
    # the model follows without a transaction of its own (none records plate again)
    assert len(kb.transactions()) == count + 1
    assert model_changes(kb, where)[0]["tx"] == undone


def test_an_undo_whose_model_is_gone_is_refused_and_changes_nothing(
    tmp_path, views, kb, dictionary
):
    where = tmp_path / "model"
    teach(where, views, "mug", kb, dictionary)
    teach(where, views, "plate", kb, dictionary)
    PerceptionAgent.forget_saved(where, "mug", kb)
    forgot = kb.transactions()[-1].txid
    blob = Path(kb.facts(predicate=MODEL_FACTS[0], retracted=True)[0]["object"])
    assert blob.is_file()  # kept while the KB names it
    blob.unlink()
    count, files = len(kb.transactions()), sorted(p.name for p in where.iterdir())
    with pytest.raises(IntegrityError, match=f"brings back category:mug of .*{blob.name}"):
        undo(kb, forgot)
    assert len(kb.transactions()) == count and sorted(p.name for p in where.iterdir()) == files
    assert agrees(kb, where) == {"plate": 4}


def test_a_save_keeps_the_blobs_the_kb_names_only(tmp_path, views, kb, dictionary):
    where, bare = tmp_path / "model", tmp_path / "bare"
    teach(where, views, "mug", kb, dictionary, n=1)
    teach(where, views, "mug", kb, dictionary, n=1)
    named = {Path(f["object"]).name for f in kb.facts(predicate=MODEL_FACTS[0], retracted=True)}
    blobs = {p.name for p in where.glob("category_*.npz")}
    assert len(named) == 2 and blobs == named
    agent = PerceptionAgent.load(where)
    agent.save(bare)
    agent.teach(views[0].points, "mug")
    agent.save(bare)  # no KB names the earlier state, so it is not kept
    assert len(list(bare.glob("category_*.npz"))) == 1


def test_an_undo_that_touches_no_model_leaves_it_alone(tmp_path, views, kb, dictionary):
    where = tmp_path / "model"
    teach(where, views, "mug", kb, dictionary)
    files = {p.name: p.stat().st_mtime_ns for p in where.iterdir()}
    txid = kb.add_fact("object:1", "like_category", "mug")
    undo(kb, txid)
    assert not kb.facts(subject="object:1")
    assert {p.name: p.stat().st_mtime_ns for p in where.iterdir()} == files


def test_a_models_fact_is_not_retracted_on_its_own(tmp_path, views, kb, dictionary):
    where = tmp_path / "model"
    taught = teach(where, views, "mug", kb, dictionary)
    count = len(kb.transactions())
    for fact in facts_of(kb, where)["mug"].values():
        with pytest.raises(IntegrityError, match=f"`seewhy kb undo {taught}`"):
            retract_fact(kb, fact["id"], actor="alice")
    assert len(kb.transactions()) == count and agrees(kb, where) == {"mug": 4}
    kb.add_fact("object:1", "like_category", "mug")
    (answer,) = kb.facts(subject="object:1")
    retract_fact(kb, answer["id"], actor="alice")  # a perception answer is retracted
    assert not kb.facts(subject="object:1") and kb.transactions()[-1].actor == "alice"


def test_undoing_the_first_teach_with_a_kb_keeps_what_was_saved_without_it(
    tmp_path, views, kb, dictionary
):
    """A model saved without this KB is recorded as it was before the teach, so the
    undo of the teach takes it back there, not to no category."""
    where = tmp_path / "model"
    agent = PerceptionAgent.new(dictionary)
    for category, n in (("mug", 2), ("plate", None)):
        for points, normals in of(views, category)[:n]:
            agent.teach(points, category, normals)
    agent.save(where)
    before = dict(agent.learner.views)
    taught = teach(where, views, "mug", kb, dictionary, n=1)
    rows = model_changes(kb, where)
    assert [(r["tx"], r["change"]) for r in rows] == [
        (taught, "updated mug"),
        (taught - 1, f"updated {', '.join(before)}"),
    ]
    assert rows[1]["note"].startswith("perception model recorded as it was saved before")
    undo(kb, taught, actor="alice")
    assert agrees(kb, where) == before
    assert model_changes(kb, where)[0]["change"] == f"undid {taught}: updated mug"


def test_model_save_bench_writes_its_table(tmp_path):
    """``bench/model_save.py`` end to end on a KB of 300 facts."""
    bench = Path(__file__).resolve().parents[2] / "bench" / "model_save.py"
    out = tmp_path / "s.json"
    args = [sys.executable, str(bench), "--sizes", "300", "--json", str(out)]
    run = subprocess.run(args, check=True, capture_output=True, text=True)
    assert "a KB of n perception facts" in run.stdout and " 300 │" in run.stdout
    (row,) = json.loads(out.read_text()).values()
    assert set(row) == {"save_ms", "by_predicate_ms", "all_facts_ms"}
    assert all(value > 0 for value in row.values())


def test_a_model_left_with_no_category_is_refused_by_ask_and_taught_again(
    tmp_path, views, kb, dictionary
):
    where = tmp_path / "model"
    first = teach(where, views, "mug", kb, dictionary)
    undo(kb, first)
    assert agrees(kb, where) == {}
    cloud = tmp_path / "mug.xyz"
    np.savetxt(cloud, views[0].points)
    count = len(kb.facts())
    args = ["perceive", "ask", str(cloud), "--model", str(where), "--kb", kb.url]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 2, res.output
    assert "knows no category" in " ".join(res.output.replace("│", " ").split())
    assert len(kb.facts()) == count  # nothing recorded
    teach(where, views, "mug", kb, dictionary)
    assert agrees(kb, where) == {"mug": 4}


def test_a_segmenter_whose_every_teach_was_undone_is_taught_afresh(tmp_path, kb):
    where = tmp_path / "see-model"
    mugs = generate_dataset(["mug"], per_category=2, views=1, seed=3)
    labelled = [(v.points, [v.part_names[i] for i in v.parts], None) for v in mugs]
    taught = Recogniser.teach_saved(where, kb, "mug", labelled)
    scores = taught.see(mugs[0].points).scores
    undo(kb, kb.transactions()[-1].txid)
    assert PartSegmenter.saved_labels(where) == {}
    Recogniser.teach_saved(where, kb, "mug", labelled)  # not "the KB has no see:aabl"
    again = Recogniser.load(where, kb)
    assert list(again.known()) == ["mug"] and again.see(mugs[0].points).scores == scores


def test_an_undo_that_a_later_teach_superseded_is_refused_naming_it(
    tmp_path, views, kb, dictionary
):
    """Teach mug three times, undo the second: the third changed mug since, so it
    is named to be undone first; in that order both undos go through."""
    where = tmp_path / "model"
    teaches = [teach(where, views, "mug", kb, dictionary, n=1) for _ in range(3)]
    count = len(kb.transactions())
    with pytest.raises(IntegrityError, match=f"transaction {teaches[2]} changed category:mug"):
        undo(kb, teaches[1])
    assert len(kb.transactions()) == count and agrees(kb, where) == {"mug": 3}
    undo(kb, teaches[2])
    undo(kb, teaches[1])  # undo, undo: the copy of the second teach's facts goes with it
    assert agrees(kb, where) == {"mug": 1}
    live = [(f["subject"], f["predicate"]) for f in kb.facts()]
    assert sorted(live) == [("category:mug", p) for p in sorted(MODEL_FACTS)]
    with pytest.raises(IntegrityError, match=f"transaction {teaches[1]} is undone already"):
        undo(kb, teaches[1])


def test_undoing_a_forget_after_the_category_was_taught_again_is_refused(
    tmp_path, views, kb, dictionary
):
    where = tmp_path / "model"
    teach(where, views, "mug", kb, dictionary)
    teach(where, views, "plate", kb, dictionary, n=1)
    PerceptionAgent.forget_saved(where, "plate", kb)
    forgot = kb.transactions()[-1].txid
    again = teach(where, views, "plate", kb, dictionary, n=2)
    with pytest.raises(IntegrityError, match=f"undo {again} first"):
        undo(kb, forgot)  # two plates, the forgotten one and the new one, cannot both be
    assert agrees(kb, where) == {"mug": 4, "plate": 2}


def test_two_models_of_one_kb_keep_their_own_facts_of_a_shared_category(
    tmp_path, views, kb, dictionary
):
    first, second = tmp_path / "first", tmp_path / "second"
    taught_first = teach(first, views, "mug", kb, dictionary)
    teach(first, views, "plate", kb, dictionary)
    mug_first = facts_of(kb, first)["mug"]
    taught_second = teach(second, views, "mug", kb, dictionary, n=2)

    assert facts_of(kb, first)["mug"] == mug_first  # the second model left them alone
    res = CliRunner().invoke(app, ["kb", "facts", "--kb", kb.url, "--model", str(second), "--json"])
    assert [(f["subject"], f["predicate"]) for f in json.loads(res.stdout)] == [
        ("category:mug", "local_hdp_model"),
        ("category:mug", "taught_views"),
    ]
    assert facts_of_model(kb, second) == json.loads(res.stdout)
    assert [f["id"] for f in facts_of_model(kb, first)] == sorted(
        f["id"] for row in facts_of(kb, first).values() for f in row.values()
    )
    assert agrees(kb, first) == {"mug": 4, "plate": 4}
    assert agrees(kb, second) == {"mug": 2}
    assert [row["tx"] for row in model_changes(kb, first)] == [taught_first + 1, taught_first]
    assert forgotten(kb, first) == {}

    undo(kb, taught_second)  # drops the second model's mug only
    assert agrees(kb, first) == {"mug": 4, "plate": 4}
    assert agrees(kb, second) == {}
    teach(second, views, "mug", kb, dictionary, n=1)
    undo(kb, taught_first)  # not refused: the second model's teach changed its own mug
    assert agrees(kb, first) == {"plate": 4}
    assert agrees(kb, second) == {"mug": 1}


def test_a_moved_model_takes_its_facts_along_and_its_old_undos_are_refused(
    tmp_path, views, kb, dictionary
):
    where, moved = tmp_path / "model", tmp_path / "moved"
    first = teach(where, views, "mug", kb, dictionary, n=2)
    teach(where, views, "plate", kb, dictionary)
    where.rename(moved)
    taught = teach(moved, views, "mug", kb, dictionary, n=3)  # one more view than before

    assert facts_of(kb, where) == {}  # no fact names the old place any more
    assert agrees(kb, moved) == {"mug": 5, "plate": 4}
    record = kb.transactions()[-2]
    assert record.note == f"perception model moved here from {where.resolve()}"
    with pytest.raises(
        IntegrityError,
        match=f"transaction {first} changed the model in .*model, which holds none now",
    ):
        undo(kb, first)
    with pytest.raises(IntegrityError, match="which holds none now"):
        undo(kb, record.txid)  # would take the facts back to where the model is not
    undo(kb, taught)  # the undo of a teach in the new place takes the model along
    assert agrees(kb, moved) == {"mug": 2, "plate": 4}


def test_a_removed_models_facts_can_be_retracted_but_its_teach_not_undone(
    tmp_path, views, kb, dictionary
):
    where = tmp_path / "model"
    taught = teach(where, views, "mug", kb, dictionary)
    blob = facts_of(kb, where)["mug"]["local_hdp_model"]
    with pytest.raises(IntegrityError, match="describes a saved model"):
        retract_fact(kb, blob["id"])
    shutil.rmtree(where)
    with pytest.raises(IntegrityError, match="which holds none now"):
        undo(kb, taught)
    retract_fact(kb, blob["id"], actor="tidy")
    assert [f["predicate"] for f in kb.facts()] == ["taught_views"]


def test_a_moved_segmenter_takes_its_part_facts_along_when_it_is_taught_there(tmp_path, kb):
    where, moved = tmp_path / "see-model", tmp_path / "moved"
    objects = generate_dataset(["mug", "bowl"], per_category=2, views=1, seed=3)

    def labelled(category, n):
        return [(v.points, [v.part_names[i] for i in v.parts], None)
                for v in objects if v.category == category][:n]  # fmt: skip

    Recogniser.teach_saved(where, kb, "mug", labelled("mug", 1))
    Recogniser.teach_saved(where, kb, "bowl", labelled("bowl", 2))
    where.rename(moved)
    Recogniser.teach_saved(moved, kb, "mug", labelled("mug", 2))  # new blobs of the mug's parts
    folders = {Path(f["object"]).parent for f in kb.facts(predicate="part_model")}
    assert folders == {moved.resolve()}  # the bowl's came along, the mug's old ones went
    assert {f["subject"] for f in kb.facts(predicate="part_model")} == set(
        SEGMENTER.pieces(moved.resolve())
    )
