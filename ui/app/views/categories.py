"""Categories page: open-ended category learning (thesis §4.3.5) with Local-HDP, as
``seewhy perceive teach`` and ``seewhy perceive ask`` do it, on the same model
directory.

*Ask* names the cloud's category, gives every known category's per-word bound,
best first, with its confidence, and records the answer in the KB
(``like_category`` and ``local_hdp_bounds``); *Asked before* lists the KB's
Local-HDP answers and explains any of them again from what was recorded with it,
as ``seewhy why NAME --object`` does. *Teach* adds the cloud to a
category's model and saves the model and its KB facts under the expert's name
(:meth:`perception.agent.PerceptionAgent.teach_saved`): a category never taught
before is created, and teaching the right category after a wrong answer is the
correction of §4.3.5; *Teach several* does the same with several uploaded
views at once, as ``seewhy perceive teach LABEL CLOUD…``. The first teach of a
new directory builds its dictionary from synthetic views
(:func:`perception.agent.synthetic_dictionary`), as the CLI does. *Forget* drops a
category taught by mistake, as ``seewhy perceive forget``; *Bring back* undoes
a forget, and *Changes to this model* lists the transactions that changed its
categories and undoes any one, as ``seewhy kb undo`` does
(:mod:`perception.model_sync`), and removes the files of earlier states that
those undos keep, as ``seewhy kb prune`` (:mod:`perception.model_prune`).
"""

from __future__ import annotations

import os
from datetime import UTC, datetime, timedelta
from pathlib import Path

import streamlit as st

from kb.errors import KBError
from perception.agent import Answer, PerceptionAgent
from perception.local_hdp import known_categories
from perception.model_files import ModelFormatError
from perception.model_prune import prune
from perception.model_sync import forgotten, model_changes, undo
from perception.recorded import explain_recorded, local_hdp_answers
from perception.render import word_leaning
from ui.app import session
from ui.app.clouds import (
    SUFFIXES,
    Cloud,
    cloud_inputs,
    png,
    read_chosen,
    read_upload,
    typed_path,
)

MODEL_ENV = "SEEWHY_PERCEIVE_MODEL"
DEFAULT_MODEL = "perceive-model"  # as `seewhy perceive teach --model`; the demo: <out>/…


def default_model() -> str:
    """``$SEEWHY_PERCEIVE_MODEL``, else ``perceive-model`` (the CLI's default)."""
    return os.environ.get(MODEL_ENV) or DEFAULT_MODEL


def load_agent(where: Path) -> PerceptionAgent | None:
    """The agent saved in ``where``, or ``None`` after saying that there is none yet
    or why it cannot be read."""
    saved = PerceptionAgent.saved_in(where)
    if where.is_file() or (not saved and where.is_dir() and any(where.iterdir())):
        kind = "is a file" if where.is_file() else "holds other files (a part segmenter's?)"
        st.error(
            f"`{where}` {kind}, not a perception model: give the directory of "
            "`seewhy perceive teach`, or a new one.",
            icon=":material/folder_off:",
        )
        return None
    if not saved:
        st.caption(
            f"No model in `{where}` yet: the first *Teach* creates it (its dictionary "
            "comes from synthetic views, which takes a few seconds)."
        )
        return None
    try:
        return PerceptionAgent.load(where)
    except (ModelFormatError, OSError) as exc:  # malformed, or a blob missing
        st.error(f"Cannot load the model `{where}`: {exc}", icon=":material/block:")
    return None


def ranking(answer: Answer, agent: PerceptionAgent) -> list[dict]:
    """Every category of ``answer``, best first, with its bound and confidence."""
    conf, taught = answer.confidences, agent.learner.views
    return [
        {"category": c, "nats per word": s, "confidence": conf[c], "taught views": taught[c]}
        for c, s in answer.scores.items()
    ]


def show_ranking(answer: Answer, agent: PerceptionAgent) -> None:
    st.dataframe(
        ranking(answer, agent),
        hide_index=True,
        width="stretch",
        column_config={
            "nats per word": st.column_config.NumberColumn(format="%.3f"),
            "confidence": st.column_config.NumberColumn(format="%.2f"),
        },
    )


