"""The Categories page (Local-HDP's open-ended teach / ask / correct, thesis §4.3.5)
in :class:`~streamlit.testing.v1.AppTest`, on a real SQLite KB, real models saved
on disk and the real GOOD scans."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from streamlit.testing.v1 import AppTest

from kb.store import KnowledgeBase
from perception.agent import LIKE_CATEGORY, PerceptionAgent
from perception.bow import build_dictionary
from perception.features import DescriptorConfig, read_view, view_spin_images
from perception.io import write_pcd
from perception.recorded import explain_recorded
from ui.app.session import ACTOR_KEY
from ui.app.views.categories import MODEL_ENV

GOOD = Path(__file__).resolve().parents[2] / "data" / "pointclouds" / "good"
TAUGHT = ("bowl", "plate")


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A model taught one scan each of bowl and plate, with a small dictionary of
    those scans' own spin images (no KB)."""
    views = {name: read_view(GOOD / f"{name}.pcd") for name in TAUGHT}
    spins = [view_spin_images(v.points, DescriptorConfig(), v.normals) for v in views.values()]
    where = tmp_path_factory.mktemp("models") / "model"
    for name, view in views.items():
        PerceptionAgent.teach_saved(
            where,
            name,
            [(view.points, view.normals)],
            dictionary=lambda: build_dictionary(spins, 30, 0),
        )
    return where


@pytest.fixture
def model(saved: Path, tmp_path: Path) -> Path:
    """A copy of ``saved`` this test may change."""
    return Path(shutil.copytree(saved, tmp_path / "model"))


def texts(elements) -> str:
    return "\n".join(str(e.value) for e in elements)


def click(at: AppTest, button: str, **inputs: str) -> AppTest:
    for key, value in inputs.items():
        at.text_input(key=f"cat_{key}").set_value(value)
    at.button(key=f"cat_{button}").click().run()
    assert not at.exception, at.exception
    return at


def test_the_first_teach_creates_the_model_and_logs_its_facts_under_the_expert(
    open_page, app_kb: KnowledgeBase, tmp_path: Path
) -> None:
    where = tmp_path / "new-model"
    at = open_page("categories", {ACTOR_KEY: "dr-bowl"})
    at.text_input(key="cat_model").set_value(str(where)).run()
    assert f"No model in `{where}` yet" in texts(at.caption)
    assert "No Local-HDP answer is recorded in this KB yet." in texts(at.caption)
    assert not at.dataframe
    click(at, "teach", path=str(GOOD / "bowl.pcd"), label=" bowl ")
    assert not at.error, texts(at.error)
    assert [s.value for s in at.success] == [
        "Taught bowl with `bowl.pcd`: its model has 1 view(s) now."
    ]
    known = at.dataframe[0]  # then this model's changes
    assert known.value.to_dict("records")[0]["category"] == "bowl"
    assert PerceptionAgent.load(where).learner.views == {"bowl": 1}
    facts = {f["predicate"]: f for f in app_kb.facts("category:bowl")}
    assert facts["taught_views"]["object"] == "1"
    assert Path(facts["local_hdp_model"]["object"]).parent == where.resolve()
    assert app_kb.transactions()[-1].actor == "dr-bowl"


def test_ask_records_the_answer_and_teaching_the_right_category_corrects_it(
    open_page, app_kb: KnowledgeBase, model: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv(MODEL_ENV, str(model))
    at = open_page("categories")
    assert at.text_input(key="cat_model").value == str(model)
    assert list(at.dataframe[0].value["category"]) == list(TAUGHT)
    vase = str(GOOD / "vase.pcd")
    click(at, "ask", path=vase, object="thing")
    assert not at.error, texts(at.error)
    (first,) = at.success
    wrong = first.value.split("**")[1]
    assert wrong in TAUGHT  # a vase, taken for one of the two categories known
    ranked = at.dataframe[1].value
    assert sorted(ranked["category"]) == sorted(TAUGHT) and ranked["category"].iloc[0] == wrong
    assert abs(ranked["confidence"].sum() - 1) < 1e-9
    assert f"the {wrong} model, taught 1 view, explains its visual words best" in texts(at.markdown)
    assert "Where on the cloud: of its " in texts(at.markdown)
    (image,) = at.image  # the keypoints by the category their word leans to
    assert image.value and image.value[0].endswith(".png")
    assert [f["object"] for f in app_kb.facts("thing") if f["predicate"] == LIKE_CATEGORY] == [
        wrong
    ]
    click(at, "teach", label="vase")
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1, "vase": 1}
    assert list(at.dataframe[0].value["category"]) == ["bowl", "plate", "vase"]
    click(at, "ask")
    assert [s.value.split("**")[1] for s in at.success] == ["vase"]
    assert explain_recorded(app_kb, "thing").text.startswith("thing: vase")
    listed = at.dataframe[-1].value  # "Asked before": the latest answer of each object
    assert list(listed["object"]) == ["thing"] and list(listed["category"]) == ["vase"]
    at.selectbox(key="cat_recall").set_value("thing").run()
    assert [i.value for i in at.info] == [explain_recorded(app_kb, "thing").text]


