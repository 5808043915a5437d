"""See page: explained object recognition (thesis §6.5.3), as ``seewhy see`` does it.

Pick a trained model (the segmenter directory of ``seewhy see-train`` or
``seewhy demo``, whose AABL lives in the KB framework ``see:aabl``) and a point
cloud (a PCD / PLY / XYZ path or an uploaded file); *Recognise* segments it,
writes its part facts and category to the KB, and shows the category, the
explanation, the part facts, the category scores and a picture of the parts.
*Teach parts* teaches a labelled cloud (each point's part index in a ``label``
field) as ``seewhy see-teach`` does: its category's parts to the segmenter and
the category to AABL, under the expert's name (§6.4: new categories and parts at
any time; the first teach of an empty directory creates the model).
*Recognised before* lists the objects of the KB with a ``recognised_as`` fact
(:func:`perception.recorded.recognitions`).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import streamlit as st

from kb.errors import KBError, NotFoundError
from perception.model_files import ModelFormatError
from perception.parts import PartSegmenter
from perception.recognise import (
    FRAMEWORK,
    Recogniser,
    Seen,
    known_parts,
    known_text,
    parts_of_points,
)
from perception.recorded import explain_recorded, recognitions
from perception.render import recognised
from ui.app import session
from ui.app.clouds import Cloud, cloud_inputs, png, read_chosen, typed_path

# Bare strings at module level would be drawn on the page (Streamlit's "magic"),
# so these constants are documented with comments.
MODEL_ENV = "SEEWHY_SEE_MODEL"
DEFAULT_MODEL = "see-model"  # as `seewhy see --model`; `seewhy demo` saves into <out>/see-model


def default_model() -> str:
    """``$SEEWHY_SEE_MODEL``, else ``see-model`` (the CLI's default)."""
    return os.environ.get(MODEL_ENV) or DEFAULT_MODEL


@st.cache_resource(max_entries=8, show_spinner="Loading the recogniser…")
def _recogniser(model: str, url: str, revision: int, stamp: float) -> Recogniser:
    """One recogniser per model directory and KB, reloaded when the KB's ``see:aabl``
    framework (``revision``) or the segmenter's ``parts.json`` (``stamp``) changes."""
    return Recogniser.load(model, session.knowledge_base(url))


def load_recogniser(model: str) -> Recogniser | None:
    """The recogniser of ``model`` and the app's KB, or ``None`` after showing why
    not (nothing is written to the KB either way)."""
    where = typed_path(model)
    header = where / "parts.json"
    if not where.is_dir():
        problem = "is a file, not a model directory" if where.exists() else "not found"
        st.error(f"Model directory `{where}` {problem}.", icon=":material/folder_off:")
        return None
    if not header.is_file():
        st.error(
            f"`{where}` holds no segmenter model (no `parts.json`): train one with "
            "`seewhy see-train --model DIR` or `seewhy demo`.",
            icon=":material/folder_off:",
        )
        return None
    try:
        revision = session.kb().revision(FRAMEWORK)
        return _recogniser(str(where.resolve()), session.kb_url(), revision, header.stat().st_mtime)
    except NotFoundError as exc:
        st.error(
            f"The KB holds no recogniser for `{where}` (framework `{FRAMEWORK}`): {exc}. "
            "Train and save one with `seewhy see-train` or `seewhy demo` on this KB.",
            icon=":material/block:",
        )
    except (OSError, ValueError, KeyError, TypeError, KBError) as exc:
        st.error(f"Cannot load the model `{where}`: {exc}", icon=":material/block:")
    return None


def show(cloud: Cloud, object_id: str, seen: Seen) -> None:
    """The answer: category, explanation, part facts, scores and the picture."""
    if seen.category is None:
        st.warning(f"`{object_id}`: no category (nothing learned yet).", icon=":material/help:")
    else:
        st.success(f"`{object_id}` is a **{seen.category}**.", icon=":material/visibility:")
    st.subheader("Why")
    st.markdown(session.literal(seen.text))
    source = "the file's own" if cloud.normals is not None else "estimated (the file has none)"
    st.caption(f"Surface normals: {source}.")
    left, right = st.columns([3, 2])
    with left:
        st.subheader("Part facts")
        st.caption(f"Written to the KB as `{object_id} has_part P` and `{object_id}/P like C`.")
        st.dataframe(
            [
                {"part": f.part, "like": f.like, "confidence": f.confidence, "share": f.share}
                for f in seen.facts
            ],
            hide_index=True,
            width="stretch",
            column_config={
                "confidence": st.column_config.NumberColumn(format="%.2f"),
                "share": st.column_config.NumberColumn(format="%.2f"),
            },
        )
        st.subheader("Category scores")
        st.caption("Mean best log-likelihood of the keypoints under each category's parts.")
        st.dataframe(
            [{"category": c, "score": s} for c, s in seen.scores.items()],
            hide_index=True,
            width="stretch",
            column_config={"score": st.column_config.NumberColumn(format="%.2f")},
        )
    with right, st.spinner("Drawing the parts…"):
        drawn = recognised(cloud.points, seen, cloud.name)
        st.image(png(drawn), caption="Segmented parts", width="stretch")


def teach_parts(where: Path, category: str, parts: list[str], cloud: Cloud) -> None:
    """Teach ``cloud``'s labelled parts (label i = ``parts[i]``) as a ``category`` and
    save the recogniser; a refusal is shown and nothing is saved."""
    if cloud.labels is None:
        st.error(
            f"`{cloud.name}` has no per-point `label` field: each point's part index "
            "is what teaches the parts.",
            icon=":material/block:",
        )
        return
    try:
        each = parts_of_points(cloud.labels, parts)
        with st.spinner(f"Teaching {category}…"):
            rec = Recogniser.teach_saved(where, session.kb(), category, [(cloud.points, each,
                                         cloud.normals)], session.actor())  # fmt: skip
    except (ValueError, ModelFormatError, KBError, OSError) as exc:
        st.error(f"Not taught: {exc}", icon=":material/block:")
        return
    session.flash(f"Taught {category} with `{cloud.name}`; `{where}` now knows {rec.known_text()}.")
    st.rerun()


def teach_section(model: str, path: str, upload) -> None:
    """The labelled-cloud teacher, on the cloud chosen above."""
    with st.expander("Teach parts: a labelled cloud of a category"):
        st.caption(
            "The cloud chosen above, with each point's part index in a `label` field "
            "(PCD or PLY, as `seewhy data synth` writes them): label i is the i-th part "
            "named here. New categories and parts can be taught at any time (§6.4)."
        )
        where = typed_path(model)
        if Recogniser.saved_in(where):
            with contextlib.suppress(ModelFormatError):  # named when it is used
                labels = PartSegmenter.saved_labels(where)
                st.caption(f"`{where}` knows {known_text(known_parts(labels))}.")
        left, right = st.columns(2)
        category = left.text_input("Category", key="see_teach_category").strip()
        names = right.text_input("Part names, in label order", key="see_teach_parts",
                                 placeholder="body, handle")  # fmt: skip
        if st.button("Teach", key="see_teach"):
            parts = [n.strip() for n in names.split(",")]
            if not category or not all(parts):
                st.warning("Name the category and every part first.", icon=":material/info:")
                return
            cloud = read_chosen(path, upload)
            if cloud is not None:
                teach_parts(where, category, parts, cloud)


def recognised_before(facts: list[dict]) -> list[dict]:
    """One row per recognised object: its latest category and the part facts written
    by that recognition (:func:`perception.recorded.recognitions`)."""
    return [
        {"object": obj, "category": rec.category, "parts": rec.parts_text()}
        for obj, rec in recognitions(facts).items()
    ]


def render() -> None:
    """Draw the page."""
    st.title("See")
    session.show_flash()
    st.caption(
        "Explained object recognition (thesis §6.5.3): parts → KB facts → AABL category. "
        f"The model is a segmenter directory plus the KB framework `{FRAMEWORK}` "
        "(`seewhy see-train`, or `seewhy demo`, which saves into `<out>/see-model`)."
    )
    model = st.text_input("Model directory", value=default_model(), key="see_model")
    path, upload = cloud_inputs("see")
    object_id = st.text_input(
        "Object id", key="see_object", placeholder="the file name without its suffix"
    )
    # Not disabled while the path is empty: a click that commits a freshly typed
    # path would otherwise be lost on the disabled button.
    if st.button("Recognise", type="primary", key="see_run"):
        cloud = read_chosen(path, upload)
        rec = load_recogniser(model.strip()) if cloud is not None else None
        if cloud is not None and rec is not None:
            name = object_id.strip() or cloud.stem
            try:
                with st.spinner("Segmenting and recognising…"):
                    seen = rec.see(cloud.points, session.kb(), name, cloud.normals)
            except (ValueError, KBError) as exc:
                st.error(f"Cannot recognise `{cloud.name}`: {exc}", icon=":material/block:")
            else:
                show(cloud, name, seen)
    teach_section(model.strip(), path, upload)
    st.divider()
    st.subheader("Recognised before")
    rows = recognised_before(session.kb().facts())
    if rows:
        st.dataframe(rows, hide_index=True, width="stretch")
        again = st.selectbox("Why is it that, as the KB stands now?", [r["object"] for r in rows],
                             index=None, key="see_recall")  # fmt: skip
        if again is not None:
            with session.refusals():
                st.info(explain_recorded(session.kb(), again).text, icon=":material/help:")
    else:
        st.caption("No object of this KB has been recognised yet.")


render()
