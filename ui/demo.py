"""``seewhy demo``: the main job, end to end on one KB.

1. *Reasoning*: creates (or opens) the KB, imports the thesis's example
   frameworks (Fig. 2.1, an AF, and Fig. 2.3, a BAF) from ``data/examples``,
   computes their extensions with both engines cross-checked and prints
   why-explanations.
2. *Learning* (chapter 3): AABL learns the robot failure-recovery scenario 1
   online, is checkpointed to the KB (framework ``demo:recovery-aabl``) and
   explains one prediction.
3. *Explain what you see* (§6.5.3): synthetic objects of a few categories
   train the part segmenter and AABL (:class:`perception.recognise.Recogniser`,
   framework ``see:aabl``); a held-out complete object and an occluded one
   (§6.5.3.1) are recognised, their part facts written to the KB, and the
   answers explained. Then an expert's labelled clouds of a category the
   recogniser has never seen (a lamp) are written as ``seewhy data synth``
   writes them, read back and taught as ``seewhy see-teach`` does (§6.4:
   new categories and parts at any time), and a held-out lamp is recognised.
   *Real scans* (3b, §4.3.5): Local-HDP (:class:`perception.agent.PerceptionAgent`,
   as ``seewhy perceive teach`` / ``ask`` run it) is taught two rotated, cropped
   views of each real object in ``data/pointclouds/good`` and asked a third; the
   answers go to the KB as ``like_category`` facts, the model to ``--out``.
4. *Expert injection* (§6.1): a body-only mug that is mis-recognised gets an
   expert's "some mugs have no handle" argument; it is then recognised, the
   explanation cites the argument and its author; retracting it restores the
   old answer.
5. *Export*: every framework of the demo in every writable format to ``--out``.
6. How to open the expert app on the same KB.

Everything is seeded, so two runs print the same; the second reuses what the
first imported (and re-checkpoints the learners). ``--quick`` trains on fewer
objects (the test suite's smoke run) but runs every step.
"""

from __future__ import annotations

import random
import time
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.panel import Panel
from rich.progress import Progress
from rich.table import Table

from kb import formats
from kb.errors import NotFoundError
from kb.store import KnowledgeBase
from learners.aabl import AABL
from learners.evaluate import run_once
from learners.explain import explain_prediction
from learners.scenarios import BEHAVIOURS, scenario
from perception.agent import PerceptionAgent, synthetic_dictionary
from perception.features import read_view
from perception.real_views import read_scans, rotated_crops
from perception.recognise import FRAMEWORK as SEE_FRAMEWORK
from perception.recognise import Recogniser, add_expert_argument, occlude, parts_of_points
from perception.render import render_segmentations, word_leaning
from perception.synthetic import generate_dataset, write_labelled
from reasoning import extensions
from reasoning.explanation import explain
from ui.cli_kb import KbUrl, require_folder, user_errors

EXAMPLES = Path(__file__).resolve().parent.parent / "data" / "examples"
REAL_SCANS = EXAMPLES.parent / "pointclouds" / "good"
REAL_WORDS = {"quick": 40, "full": 90}  # dictionary size of the real-scan agent
DEMO_FRAMEWORKS = {
    "thesis-fig2.1": ("fig2_1.apx", ("GR", "CO", "PR", "ST", "SST", "ID")),
    "thesis-fig2.3": ("fig2_3.apx", ("CAD", "CPR", "DPR", "SPR")),
}
WHY = (("thesis-fig2.1", "c", "GR", "credulous"), ("thesis-fig2.1", "a", "GR", "credulous"),
       ("thesis-fig2.1", "a", "PR", "credulous"))  # fmt: skip

RECOVERY_FRAMEWORK = "demo:recovery-aabl"
SEE_CATEGORIES = {
    "quick": ["mug", "cup", "bottle"],
    "full": ["mug", "cup", "bottle", "bowl", "can", "hammer"],
}
SEE_INSTANCES = {"quick": (2, 1), "full": (3, 2)}  # (instances per category, views each)
NEW_CATEGORY = "lamp"  # taught from labelled files after the others (§6.4 open-ended)
EXPERT = "mugs_without_handle"
EXPERT_ACTOR = "dr-mug"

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


