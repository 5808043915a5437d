"""``seewhy perceive teach`` and ``seewhy perceive ask``: open-ended category
recognition on point-cloud files (thesis §4.3.5), through
:class:`perception.agent.PerceptionAgent` (Local-HDP).

``teach LABEL CLOUD…`` creates the model directory on first use (its dictionary
from synthetic views, :func:`perception.agent.synthetic_dictionary`), updates
``LABEL``'s local model with each cloud and saves the model and its KB facts;
the same command is the correction after a wrong answer (§4.3.5: the
category's model is updated with the view). ``ask CLOUD…`` names each cloud's
category with the per-word bound of every category and records
``(object, like_category, label)`` in the KB. ``forget LABEL`` drops a category
taught by mistake (:meth:`perception.agent.PerceptionAgent.forget_saved`) and
names the ``seewhy kb undo`` that brings it back (:mod:`perception.model_sync`);
``categories`` lists what a model knows, ``changes`` the transactions that
changed it.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, TypeVar

import typer
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from perception.agent import Answer, PerceptionAgent, synthetic_dictionary
from perception.bow import Dictionary
from perception.features import read_view
from perception.io import CLOUD_SUFFIXES, Cloud
from perception.local_hdp import known_categories
from perception.model_sync import LOCAL_HDP, forgotten, last_written, model_changes
from perception.render import render_segmentations, word_leaning
from perception.word_evidence import WordEvidence
from ui.cli_kb import (
    Actor,
    JsonFlag,
    KbUrl,
    open_kb,
    require_directory,
    require_folder,
    require_image,
    shown_time,
    user_errors,
)
from ui.iccma import writing

out = Console(markup=False)  # names and paths are shown as given, never as markup
ModelDir = Annotated[
    Path, typer.Option("--model", help="Local-HDP model directory (created by teach).")
]
Clouds = Annotated[list[Path], typer.Argument(help="Point clouds (PCD, PLY, XYZ).")]
T = TypeVar("T")


def _read_all(clouds: list[Path]) -> list[tuple[Path, Cloud]]:
    """Every cloud, read (and refused if too small) before anything is taught or
    written; a file's own normals are used, else they are estimated."""
    return [(path, read_view(path)) for path in clouds]


def teach(
    label: Annotated[str, typer.Argument(help="The category of every cloud given.")],
    clouds: Clouds,
    model: ModelDir = Path("perceive-model"),
    kb: KbUrl = None,
    dictionary_size: Annotated[
        int, typer.Option(min=2, help="Visual words of a new model's dictionary.")
    ] = 90,
    seed: Annotated[int, typer.Option(help="Seed of a new model's dictionary.")] = 0,
    actor: Actor = None,
) -> None:
    """Teach LABEL with each cloud and save the model and its KB facts.

    A new category can be taught at any time; teaching the right label after a
    wrong answer is the correction of §4.3.5. A file's own surface normals are
    used (PCD normal_x.., PLY nx..), else they are estimated."""
    label = label.strip()
    if not label:
        raise typer.BadParameter("the label must not be empty", param_hint="LABEL")
    if Path(label).suffix.lower() in CLOUD_SUFFIXES:
        raise typer.BadParameter(
            f"{label!r} names a point-cloud file, not a category; the label comes first: "
            "seewhy perceive teach LABEL CLOUD…",
            param_hint="LABEL",
        )
    require_folder(model, "--model")

    def dictionary() -> Dictionary:
        out.print(f"new model: a {dictionary_size}-word dictionary from synthetic views")
        return synthetic_dictionary(dictionary_size, seed)

    with user_errors():
        PerceptionAgent.check_target(model)
        views = _read_all(clouds)
        # a new model's first teach makes the KB; a taught one's KB must be there
        with open_kb(kb, create=not PerceptionAgent.saved_in(model)) as store:
            taught = ((c.points, c.normals) for _, c in tracked(views, f"teaching {label}"))
            agent = PerceptionAgent.teach_saved(model, label, taught, store, dictionary, actor)
            txid = last_written(store, LOCAL_HDP, model, [f"category:{label}"])
    known = ", ".join(f"{c} ({_views(n)})" for c, n in agent.learner.views.items())
    out.print(f"taught {label} {_views(len(views))}; the model in {model} knows {known}")
    print_undo(txid, "takes this teach back")


