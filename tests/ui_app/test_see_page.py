"""The See page in :class:`~streamlit.testing.v1.AppTest`, on a real SQLite KB and a
real (small) :class:`perception.recognise.Recogniser`: three synthetic categories,
two instances each, one view per instance; a held-out view of another seed is
the cloud recognised."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from streamlit.testing.v1 import AppTest

from kb.store import KnowledgeBase
from perception.io import read_cloud, write_pcd, write_ply
from perception.recognise import FRAMEWORK, Recogniser
from perception.synthetic import generate_complete, generate_dataset
from ui.app.session import SELECT_KEY
from ui.app.views.see import MODEL_ENV, recognised_before

CATEGORIES = ["mug", "cup", "bottle"]


@dataclass(frozen=True)
class Trained:
    recogniser: Recogniser
    cloud: Path
    """A held-out view, as a PCD file."""
    category: str
    """What the recogniser makes of it (checked to be its true category)."""


@pytest.fixture(scope="module")
def trained(tmp_path_factory: pytest.TempPathFactory) -> Trained:
    rec = Recogniser()
    for view in generate_dataset(CATEGORIES, 2, 1, seed=0):
        rec.teach_view(view)
    held = generate_dataset(CATEGORIES, 1, 1, seed=5)
    view = next((v for v in held if rec.see(v.points).category == v.category), None)
    assert view is not None, "the small recogniser gets no held-out view right"
    cloud = tmp_path_factory.mktemp("clouds") / f"held_{view.category}.pcd"
    write_pcd(cloud, view.points)
    return Trained(rec, cloud, view.category)


@pytest.fixture
def model(trained: Trained, app_kb: KnowledgeBase, tmp_path: Path) -> Path:
    """The trained recogniser saved as ``seewhy see-train`` does: segmenter blobs
    into a directory, AABL into the app's KB."""
    where = tmp_path / "see-model"
    trained.recogniser.save(where, app_kb)
    return where


def texts(elements) -> str:
    return "\n".join(str(e.value) for e in elements)


def submit(open_page, button: str, **inputs: str | Path) -> AppTest:
    """Open the See page, fill the text inputs ``see_<name>`` and click ``button``."""
    at = open_page("see")
    for name, value in inputs.items():
        at.text_input(key=f"see_{name}").set_value(str(value))
    at.button(key=button).click().run()
    assert not at.exception, at.exception
    return at


def recognise(open_page, model: Path, cloud: Path, object_id: str = "") -> AppTest:
    return submit(open_page, "see_run", model=model, path=cloud, object=object_id)


def test_recognising_a_file_shows_the_category_explanation_parts_and_picture(
    open_page, app_kb: KnowledgeBase, trained: Trained, model: Path
) -> None:
    at = recognise(open_page, model, trained.cloud)
    assert not at.error, texts(at.error)
    stem = trained.cloud.stem
    assert [s.value for s in at.success] == [f"`{stem}` is a **{trained.category}**."]
    assert f"{trained.category}: it has " in texts(at.markdown)
    assert "Surface normals: estimated (the file has none)." in texts(at.caption)
    facts, scores = at.dataframe[0].value, at.dataframe[1].value
    assert list(facts.columns) == ["part", "like", "confidence", "share"]
    assert len(facts) >= 1 and set(facts["like"]) == {trained.category}
    assert sorted(scores["category"]) == sorted(CATEGORIES)
    assert scores["category"].iloc[0] == trained.category
    (image,) = at.image
    assert image.value and image.value[0].endswith(".png")
    recognised = [f for f in app_kb.facts(stem) if f["predicate"] == "recognised_as"]
    assert [f["object"] for f in recognised] == [trained.category]
    parts = {f["object"] for f in app_kb.facts(stem) if f["predicate"] == "has_part"}
    assert parts == set(facts["part"])
    # ... and the object is listed under "Recognised before" in the same run
    listed = at.dataframe[2].value
    assert list(listed["object"]) == [stem] and list(listed["category"]) == [trained.category]


def test_the_object_id_and_the_model_default_come_from_the_inputs(
    open_page, app_kb: KnowledgeBase, trained: Trained, model: Path, monkeypatch
) -> None:
    monkeypatch.setenv(MODEL_ENV, str(model))
    at = open_page("see")
    assert at.text_input(key="see_model").value == str(model)
    at.text_input(key="see_path").set_value(str(trained.cloud))
    at.text_input(key="see_object").set_value("thing7")
    at.button(key="see_run").click().run()
    assert not at.error, texts(at.error)
    assert [f["object"] for f in app_kb.facts("thing7") if f["predicate"] == "recognised_as"] == [
        trained.category
    ]
    assert app_kb.facts(trained.cloud.stem) == []