def _recovery(store: KnowledgeBase, attempts: int = 200) -> None:
    """AABL learns failure-recovery scenario 1 online (Algorithm 3.1 with the
    environment of §2.4.10), is checkpointed to the KB and explains a prediction."""
    sc = scenario("1")
    stream = sc.stream(random.Random(3), attempts)
    learner = AABL(seed=1)
    hits = sum(run_once(learner, stream, BEHAVIOURS))
    txid = learner.save(store, RECOVERY_FRAMEWORK, actor="demo")
    size = learner.size()
    out.print(
        f"AABL on {sc.name}: {hits}/{attempts} first guesses right; {size['nodes']} nodes, "
        f"{size['marked']} pruned; checkpointed to [bold]{RECOVERY_FRAMEWORK}[/] (tx {txid})"
    )
    x = {f"loc{i}": "none" for i in range(1, sc.locations + 1)} | {"loc5": "red-ball"}
    e = explain_prediction(learner, x)
    out.print(Panel(e.to_text(), title=f"why {e.prediction} for {x['loc5']} at loc5", expand=False))


def _train_recogniser(quick: bool) -> Recogniser:
    mode = "quick" if quick else "full"
    per_category, views = SEE_INSTANCES[mode]
    train = generate_dataset(SEE_CATEGORIES[mode], per_category, views, seed=0)
    rec = Recogniser()
    with Progress(console=out, transient=True) as progress:
        task = progress.add_task("teaching parts and AABL", total=len(train))
        for v in train:
            rec.teach_view(v)
            progress.advance(task)
    out.print(
        f"taught {len(train)} complete views of {', '.join(SEE_CATEGORIES[mode])}: "
        f"{len(rec.segmenter.labels)} (category, part) models, AABL {rec.learner.size()['nodes']}"
        " nodes"
    )
    return rec


def _see(store: KnowledgeBase, rec: Recogniser) -> None:
    """A held-out complete mug and an occluded one: facts into the KB, explained."""
    mug = generate_dataset(["mug"], per_category=1, views=1, seed=3)[0]
    cut = occlude(mug.points, np.random.default_rng(2))
    for name, points in (("demo-mug", mug.points), ("demo-mug-occluded", cut)):
        seen = rec.see(points, store, name)
        facts = ", ".join(f"{f.part} like a {f.like} ({f.share:.0%})" for f in seen.facts)
        out.print(
            Panel(
                f"{len(points)} points; parts: {facts}\n{seen.text}",
                title=f"{name} (a held-out mug) → {seen.category}",
                expand=False,
            )
        )


def _teach_new_category(store: KnowledgeBase, model_dir: Path, out_dir: Path) -> Recogniser:
    """§6.4 open-ended: two labelled clouds of a category the recogniser has not seen,
    written in ``seewhy data synth``'s layout, read back and taught as ``seewhy
    see-teach`` does; a held-out one is then recognised. Returns the recogniser as
    saved, attached to the KB."""
    views = generate_dataset([NEW_CATEGORY], per_category=2, views=1, seed=0)
    names = list(views[0].part_names)
    files = write_labelled(views, out_dir / "labelled")
    folder = files[0].parent
    clouds = [read_view(path) for path in files]
    taught = [(c.points, parts_of_points(c.labels, names), c.normals) for c in clouds]
    rec = Recogniser.teach_saved(model_dir, store, NEW_CATEGORY, taught, actor="demo")
    rec.learner.attach(store, SEE_FRAMEWORK)
    out.print(
        f"an expert's labelled {NEW_CATEGORY}s ({', '.join(names)}), taught as "
        f"[bold]seewhy see-teach {_shown(folder)}/*.pcd --model {_shown(model_dir)}[/]: "
        f"the recogniser knows {rec.known_text()}"
    )
    held = generate_dataset([NEW_CATEGORY], per_category=1, views=1, seed=3)[0]
    seen = rec.see(held.points, store, f"demo-{NEW_CATEGORY}")
    title = f"demo-{NEW_CATEGORY} (a held-out {NEW_CATEGORY}) → {seen.category}"
    out.print(Panel(seen.text, title=title, expand=False))
    return rec


