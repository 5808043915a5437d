"""``seewhy learn`` (evaluation) and ``seewhy learner train|why`` (a learner in the KB).

``register(app)`` adds them to the ``seewhy`` app; the work is done by
:mod:`learners.evaluate`, :mod:`learners.persistence` and :mod:`learners.explain`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from kb.store import KnowledgeBase
from learners.aabl import AABL
from learners.abl import ABL
from learners.datasets import DATASETS
from learners.evaluate import (
    BREAKDOWN_SPLIT,
    MethodError,
    Task,
    check_methods,
    evaluate,
    known_methods,
    method_name,
    run_once,
)
from learners.explain import explain_prediction
from learners.multi_success import RewardABL
from learners.persistence import META
from learners.plots import learning_curves
from ui.cli_kb import KbUrl, open_kb, require_directory, require_image
from ui.iccma import BadInput, bad_input, writing

out = Console(markup=False)  # names and paths are shown as given, never as markup
learner_app = typer.Typer(no_args_is_help=True, help="A learner checkpointed in the KB.")
LEARNERS = {"abl": ABL, "aabl": AABL, "abl-eps": RewardABL}
"""``learner train --method``: each learner's name (``abl_eps`` is ``abl-eps`` too)."""
LEARNER_NAMES = "abl, aabl, abl-eps (or abl_eps)"