def test_refusals_leave_the_model_and_the_kb_as_they_were(
    open_page, app_kb: KnowledgeBase, model: Path, tmp_path: Path
) -> None:
    before = app_kb.facts()
    at = open_page("categories")
    at.text_input(key="cat_model").set_value(str(model)).run()
    click(at, "teach", path=str(GOOD / "vase.pcd"))
    assert "Type the category to teach first." in texts(at.warning)
    click(at, "ask", path="")
    assert "Give a cloud file first." in texts(at.warning)
    tiny = tmp_path / "tiny.pcd"
    write_pcd(tiny, read_view(GOOD / "vase.pcd").points[:5])
    click(at, "teach", path=str(tiny), label="vase")
    assert "tiny.pcd" in texts(at.error)
    other = tmp_path / "notes"
    other.mkdir()
    (other / "todo.txt").write_text("mine")
    click(at, "teach", model=str(other), path=str(GOOD / "vase.pcd"), label="vase")
    assert "holds other files, not a perception model" in texts(at.error)
    assert [p.name for p in other.iterdir()] == ["todo.txt"]
    click(at, "ask", model=str(tmp_path / "none"))
    assert "to ask: teach it first" in texts(at.warning)
    broken = Path(shutil.copytree(model, tmp_path / "broken"))
    (broken / "dictionary.npy").unlink()
    at.text_input(key="cat_model").set_value(str(broken)).run()
    assert f"Cannot load the model `{broken}`" in texts(at.error) and not at.exception
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1}
    assert app_kb.facts() == before


def test_forget_drops_a_category_under_the_experts_name(
    open_page, app_kb: KnowledgeBase, model: Path
) -> None:
    vase = read_view(GOOD / "vase.pcd")
    PerceptionAgent.teach_saved(model, "bwol", [(vase.points, vase.normals)], app_kb)  # a typo
    at = open_page("categories", {ACTOR_KEY: "dr-typo"})
    at.text_input(key="cat_model").set_value(str(model)).run()
    assert list(at.dataframe[0].value["category"]) == ["bowl", "plate", "bwol"]
    assert at.button(key="cat_forget_button").disabled
    at.selectbox(key="cat_forget").set_value("bwol").run()
    at.button(key="cat_forget_button").click().run()
    assert not at.exception and not at.error, texts(at.error)
    assert texts(at.success).startswith("Forgot bwol (1 view(s) taught).")
    assert list(at.dataframe[0].value["category"]) == ["bowl", "plate"]
    assert at.selectbox(key="cat_forget").options == ["bowl", "plate"]
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1}
    subjects = {f["subject"] for f in app_kb.facts()}
    assert "category:bwol" not in subjects and {"category:bowl", "category:plate"} <= subjects
    forgot = app_kb.transactions()[-1]
    assert forgot.actor == "dr-typo"
    # forgotten by mistake after all: brought back, as it was
    assert at.selectbox(key="cat_back").options == ["bwol"]
    at.selectbox(key="cat_back").set_value("bwol").run()
    at.button(key="cat_back_button").click().run()
    assert not at.exception and not at.error, texts(at.error)
    assert texts(at.success) == f"Brought bwol back: transaction {forgot.txid} undone."
    assert list(at.dataframe[0].value["category"]) == ["bowl", "plate", "bwol"]
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1, "bwol": 1}
    assert "cat_back" not in [box.key for box in at.selectbox]  # nothing left to bring back
    assert app_kb.transactions()[-1].actor == "dr-typo"


def test_a_teach_is_undone_from_the_models_changes(
    open_page, app_kb: KnowledgeBase, model: Path
) -> None:
    """The fixture's model was saved without this KB: the first teach with it records
    the model as it was first, so undoing the teach keeps bowl's and plate's views."""
    at = open_page("categories")
    at.text_input(key="cat_model").set_value(str(model)).run()
    assert "cat_undo" not in [box.key for box in at.selectbox]  # no change in this KB yet
    bowl = read_view(GOOD / "bowl.pcd")
    PerceptionAgent.teach_saved(model, "bowl", [(bowl.points, bowl.normals)], app_kb)
    at = open_page("categories", {ACTOR_KEY: "dr-undo"})
    at.text_input(key="cat_model").set_value(str(model)).run()
    rows = at.dataframe[1].value.to_dict("records")
    taught = app_kb.transactions()[-1].txid
    assert [(r["tx"], r["change"]) for r in rows] == [
        (taught, "updated bowl"),
        (taught - 1, "updated bowl, plate"),
    ]
    at.selectbox(key="cat_undo").set_value(taught).run()
    at.button(key="cat_undo_button").click().run()
    assert not at.exception and not at.error, texts(at.error)
    assert texts(at.success) == f"Transaction {taught} undone."
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1}
    assert app_kb.transactions()[-1].actor == "dr-undo"


def teach_uploads(open_page, model: Path, files: list[tuple[str, bytes]], label: str) -> AppTest:
    at = open_page("categories")
    at.text_input(key="cat_model").set_value(str(model)).run()
    uploads = [(name, data, "application/octet-stream") for name, data in files]
    at.file_uploader(key="cat_uploads").set_value(uploads).run()
    at.text_input(key="cat_many_label").set_value(label)
    at.button(key="cat_teach_many").click().run()
    assert not at.exception, at.exception
    return at