def _real_scans(store: KnowledgeBase, model_dir: Path, quick: bool) -> None:
    """Local-HDP on the real GOOD scans: 2 taught views each, a third asked."""
    clouds = read_scans(REAL_SCANS)
    rng = np.random.default_rng(0)
    agent = PerceptionAgent.new(synthetic_dictionary(REAL_WORDS["quick" if quick else "full"]))
    with Progress(console=out, transient=True) as progress:
        task = progress.add_task("teaching Local-HDP real scans", total=3 * len(clouds))
        for name, points in clouds.items():
            for view in rotated_crops(points, rng, 2):
                agent.teach(view, name)
                progress.advance(task)
        explained = {}
        for name, points in clouds.items():
            explained[name] = agent.explained(rotated_crops(points, rng, 1)[0])
            progress.advance(task)
    answers = {name: answer for name, (answer, _) in explained.items()}
    with store.transaction(source="perception", note="demo: real scans asked") as tx:
        for name, (answer, evidence) in explained.items():
            agent.record(tx, f"demo-real-{name}", answer, evidence)
    agent.save(model_dir, store, actor="demo")
    right = [n for n, a in answers.items() if a.label == n]
    wrong = [f"{n} → {a.label}" for n, a in answers.items() if a.label != n]
    out.print(
        f"Local-HDP taught 2 views of each real scan ({', '.join(clouds)}), asked a new view "
        f"of each: {len(right)}/{len(clouds)} right"
        + (f" (wrong: {', '.join(wrong)})" if wrong else "")
        + f"; model saved to {model_dir}"
    )
    closest = min(answers, key=lambda n: answers[n].margin)
    answer, evidence = explained[closest]
    picture = render_segmentations(
        [word_leaning(evidence, f"a new view of {closest}")], model_dir.parent / "real-closest.png"
    )
    why = answer.text(f"a new view of {closest}", agent.learner.views)
    title = f"the closest call: {closest} → {answer.label}"
    out.print(Panel(f"{why}\n{evidence.text()} (drawn in {picture})", title=title, expand=False))


def _expert(store: KnowledgeBase, rec: Recogniser) -> None:
    """§6.1: inject "some mugs have no handle", see it work, retract it."""
    if any(a.name == EXPERT for a in store.arguments(SEE_FRAMEWORK)):
        store.retract_argument(SEE_FRAMEWORK, EXPERT, actor="demo")  # left by an interrupted run
    for seed in range(4, 20):
        mug = generate_dataset(["mug"], per_category=1, views=1, seed=seed)[0]
        body = mug.points[np.asarray(mug.part_names)[mug.parts] == "body"]
        before = rec.see(body, store, f"demo-handleless-mug-{seed}")
        if before.category != "mug":
            break
    else:
        out.print("[yellow]every body-only mug tried is already recognised; no expert needed[/]")
        return
    out.print(f"[bold]before[/]: a mug without handle (seed {seed}) → {before.text}")
    premises = sorted(f"{k}={v}" for k, v in before.features.items())
    txid = add_expert_argument(
        store, EXPERT, premises, "mug", label="some mugs have no handle", actor=EXPERT_ACTOR
    )
    out.print(
        f"expert [bold]{EXPERT_ACTOR}[/] adds '{EXPERT}': {' ∧ '.join(premises)} → mug, "
        f"attacking the learned supporters {', '.join(premises)} (tx {txid})"
    )
    after = rec.see(body, store, f"demo-handleless-mug-{seed}")
    out.print(f"[bold]with the expert argument[/]: → {after.text}")
    store.retract_argument(SEE_FRAMEWORK, EXPERT, actor=EXPERT_ACTOR)
    again = rec.see(body, store, f"demo-handleless-mug-{seed}")
    out.print(
        f"[bold]retracted[/]: → {again.category} (as before: {again.category == before.category})"
    )