def test_a_cloud_with_normals_is_recognised_with_them(
    open_page, app_kb: KnowledgeBase, model: Path, tmp_path: Path
) -> None:
    whole = generate_complete(["mug"], per_category=1, samples=1, seed=6)[0]
    cloud = tmp_path / "whole_mug.ply"
    write_ply(cloud, whole.points, normals=whole.normals)
    at = recognise(open_page, model, cloud)
    assert not at.error, texts(at.error)
    assert len(at.success) == 1
    assert "Surface normals: the file's own." in texts(at.caption)
    assert [f["predicate"] for f in app_kb.facts("whole_mug")].count("recognised_as") == 1


def test_an_uploaded_cloud_is_recognised_under_its_file_stem(
    open_page, app_kb: KnowledgeBase, trained: Trained, model: Path
) -> None:
    at = open_page("see")
    at.text_input(key="see_model").set_value(str(model))
    at.radio(key="see_origin").set_value("Upload").run()
    at.file_uploader(key="see_upload").upload("upload_9.pcd", trained.cloud.read_bytes())
    at.button(key="see_run").click().run()
    assert not at.exception, at.exception
    assert not at.error, texts(at.error)
    assert [s.value for s in at.success] == [f"`upload_9` is a **{trained.category}**."]
    assert len(at.image) == 1
    assert [f["object"] for f in app_kb.facts("upload_9") if f["predicate"] == "recognised_as"] == [
        trained.category
    ]


def test_a_missing_model_dir_is_an_error_and_writes_nothing(
    open_page, app_kb: KnowledgeBase, trained: Trained, model: Path, tmp_path: Path
) -> None:
    missing = tmp_path / "no-such-model"
    before = len(app_kb.facts())
    at = recognise(open_page, missing, trained.cloud)
    assert len(at.error) == 1 and str(missing) in at.error[0].value
    assert "not found" in at.error[0].value
    assert not at.success and not at.image
    assert len(app_kb.facts()) == before


def test_a_model_the_kb_does_not_hold_is_an_error_and_writes_nothing(
    open_page, app_kb: KnowledgeBase, trained: Trained, tmp_path: Path
) -> None:
    """Segmenter blobs present but no ``see:aabl`` framework in the app's KB."""
    where = tmp_path / "blobs-only"
    trained.recogniser.segmenter.save(where)
    at = recognise(open_page, where, trained.cloud)
    assert len(at.error) == 1 and FRAMEWORK in at.error[0].value
    assert app_kb.facts() == []


def test_a_malformed_cloud_is_an_error_naming_the_file(
    open_page, app_kb: KnowledgeBase, model: Path, tmp_path: Path
) -> None:
    bad = tmp_path / "broken.pcd"
    bad.write_text("this is not a point cloud\n")
    before = len(app_kb.facts())
    at = recognise(open_page, model, bad)
    assert len(at.error) == 1 and str(bad) in at.error[0].value
    assert "Cannot read the cloud" in at.error[0].value
    assert not at.success
    assert len(app_kb.facts()) == before


def test_a_malformed_upload_is_named_by_its_own_file_name_and_line(
    open_page, app_kb: KnowledgeBase, model: Path
) -> None:
    header = "ply\nformat ascii 1.0\nelement vertex 2\n"
    header += "".join(f"property float {c}\n" for c in "xyz") + "end_header\n"
    before = app_kb.facts()  # the segmenter's blobs (part_model)
    at = open_page("see")
    at.text_input(key="see_model").set_value(str(model))
    at.radio(key="see_origin").set_value("Upload").run()
    at.file_uploader(key="see_upload").upload("scan_3.ply", (header + "1 2 3\n4 5\n").encode())
    at.button(key="see_run").click().run()
    assert not at.exception, at.exception
    assert texts(at.error) == "Cannot read the cloud `scan_3.ply:9`: expected 3 numbers, found 2"
    assert not at.success and app_kb.facts() == before


def test_recognised_before_lists_an_earlier_object_with_its_parts(
    open_page, app_kb: KnowledgeBase, trained: Trained, model: Path
) -> None:
    at = open_page("see")
    assert "No object of this KB has been recognised yet." in texts(at.caption)
    assert not at.dataframe
    points = read_cloud(trained.cloud).points
    seen = Recogniser.load(model, app_kb).see(points, app_kb, "earlier")
    at = open_page("see")
    (listed,) = at.dataframe
    rows = listed.value
    assert list(rows["object"]) == ["earlier"]
    assert list(rows["category"]) == [seen.category]
    for f in seen.facts:
        assert f"{f.part} like a {f.like} (share {f.share:.2f}" in rows["parts"].iloc[0]
    at.selectbox(key="see_recall").set_value("earlier").run()
    assert texts(at.info).startswith(f"{seen.category}: it has ")


