"""``seewhy demo``: the main job, end to end on one KB.

Creates (or opens) the KB, imports the thesis's example frameworks (Fig. 2.1,
an AF, and Fig. 2.3, a BAF) from ``data/examples``, computes their extensions
with both engines cross-checked, prints why-explanations, and exports each
framework in every writable format.  Running it twice reuses what the first
run imported.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.panel import Panel
from rich.table import Table

from kb import formats
from kb.errors import NotFoundError
from kb.store import KnowledgeBase
from reasoning import extensions
from reasoning.explain import explain
from ui.cli_kb import KbUrl, user_errors

EXAMPLES = Path(__file__).resolve().parent.parent / "data" / "examples"
DEMO_FRAMEWORKS = {
    "thesis-fig2.1": ("fig2_1.apx", ("GR", "CO", "PR", "ST", "SST", "ID")),
    "thesis-fig2.3": ("fig2_3.apx", ("CAD", "CPR", "DPR", "SPR")),
}
WHY = (("thesis-fig2.1", "c", "GR", "credulous"), ("thesis-fig2.1", "a", "GR", "credulous"),
       ("thesis-fig2.1", "a", "PR", "credulous"))  # fmt: skip

out = Console()


def _ensure_imported(store: KnowledgeBase, name: str, path: Path) -> int:
    """Import ``path`` as framework ``name`` unless it is already there; returns its revision."""
    try:
        revision = store.revision(name)
    except NotFoundError:
        revision = None
    if revision is not None and store.arguments(name):
        out.print(f"[dim]{name}: already in the KB at revision {revision}[/]")
        return revision
    txid = store.import_document(formats.read_document(path), name, note=f"demo: {path.name}")
    out.print(f"{name}: imported [bold]{path.name}[/] (revision {txid})")
    return txid


def _extension_table(store: KnowledgeBase, name: str, semantics: tuple[str, ...]) -> Table:
    fw = store.snapshot(name)
    table = Table("semantics", "extensions (native = asp, cross-checked)", title=name)
    for sem in semantics:
        exts = extensions(fw, sem, engine="both")
        table.add_row(sem, "  ".join("{" + ", ".join(sorted(e)) + "}" for e in exts) or "none")
    return table


def demo(
    kb: KbUrl = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Where exports are written.")] = Path(
        "out"
    ),
) -> None:
    """Run the main job: KB → import → extensions (both engines) → why → export."""
    with user_errors(), KnowledgeBase(kb) as store:
        out.rule(f"seewhy demo — knowledge base {store.url}")
        for name, (file, _) in DEMO_FRAMEWORKS.items():
            _ensure_imported(store, name, EXAMPLES / file)
        for name, (_, semantics) in DEMO_FRAMEWORKS.items():
            out.print(_extension_table(store, name, semantics))
        for name, arg, sem, mode in WHY:
            e = explain(store.snapshot(name), arg, sem, mode)
            verdict = "accepted" if e.accepted else "not accepted"
            out.print(Panel(e.to_text(), title=f"why is {arg} {verdict} under {sem} ({name})",
                            expand=False))  # fmt: skip
        out_dir.mkdir(parents=True, exist_ok=True)
        written = []
        for name in DEMO_FRAMEWORKS:
            doc = store.export_document(name)
            has_supports = bool(doc.supports)
            for fmt, spec in formats.FORMATS.items():
                if not spec.can_write or (fmt == "i23" and has_supports):
                    continue  # ICCMA'23 cannot express supports
                path = out_dir / f"{name}{spec.extensions[0]}"
                path.write_text(formats.write(doc, fmt), encoding="utf-8")
                written.append(path.name)
        out.print(f"exported to [bold]{out_dir}/[/]: {', '.join(written)}")
        out.print("next: [bold]seewhy kb list[/], [bold]seewhy why c -s GR -F thesis-fig2.1[/], "
                  "[bold]seewhy solve -p EE-PR -f data/examples/fig2_1.apx[/]")  # fmt: skip


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)