def _shown(path: Path) -> Path:
    """``path`` relative to the working directory when it lies under it."""
    return path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path


def _export(store: KnowledgeBase, names: list[str], out_dir: Path) -> list[str]:
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in names:
        doc = store.export_document(name)
        has_supports = bool(doc.supports)
        for fmt, spec in formats.FORMATS.items():
            if not spec.can_write or (fmt == "i23" and has_supports):
                continue  # ICCMA'23 cannot express supports
            path = out_dir / f"{name.replace(':', '-')}{spec.extensions[0]}"
            path.write_text(formats.write(doc, fmt), encoding="utf-8")
            written.append(path.name)
    return written


def demo(
    kb: KbUrl = None,
    out_dir: Annotated[Path, typer.Option("--out", help="Where exports are written.")] = Path(
        "out"
    ),
    quick: Annotated[
        bool, typer.Option("--quick", help="Fewer training objects; every step still runs.")
    ] = False,
) -> None:
    """Run the main job: reasoning, learning, explained recognition, expert, export."""
    require_folder(out_dir, "--out")
    start = time.perf_counter()
    with user_errors(), KnowledgeBase(kb) as store:
        out.rule(f"seewhy demo — knowledge base {store.url}")
        out.rule("1. reasoning: the thesis's example frameworks")
        for name, (file, _) in DEMO_FRAMEWORKS.items():
            _ensure_imported(store, name, EXAMPLES / file)
        for name, (_, semantics) in DEMO_FRAMEWORKS.items():
            out.print(_extension_table(store, name, semantics))
        for name, arg, sem, mode in WHY:
            e = explain(store.snapshot(name), arg, sem, mode)
            verdict = "accepted" if e.accepted else "not accepted"
            out.print(Panel(e.to_text(), title=f"why is {arg} {verdict} under {sem} ({name})",
                            expand=False))  # fmt: skip
        out.rule("2. learning: AABL on robot failure recovery (chapter 3)")
        _recovery(store)
        out.rule("3. explain what you see: parts → KB facts → AABL (§6.5.3)")
        rec = _train_recogniser(quick)
        rec.save(out_dir / "see-model", store)
        rec.learner.attach(store, SEE_FRAMEWORK)
        out.print(f"segmenter saved to {out_dir / 'see-model'}; AABL to [bold]{SEE_FRAMEWORK}[/]")
        _see(store, rec)
        rec = _teach_new_category(store, out_dir / "see-model", out_dir)
        out.rule("3b. real scans: Local-HDP taught on site (§4.3.5)")
        _real_scans(store, out_dir / "perceive-model", quick)
        out.rule("4. expert injection (§6.1)")
        _expert(store, rec)
        out.rule("5. export")
        names = [*DEMO_FRAMEWORKS, RECOVERY_FRAMEWORK, SEE_FRAMEWORK]
        written = _export(store, names, out_dir)
        out.print(f"exported to [bold]{out_dir}/[/]: {', '.join(written)}")
        out.rule("6. next")
        out.print(
            "open the expert app on this KB (its See and Categories pages use the models above): "
            f"[bold]SEEWHY_SEE_MODEL={out_dir / 'see-model'} "
            f"SEEWHY_PERCEIVE_MODEL={out_dir / 'perceive-model'} seewhy ui --kb {store.url}[/]"
        )
        out.print("more: [bold]seewhy kb list[/], [bold]seewhy why c -s GR -F thesis-fig2.1[/], "
                  f"[bold]seewhy solve -p EE-PR -f {_shown(EXAMPLES / 'fig2_1.apx')}[/], "
                  "[bold]seewhy see --help[/], [bold]seewhy why demo-mug-occluded --object[/], "
                  "[bold]seewhy kb facts[/], "
                  f"[bold]seewhy perceive ask {_shown(REAL_SCANS / 'vase.pcd')} "
                  f"--model {out_dir / 'perceive-model'}[/]")  # fmt: skip
        out.print(f"[dim]demo done in {time.perf_counter() - start:.0f} s[/]")


def register(app: typer.Typer) -> None:
    app.command("demo")(demo)
