"""``seewhy kb …``: create, edit, import, export and inspect the knowledge base."""

from __future__ import annotations

import json
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table
from rich.text import Text

from kb import formats
from kb.errors import KBError
from kb.store import KnowledgeBase, check_argument, check_framework_name
from perception.io_checks import CloudFormatError
from perception.model_files import ModelFormatError
from reasoning.framework import FrameworkError

app = typer.Typer(no_args_is_help=True)
add_app = typer.Typer(no_args_is_help=True, help="Add an argument, attack or support.")
retract_app = typer.Typer(
    no_args_is_help=True, help="Retract an argument, attack, support or fact."
)
app.add_typer(add_app, name="add")
app.add_typer(retract_app, name="retract")

out = Console(markup=False)  # names and paths are shown as given, never as markup
err = Console(stderr=True, markup=False)
FACT_OBJECT_WIDTH = 32  # longer objects are cut in `kb facts`' table, not in --json

KbUrl = Annotated[
    str | None,
    typer.Option("--kb", envvar="SEEWHY_KB", help="KB URL (default sqlite:///seewhy.db)."),
]
DEFAULT_FRAMEWORK = "default"
"""The framework of the commands that are given none."""
FrameworkName = Annotated[str, typer.Option("--framework", "-F", help="Framework name.")]
Actor = Annotated[str | None, typer.Option(help="Who makes the change (default: login).")]
Note = Annotated[str | None, typer.Option(help="Why the change is made.")]
Revision = Annotated[
    int | None,
    typer.Option("--expected-revision", help="Refuse if the framework moved past this revision."),
]
JsonFlag = Annotated[bool, typer.Option("--json", help="Machine-readable JSON output.")]


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn the project's refusals into a one-line message on stderr and exit code 2."""
    try:
        yield
    except (formats.FormatError, CloudFormatError, ModelFormatError, KBError, FrameworkError,
            OSError) as exc:  # fmt: skip
        err.print(Text.assemble(("error:", "bold red"), f" {exc}"), highlight=False, soft_wrap=True)
        raise typer.Exit(2) from None


def require_directory(path: Path | None, option: str) -> None:
    """Refuse an output file ``path`` whose directory does not exist, or that is a
    directory itself, before any work is done."""
    if path is None:
        return
    try:
        if not path.parent.is_dir():
            raise typer.BadParameter(
                f"no directory {path.parent} to write {path.name} in", param_hint=option
            )
        if path.is_dir():
            raise typer.BadParameter(f"{path} is a directory, not a file", param_hint=option)
    except OSError as exc:  # a name too long for the file system, say
        message = f"cannot write {path}: {exc.strerror}"
        raise typer.BadParameter(message, param_hint=option) from None


def require_image(path: Path | None, option: str) -> Path | None:
    """An image file option, checked as :func:`require_directory` checks a file
    before any work is done; its suffix is its format, one that matplotlib writes
    (``.png`` when it has none). Returns the path the image will have."""
    if path is None:
        return None
    if not path.suffix:
        path = path.with_name(path.name + ".png")
    require_directory(path, option)
    from matplotlib.backend_bases import FigureCanvasBase  # only when an image is asked for

    formats = FigureCanvasBase.get_supported_filetypes()
    if path.suffix[1:].lower() not in formats:
        known = ", ".join(f".{name}" for name in sorted(formats))
        raise typer.BadParameter(
            f"{path.name}: no image format {path.suffix!r} (matplotlib writes {known})",
            param_hint=option,
        )
    return path


def require_folder(path: Path | None, option: str) -> None:
    """Refuse a folder option that names an existing file, before any work is done
    (the folder itself is created when the results are written)."""
    if path is not None and path.exists() and not path.is_dir():
        raise typer.BadParameter(f"{path} is a file, not a directory", param_hint=option)


def open_kb(url: str | None, *, create: bool = False) -> KnowledgeBase:
    """The KB at ``url``; one that is not there yet is made only with ``create`` (the
    commands that add to it), else refused, so that a mistyped URL is no empty KB."""
    return KnowledgeBase(url, existing=not create)