def ask(agent: PerceptionAgent, cloud: Cloud, object_id: str) -> None:
    """Answer for ``cloud``, record the answer under ``object_id`` and show why."""
    with st.spinner("Describing the cloud and asking every category's model…"):
        answer, evidence = agent.explained(cloud.points, cloud.normals)
    if answer.label is None:
        st.warning("The model knows no category yet.", icon=":material/help:")
        return
    with session.refusals():
        kb = session.kb()
        with kb.transaction(session.actor(), source="perception", note="app: ask") as tx:
            agent.record(tx, object_id, answer, evidence)
        st.success(
            f"`{object_id}` is a **{answer.label}** "
            f"(confidence {answer.confidences[answer.label]:.2f}).",
            icon=":material/visibility:",
        )
        st.markdown(answer.text(f"`{object_id}`", agent.learner.views))
        if evidence is None:
            show_ranking(answer, agent)
        else:
            left, right = st.columns([3, 2])
            with left:
                st.markdown(f"Where on the cloud: {evidence.text()}.")
                show_ranking(answer, agent)
            with right, st.spinner("Drawing the keypoints…"):
                caption = "Keypoints by the category their visual word leans to"
                st.image(png(word_leaning(evidence, cloud.name)), caption=caption, width="stretch")
        st.caption(
            "Recorded in the KB. Wrong? Type the right category and *Teach* this cloud: "
            "that is the correction (§4.3.5)."
        )


def teach(where: Path, label: str, clouds: list[Cloud]) -> None:
    """Teach every cloud of ``clouds`` as ``label``, save, and rerun so that the page
    shows the model as saved; a refusal is shown and nothing is saved."""
    try:
        with st.spinner(f"Teaching {label}…"):
            agent = PerceptionAgent.teach_saved(
                where, label, [(c.points, c.normals) for c in clouds], session.kb(),
                actor=session.actor(),
            )  # fmt: skip
    except (FileExistsError, ModelFormatError, KBError, OSError) as exc:
        st.error(f"Not taught: {session.literal(str(exc))}", icon=":material/block:")
        return
    n = agent.learner.views[label]
    names = ", ".join(f"`{c.name}`" for c in clouds)  # a code span shows a name as it is
    session.flash(f"Taught {session.literal(label)} with {names}: its model has {n} view(s) now.")
    st.rerun()


def teach_several(where: Path) -> None:
    """Several views of one category taught at once, as ``seewhy perceive teach LABEL
    CLOUD…``; when any file cannot be read, each such file is named and none is taught."""
    with st.expander("Teach several views of one category at once"):
        uploads = st.file_uploader("Cloud files", type=list(SUFFIXES), accept_multiple_files=True,
                                   key="cat_uploads")  # fmt: skip
        label = st.text_input("Their category", key="cat_many_label").strip()
        if st.button("Teach all", key="cat_teach_many", disabled=not uploads):
            if not label:
                st.warning("Type their category first.", icon=":material/info:")
                return
            clouds = [read_upload(u) for u in uploads]
            if all(c is not None for c in clouds):
                teach(where, label, clouds)


def forget(where: Path, label: str) -> None:
    """Drop ``label`` from the model and its facts from the KB, under the expert's
    name, and rerun; a refusal is shown and nothing changes."""
    try:
        views = PerceptionAgent.forget_saved(where, label, session.kb(), session.actor())
    except KeyError as exc:
        st.error(f"Not forgotten: {session.literal(exc.args[0])}", icon=":material/block:")
        return
    except (FileNotFoundError, ModelFormatError, KBError, OSError) as exc:
        st.error(f"Not forgotten: {session.literal(str(exc))}", icon=":material/block:")
        return
    session.flash(
        f"Forgot {session.literal(label)} ({views} view(s) taught). The answers recorded for "
        "objects stay in the KB (Facts page); *Bring back* below undoes this."
    )
    st.rerun()


def forget_section(where: Path, agent: PerceptionAgent) -> None:
    """A category taught by mistake (a typo, a wrong name), dropped on request; and
    one forgotten by mistake, brought back."""
    with st.expander("Forget a category taught by mistake"):
        st.caption("The other categories answer exactly as before: each has its own model.")
        label = st.selectbox("Category", list(agent.learner.views), index=None, key="cat_forget")
        if st.button("Forget", key="cat_forget_button", disabled=label is None):
            forget(where, label)
        dropped = forgotten(session.kb(), where)
        if dropped:
            back = st.selectbox("Forgotten category", list(dropped), index=None, key="cat_back")
            if st.button("Bring back", key="cat_back_button", disabled=back is None):
                txid = dropped[back]
                done = f"Brought {session.literal(back)} back: transaction {txid} undone."
                undo_change(txid, f"bring back {back}", done)


def changes_section(where: Path) -> None:
    """The transactions that changed this model (teaches, forgets, undos), newest
    first, and the undo of one, as ``seewhy kb undo`` does."""
    rows = model_changes(session.kb(), where)
    if not rows:
        return
    with st.expander("Changes to this model (undo one)"):
        st.dataframe(rows, hide_index=True, width="stretch")
        txid = st.selectbox("Transaction", [r["tx"] for r in rows], index=None, key="cat_undo")
        if st.button("Undo", key="cat_undo_button", disabled=txid is None):
            undo_change(txid, "undone on the Categories page", f"Transaction {txid} undone.")
        earlier_states(where)