def print_undo(txid: int | None, what: str) -> None:
    """Name the ``seewhy kb undo`` of transaction ``txid`` (when there is one)."""
    if txid is not None:
        out.print(f"`seewhy kb undo {txid}` {what}", highlight=False)


def tracked(items: list[T], what: str) -> Iterator[T]:
    """``items`` (views, mostly) one by one, behind a progress bar (a view of 30,000
    points takes about half a second to describe)."""
    with Progress(console=out, transient=True, disable=not out.is_terminal) as progress:
        yield from progress.track(items, description=what)


def _views(n: int) -> str:
    return f"{n} view" + ("" if n == 1 else "s")


def ask(
    clouds: Clouds,
    model: ModelDir = Path("perceive-model"),
    kb: KbUrl = None,
    json_file: Annotated[
        Path | None, typer.Option("--json", help="Write the answers here.")
    ] = None,
    object_id: Annotated[
        str, typer.Option("--id", help="Object name in the KB (one cloud; default: its stem).")
    ] = "",
    png: Annotated[
        Path | None,
        typer.Option("--png", help="Draw each cloud's keypoints by the category they lean to."),
    ] = None,
    actor: Actor = None,
) -> None:
    """Name each cloud's category, say why, and record the answer in the KB.

    Why: every category's per-word bound, best first, and how many keypoints
    have visual words likelier under the answer than under the runner-up
    (perception.word_evidence; --png draws them). The KB gets the fact (object,
    like_category, label) with its confidence; the object is the cloud's file
    name without its suffix (with its folder's name in front where clouds of the
    run share that name: mug/000_00), or --id."""
    require_directory(json_file, "--json")
    png = require_image(png, "--png")
    if object_id and len(clouds) > 1:
        raise typer.BadParameter("names one object; give one cloud with it", param_hint="--id")
    names = [object_id] if object_id else object_names(clouds)
    with user_errors():
        views = _read_all(clouds)
        if not PerceptionAgent.saved_in(model):
            raise FileNotFoundError(
                f"no perception model in {model}; teach one with "
                f"`seewhy perceive teach LABEL CLOUD… --model {model}`"
            )
        agent = PerceptionAgent.load(model)
        if not agent.learner.views:  # every category forgotten, or every teach undone
            raise typer.BadParameter(
                f"the model in {model} knows no category; teach one with "
                f"`seewhy perceive teach LABEL CLOUD… --model {model}`",
                param_hint="--model",
            )
        answers = [
            (name, path, *agent.explained(cloud.points, cloud.normals))
            for name, (path, cloud) in zip(names, tracked(views, "asking"), strict=True)
        ]
        with (
            open_kb(kb) as store,
            store.transaction(actor, source="perception", note="seewhy perceive ask") as tx,
        ):
            for name, _, answer, evidence in answers:
                agent.record(tx, name, answer, evidence)
    taught, topics = agent.learner.views, agent.learner.n_topics()
    for name, path, answer, evidence in answers:
        recorded = "" if name == path.stem else f" (in the KB: {name})"
        out.print(answer.text(path.name, taught) + recorded, highlight=False)
        if evidence is not None:
            out.print(f"  {evidence.text()}", highlight=False)
        out.print(_ranking(answer, taught, topics))
    if json_file is not None:  # the answers are in the KB: a file that cannot be written is said so
        doc = [_as_json(path, name, a, e) for name, path, a, e in answers]
        with user_errors(), writing(json_file):
            json_file.write_text(json.dumps(doc, indent=1) + "\n")
    drawn = [word_leaning(e, path.name) for _, path, _, e in answers if e is not None]
    if png is not None and drawn:
        with user_errors(), writing(png):
            drawn_to = render_segmentations(drawn, png)
        out.print(f"keypoints by the category they lean to: {drawn_to}")
    elif png is not None:
        out.print(f"no {png} drawn: with one category known there is no runner-up to weigh")


def object_names(clouds: list[Path]) -> list[str]:
    """Each cloud's object name in the KB: its file name without the suffix, or,
    where clouds of one run share that name (``mug/000_00.pcd``, ``bowl/000_00.pcd``),
    its folder's name and that (``mug/000_00``), so that they stay apart. The same
    file given twice is one object; two that would still share a name are refused."""
    stems = [path.stem for path in clouds]
    names = [
        f"{path.parent.name}/{path.stem}" if stems.count(path.stem) > 1 else path.stem
        for path in clouds
    ]
    files: dict[str, set[Path]] = {}
    for name, path in zip(names, clouds, strict=True):
        files.setdefault(name, set()).add(path.resolve())
    for name, paths in files.items():
        if len(paths) > 1:
            shown = ", ".join(sorted(map(str, paths)))
            raise typer.BadParameter(
                f"{shown} would be one object, {name!r}, in the KB; ask them one at a time"
                " with --id",
                param_hint="CLOUDS",
            )
    return names


