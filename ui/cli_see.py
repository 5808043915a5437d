"""``seewhy see CLOUD``, ``seewhy see-train`` and ``seewhy see-teach``: explained
recognition (thesis §6.5.3).

``see-train`` teaches a :class:`perception.recognise.Recogniser` the synthetic
categories (parts and AABL) and saves it: segmenter blobs into ``--model`` and
the AABL arguments into the KB. ``see-teach`` teaches a saved (or new)
recogniser labelled clouds of one category, such as an expert's annotated scans
or ``seewhy data synth``'s files (§6.4: new categories and parts at any time).
``see`` segments a cloud, writes its part facts to the KB, and prints the
category with its argument-based explanation.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from kb.errors import NotFoundError
from perception.agent import PerceptionAgent
from perception.features import read_view
from perception.io import Cloud
from perception.io_checks import CloudFormatError
from perception.model_sync import SEGMENTER, last_written
from perception.recognise import Recogniser, part_subject, parts_of_points
from perception.render import recognised, render_segmentations
from perception.synthetic import CATEGORIES, generate_dataset
from ui.cli_categories import print_undo, tracked
from ui.cli_kb import (
    Actor,
    KbUrl,
    open_kb,
    require_directory,
    require_folder,
    require_image,
    user_errors,
)
from ui.iccma import writing

out = Console(markup=False)  # names and paths are shown as given, never as markup
ModelDir = Annotated[Path, typer.Option("--model", help="Segmenter model directory.")]


def train(
    model: ModelDir = Path("see-model"),
    kb: KbUrl = None,
    categories: Annotated[str, typer.Option(help="Comma-separated categories.")] = ",".join(
        CATEGORIES
    ),
    per_category: Annotated[int, typer.Option(min=1, help="Instances per category.")] = 4,
    views: Annotated[int, typer.Option(min=1, help="Views per instance.")] = 2,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
) -> None:
    """Teach the recogniser synthetic views and save it (model dir + KB)."""
    chosen = [c.strip() for c in categories.split(",") if c.strip()]
    unknown = [c for c in chosen if c not in CATEGORIES]
    if unknown or not chosen:
        known = ", ".join(CATEGORIES)
        problem = f"no category {', '.join(unknown)}" if unknown else "no category given"
        raise typer.BadParameter(f"{problem}; known: {known}", param_hint="--categories")
    require_folder(model, "--model")
    # The KB is opened first: one that cannot be opened fails before the teaching.
    with user_errors(), open_kb(kb, create=True) as store:
        Recogniser.check_kb(store, model)  # before the teaching, which takes a while
        rec = Recogniser()
        for view in generate_dataset(chosen, per_category, views, seed):
            rec.teach_view(view)
        rec.save(model, store)
    out.print(f"taught {len(rec.segmenter.labels)} parts; saved to {model}")


def teach(
    clouds: Annotated[
        list[Path],
        typer.Argument(help="Point clouds (PCD, PLY) with each point's part index in 'label'."),
    ],
    category: Annotated[
        str | None,
        typer.Option(help="Their category (default: the clouds' folder, as data synth writes)."),
    ] = None,
    parts: Annotated[
        str | None,
        typer.Option(
            help="Part names in label order, comma-separated (default: the category's entry"
            " in parts.json beside the clouds' folder)."
        ),
    ] = None,
    model: ModelDir = Path("see-model"),
    kb: KbUrl = None,
    actor: Actor = None,
) -> None:
    """Teach the recogniser labelled clouds of one category and save it (model dir + KB).

    Each point's part is its label: label i is the i-th name of --parts. New
    categories and new parts can be taught at any time (§6.4); the first teach
    of an empty --model creates it. Clouds written by `seewhy data synth`
    (DIR/<category>/*.pcd beside DIR/parts.json) need neither option."""
    require_folder(model, "--model")
    with user_errors():
        Recogniser.check_target(model)
        category, names = _category_and_parts(clouds, category, parts)
        read = [(path, read_view(path)) for path in clouds]
        labelled = [(path, cloud, _part_of_each_point(path, cloud, names)) for path, cloud in read]
        # a new model's first teach makes the KB; a taught one's KB must be there
        with open_kb(kb, create=not Recogniser.saved_in(model)) as store:
            taught = (
                (cloud.points, each, cloud.normals)
                for _, cloud, each in tracked(labelled, f"teaching {category}")
            )
            rec = Recogniser.teach_saved(model, store, category, taught, actor)
            subjects = [part_subject(category, part) for part in rec.known()[category]]
            txid = last_written(store, SEGMENTER, model, subjects)
    n = len(labelled)
    clouds_taught = f"{n} cloud{'' if n == 1 else 's'}"
    out.print(f"taught {category} from {clouds_taught}; {model} now knows {rec.known_text()}")
    print_undo(txid, "takes this teach back (segmenter and AABL)")


def _category_and_parts(
    clouds: list[Path], category: str | None, parts: str | None
) -> tuple[str, list[str]]:
    """The category and its part names in label order: as given, else from the
    layout ``seewhy data synth`` writes (the clouds' folder is the category and
    ``parts.json`` beside it lists each category's parts)."""
    folders = {path.resolve().parent for path in clouds}
    folder = folders.pop() if len(folders) == 1 else None
    listing = folder.parent / "parts.json" if folder else None
    synthesised = listing is not None and listing.is_file()
    category = (category or (folder.name if synthesised else "")).strip()
    if not category:
        raise typer.BadParameter("give the clouds' category", param_hint="--category")
    if parts is not None:
        names = [p.strip() for p in parts.split(",")]
        if not all(names):
            raise typer.BadParameter(f"an empty part name in {parts!r}", param_hint="--parts")
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise typer.BadParameter(
                f"{', '.join(twice)} named twice in {parts!r}: label i is the i-th part, so "
                "two labels would be taught as one part",
                param_hint="--parts",
            )
        return category, names
    if not synthesised:
        where = f" (there is no {listing})" if listing else ""
        raise typer.BadParameter(f"give the part names in label order{where}", param_hint="--parts")
    try:
        names = json.loads(listing.read_text()).get(category)
    except (json.JSONDecodeError, AttributeError) as exc:
        raise typer.BadParameter(
            f"{listing} is not a parts listing: {exc}", param_hint="--parts"
        ) from None
    if not names:
        raise typer.BadParameter(f"{listing} lists no parts of {category!r}", param_hint="--parts")
    return category, [str(n) for n in names]


def _part_of_each_point(path: Path, cloud: Cloud, names: list[str]) -> list[str]:
    """Each point's part name; a cloud without labels, or with a label that names no
    part, is refused (:class:`CloudFormatError`) before anything is taught."""
    if cloud.labels is None:
        raise CloudFormatError(path, "no per-point 'label' field (each point's part index)")
    try:
        return parts_of_points(cloud.labels, names)
    except ValueError as exc:
        raise CloudFormatError(path, str(exc)) from None


def see(
    cloud: Annotated[Path, typer.Argument(help="Point cloud (PCD, PLY, XYZ).")],
    model: ModelDir = Path("see-model"),
    kb: KbUrl = None,
    object_id: Annotated[str, typer.Option("--id", help="Object name in the KB.")] = "",
    png: Annotated[
        Path | None, typer.Option(help="Draw the segmented parts into this PNG (Fig. 6.9 style).")
    ] = None,
    json_file: Annotated[
        Path | None, typer.Option("--json", help="Write the answer here (JSON).")
    ] = None,
) -> None:
    """Segment parts, record them in the KB, recognise the category and explain it."""
    png = require_image(png, "--png")
    require_directory(json_file, "--json")
    with user_errors():
        read = read_view(cloud)
        if not Recogniser.saved_in(model):
            raise FileNotFoundError(_no_segmenter(model))
        with open_kb(kb) as store:
            try:
                recogniser = Recogniser.load(model, store)
            except NotFoundError as exc:
                hint = f"teach one with `seewhy see-train --model {model}` on this KB"
                raise NotFoundError(f"{exc}; {hint}, or run `seewhy demo`") from None
            if not recogniser.known():  # its teaches undone, as the KB's AABL's were not
                raise typer.BadParameter(
                    f"the part segmenter in {model} knows no category; teach one with "
                    f"`seewhy see-teach CLOUD… --model {model}`",
                    param_hint="--model",
                )
            seen = recogniser.see(read.points, store, object_id or cloud.stem, read.normals)
    out.print(seen.text)
    source = "the file's own" if read.normals is not None else "estimated (the file has none)"
    out.print(f"surface normals: {source}")
    if png is not None:  # the answer is in the KB: a file that cannot be written is said so
        with user_errors(), writing(png):
            drawn = render_segmentations([recognised(read.points, seen, cloud.name)], png)
        out.print(f"parts drawn to {drawn}")
    if json_file is not None:
        doc = {"cloud": str(cloud), "object": object_id or cloud.stem, **seen.to_dict()}
        with user_errors(), writing(json_file):
            json_file.write_text(json.dumps(doc, indent=1) + "\n")


def _no_segmenter(model: Path) -> str:
    """Why ``model`` is no part recogniser's directory, and what to give instead."""
    if model.is_file():
        return f"{model} is a file, not a part recogniser's directory (--model)"
    if PerceptionAgent.saved_in(model):
        return (f"{model} holds a Local-HDP model (`seewhy perceive`), not a part "
                "segmenter; give the --model of see-train or see-teach")  # fmt: skip
    if model.is_dir() and any(model.iterdir()):
        return f"{model} holds other files, not a part segmenter"
    return (f"{model} holds no part segmenter; teach one with `seewhy see-train --model "
            f"{model}` or `seewhy see-teach … --model {model}`, or run `seewhy demo`")  # fmt: skip


def register(app: typer.Typer) -> None:
    """Add ``see``, ``see-train`` and ``see-teach`` to the ``seewhy`` app."""
    app.command("see")(see)
    app.command("see-train")(train)
    app.command("see-teach")(teach)
