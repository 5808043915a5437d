"""SDT-BP bench (thesis §5.4, Table 5.1): inpainting + denoising of a scikit-image picture.

Problem: ``--image`` (``camera`` by default; ``astronaut`` and ``chelsea`` are the
other two case studies, like the thesis's three; colour pictures are turned grey and
cropped to their central square) downscaled to ``--size``², ``--labels`` grey levels, a missing
rectangle (centre, a quarter of each side) and 5 % salt-and-pepper noise; data cost
``|f − I_p|`` on known pixels, 0 in the hole; linear smoothness ``s = 1`` (untruncated,
so the energy is convex and PyMaxflow's per-level min-cuts give the exact optimum).
Runs DT-BP (normal stopping, max 400 iterations), DT-BP with β = 30 early stopping,
SDT-BP with static B_conf = 80 and with dynamic B_conf = B_max/3 (both with β = 30),
and the exact solve; prints time, iterations, energy, gap to the optimum, the
thesis "acceleration" ``1 − t / t_DT-BP`` and the time ratio to the exact solve;
writes JSON and PNGs (Fig. 5.3 style; ``bench/sdtbp_<image>.png``, with ``_<size>`` unless
128).  ``--repeat N`` runs every method N times, in N rounds of all methods, and reports
each method's fastest run.  ``--threads N`` gives every method N cores: BP sweeps
each colour of the checkerboard with N threads, the min-cut deals its levels out to
N forked processes (default: all cores; ``--threads 1`` is the serial comparison).

    python bench/sdtbp.py --json bench/sdtbp.json [--image camera] [--size 128] [--labels 256]
        [--repeat 1] [--threads N]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib
import numba

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402
from skimage import data as pictures  # noqa: E402
from skimage.color import rgb2gray  # noqa: E402
from skimage.transform import resize  # noqa: E402

# Run as a script, bench/ comes first on sys.path and bench/perception.py would shadow
# the ``perception`` package; drop the folder before importing it.
OUT = Path(__file__).resolve().parent
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != OUT]

from perception.sdtbp import BPResult, belief_propagation, energy, grid_graph, warm_up  # noqa: E402
from perception.sdtbp.exact import exact_convex  # noqa: E402

BETA = 30
IMAGES = ("camera", "astronaut", "chelsea")


def grey_square(image: str) -> np.ndarray:
    """The scikit-image picture ``image`` in grey levels 0–255, central square crop."""
    picture = getattr(pictures, image)()
    if picture.ndim == 3:
        picture = rgb2gray(picture) * 255.0
    h, w = picture.shape
    side = min(h, w)
    top, left = (h - side) // 2, (w - side) // 2
    return picture[top : top + side, left : left + side].astype(float)


def make_problem(
    size: int, labels: int, seed: int = 0, image: str = "camera"
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return ``(clean, observed, hole)`` images in ``[0, labels)``; ``hole`` is boolean."""
    rng = np.random.default_rng(seed)
    clean = resize(grey_square(image), (size, size), anti_aliasing=True, preserve_range=True)
    clean = np.rint(clean * (labels - 1) / 255.0).astype(np.int64)
    observed = clean.copy()
    noise = rng.random(clean.shape)
    observed[noise < 0.025] = 0
    observed[noise > 0.975] = labels - 1
    hole = np.zeros(clean.shape, dtype=bool)
    hole[3 * size // 8 : 5 * size // 8, 3 * size // 8 : 5 * size // 8] = True
    return clean, observed, hole


def data_cost(observed: np.ndarray, hole: np.ndarray, labels: int) -> np.ndarray:
    """``D_p(f) = |f − I_p|`` on known pixels, 0 in the hole; shape ``(N, labels)``."""
    d = np.abs(np.arange(labels)[None, :] - observed.reshape(-1, 1)).astype(np.float32)
    d[hole.ravel()] = 0.0
    return d


def save_figures(stem: str, images: dict[str, np.ndarray], pruned: np.ndarray, labels: int) -> None:
    """Input / results / optimum panels and the SDT-BP pruning map (Fig. 5.3)."""
    fig, axes = plt.subplots(1, len(images) + 1, figsize=(3 * (len(images) + 1), 3.2))
    for ax, (name, img) in zip(axes, images.items(), strict=False):
        ax.imshow(img, cmap="gray", vmin=0, vmax=labels - 1)
        ax.set_title(name, fontsize=9)
    axes[-1].imshow(labels - 1 - pruned, cmap="gray", vmin=0, vmax=labels - 1)
    axes[-1].set_title("pruning map (dark = pruned)", fontsize=9)
    for ax in axes:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(OUT / f"sdtbp_{stem}.png", dpi=80)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, required=True)
    parser.add_argument("--image", choices=IMAGES, default="camera")
    parser.add_argument("--size", type=int, default=128)
    parser.add_argument("--labels", type=int, default=256)
    parser.add_argument(
        "--repeat", type=int, default=1,
        help="run every method this many times and keep its fastest run (the host is noisy)",
    )  # fmt: skip
    parser.add_argument(
        "--threads", type=int, default=numba.config.NUMBA_NUM_THREADS,
        help="cores for every method: BP's threads and the min-cut's forked workers "
        "(default: all)",
    )  # fmt: skip
    args = parser.parse_args()
    numba.set_num_threads(args.threads)

    _, observed, hole = make_problem(args.size, args.labels, image=args.image)
    data = data_cost(observed, hole, args.labels)
    graph = grid_graph(args.size, args.size)
    warm_up()

    settings = {
        "dtbp": {},
        "dtbp_beta": {"beta": BETA},
        "sdtbp_static": {"pruning": "static", "b_conf": 80.0, "beta": BETA},
        "sdtbp_dynamic": {"pruning": "dynamic", "beta": BETA},
    }
    runs: dict[str, BPResult] = {}
    exact: tuple[np.ndarray, float] | None = None
    for _ in range(args.repeat):  # rounds, so that every method meets the same host load
        for name, kwargs in settings.items():
            run = belief_propagation(data, graph, **kwargs)
            if name not in runs or run.seconds < runs[name].seconds:
                runs[name] = run
        solved = exact_convex(data, graph, workers=args.threads)
        if exact is None or solved[1] < exact[1]:
            exact = solved
    opt_labels, opt_seconds = exact
    optimum = energy(opt_labels, data, graph)
    result: dict[str, object] = {
        name: {"seconds": r.seconds, "iterations": r.iterations, "energy": r.energy}
        for name, r in runs.items()
    }
    result["maxflow"] = {"seconds": opt_seconds, "iterations": args.labels - 1, "energy": optimum}
    result["optimum_energy"] = optimum
    result["problem"] = {
        "image": args.image,
        "size": args.size,
        "labels": args.labels,
        "beta": BETA,
        "s": 1.0,
        "repeat": args.repeat,
        "threads": args.threads,
    }
    args.json.write_text(json.dumps(result, indent=2) + "\n")

    base = runs["dtbp"]
    table = Table(
        title=f"SDT-BP on {args.image} {args.size}² × {args.labels} labels (s = 1, linear), "
        f"fastest of {args.repeat} run(s) each, {args.threads} core(s)"
    )
    for col in ["method", "seconds", "iter", "stop", "energy", "gap to opt", "ΔE vs DT-BP",
                "accel. vs DT-BP", "accel. vs DT-BP β", "time / maxflow", "label ops"]:  # fmt: skip
        table.add_column(col, justify="right")
    for name, r in runs.items():
        stop = "converged" if r.converged else "β" if r.stopped_early else "max iter"
        table.add_row(
            name, f"{r.seconds:.3f}", str(r.iterations), stop, f"{r.energy:.0f}",
            f"{100 * (r.energy / optimum - 1):+.2f} %",
            f"{100 * (r.energy / base.energy - 1):+.2f} %",
            f"{100 * (1 - r.seconds / base.seconds):.2f} %",
            f"{100 * (1 - r.seconds / runs['dtbp_beta'].seconds):.2f} %",
            f"{r.seconds / opt_seconds:.2f}×",
            f"{r.label_ops:.3g}",
        )  # fmt: skip
    table.add_row("maxflow", f"{opt_seconds:.3f}", str(args.labels - 1), "exact",
                  f"{optimum:.0f}", "+0.00 %", f"{100 * (optimum / base.energy - 1):+.2f} %",
                  f"{100 * (1 - opt_seconds / base.seconds):.2f} %", "", "1.00×", "")  # fmt: skip
    Console(width=170).print(table)

    shape = (args.size, args.size)
    shown = observed.astype(float)
    shown[hole] = np.nan
    save_figures(
        args.image if args.size == 128 else f"{args.image}_{args.size}",
        {
            "input (hole + salt & pepper)": shown,
            "DT-BP": runs["dtbp"].labels.reshape(shape),
            "SDT-BP dynamic": runs["sdtbp_dynamic"].labels.reshape(shape),
            "optimum (maxflow)": opt_labels.reshape(shape),
        },
        runs["sdtbp_dynamic"].pruned.reshape(shape),
        args.labels,
    )


if __name__ == "__main__":
    main()
