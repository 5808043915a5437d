"""Categories page: open-ended category learning (thesis §4.3.5) with Local-HDP, as
``seewhy perceive teach`` and ``seewhy perceive ask`` do it, on the same model
directory.

*Ask* names the cloud's category, gives every known category's per-word bound,
best first, with its confidence, and records the answer in the KB
(``like_category`` and ``local_hdp_bounds``), so that the See page and ``seewhy
why NAME --object`` explain it again later. *Teach* adds the cloud to a
category's model and saves the model and its KB facts under the expert's name
(:meth:`perception.agent.PerceptionAgent.teach_saved`): a category never taught
before is created, and teaching the right category after a wrong answer is the
correction of §4.3.5. The first teach of a new directory builds its dictionary
from synthetic views (:func:`perception.agent.synthetic_dictionary`), as the CLI
does. *Forget* drops a category taught by mistake, as ``seewhy perceive forget``.
"""

from __future__ import annotations

import os
from pathlib import Path

import streamlit as st

from kb.errors import KBError
from perception.agent import Answer, PerceptionAgent
from perception.local_hdp import known_categories
from perception.model_files import ModelFormatError
from ui.app import session
from ui.app.clouds import Cloud, cloud_inputs, read_chosen

MODEL_ENV = "SEEWHY_PERCEIVE_MODEL"
DEFAULT_MODEL = "perceive-model"  # as `seewhy perceive teach --model`; the demo: <out>/…


def default_model() -> str:
    """``$SEEWHY_PERCEIVE_MODEL``, else ``perceive-model`` (the CLI's default)."""
    return os.environ.get(MODEL_ENV) or DEFAULT_MODEL


def load_agent(where: Path) -> PerceptionAgent | None:
    """The agent saved in ``where``, or ``None`` after saying that there is none yet
    or why it cannot be read."""
    if not PerceptionAgent.saved_in(where):
        st.caption(
            f"No model in `{where}` yet: the first *Teach* creates it (its dictionary "
            "comes from synthetic views, which takes a few seconds)."
        )
        return None
    try:
        return PerceptionAgent.load(where)
    except ModelFormatError as exc:
        st.error(str(exc), icon=":material/block:")
    return None


def ranking(answer: Answer, agent: PerceptionAgent) -> list[dict]:
    """Every category of ``answer``, best first, with its bound and confidence."""
    conf, taught = answer.confidences, agent.learner.views
    return [
        {"category": c, "nats per word": s, "confidence": conf[c], "taught views": taught[c]}
        for c, s in answer.scores.items()
    ]


def ask(agent: PerceptionAgent, cloud: Cloud, object_id: str) -> None:
    """Answer for ``cloud``, record the answer under ``object_id`` and show why."""
    with st.spinner("Describing the cloud and asking every category's model…"):
        answer = agent.answer(cloud.points, cloud.normals)
    if answer.label is None:
        st.warning("The model knows no category yet.", icon=":material/help:")
        return
    with session.refusals():
        kb = session.kb()
        with kb.transaction(session.actor(), source="perception", note="app: ask") as tx:
            agent.record(tx, object_id, answer)
        st.success(
            f"`{object_id}` is a **{answer.label}** "
            f"(confidence {answer.confidences[answer.label]:.2f}).",
            icon=":material/visibility:",
        )
        st.markdown(answer.text(f"`{object_id}`", agent.learner.views))
        st.dataframe(
            ranking(answer, agent),
            hide_index=True,
            width="stretch",
            column_config={
                "nats per word": st.column_config.NumberColumn(format="%.3f"),
                "confidence": st.column_config.NumberColumn(format="%.2f"),
            },
        )
        st.caption(
            "Recorded in the KB. Wrong? Type the right category and *Teach* this cloud: "
            "that is the correction (§4.3.5)."
        )


def teach(where: Path, label: str, cloud: Cloud) -> None:
    """Teach ``cloud`` as ``label``, save, and rerun so that the page shows the model
    as saved; a refusal is shown and nothing is saved."""
    try:
        with st.spinner(f"Teaching {label}…"):
            agent = PerceptionAgent.teach_saved(
                where, label, [(cloud.points, cloud.normals)], session.kb(), actor=session.actor()
            )
    except (FileExistsError, ModelFormatError, KBError, OSError) as exc:
        st.error(f"Not taught: {exc}", icon=":material/block:")
        return
    n = agent.learner.views[label]
    session.flash(f"Taught {label} with `{cloud.name}`: its model has {n} view(s) now.")
    st.rerun()


def forget(where: Path, label: str) -> None:
    """Drop ``label`` from the model and its facts from the KB, under the expert's
    name, and rerun; a refusal is shown and nothing changes."""
    try:
        views = PerceptionAgent.forget_saved(where, label, session.kb(), session.actor())
    except KeyError as exc:
        st.error(f"Not forgotten: {exc.args[0]}", icon=":material/block:")
        return
    except (FileNotFoundError, ModelFormatError, KBError, OSError) as exc:
        st.error(f"Not forgotten: {exc}", icon=":material/block:")
        return
    session.flash(
        f"Forgot {label} ({views} view(s) taught). The answers recorded for objects stay "
        "in the KB (Facts page)."
    )
    st.rerun()


def forget_section(where: Path, agent: PerceptionAgent) -> None:
    """A category taught by mistake (a typo, a wrong name), dropped on request."""
    with st.expander("Forget a category taught by mistake"):
        st.caption("The other categories answer exactly as before: each has its own model.")
        label = st.selectbox("Category", list(agent.learner.views), index=None, key="cat_forget")
        if st.button("Forget", key="cat_forget_button", disabled=label is None):
            forget(where, label)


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
    where = Path(st.text_input("Model directory", value=default_model(), key="cat_model").strip())
    agent = load_agent(where.expanduser())
    if agent is not None:
        st.caption(f"The model in `{where}` knows:")
        st.dataframe(
            known_categories(agent.learner),
            hide_index=True,
            width="stretch",
            column_config={"taught_views": "taught views"},
        )
        forget_section(where.expanduser(), agent)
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
    if not (asked or taught):
        return
    if taught and not label:
        st.warning("Type the category to teach first.", icon=":material/info:")
        return
    if asked and agent is None:
        st.warning(f"No model in `{where}` to ask: teach it first.", icon=":material/info:")
        return
    cloud = read_chosen(path, upload)
    if cloud is None:
        return
    if taught:
        teach(where.expanduser(), label, cloud)
    elif agent is not None:
        ask(agent, cloud, object_id.strip() or cloud.stem)


render()