def earlier_states(where: Path) -> None:
    """How much disk the undo history takes, and its removal, as ``seewhy kb prune``
    does (:func:`perception.model_prune.prune`)."""
    days = st.number_input("Keep the states replaced in the last … days", min_value=0.0,
                           value=0.0, step=1.0, key="cat_prune_days")  # fmt: skip
    before = datetime.now(UTC) - timedelta(days=days)
    pending = prune(session.kb(), where, before, dry_run=True)
    if not pending.removed:
        st.caption("No earlier state of a category is kept on disk for these undos.")
        return
    txids = ", ".join(map(str, pending.undoes))
    st.caption(
        f"{len(pending.removed)} file(s), {pending.size / 1024:.0f} KiB, hold earlier states "
        f"that undoing transaction(s) {txids} would bring back."
    )
    if st.button("Remove them", key="cat_prune_button"):
        done = prune(session.kb(), where, before)
        session.flash(
            f"Removed {len(done.removed)} file(s), {done.size / 1024:.0f} KiB: undoing "
            f"transaction(s) {', '.join(map(str, done.undoes))} can no longer take the "
            "model back. It answers as before."
        )
        st.rerun()


def undo_change(txid: int, note: str, done: str) -> None:
    """Undo transaction ``txid`` under the expert's name with ``note``, the model
    following the KB (:func:`perception.model_sync.undo`), and rerun saying ``done``;
    a refusal is shown and nothing changes."""
    try:
        undo(session.kb(), txid, actor=session.actor(), note=note, source="expert")
    except (ModelFormatError, KBError, OSError) as exc:
        st.error(f"Not undone: {session.literal(str(exc))}", icon=":material/block:")
        return
    session.flash(done)
    st.rerun()


def asked_before() -> None:
    """The KB's Local-HDP answers, each explained again on request from what was
    recorded with it (:func:`perception.recorded.explain_recorded`)."""
    st.subheader("Asked before")
    answers = local_hdp_answers(session.kb().facts())
    if not answers:
        st.caption("No Local-HDP answer is recorded in this KB yet.")
        return
    st.dataframe(
        [{"object": o, "category": f["object"], "confidence": f["confidence"]}
         for o, f in answers.items()],
        hide_index=True,
        width="stretch",
        column_config={"confidence": st.column_config.NumberColumn(format="%.2f")},
    )  # fmt: skip
    again = st.selectbox("Why is it that?", list(answers), index=None, key="cat_recall")
    if again is not None:
        with session.refusals():
            st.info(explain_recorded(session.kb(), again).text, icon=":material/help:")


def act(where: Path, agent: PerceptionAgent | None, path: str, upload, object_id: str,
        label: str | None) -> None:  # fmt: skip
    """Teach the chosen cloud as ``label`` or, with ``label`` None, ask for it."""
    if label == "":
        st.warning("Type the category to teach first.", icon=":material/info:")
        return
    if label is None and agent is None:
        st.warning(f"No model in `{where}` to ask: teach it first.", icon=":material/info:")
        return
    cloud = read_chosen(path, upload)
    if cloud is None:
        return
    if label is not None:
        teach(where, label, [cloud])
    elif agent is not None:
        ask(agent, cloud, object_id or cloud.stem)


def render() -> None:
    """Draw the page."""
    st.title("Categories")
    st.caption(
        "Open-ended category learning (thesis §4.3.5): one Local-HDP model per category. "
        "*Ask* names a cloud's category and records the answer; *Teach* adds the cloud to a "
        "category's model, a new category or the correction of a wrong answer. The model is "
        "the directory of `seewhy perceive teach` (`seewhy demo` saves `<out>/perceive-model`)."
    )
    session.show_flash()
    typed = st.text_input("Model directory", value=default_model(), key="cat_model")
    where = typed_path(typed)
    agent = load_agent(where)
    if agent is not None:
        st.caption(f"The model in `{where}` knows:")
        st.dataframe(
            known_categories(agent.learner),
            hide_index=True,
            width="stretch",
            column_config={"taught_views": "taught views"},
        )
        forget_section(where, agent)
        changes_section(where)
    path, upload = cloud_inputs("cat")
    left, right = st.columns(2, vertical_alignment="bottom")
    object_id = left.text_input(
        "Object id", key="cat_object", placeholder="the file name without its suffix"
    )
    asked = left.button("Ask", type="primary", key="cat_ask")
    label = right.text_input(
        "Category to teach", key="cat_label", placeholder="a known category or a new one"
    ).strip()
    taught = right.button("Teach", key="cat_teach")
    if asked or taught:
        act(where, agent, path, upload, object_id.strip(), label if taught else None)
    teach_several(where)
    st.divider()
    asked_before()


render()