def test_several_uploaded_views_are_taught_at_once(
    open_page, app_kb: KnowledgeBase, model: Path, tmp_path: Path
) -> None:
    """As ``seewhy perceive teach vase A B``: one new category, both views, one save."""
    vase = read_view(GOOD / "vase.pcd")
    write_pcd(tmp_path / "half.pcd", vase.points[vase.points[:, 0] > np.median(vase.points[:, 0])])
    files = [("vase_a.pcd", (GOOD / "vase.pcd").read_bytes()),
             ("vase_b.pcd", (tmp_path / "half.pcd").read_bytes())]  # fmt: skip
    at = teach_uploads(open_page, model, files, "vase")
    assert not at.error, texts(at.error)
    expected = "Taught vase with `vase_a.pcd`, `vase_b.pcd`: its model has 2 view(s) now."
    assert [s.value for s in at.success] == [expected]
    assert PerceptionAgent.load(model).learner.views == {"bowl": 1, "plate": 1, "vase": 2}
    facts = {f["predicate"]: f["object"] for f in app_kb.facts("category:vase")}
    assert facts["taught_views"] == "2"


def test_one_unreadable_upload_teaches_none_of_them(
    open_page, app_kb: KnowledgeBase, model: Path
) -> None:
    saved = {p.name: p.read_bytes() for p in model.iterdir()}
    before = len(app_kb.transactions())
    good = ("vase.pcd", (GOOD / "vase.pcd").read_bytes())
    bad = ("broken.pcd", b"VERSION 0.7\nFIELDS x y z\nDATA ascii\n1 2 3\n")
    at = teach_uploads(open_page, model, [good, bad], "vase")
    assert "Cannot read the cloud `broken.pcd" in texts(at.error)
    at = teach_uploads(open_page, model, [good], "")
    assert "Type their category first." in texts(at.warning)
    assert {p.name: p.read_bytes() for p in model.iterdir()} == saved
    assert len(app_kb.transactions()) == before


def test_the_earlier_states_kept_for_undo_are_removed_on_request(
    open_page, app_kb: KnowledgeBase, model: Path
) -> None:
    """As ``seewhy kb prune``: the file of bowl's state before the teach goes, the
    model answers as before, and the undo that needed it is refused."""
    bowl = read_view(GOOD / "bowl.pcd")
    PerceptionAgent.teach_saved(model, "bowl", [(bowl.points, bowl.normals)], app_kb)
    taught = app_kb.transactions()[-1].txid
    views = PerceptionAgent.load(model).learner.views
    at = open_page("categories", {ACTOR_KEY: "dr-disk"})
    at.text_input(key="cat_model").set_value(str(model)).run()
    assert f"that undoing transaction(s) {taught} would bring back" in texts(at.caption)
    at.number_input(key="cat_prune_days").set_value(1.0).run()  # bowl was taught just now
    assert "No earlier state of a category is kept" in texts(at.caption)
    assert "cat_prune_button" not in [b.key for b in at.button]
    at.number_input(key="cat_prune_days").set_value(0.0).run()
    at.button(key="cat_prune_button").click().run()
    assert not at.exception and not at.error, texts(at.error)
    assert texts(at.success).startswith("Removed 1 file(s)")
    assert PerceptionAgent.load(model).learner.views == views
    at.selectbox(key="cat_undo").set_value(taught).run()
    at.button(key="cat_undo_button").click().run()
    assert texts(at.error).startswith(f"Not undone: undoing transaction {taught} brings back")
    assert PerceptionAgent.load(model).learner.views == views


def test_a_home_of_no_user_is_a_directory_not_found(open_page, app_kb: KnowledgeBase) -> None:
    """``~nobody/…`` cannot be expanded: it is taken as typed, on both pages."""
    at = open_page("categories")
    at.text_input(key="cat_model").set_value("~no-such-user-here/model").run()
    assert not at.exception and "No model in `~no-such-user-here/model` yet" in texts(at.caption)
    at = open_page("see")
    at.text_input(key="see_model").set_value("~no-such-user-here/model")
    at.text_input(key="see_path").set_value(str(GOOD / "bowl.pcd"))
    at.button(key="see_run").click().run()
    assert not at.exception
    assert "`~no-such-user-here/model` not found" in texts(at.error)


def test_a_folder_of_other_files_or_a_file_is_no_model_to_teach(open_page, tmp_path: Path) -> None:
    """A part segmenter's folder (or a file) typed as the model is named as such, not
    offered as a new model (a *Teach* would be refused there anyway)."""
    segmenter = tmp_path / "see-model"
    segmenter.mkdir()
    (segmenter / "parts.json").write_text('{"config": {}}')
    at = open_page("categories")
    for where, kind in ((segmenter, "holds other files"), (segmenter / "parts.json", "is a file")):
        at.text_input(key="cat_model").set_value(str(where)).run()
        assert not at.exception
        assert f"`{where}` {kind}" in at.error[0].value
        assert "No model in" not in texts(at.caption)
