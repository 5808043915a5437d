"""``seewhy see CLOUD`` and ``seewhy see-train``: explained recognition (thesis §6.5.3).

``see-train`` teaches a :class:`perception.recognise.Recogniser` the synthetic
categories (parts and AABL) and saves it: segmenter blobs into ``--model`` and
the AABL arguments into the KB. ``see`` segments a cloud, writes its part facts
to the KB, and prints the category with its argument-based explanation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from kb.errors import NotFoundError
from kb.store import KnowledgeBase
from perception.features import read_view
from perception.recognise import Recogniser
from perception.render import recognised, render_segmentations
from perception.synthetic import CATEGORIES, generate_dataset
from ui.cli_kb import require_directory, require_folder, user_errors
from ui.cli_learn import KbUrl

out = Console()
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
        raise typer.BadParameter(
            f"unknown categories {unknown}; known: {known}", param_hint="--categories"
        )
    require_folder(model, "--model")
    # The KB is opened first: one that cannot be opened fails before the teaching.
    with user_errors(), KnowledgeBase(kb) as store:
        rec = Recogniser()
        for view in generate_dataset(chosen, per_category, views, seed):
            rec.teach_view(view)
        rec.save(model, store)
    out.print(f"taught {len(rec.segmenter.labels)} parts; saved to {model}")


def see(
    cloud: Annotated[Path, typer.Argument(help="Point cloud (PCD, PLY, XYZ).")],
    model: ModelDir = Path("see-model"),
    kb: KbUrl = None,
    object_id: Annotated[str, typer.Option("--id", help="Object name in the KB.")] = "",
    png: Annotated[
        Path | None, typer.Option(help="Draw the segmented parts into this PNG (Fig. 6.9 style).")
    ] = None,
) -> None:
    """Segment parts, record them in the KB, recognise the category and explain it."""
    require_directory(png, "--png")
    with user_errors():
        read = read_view(cloud)
        with KnowledgeBase(kb) as store:
            try:
                recogniser = Recogniser.load(model, store)
            except (FileNotFoundError, NotFoundError) as exc:
                hint = f"teach one with `seewhy see-train --model {model}` on this KB"
                raise type(exc)(f"{exc}; {hint}, or run `seewhy demo`") from None
            seen = recogniser.see(read.points, store, object_id or cloud.stem, read.normals)
    out.print(seen.text)
    source = "the file's own" if read.normals is not None else "estimated (the file has none)"
    out.print(f"surface normals: {source}")
    if png is not None:
        drawn = render_segmentations([recognised(read.points, seen, cloud.name)], png)
        out.print(f"parts drawn to {drawn}")


def register(app: typer.Typer) -> None:
    """Add ``see`` and ``see-train`` to the ``seewhy`` app."""
    app.command("see")(see)
    app.command("see-train")(train)