def _ranking(answer: Answer, taught: dict[str, int], topics: dict[str, int]) -> Table:
    table = Table(box=None, pad_edge=False)
    for col in ("category", "nats per word", "confidence", "taught views", "topics"):
        table.add_column(col, justify="left" if col == "category" else "right")
    conf = answer.confidences
    for label, score in answer.scores.items():
        table.add_row(
            label, f"{score:.3f}", f"{conf[label]:.2f}", str(taught[label]), str(topics[label])
        )
    return table


def _as_json(path: Path, name: str, answer: Answer, evidence: WordEvidence | None) -> dict:
    return {
        "cloud": str(path),
        "object": name,
        "label": answer.label,
        "confidence": answer.confidences[answer.label],
        "margin": answer.margin,
        "scores": answer.scores,
        "evidence": None if evidence is None else evidence.to_dict(),
    }


def forget(
    label: Annotated[str, typer.Argument(help="The category to drop.")],
    model: ModelDir = Path("perceive-model"),
    kb: KbUrl = None,
    actor: Actor = None,
) -> None:
    """Drop LABEL's model (a category taught by mistake) and its KB facts.

    Every other category answers exactly as before (each has its own model).
    The answers recorded for objects stay in the KB (`seewhy kb facts`)."""
    with user_errors():
        if not PerceptionAgent.saved_in(model):  # before the KB is opened (or created)
            raise FileNotFoundError(f"no perception model in {model}")
        with open_kb(kb) as store:
            try:
                views = PerceptionAgent.forget_saved(model, label, store, actor)
            except KeyError as exc:
                raise typer.BadParameter(exc.args[0], param_hint="LABEL") from None
            txid = forgotten(store, model).get(label)
    left = ", ".join(PerceptionAgent.load(model).learner.views) or "no category"
    out.print(f"forgot {label} ({_views(views)}); the model in {model} knows {left}")
    print_undo(txid, f"brings {label} back")


def categories(model: ModelDir = Path("perceive-model"), as_json: JsonFlag = False) -> None:
    """List the categories the model knows: taught views and topics of each."""
    with user_errors():
        if not PerceptionAgent.saved_in(model):
            raise FileNotFoundError(f"no perception model in {model}")
        learner = PerceptionAgent.load(model).learner
    rows = known_categories(learner)
    if as_json:
        typer.echo(json.dumps(rows, indent=1))
        return
    out.print(f"{model} knows {len(rows)} categor{'y' if len(rows) == 1 else 'ies'}")
    table = Table("category", "taught views", "topics", box=None)
    for row in rows:
        table.add_row(row["category"], str(row["taught_views"]), str(row["topics"]))
    out.print(table)


def changes(
    model: ModelDir = Path("perceive-model"), kb: KbUrl = None, as_json: JsonFlag = False
) -> None:
    """List the KB's transactions that taught, forgot or undid the model's categories.

    Newest first; `seewhy kb undo TX` takes any of them back, the model
    with it, and `seewhy kb prune` removes the files of the earlier states
    those undos need."""
    with user_errors():
        if not PerceptionAgent.saved_in(model):  # before the KB is opened (or created)
            raise FileNotFoundError(f"no perception model in {model}")
        with open_kb(kb) as store:
            rows = model_changes(store, model)
    if as_json:
        typer.echo(json.dumps(rows, indent=1))
        return
    table = Table("tx", "time (UTC)", "actor", "change", "note", box=None)
    for row in rows:
        table.add_row(str(row["tx"]), shown_time(row["time"]),
                      *(str(row[key]) for key in ("actor", "change", "note")))  # fmt: skip
    out.print(table if rows else f"no transaction of this KB changed {model}")


def register(group: typer.Typer) -> None:
    """Add ``teach``, ``ask``, ``forget``, ``categories`` and ``changes`` to ``seewhy perceive``."""
    group.command("teach")(teach)
    group.command("ask")(ask)
    group.command("forget")(forget)
    group.command("categories")(categories)
    group.command("changes")(changes)