def learn(
    scenario: Annotated[str, typer.Option(help="1, 2, 3, spect, mushroom or locations:N.")] = "1",
    methods: Annotated[str, typer.Option(help=f"Comma-separated: {known_methods()}.")] = (
        "abl,aabl,ht,hat,arf,nb,knn,bandit"
    ),
    runs: Annotated[int, typer.Option(min=1, help="Independent runs.")] = 10,
    abl_runs: Annotated[
        int | None, typer.Option(min=1, help="Run ABL (exponential) on only the first N runs.")
    ] = None,
    attempts: Annotated[
        int | None,
        typer.Option(min=1, help="Attempts per run (default 200; data sets: thesis count)."),
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the streams.")] = 0,
    table: Annotated[
        str, typer.Option(help="Scenarios: 'joint' table over the relevant keys, or 'path'.")
    ] = "joint",
    successes: Annotated[
        str, typer.Option(help="Scenarios: 'single' best behaviour, or 'multi' (§2.4.10).")
    ] = "single",
    json_file: Annotated[Path | None, typer.Option("--json", help="Write results here.")] = None,
    plot: Annotated[Path | None, typer.Option(help="Write the learning curves (PNG).")] = None,
) -> None:
    """Evaluate learners online on a thesis scenario or data set (thesis §2.5)."""
    with bad_input("seewhy learn"):
        with writing(json_file):  # a name too long for the file system fails here
            require_directory(json_file, "--json")
        with writing(plot):
            plot = require_image(plot, "--plot")
        names = [method_name(m.strip()) for m in methods.split(",") if m.strip()]
        try:
            check_methods(names or [methods])  # nothing but commas: name what was given
        except ValueError as exc:
            raise BadInput(str(exc)) from None
        default = DATASETS[scenario][1] if scenario in DATASETS else 200
        if successes not in ("single", "multi"):
            raise BadInput(f"--successes must be single or multi, not {successes!r}")
        task = Task(scenario, runs, attempts or default, seed, table, successes)
        try:
            task.stream(0)
        except ValueError as exc:
            raise BadInput(str(exc)) from None
        columns = (
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
        )
        with Progress(*columns, console=out, transient=True) as progress:
            bars = {
                m: progress.add_task(
                    m, total=min(runs, abl_runs or runs) if m.startswith("abl") else runs
                )
                for m in names
            }
            try:
                result = evaluate(
                    task, names, on_tick=lambda m: progress.advance(bars[m]), abl_runs=abl_runs
                )
            except ValueError as exc:
                raise BadInput(str(exc)) from None
            except MethodError as exc:
                typer.echo(f"seewhy learn: error: {exc}", err=True)
                raise typer.Exit(1) from None
    out.print(results_table(result))
    if result["ceilings"]:
        out.print(breakdown_table(result))
    with bad_input("seewhy learn"):
        if json_file is not None:
            with writing(json_file):
                json_file.write_text(json.dumps(result, indent=1) + "\n", encoding="utf-8")
        if plot is not None:
            with writing(plot):
                learning_curves(result, plot)
            out.print(f"learning curves: {plot}")


def results_table(result: dict) -> Table:
    """The summary table of an evaluation result."""
    table_kind = "" if result.get("table", "joint") == "joint" else f" ({result['table']} table)"
    if result.get("successes") == "multi":
        table_kind += " (multi-success)"
    title = f"{result['task']}{table_kind}: {result['runs']} runs × {result['attempts']} attempts"
    table = Table(title=title)
    at = f"acc@{min(BREAKDOWN_SPLIT, result['attempts'])}"  # acc_at_30 of a shorter run
    for col in ("method", "runs", at, "final", "std", "s/run", "peak MB", "arguments"):
        table.add_column(col, justify="left" if col == "method" else "right")
    for name, r in {**result["methods"], **result["ceilings"]}.items():
        if "skipped" in r:
            table.add_row(name, "-", "-", "-", "-", "-", "-", r["skipped"])
            continue
        stored = r.get("arguments_stored")
        table.add_row(
            name,
            str(r.get("runs", result["runs"])),
            f"{r['acc_at_30']:.3f}",
            f"{r['acc_final']:.3f}",
            f"{r['std_final']:.3f}" if "std_final" in r else "-",
            f"{r['seconds_per_run']:.4f}" if "seconds_per_run" in r else "-",
            f"{r['peak_rss_mb']:.1f}" if "peak_rss_mb" in r else "-",
            "-" if stored is None else f"{stored:.0f}",
        )
    return table


def breakdown_table(result: dict) -> Table:
    """Per-step analysis: attempts per run on keys seen before or not, right or wrong."""
    table = Table(title="per-step analysis: attempts per run whose relevant key was seen before")
    kinds = ("seen_ok", "seen_wrong", "unseen_ok", "unseen_wrong")
    for col in ("method", "attempts", *kinds):
        table.add_column(col, justify="left" if col == "method" else "right")
    for name, r in result["methods"].items():
        for part, span in breakdown_spans(result["attempts"]):
            if r.get("breakdown"):
                table.add_row(name, span, *(f"{r['breakdown'][part][k]:.1f}" for k in kinds))
    return table


def breakdown_spans(attempts: int) -> list[tuple[str, str]]:
    """The breakdown's parts and the attempts each covers, only those the run has."""
    split = BREAKDOWN_SPLIT
    if attempts <= split:
        return [("first_30", f"1–{attempts}")]
    return [("first_30", f"1–{split}"), ("after_30", f"{split + 1}–{attempts}")]


def parse_instance(text: str) -> dict[str, str]:
    """``"k=v,k=v"`` → ``{"k": "v", …}``; a key given twice is refused."""
    pairs = [p.split("=", 1) for p in text.split(",") if p.strip()]
    if any(len(p) != 2 for p in pairs):
        raise BadInput(f"instance must be k=v,k=v, not {text!r}")
    instance: dict[str, str] = {}
    for k, v in pairs:
        if not k.strip():
            raise BadInput(f"instance: a value without its feature in {text!r}")
        if k.strip() in instance:
            raise BadInput(f"instance: {k.strip()} given twice")
        instance[k.strip()] = v.strip()
    return instance


def _saved_learner(kb: KnowledgeBase, name: str) -> str | None:
    """The :data:`LEARNERS` key of the learner saved in framework ``name``, if any."""
    meta = next((a for a in kb.arguments(name) if a.kind == META), None)
    if meta is None or meta.label.lower() not in LEARNERS:
        return None
    return meta.label.lower()


def _load(kb: KnowledgeBase, name: str) -> ABL | AABL:
    saved = _saved_learner(kb, name)
    if saved is None:
        raise BadInput(f"framework {name!r} holds no saved learner")
    return LEARNERS[saved].load(kb, name)


def _check_trainable(kb: KnowledgeBase, name: str) -> None:
    """Refuse to save a learner into a framework that holds arguments but no saved
    learner (an expert's or an import's): the learner would be merged into it."""
    if name not in {f["name"] for f in kb.frameworks()} or _saved_learner(kb, name):
        return
    if kb.arguments(name):
        raise BadInput(
            f"framework {name!r} holds no saved learner (it has other arguments); "
            "train into a new framework or one that holds a learner"
        )


@learner_app.command("train")
def train(
    framework: Annotated[str, typer.Option("--framework", "-F", help="Learner framework.")],
    method: Annotated[str, typer.Option(help=f"{LEARNER_NAMES}.")] = "aabl",
    scenario: Annotated[str, typer.Option(help="1, 2, 3, spect, mushroom or locations:N.")] = "1",
    attempts: Annotated[int, typer.Option(min=1, help="Attempts to learn from.")] = 200,
    seed: Annotated[int, typer.Option(help="Seed.")] = 0,
    kb: KbUrl = None,
) -> None:
    """Train a learner on one run of a scenario and checkpoint it to the KB."""
    with bad_input("seewhy learner train"):
        given, method = method, method.replace("_", "-")
        if method not in LEARNERS:
            raise BadInput(f"--method must be one of {LEARNER_NAMES}, not {given!r}")
        task = Task(scenario, 1, attempts, seed)
        try:
            stream = task.stream(0)
        except ValueError as exc:
            raise BadInput(str(exc)) from None
        with open_kb(kb, create=True) as store:
            _check_trainable(store, framework)
            learner = LEARNERS[method](seed=seed)
            hits = run_once(learner, stream, task.behaviours(stream))
            txid = learner.save(store, framework)
    out.print(f"{method}: {sum(hits)}/{len(hits)} correct; saved to {framework!r} (tx {txid})")


@learner_app.command("why")
def why(
    framework: Annotated[str, typer.Option("--framework", "-F", help="Learner framework.")],
    instance: Annotated[str, typer.Option(help='The instance, "k=v,k=v".')],
    kb: KbUrl = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON.")] = False,
) -> None:
    """Explain the saved learner's prediction for INSTANCE in terms of its arguments."""
    with bad_input("seewhy learner why"):
        x = parse_instance(instance)
        with open_kb(kb) as store:
            explanation = explain_prediction(_load(store, framework), x)
    typer.echo(explanation.to_json() if as_json else explanation.to_text())


def register(app: typer.Typer) -> None:
    """Add ``learn`` and ``learner`` to the ``seewhy`` app."""
    app.command("learn")(learn)
    app.add_typer(learner_app, name="learner")