@app.command("init")
def init(kb: KbUrl = None) -> None:
    """Create (or upgrade) the knowledge base schema."""
    with user_errors(), open_kb(kb, create=True) as store:
        out.print(f"knowledge base ready at {store.url}")


@app.command("import")
def import_(
    file: Annotated[Path, typer.Argument(help="File to import.")],
    kb: KbUrl = None,
    framework: Annotated[
        str | None, typer.Option("--framework", "-F", help="Target framework (default: file's).")
    ] = None,
    fmt: Annotated[
        str | None,
        typer.Option(
            "--format",
            "-f",
            help=f"{', '.join(formats.format_names('read'))} (default: from the extension).",
        ),
    ] = None,
    actor: Actor = None,
    note: Note = None,
) -> None:
    """Import a framework file in one transaction (all or nothing).

    The file is read and checked before the KB is opened: a failed import makes no KB."""
    with user_errors():
        if framework is not None:
            check_framework_name(framework)
        doc = formats.read_document(file, fmt)
        name = framework if framework is not None else _file_framework(doc, file)
        with open_kb(kb, create=True) as store:
            txid = store.import_document(doc, name, actor=actor, note=_import_note(file, note))
        out.print(
            f"imported {len(doc.arguments)} arguments and {len(doc.relations)} relations "
            f"into {name} (revision {txid})"
        )


def _file_framework(doc: formats.Document, file: Path) -> str:
    """The framework an imported file goes to without ``-F``: the name it carries,
    else the file's stem."""
    return doc.name if doc.name != "default" else file.stem


def _import_note(file: Path, note: str | None) -> str:
    """The note of an import: the file, and the user's ``--note`` after it."""
    return f"import {file}" if note is None else f"import {file}: {note}"


@app.command("export")
def export(
    kb: KbUrl = None,
    framework: FrameworkName = DEFAULT_FRAMEWORK,
    fmt: Annotated[
        str | None,
        typer.Option(
            "--format",
            "-f",
            help=f"{', '.join(formats.format_names('write'))} "
            "(default: from -o's extension, json on stdout).",
        ),
    ] = None,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="File (else stdout).")
    ] = None,
    revision: Annotated[int | None, typer.Option(help="Export the state at this revision.")] = None,
) -> None:
    """Write a framework in any supported format."""
    with user_errors():
        fmt = _export_format(fmt, output)
        with open_kb(kb) as store:
            text = formats.write(store.export_document(framework, revision), fmt)
        if output is None:
            typer.echo(text, nl=not text.endswith("\n"))
        else:
            output.write_text(text, encoding="utf-8")
            err.print(f"wrote {output}")


def _export_format(fmt: str | None, output: Path | None) -> str:
    """The format to export in: ``fmt`` when given, else the one ``output``'s
    extension names (as ``kb import`` reads it; an unknown one is refused, naming
    the formats), else JSON."""
    if fmt is not None:
        return fmt
    if output is None:
        return "json"
    return formats.detect_format(output, "write")


@add_app.command("argument")
def add_argument(
    name: str,
    kb: KbUrl = None,
    framework: FrameworkName = DEFAULT_FRAMEWORK,
    label: Annotated[str | None, typer.Option(help="Readable label.")] = None,
    premise: Annotated[
        list[str] | None, typer.Option(help="A premise / precondition item (repeatable).")
    ] = None,
    conclusion: Annotated[str | None, typer.Option(help="Conclusion / postcondition.")] = None,
    weight: Annotated[float | None, typer.Option(help="Argument weight.")] = None,
    kind: Annotated[str | None, typer.Option(help="Free-form kind, e.g. hypothesis.")] = None,
    source: Annotated[str, typer.Option(help="learner|perception|expert|import.")] = "expert",
    actor: Actor = None,
    note: Note = None,
    expected_revision: Revision = None,
) -> None:
    """Add an argument (the framework is created on first use)."""
    with user_errors():
        check_argument(framework, name, weight, source)  # before a new KB file is made
    with user_errors(), open_kb(kb, create=True) as store:
        txid = store.add_argument(
            framework, name, label=label, premises=tuple(premise or ()), conclusion=conclusion,
            weight=weight, kind=kind, source=source, actor=actor, note=note,
            expected_revision=expected_revision,
        )  # fmt: skip
        out.print(f"added argument {name!r} to {framework} (revision {txid})")


