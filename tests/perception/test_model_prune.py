"""Pruning a saved model's undo history: the earlier states' blobs go, the model
answers as before, and only the undos that needed them are refused."""

import json
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from kb.errors import IntegrityError, NotFoundError
from kb.store import KnowledgeBase
from perception.agent import PerceptionAgent
from perception.model_prune import prune
from perception.model_sync import undo
from perception.recognise import Recogniser
from perception.synthetic import generate_dataset
from ui.cli import app


@pytest.fixture(scope="module")
def views():
    return generate_dataset(["mug", "plate"], per_category=2, views=2, seed=12)


def teach(where, views, category, kb, dictionary, pick):
    chosen = [(v.points, None) for v in views if v.category == category][pick]
    PerceptionAgent.teach_saved(where, category, chosen, kb, lambda: dictionary)
    return kb.transactions()[-1].txid


def blobs(where: Path) -> set[str]:
    return {p.name for p in where.glob("*_*.npz")}


def taught_twice(tmp_path, views, kb, dictionary):
    """mug taught, plate taught, mug taught again: one earlier state of mug."""
    where = tmp_path / "model"
    first = teach(where, views, "mug", kb, dictionary, slice(0, 2))
    plate = teach(where, views, "plate", kb, dictionary, slice(None))
    again = teach(where, views, "mug", kb, dictionary, slice(2, None))
    return where, first, plate, again


def test_prune_drops_the_earlier_state_and_only_its_undo(tmp_path, views, kb, dictionary):
    where, first, plate, again = taught_twice(tmp_path, views, kb, dictionary)
    probe = views[-1].points
    scores = PerceptionAgent.load(where).answer(probe).scores
    count = len(kb.transactions())

    pruning = prune(kb, where)
    (gone,) = pruning.removed
    assert gone.subjects == ["category:mug"] and gone.undoes == [again]
    assert not gone.path.exists() and pruning.kept == 2 and pruning.size > 0
    assert len(blobs(where)) == 2 and len(kb.transactions()) == count  # the KB is unchanged
    assert PerceptionAgent.load(where).answer(probe).scores == scores
    with pytest.raises(IntegrityError, match=f"{gone.path.name} is gone"):
        undo(kb, again)  # it would bring the pruned state back
    assert len(kb.transactions()) == count
    undone = undo(kb, plate)  # an undo that needs no pruned blob still works
    assert list(PerceptionAgent.load(where).learner.views) == ["mug"]
    # plate's blob is now an earlier state: only undoing that undo needs it
    (plate_blob,) = prune(kb, where, dry_run=True).removed
    assert plate_blob.subjects == ["category:plate"] and plate_blob.undoes == [undone]


def test_prune_keeps_recent_history_and_a_dry_run_removes_nothing(tmp_path, views, kb, dictionary):
    where, *_, again = taught_twice(tmp_path, views, kb, dictionary)
    files = blobs(where)
    assert prune(kb, where, before=datetime.now(UTC) - timedelta(days=1)).removed == []
    assert len(prune(kb, where, dry_run=True).removed) == 1 and blobs(where) == files
    assert len(prune(kb, where, before=datetime.now(UTC) + timedelta(seconds=1)).removed) == 1


def test_prune_removes_a_blob_no_fact_names_and_refuses_other_folders(
    tmp_path, views, kb, dictionary
):
    where = tmp_path / "model"
    teach(where, views, "mug", kb, dictionary, slice(None))
    stray = where / "category_0000000000deadbeef.npz"
    np.savez(stray, views=np.array(1))
    (gone,) = prune(kb, where).removed
    assert gone.path == stray and gone.subjects == [] and gone.undoes == []
    with pytest.raises(FileNotFoundError, match="holds no saved perception model"):
        prune(kb, tmp_path)


def test_prune_with_a_kb_that_never_saw_the_model_is_refused(tmp_path, views, kb, dictionary):
    where, *_ = taught_twice(tmp_path, views, kb, dictionary)
    files = blobs(where)
    with (
        KnowledgeBase(f"sqlite:///{tmp_path / 'typo.db'}") as other,
        pytest.raises(NotFoundError, match="prune with the KB it was taught with"),
    ):
        prune(other, where)
    assert blobs(where) == files


def test_prune_of_a_part_segmenter(tmp_path, kb):
    where = tmp_path / "see-model"
    mugs = generate_dataset(["mug"], per_category=2, views=1, seed=3)
    teach_mug = [(v.points, [v.part_names[i] for i in v.parts], None) for v in mugs]
    Recogniser.teach_saved(where, kb, "mug", teach_mug[:1])
    Recogniser.teach_saved(where, kb, "mug", teach_mug[1:])
    again = kb.transactions()[-1].txid
    probe = mugs[0].points
    scores = Recogniser.load(where, kb).see(probe).scores
    pruning = prune(kb, where)
    assert sorted(b.subjects[0] for b in pruning.removed) == ["part:mug/body", "part:mug/handle"]
    assert pruning.undoes == [again] and pruning.kept == 2
    assert Recogniser.load(where, kb).see(probe).scores == scores
    with pytest.raises(IntegrityError, match="is gone"):
        undo(kb, again)


def test_cli_kb_prune(tmp_path, views, kb, dictionary):
    where, *_, again = taught_twice(tmp_path, views, kb, dictionary)
    runner = CliRunner()
    url = kb.url
    res = runner.invoke(app, ["kb", "prune", str(where), "--kb", url, "--dry-run"])
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())
    assert "would remove 1 file(s)" in text and "kept 2" in text and "category:mug" in text
    assert f"`seewhy kb undo` of transaction(s) {again} can no longer" in text
    res = runner.invoke(app, ["kb", "prune", str(where), "--kb", url, "--json"])
    assert res.exit_code == 0, res.output
    (row,) = json.loads(res.output)
    assert row["undoes"] == [again] and len(row["removed"]) == 1 and len(blobs(where)) == 2
    res = runner.invoke(app, ["kb", "prune", str(tmp_path / "none"), "--kb", url])
    assert res.exit_code == 2 and "holds no saved perception model" in res.output
