"""Learning-curve figures like thesis Fig. 2.10–2.15 and 3.7–3.8."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def pyplot():
    """matplotlib's pyplot on the Agg backend (files, no display), imported on first
    use: it takes about 0.4 s, which every ``seewhy`` command would otherwise pay."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def learning_curves(result: dict[str, Any], path: Path) -> None:
    """Accuracy (successes / attempts) against attempts for every method of an
    :func:`learners.evaluate.evaluate` result, ceilings dashed."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, r in result["methods"].items():
        if "accuracy_curve" in r:
            curve = r["accuracy_curve"]
            ax.plot(range(1, len(curve) + 1), curve, label=name.upper())
    for name, r in result["ceilings"].items():
        curve = r["accuracy_curve"]
        ax.plot(range(1, len(curve) + 1), curve, "--", color="grey", label=name)
    ax.set_xlabel("recovery attempts" if result["ceilings"] else "instances")
    ax.set_ylabel("accuracy")
    ax.set_ylim(0, 1)
    reading = "" if result.get("table", "joint") == "joint" else f", {result['table']} table"
    reading += ", multi-success" if result.get("successes") == "multi" else ""
    task = f"scenario {result['task']}" if result["ceilings"] else result["task"]
    ax.set_title(f"{task}{reading}: {result['runs']} runs")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