def _register_relation_commands(kind: str) -> None:
    """``seewhy kb add KIND`` and ``seewhy kb retract KIND`` for one relation kind."""

    def add(
        src: str,
        dst: str,
        kb: KbUrl = None,
        framework: FrameworkName = DEFAULT_FRAMEWORK,
        weight: Annotated[float | None, typer.Option(help="Relation weight.")] = None,
        actor: Actor = None,
        note: Note = None,
        expected_revision: Revision = None,
    ) -> None:
        with user_errors(), open_kb(kb) as store:
            txid = store.add_relation(
                framework, kind, src, dst, weight=weight, actor=actor, note=note,
                expected_revision=expected_revision,
            )  # fmt: skip
            out.print(f"added {kind} {src!r} -> {dst!r} to {framework} (revision {txid})")

    def retract(
        src: str,
        dst: str,
        kb: KbUrl = None,
        framework: FrameworkName = DEFAULT_FRAMEWORK,
        actor: Actor = None,
        note: Note = None,
        expected_revision: Revision = None,
    ) -> None:
        with user_errors(), open_kb(kb) as store:
            txid = store.retract_relation(
                framework, kind, src, dst, actor=actor, note=note,
                expected_revision=expected_revision,
            )  # fmt: skip
            out.print(f"retracted {kind} {src!r} -> {dst!r} from {framework} (revision {txid})")

    add_app.command(kind, help=f"Add the {kind} SRC -> DST between existing arguments.")(add)
    retract_app.command(kind, help=f"Retract the {kind} SRC -> DST.")(retract)


for _kind in ("attack", "support"):
    _register_relation_commands(_kind)


@retract_app.command("argument")
def retract_argument(
    name: str,
    kb: KbUrl = None,
    framework: FrameworkName = DEFAULT_FRAMEWORK,
    actor: Actor = None,
    note: Note = None,
    expected_revision: Revision = None,
) -> None:
    """Retract an argument and every relation touching it (soft delete)."""
    with user_errors(), open_kb(kb) as store:
        txid = store.retract_argument(
            framework, name, actor=actor, note=note, expected_revision=expected_revision
        )
        out.print(f"retracted argument {name!r} from {framework} (revision {txid})")


@retract_app.command("fact")
def retract_fact(
    fact_id: Annotated[int, typer.Argument(help="The fact's id (seewhy kb facts).")],
    kb: KbUrl = None,
    actor: Actor = None,
    note: Note = None,
) -> None:
    """Retract a fact, e.g. a wrong perception answer (soft delete; kb undo restores it).

    A saved model's facts are refused: forget the category or undo the teach instead."""
    from perception.model_sync import retract_fact as retract_unless_model  # as in undo

    with user_errors(), open_kb(kb) as store:
        txid = retract_unless_model(store, fact_id, actor=actor, note=note)
        out.print(f"retracted fact {fact_id} (transaction {txid})")


