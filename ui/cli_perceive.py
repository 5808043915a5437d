"""``seewhy data synth`` and ``seewhy perceive eval``: the perception commands.

``register(app)`` adds the ``data`` and ``perceive`` groups to the top-level app
(``perceive teach``, ``ask``, ``forget`` and ``categories`` come from
:mod:`ui.cli_categories`);
the work is done by :mod:`perception.synthetic` and :mod:`perception.evaluate`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import Progress
from rich.table import Table

from perception.evaluate import EvalPlan, full_evaluation
from perception.synthetic import CATEGORIES, CLOUDS, remove_labelled, write_labelled
from ui import cli_categories
from ui.cli_kb import require_directory, require_folder, user_errors

out = Console(markup=False)  # names and paths are shown as given, never as markup
data_app = typer.Typer(no_args_is_help=True, help="Synthetic data.")
PERCEIVE_HELP = "Local-HDP category recognition: teach, ask, forget (§4.3.5); evaluate (§4.4)."
perceive_app = typer.Typer(no_args_is_help=True, help=PERCEIVE_HELP)


@data_app.command("synth")
def synth(
    out_dir: Annotated[Path, typer.Option("--out", help="Output directory.")],
    per_category: Annotated[int, typer.Option(min=1, help="Object instances per category.")] = 10,
    views: Annotated[int, typer.Option(min=1, help="Views per instance.")] = 3,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    fmt: Annotated[str, typer.Option("--format", help="pcd or ply.")] = "pcd",
    complete: Annotated[
        bool,
        typer.Option(
            "--complete",
            help="Whole models sampled evenly over their surface (ShapeNet-style) instead"
            " of camera views; --views then counts samples per instance.",
        ),
    ] = False,
    replace: Annotated[
        bool,
        typer.Option("--replace", help="Remove what an earlier data synth wrote in --out first."),
    ] = False,
) -> None:
    """Write labelled synthetic clouds of household objects, with their part names.

    Partial views (or, with --complete, whole models with their surface normals):
    DIR/<category>/<instance>_<view>.<fmt> with a per-point `label` field (the
    part's index) and DIR/parts.json (each category's part names). DIR must be
    new or empty, so that no clouds of an earlier set are taught with these;
    --replace removes an earlier set first."""
    if fmt not in ("pcd", "ply"):
        raise typer.BadParameter("--format must be pcd or ply")
    require_folder(out_dir, "--out")
    if not replace and out_dir.is_dir() and any(out_dir.iterdir()):
        raise typer.BadParameter(
            f"{out_dir} is not empty; give a new or empty folder, or --replace to remove "
            "what an earlier `seewhy data synth` wrote there",
            param_hint="--out",
        )
    with user_errors():
        if replace:
            remove_labelled(out_dir)
        write_labelled(CLOUDS["complete" if complete else "views"](None, per_category, views, seed),
                       out_dir, fmt)  # fmt: skip
    kind = "complete samples" if complete else "views"
    out.print(f"{len(CATEGORIES)} categories × {per_category} × {views} {kind} → {out_dir}")


@perceive_app.command("eval")
def evaluate(
    json_file: Annotated[Path | None, typer.Option("--json", help="Write results here.")] = None,
    plots: Annotated[Path | None, typer.Option(help="Directory for the PNGs.")] = None,
    folds: Annotated[int, typer.Option(min=2, help="Cross-validation folds.")] = 10,
    experiments: Annotated[int, typer.Option(min=1, help="Open-ended experiments.")] = 10,
    per_category: Annotated[
        int, typer.Option(min=1, help="Open-ended instances per category.")
    ] = 6,
    views: Annotated[int, typer.Option(min=1, help="Open-ended views per instance.")] = 8,
    offline_per_category: Annotated[
        int, typer.Option(min=2, help="Offline instances per category.")
    ] = 11,
    dictionary_size: Annotated[int, typer.Option(min=1, help="Visual words.")] = 90,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    permutations: Annotated[
        int, typer.Option(min=1, help="Teaching orders of the offline CV, averaged (§4.4.2: 10).")
    ] = 10,
) -> None:
    """Offline 10-fold CV, simulated-teacher experiments and latency (thesis §4.4)."""
    require_directory(json_file, "--json")
    require_folder(plots, "--plots")
    plan = EvalPlan(
        offline_per_category,
        3,
        per_category,
        views,
        folds,
        experiments,
        dictionary_size,
        seed,
        permutations,
    )
    with Progress(console=out, transient=True) as progress:
        result = full_evaluation(plan, str(plots) if plots else None, progress)
    print_result(result)
    if json_file is not None:
        json_file.write_text(json.dumps(result, indent=2) + "\n")


def print_result(result: dict) -> None:
    """Offline accuracy (mean ± std over the permutations of §4.4.2) and the
    open-ended summary (Table 4.4), ratios against Local-HDP's mean; the latency."""
    perms = len(result["offline"]["local_hdp"]["per_permutation"])
    table = Table(
        title=f"Offline accuracy (mean ± std over {perms} permutations of the CV) "
        "and open-ended summary (means over experiments)"
    )
    for col in ("method", "offline acc", "vs local_hdp", "#QCI", "#LC", "AIC", "GCA"):
        table.add_column(col, justify="right")
    ref = result["offline"]["local_hdp"]["accuracy"]
    for m, off in result["offline"].items():
        oe = result["open_ended"][m]
        table.add_row(
            m,
            f"{off['accuracy']:.3f} ± {off['std']:.3f}",
            f"{off['accuracy'] / ref:.2f}×",
            f"{oe['qci']:.0f}",
            f"{oe['lc']:.1f}/{oe['categories']:.0f}",
            f"{oe['aic']:.2f}",
            f"{oe['gca']:.3f}",
        )
    out.print(table)
    lat = result["latency_ms"]
    out.print(
        f"latency (median, {lat['points']:.0f}-point views): teach {lat['teach']:.1f} ms, "
        f"ask {lat['ask']:.1f} ms"
    )


def register(app: typer.Typer) -> None:
    app.add_typer(data_app, name="data", help="Synthetic data.")
    cli_categories.register(perceive_app)
    app.add_typer(perceive_app, name="perceive", help=PERCEIVE_HELP)