def test_recognised_before_rows_name_the_parts_with_their_numbers() -> None:
    """The row of one recognition (which one is latest: ``tests/perception/test_recorded.py``)."""

    def fact(i, s, p, o, c=None):
        return {"id": i, "subject": s, "predicate": p, "object": o, "confidence": c}

    facts = [fact(5, "o", "has_part", "body", 1.0), fact(6, "o/body", "like", "cup", 0.5),
             fact(7, "o", "recognised_as", "cup")]  # fmt: skip
    assert recognised_before(facts) == [
        {"object": "o", "category": "cup", "parts": "body like a cup (share 1.00, confidence 0.50)"}
    ]


def teach_parts(open_page, model: Path, cloud: Path, category: str, parts: str) -> AppTest:
    inputs = {"teach_category": category, "teach_parts": parts}
    return submit(open_page, "see_teach", model=model, path=cloud, **inputs)


def test_teaching_a_labelled_cloud_adds_its_category_and_parts(
    open_page, app_kb: KnowledgeBase, model: Path, tmp_path: Path
) -> None:
    """§6.4 open-ended in the app: a labelled bowl, never seen, is taught under the
    expert's name; the segmenter and AABL then know it, and it can be recognised."""
    bowl = generate_dataset(["bowl"], 1, 1, seed=0)[0]
    cloud = tmp_path / "bowl.pcd"
    write_pcd(cloud, bowl.points, bowl.parts)
    names = ", ".join(bowl.part_names)
    at = open_page("see")
    at.text_input(key="see_model").set_value(str(model)).run()
    assert f"`{model}` knows {Recogniser.load(model, app_kb).known_text()}." in texts(at.caption)
    at = teach_parts(open_page, model, cloud, "bowl", names)
    assert not at.error, texts(at.error)
    assert f"; bowl ({names})." in texts(at.caption)
    known = "; ".join(f"{c} ({', '.join(p)})" for c, p in Recogniser.load(model, app_kb).known()
                      .items())  # fmt: skip
    assert f"now knows {known}." in texts(at.success)
    assert "bowl (" in known and all(f"{c} (" in known for c in CATEGORIES)
    assert app_kb.history()[-1].actor == at.session_state["actor"]
    at = recognise(open_page, model, cloud)
    assert "bowl" in list(at.dataframe[1].value["category"])
    # taught by mistake: the History page undoes the teach, segmenter and AABL alike
    at = open_page("history", {SELECT_KEY: FRAMEWORK})
    taught = app_kb.history(FRAMEWORK)[-1].txid
    assert at.selectbox(key="undo_txid").value == taught
    at.button[0].click().run()
    assert f"Transaction {taught} undone" in at.success[0].value
    assert "bowl" not in Recogniser.load(model, app_kb).known()
    at = recognise(open_page, model, cloud)
    assert "bowl" not in list(at.dataframe[1].value["category"])


def test_teaching_parts_refuses_unlabelled_clouds_and_wrong_part_lists(
    open_page, app_kb: KnowledgeBase, trained: Trained, model: Path, tmp_path: Path
) -> None:
    saved = {p.name: p.read_bytes() for p in model.iterdir()}
    before = len(app_kb.transactions())
    at = teach_parts(open_page, model, trained.cloud, "mug", "body, handle")
    assert "has no per-point `label` field" in texts(at.error)
    mug = generate_dataset(["mug"], 1, 1, seed=0)[0]
    cloud = tmp_path / "mug.pcd"
    write_pcd(cloud, mug.points, mug.parts)
    at = teach_parts(open_page, model, cloud, "mug", "body")
    assert "Not taught: point" in texts(at.error) and "which names no part" in texts(at.error)
    other = tmp_path / "notes"
    other.mkdir()
    (other / "todo.txt").write_text("not a model")
    at = teach_parts(open_page, other, cloud, "mug", "body, handle")
    assert "holds other files, not a part segmenter" in texts(at.error)
    at = teach_parts(open_page, model, cloud, "", "body, handle")
    assert "Name the category and every part first." in texts(at.warning)
    assert {p.name: p.read_bytes() for p in model.iterdir()} == saved
    assert len(app_kb.transactions()) == before