@app.command("list")
def list_(
    kb: KbUrl = None,
    framework: Annotated[
        str | None, typer.Option("--framework", "-F", help="List this framework's contents.")
    ] = None,
    as_json: JsonFlag = False,
) -> None:
    """List frameworks, or one framework's arguments and relations."""
    with user_errors(), open_kb(kb) as store:
        if framework is None:
            rows = store.frameworks()
            if as_json:
                typer.echo(json.dumps(rows, indent=2))
                return
            table = Table("framework", "revision", "arguments", "relations", title=store.url)
            for row in rows:
                table.add_row(
                    row["name"], *(str(row[k]) for k in ("revision", "arguments", "relations"))
                )
            out.print(table)
            return
        args, rels = store.arguments(framework), store.relations(framework)
        if as_json:
            typer.echo(
                json.dumps(
                    {
                        "framework": framework,
                        "revision": store.revision(framework),
                        "arguments": [asdict(a) for a in args],
                        "relations": [asdict(r) for r in rels],
                    },
                    indent=2,
                )
            )
            return
        table = Table("argument", "label", "premises → conclusion", "weight", "source",
                      title=f"{framework} — arguments")  # fmt: skip
        for a in args:
            rule = f"{', '.join(a.premises)} → {a.conclusion}" if a.conclusion else ""
            table.add_row(a.name, a.label or "", rule, _num(a.weight), a.source)
        out.print(table)
        rtable = Table(
            "kind", "from", "to", "weight", "provenance", title=f"{framework} — relations"
        )
        for r in rels:
            rtable.add_row(r.kind, r.src, r.dst, _num(r.weight), r.provenance)
        out.print(rtable)


def _num(x: float | None) -> str:
    return "" if x is None else f"{x:g}"


@app.command("facts")
def facts(
    kb: KbUrl = None,
    subject: Annotated[str | None, typer.Option(help="Only this subject's facts.")] = None,
    model: Annotated[
        Path | None,
        typer.Option(help="Only the facts of the perception model saved in this directory."),
    ] = None,
    as_json: JsonFlag = False,
) -> None:
    """List the live facts (perception's part and category facts, models' blobs)."""
    from perception.model_sync import facts_of_model

    with user_errors(), open_kb(kb) as store:
        rows = (
            store.facts(subject)
            if model is None
            else [f for f in facts_of_model(store, model) if subject in (None, f["subject"])]
        )
    if as_json:
        typer.echo(json.dumps(rows, indent=2))
        return
    if not rows:
        about = "" if subject is None else f" about {subject}"
        of = "" if model is None else f" of the model in {model}"
        out.print(f"no live fact{about}{of}", highlight=False)
        return
    long = any(len(f["object"]) > FACT_OBJECT_WIDTH for f in rows)
    caption = f"objects cut at {FACT_OBJECT_WIDTH} characters; --json gives them whole"
    table = Table(title=f"{store.url} — facts", box=None, caption=caption if long else None)
    for col in ("id", "subject", "predicate", "object", "conf", "provenance", "actor"):
        table.add_column(col, overflow="fold", min_width=16 if col == "object" else None,
                         no_wrap=col in ("id", "conf"))  # fmt: skip
    for f in rows:
        conf = "" if f["confidence"] is None else f"{f['confidence']:.3f}"
        obj = f["object"]  # a recorded ranking (JSON) would fill the screen
        obj = obj if len(obj) <= FACT_OBJECT_WIDTH else obj[: FACT_OBJECT_WIDTH - 1] + "…"
        table.add_row(str(f["id"]), f["subject"], f["predicate"], obj, conf,
                      f["provenance"], f["actor"])  # fmt: skip
    out.print(table)


@app.command("history")
def history(
    kb: KbUrl = None,
    framework: Annotated[
        str | None, typer.Option("--framework", "-F", help="Only this one.")
    ] = None,
    limit: Annotated[int | None, typer.Option(min=1, help="Only the last N changes.")] = None,
    as_json: JsonFlag = False,
) -> None:
    """Show the change log: who changed what, when."""
    with user_errors(), open_kb(kb) as store:
        entries = store.history(framework, limit)
        if as_json:
            typer.echo(json.dumps([asdict(e) for e in entries], indent=2))
            return
        table = Table("seq", "tx", "time (UTC)", "actor", "source", title="history")
        table.add_column("op", overflow="fold")  # an identifier: folded, not cut
        table.add_column("framework")
        table.add_column("detail")
        table.add_column("note", overflow="fold")
        for e in entries:
            detail = e.after if e.after is not None else e.before
            table.add_row(str(e.seq), str(e.txid), shown_time(e.time), e.actor, e.source or "",
                          e.op, e.framework or "", _brief(detail), e.note or "")  # fmt: skip
        out.print(table)


def shown_time(iso: str) -> str:
    """A change's ISO time (UTC) to the second, as a table shows it: ``2026-12-18
    12:43:15``, which a narrow column wraps between the date and the time."""
    return iso[:19].replace("T", " ")


def _brief(detail: object) -> str:
    if not isinstance(detail, dict):
        return "" if detail is None else str(detail)
    keys = ("name", "src", "dst", "arguments", "relations", "undoes", "txid", "subject",
            "predicate", "object")  # fmt: skip
    return ", ".join(f"{k}={detail[k]}" for k in keys if detail.get(k) is not None)


@app.command("undo")
def undo(
    txid: Annotated[int, typer.Argument(help="Transaction (revision) to undo.")],
    kb: KbUrl = None,
    actor: Actor = None,
    note: Note = None,
) -> None:
    """Undo a transaction by applying its inverse (itself a new, undoable transaction).

    A perception model whose categories the transaction taught or forgot follows
    the KB: a forgotten category comes back, a taught one goes back to what it was."""
    from perception.model_sync import undo as undo_with_models  # numpy & co. only here

    with user_errors(), open_kb(kb) as store:
        new = undo_with_models(store, txid, actor=actor, note=note)
        out.print(f"undid transaction {txid} (revision {new})")


@app.command("prune")
def prune(
    models: Annotated[
        list[Path], typer.Argument(help="Saved model directories (perceive or see models).")
    ],
    kb: KbUrl = None,
    older_than: Annotated[
        float | None,
        typer.Option(
            "--older-than", min=0, help="Keep what was replaced less than this many days ago."
        ),
    ] = None,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="Only list what would go.")] = False,
    as_json: JsonFlag = False,
) -> None:
    """Remove the files of the models' earlier states, kept for `kb undo`.

    The models answer as before and the KB is unchanged; undoing a
    transaction that replaced a removed state is refused from then on.
    Files that no fact of this KB names are removed too."""
    from datetime import UTC, datetime, timedelta

    from perception.model_prune import prune as prune_model  # numpy & co. only here
    from perception.model_sync import KINDS

    with user_errors():
        for model in models:  # before the KB is opened (or created)
            if not any(kind.saved_in(model) for kind in KINDS):
                raise FileNotFoundError(f"{model} holds no saved perception model or segmenter")
        before = None if older_than is None else datetime.now(UTC) - timedelta(days=older_than)
        with open_kb(kb) as store:
            done = [prune_model(store, model, before, dry_run) for model in models]
    if as_json:
        typer.echo(json.dumps([pruning.to_dict() for pruning in done], indent=1))
        return
    for pruning in done:
        _print_pruning(pruning, dry_run)


def _print_pruning(pruning, dry_run: bool) -> None:
    verb = "would remove" if dry_run else "removed"
    out.print(
        f"{pruning.directory}: {verb} {len(pruning.removed)} file(s), "
        f"{pruning.size / 1024:.0f} KiB; kept {pruning.kept}"
    )
    if not pruning.removed:
        return
    table = Table("file", "KiB", "earlier state of", "undo refused for", box=None)
    for blob in pruning.removed:
        pieces = ", ".join(blob.subjects) or "(no fact of this KB)"
        table.add_row(blob.path.name, f"{blob.size / 1024:.0f}", pieces,
                      " ".join(map(str, blob.undoes)))  # fmt: skip
    out.print(table)
    if pruning.undoes:
        txids = ", ".join(map(str, pruning.undoes))
        out.print(f"`seewhy kb undo` of transaction(s) {txids} can no longer take the model back")


def register(parent: typer.Typer) -> None:
    """Add ``kb`` to the ``seewhy`` app."""
    parent.add_typer(app, name="kb", help="Create, edit, import and export the knowledge base.")
