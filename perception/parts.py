"""Open-ended part segmentation with Local-HDP (thesis §6.4.1–6.4.4).

Feature layer (§6.4.1–6.4.2): voxel-grid keypoints; each keypoint is a
*document* — its local-to-global spin image (support = the whole object)
concatenated with its global-to-local pinpoint descriptor (Eq. 6.2–6.4).
There is no dictionary: each bin is a word, and its value, quantised to an
integer count (``quantum`` counts per descriptor), is how often the word
occurs. Topic layer (§6.4.3): one online HDP per (category, part) label,
updated only with the documents of that part, so parts and categories can be
taught at any time. A keypoint gets the label whose model gives it the
highest variational bound (Wang et al.'s per-document likelihood, §6.4.4);
every point takes the label of its nearest keypoint.

Why not :class:`perception.local_hdp.LocalHDP` directly: it updates its model
with one document per step, whereas a part receives tens of keypoint
documents from every view; here they form one chunk of the online update
(Algorithm 4.1's minibatch), and the bound of every document under every
label is computed in one batched :func:`perception.hdp.doc_e_step`. The
hyper-parameters are :class:`perception.local_hdp.HDPConfig`'s.

Normals: the spin image's axis is the keypoint's surface normal. A cloud
that carries its surface's normals (a whole model sampled from its mesh, as
the thesis's ShapeNet and ball-pivoted clouds are; :attr:`View.normals`) uses
them; others (camera views) estimate them by PCA of 12 neighbours. On whole
models of 2,048 points the estimate fails where a part is about as thin as the
point spacing — 42 % of a table's and 47 % of a chair's estimated normals lie
more than 30° off the surface's — and validation mIoU (seed 1, whole models,
8 instances, 2-fold, voxel 0.035) rose from 0.869 to 0.904 with the models'
own normals (bowl 0.66 → 0.85, chair 0.64 → 0.73; knife 0.94 → 0.91). They
are used as given (outward); flipping them towards the centroid, as the
estimate is, gave 0.901.

Keypoint voxel on whole models. Every point takes its nearest keypoint's
label, so the voxel caps the mIoU even when every keypoint is labelled
right: on whole models of 2,048 points (seed 3, 12 instances, true labels
at the keypoints) the cap is 0.917 at voxel 0.07 (≈ 230 keypoints), 0.969
at 0.035 (≈ 720) and 0.985 at 0.025 (≈ 1,130); bowl's thin foot is the most
affected, at 0.61, 0.87 and 0.95. The thesis's §6.1 reads the same way: it
down-samples with the voxel grid and describes "each point in the
point-cloud" (the down-sampled one). Validation mIoU (seeds 1 and 3,
8 and 12 instances, 2-fold): 0.900 / 0.882 at 0.035, 0.916 / 0.907 at
0.025, 0.922 / 0.904 at 0.02 (≈ 1,370 keypoints, 30 % more time). So the
whole-model part benchmark uses 0.025 (``bench/parts.py --voxel``); camera
views keep the default 0.07, which was chosen on them. For the occlusion
experiment's recognisers 0.025 did not help on the benchmark's draw
(``bench/RESULTS.md``, stop 18).

Metrics (§6.5.2): per-part IoU and the mean over a category's parts with the
ShapeNet convention — a part absent from both prediction and truth has IoU 1.

Parameters were checked on a validation set only (synthetic seed 1, all 13
categories, 4 instances × 2 views, 2-fold by instance; the benchmarks use
seeds 0 and 2). With Eq. 6.4 read as ``max(0, 1 − d/l)²``
(:mod:`perception.good`) mean mIoU rose from 0.710 to 0.751; voxel size
(0.05/0.1), spin image width (4/6/12), pinpoint bins (4/8/10), quantum
(30/120/240), the pinpoint share of the counts (0/0.25/0.5/2), HDP η
(0.1/2), T (1/2), K (30), α (0.1), γ (5/20), several passes or smaller
chunks all stayed within 0.71–0.77, inside the noise of this small
validation set, so the defaults are kept (these sweeps predate the
learning-rate fix below).

Learning rate (Algorithm 6.1, Eq. 6.13–6.16; ``PartSegmenter.corpus_average``,
on by default). A part's corpus grows view by view, and its documents arrive
in chunks of unequal size (a view's part rows split by ``chunk``, leaving
remainders of a few documents). With Eq. 4.5's D = |c| (documents taught so
far) and ρ = (τ0 + t0)^−κ, κ = 0.6, τ0 = 1, chunk t's documents end up in λ with
weight ρ_t |c_t| / B_t Π_{s>t}(1 − ρ_s): on a validation table top, a
2-document remainder counted ×17 and the first view's documents ×0.02 — the
model remembered a handful of recent keypoints. With ``corpus_average`` the
step is ρ_t = B_t / |c_t| after restating the previous estimate for the grown
corpus (see :class:`perception.hdp.OnlineHDP`): κ = 1 with t0 counted in
documents (inside the thesis's κ ∈ (0.5, 1], and Eq. 6.16 holds), which makes
λ = η + Σ over all of the part's documents of Eq. 4.5's statistics, each
document once. Validation (seed 1, 13 categories, 2 views, 2-fold by
instance; keypoint accuracy / mIoU): 4 instances 0.882 / 0.751 → 0.894 /
0.766, 6 instances 0.896 / 0.774 → 0.911 / 0.787 (mug 0.48 → 0.68); with
frame search 0.920 / 0.803 → 0.936 / 0.829. A 5-nearest-neighbour vote on
the same documents reaches 0.902 (4 instances) / 0.935 (6): after the fix the
HDPs are within 1–2 points of it, and the rest of the gap to the mIoU goal is
the features' (chair and knife, whose pinpoint frames flip between views, are
hard for the 5-NN too: 0.67 and 0.49 at 4 instances; bowl's 6-point foot caps
it at 0.79 even with every keypoint right). No gain, kept as options:
re-sweeping a view (``passes`` > 1, exact chunk replacement, 0.756–0.760),
κ = 1 with τ0 = 1 and the old per-chunk counter (0.754), scoring by the plug-in
predictive likelihood (``score="predictive"``, 0.765) or by Eq. 4.3's bound
with the 1/|c| share of the corpus terms (``score="eq4.3"``, worse on table,
bottle and hammer), η ∈ {0.1, 2, 20}, γ = 5, T = 1, a stronger random λ
initialisation.

Beyond the thesis, ``PartConfig.frame_search`` (off by default): on partial
single views GOOD's sign rule flips the PCA frame between views of the same
object (a chair's back lands at +x in some views and at −x in others), and
the pinpoint descriptor — which the thesis computes on complete, aligned
ShapeNet models — then contradicts itself across views. With the option, a
taught view's pinpoint frame is the one of the four PCA sign choices
(:data:`FRAMES`) under which the category's existing part models explain its
true labels best, and a view to segment takes the frame whose best labels
have the highest total bound. Validation mIoU 0.751 → 0.803 (knife 0.43 →
0.91, table 0.67 → 0.77, chair 0.34 → 0.51; mug 0.62 → 0.53).

On whole models, GOOD's sign rule is stable: the sign-only frame search does not
change validation mIoU (0.897 against 0.898, seed 3). What varies there is the
*order* of the PCA axes. A table's second and third eigenvalues are close, so
its vertical is axis 2 for some instances and axis 3 for others, which permutes
its pinpoint descriptors. That is the main loss on tables, the worst category.
A prototype that also searched over the swap of axes 2 and 3 gave a table gain
on one split (0.653 → 0.704) and none on the other, so it is not included
(``bench/RESULTS.md``, "Checked at stop 17").
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from perception.good import pinpoint_descriptors
from perception.hdp import Documents, OnlineHDP, doc_e_step
from perception.keypoints import length_unit, surface_normals, voxel_keypoints
from perception.local_hdp import HDPConfig
from perception.model_files import ModelFormatError, blob_name, reading_model
from perception.spin_image import local_to_global_spin_images, spin_images
from perception.synthetic import View

Label = tuple[str, str]
"""(category, part)."""


@dataclass(frozen=True)
class PartConfig:
    """Feature-layer parameters; ``voxel`` is a fraction of the view extent.

    ``quantum``: counts carried by the spin image of a keypoint;
    ``pinpoint_weight``: the pinpoint descriptor's counts relative to it;
    ``frame_search``: choose the pinpoint frame among the four PCA sign
    choices by likelihood (an extension, see the module notes);
    ``spin_support``: ``None`` for the local-to-global spin image (support =
    the whole object, §6.4.1), or a support length as a fraction of the view
    extent — a *local* spin image, an extension for occluded objects (a cut
    then changes only the keypoints near it; see ``bench/RESULTS.md``);
    ``unit``: the length the relative sizes are fractions of, when the clouds'
    scale is known (:func:`perception.keypoints.length_unit`; ``None``: the
    visible cloud's extent). The local-to-global support is then ``unit``."""

    voxel: float = 0.07
    image_width: int = 8
    pinpoint_bins: int = 6
    quantum: float = 60.0
    normal_k: int = 12
    pinpoint: bool = True
    pinpoint_weight: float = 1.0
    frame_search: bool = False
    spin_support: float | None = None
    unit: float | None = None


@dataclass(frozen=True)
class PointDocuments:
    """Keypoint indices into the cloud and their word counts ``(M, V)``."""

    keypoints: np.ndarray
    counts: np.ndarray


FRAMES = ((1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0))
"""Sign choices of the pinpoint frame's X and Y axes (see :func:`pinpoint_descriptors`)."""


def point_documents(
    points: np.ndarray,
    config: PartConfig = PartConfig(),
    frames: Sequence[tuple[float, float]] = ((1.0, 1.0),),
    normals: np.ndarray | None = None,
) -> PointDocuments | list[PointDocuments]:
    """§6.4.1–6.4.2: one bag of words per voxel-grid keypoint — the spin image
    bins, then (with ``config.pinpoint``) the pinpoint bins, the spin image
    scaled to carry ``quantum`` counts and the pinpoint descriptor
    ``pinpoint_weight · quantum``, rounded to integers. With several
    ``frames`` (pinpoint axis signs) a list, one per frame, sharing the spin block.
    ``normals``: the cloud's own normals (a whole model's), else estimated
    (:func:`perception.keypoints.surface_normals`)."""
    normals = surface_normals(points, normals, config.normal_k)
    unit = length_unit(points, config.unit)
    keys = voxel_keypoints(points, config.voxel * unit)
    if config.spin_support is None:
        spin = local_to_global_spin_images(points, normals, keys, config.image_width, support=unit)
    else:
        support = config.spin_support * unit
        spin = spin_images(points, normals, keys, support, config.image_width, -1.0)
    out = []
    for signs in frames:
        blocks = [spin]
        if config.pinpoint:
            pin = pinpoint_descriptors(points, keys, config.pinpoint_bins, signs)
            blocks.append(pin * (config.pinpoint_weight / 3.0))
        out.append(PointDocuments(keys, np.rint(np.concatenate(blocks, axis=1) * config.quantum)))
    return out[0] if len(frames) == 1 else out


def vocab_size(config: PartConfig) -> int:
    """Number of words V: (w+1)(2w+1) spin bins plus 3·n² pinpoint bins."""
    w, n = config.image_width, config.pinpoint_bins
    return (w + 1) * (2 * w + 1) + (3 * n * n if config.pinpoint else 0)


@dataclass(frozen=True)
class Segmentation:
    """Labels per point (index into ``labels``), per keypoint, and the keypoints'
    log-likelihood under each label ``(M, len(labels))``."""

    labels: list[Label]
    point_labels: np.ndarray
    keypoints: np.ndarray
    keypoint_labels: np.ndarray
    loglik: np.ndarray

    def point_parts(self) -> list[Label]:
        return [self.labels[i] for i in self.point_labels]


def _docs(counts: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    return [(np.flatnonzero(c), c[np.flatnonzero(c)]) for c in counts]


@dataclass
class PartSegmenter:
    """Open-ended part segmenter: one online HDP per (category, part) (§6.4.3).

    ``passes``: update sweeps over each taught view's documents (Algorithm
    6.1's "while stopping criterion is not met"; 1 = one online step per chunk;
    with ``corpus_average`` a later sweep replaces each chunk's earlier share).
    ``corpus_average``: the step size for a growing corpus (module notes,
    :class:`perception.hdp.OnlineHDP`); off gives ρ = (τ0 + t0)^−κ per chunk.
    ``score``: how a keypoint's fit to a label is measured — ``"bound"``, Wang
    et al.'s per-document variational bound (§6.4.4); ``"eq4.3"``, that bound plus
    the 1/|c| share of the corpus-level terms (Eq. 4.3); ``"predictive"``,
    Σ_n log Σ_k θ̄_k E[φ_k,w_n] with θ̄ the document's expected topic mixture."""

    config: PartConfig = PartConfig()
    hdp: HDPConfig = HDPConfig(K=10, T=4, max_iter=40)
    seed: int = 0
    chunk: int = 64
    passes: int = 1
    corpus_average: bool = True
    score: str = "bound"
    models: dict[Label, OnlineHDP] = field(default_factory=dict)
    documents: dict[Label, int] = field(default_factory=dict)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def _documents(
        self, points: np.ndarray, normals: np.ndarray | None = None
    ) -> list[PointDocuments]:
        """:func:`point_documents` in every frame searched (one unless
        ``config.frame_search``), remembered for the last few clouds (a view
        the teacher corrects is taught right after it was segmented)."""
        points = np.ascontiguousarray(points, dtype=float)
        digest = hashlib.blake2b(points.tobytes(), digest_size=16)
        if normals is not None:
            digest.update(np.ascontiguousarray(normals, dtype=float).tobytes())
        key = (points.shape, normals is None, digest.digest(), self.config)
        if key not in self._cache:
            while len(self._cache) >= 4:
                self._cache.pop(next(iter(self._cache)))
            search = self.config.frame_search and self.config.pinpoint
            frames = FRAMES if search else FRAMES[:1]
            docs = point_documents(points, self.config, frames, normals)
            self._cache[key] = docs if search else [docs]
        return self._cache[key]

    @property
    def labels(self) -> list[Label]:
        return list(self.models)

    def parts_of(self, category: str) -> list[str]:
        return [p for c, p in self.models if c == category]

    def _model(self, label: Label) -> OnlineHDP:
        if label not in self.models:
            self.models[label] = self._new_model(self.seed + 7919 * len(self.models))
            self.documents[label] = 0
        return self.models[label]

    def _new_model(self, seed: int) -> OnlineHDP:
        """The model of a newly taught label."""
        return OnlineHDP(
            vocab_size(self.config),
            seed=seed,
            corpus_average=self.corpus_average,
            **asdict(self.hdp),
        )

    def teach(
        self,
        points: np.ndarray,
        parts: Sequence[str],
        category: str,
        normals: np.ndarray | None = None,
    ) -> None:
        """Teach a labelled cloud: ``parts[i]`` names point ``i``'s part. Each
        part's keypoint documents update only that part's model (new labels are
        created on the fly), in chunks of ``chunk`` with |c| = documents so far.
        ``normals``: the cloud's own surface normals, if it has them."""
        frames = self._documents(points, normals)
        names = np.asarray(parts, dtype=object)[frames[0].keypoints]
        docs = frames[0]
        known = [(category, str(p)) in self.models for p in names]
        if len(frames) > 1 and any(known):
            # Frame search: teach in the frame where this category's models
            # already explain the true labels best (aligns views to one frame).
            labels = list(dict.fromkeys(lab for lab in self.labels if lab[0] == category))
            col = np.array(
                [
                    labels.index((category, str(p))) if k else -1
                    for p, k in zip(names, known, strict=True)
                ]
            )
            rows = np.flatnonzero(col >= 0)
            scores = [
                self.loglik(f.counts[rows], labels)[np.arange(len(rows)), col[rows]].sum()
                for f in frames
            ]
            docs = frames[int(np.argmax(scores))]
        for part in dict.fromkeys(names):
            self._learn((category, str(part)), docs.counts[names == part])

    def _learn(self, label: Label, rows: np.ndarray) -> None:
        """Update ``label``'s model with its new documents ``rows``: one online step
        per chunk of ``chunk`` (Algorithm 6.1), |c| = the label's documents so far."""
        model = self._model(label)
        stats: list = []
        for sweep in range(self.passes):
            for i, start in enumerate(range(0, len(rows), self.chunk)):
                batch = rows[start : start + self.chunk]
                if sweep == 0:
                    self.documents[label] += len(batch)
                revisit = self.corpus_average and sweep > 0
                model.update(_docs(batch), self.documents[label], stats[i] if revisit else None)
                if self.corpus_average:
                    order = model.last_order
                    stats = [(b[order], s[order]) for b, s in stats]
                    if sweep == 0:
                        stats.append(model.last_stats)
                    else:
                        stats[i] = model.last_stats

    def teach_view(self, view: View) -> None:
        """:meth:`teach` with a synthetic view's own part names (and normals)."""
        parts = [view.part_names[i] for i in view.parts]
        self.teach(view.points, parts, view.category, view.normals)

    def loglik(self, counts: np.ndarray, labels: Sequence[Label]) -> np.ndarray:
        """Score (``self.score``; the variational bound by default) of each document
        under each label ``(M, L)``: one document step over every (document,
        label) pair."""
        eb = np.stack([self.models[lab].elog_beta() for lab in labels])  # (L, K, V)
        es = np.stack([self.models[lab].elog_sticks() for lab in labels])  # (L, K)
        h, docs = self.hdp, Documents.from_counts(counts)
        est = doc_e_step(eb, es, docs, h.alpha, h.T, h.max_iter, h.var_converge)
        out = est.bound
        if self.score == "predictive":
            lam = np.stack([self.models[lab].lam for lab in labels])
            mean_phi = lam / lam.sum(axis=2, keepdims=True)  # E[φ_kw] (L, K, V)
            theta = np.einsum("bt,btk->bk", est.topic_counts, est.var_phi)
            theta /= np.maximum(theta.sum(axis=1, keepdims=True), 1e-300)
            pair = np.repeat(np.arange(len(theta)), np.diff(est.offsets))  # each ζ row's pair
            entry = docs.ptr[pair // len(labels)] + np.arange(len(pair)) - est.offsets[pair]
            pw = np.einsum(
                "rk,rk->r", theta[pair], mean_phi[pair % len(labels), :, docs.words[entry]]
            )
            out = np.bincount(pair, docs.counts[entry] * np.log(np.maximum(pw, 1e-300)), len(theta))
        out = out.reshape(len(counts), len(labels))
        if self.score == "eq4.3":
            share = [
                self.models[lab].corpus_bound() / max(self.documents[lab], 1) for lab in labels
            ]
            out += np.asarray(share)[None, :]
        return out

    def save(self, directory: str | Path) -> dict[tuple[str, str], Path]:
        """Write ``parts.json`` (configs, labels, document counts, blob names) and one
        blob per label, named after what it holds
        (:func:`perception.model_files.blob_name`, as Local-HDP's); returns label → blob."""
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        paths = {}
        for (category, part), model in self.models.items():
            documents = np.array(self.documents[category, part])
            state = {"category": np.array(category), "part": np.array(part),
                     "documents": documents, **model.state()}  # fmt: skip
            paths[category, part] = directory / blob_name("parts", state)
            np.savez(paths[category, part], **state)
        header = {
            "config": asdict(self.config),
            "hdp": asdict(self.hdp),
            "seed": self.seed,
            "chunk": self.chunk,
            "passes": self.passes,
            "corpus_average": self.corpus_average,
            "score": self.score,
            "labels": [[*lab, self.documents[lab], paths[lab].name] for lab in self.models],
        }
        (directory / "parts.json").write_text(json.dumps(header, indent=1))
        return paths

    @classmethod
    def load(cls, directory: str | Path, blobs: list[str] | None = None) -> PartSegmenter:
        """The segmenter saved in ``directory``; with ``blobs`` (file names there), the
        labels those blobs hold instead of the ones it was saved with."""
        directory = Path(directory)
        if not (directory / "parts.json").is_file():
            raise FileNotFoundError(f"{directory} holds no saved part segmenter (no parts.json)")
        names = list(cls.saved_labels(directory).values()) if blobs is None else blobs
        with reading_model(directory):
            header = json.loads((directory / "parts.json").read_text())
            out = cls(
                PartConfig(**header["config"]),
                HDPConfig(**header["hdp"]),
                header["seed"],
                header["chunk"],
                header.get("passes", 1),
                header.get("corpus_average", False),
                header.get("score", "bound"),
            )
            for name in names:
                with np.load(directory / name) as blob:
                    label = (str(blob["category"]), str(blob["part"]))
                    out._model(label).load_state(dict(blob))
                    out.documents[label] = int(blob["documents"])
            return out

    @staticmethod
    def saved_labels(directory: str | Path) -> dict[tuple[str, str], str]:
        """(category, part) label → blob file name of the segmenter saved in
        ``directory``, in order."""
        with reading_model(directory):
            header = json.loads((Path(directory) / "parts.json").read_text())
            if any(len(row) < 4 for row in header["labels"]):
                raise ModelFormatError(directory, "saved by an earlier seewhy; train it again")
            return {(category, part): name for category, part, _, name in header["labels"]}

    def segment(
        self,
        points: np.ndarray,
        category: str | None = None,
        normals: np.ndarray | None = None,
    ) -> Segmentation:
        """Label every point; with ``category`` only that category's parts compete
        (ShapeNet-style evaluation, category known), otherwise every label.
        ``normals``: the cloud's own surface normals, if it has them."""
        if not self.models:
            raise ValueError("nothing taught yet")
        labels = [lab for lab in self.labels if category is None or lab[0] == category]
        frames = self._documents(points, normals)
        lls = [self.loglik(f.counts, labels) for f in frames]
        ll = lls[int(np.argmax([x.max(axis=1).sum() for x in lls]))]
        docs = frames[0]
        key_labels = ll.argmax(axis=1)
        return Segmentation(
            labels, propagate(points, docs.keypoints, key_labels), docs.keypoints, key_labels, ll
        )


def propagate(points: np.ndarray, keypoints: np.ndarray, keypoint_labels: np.ndarray) -> np.ndarray:
    """Every point takes the label of its nearest keypoint."""
    _, nearest = cKDTree(points[keypoints]).query(points)
    return keypoint_labels[nearest]


def part_iou(
    truth: Sequence[str], predicted: Sequence[str], parts: Sequence[str]
) -> dict[str, float]:
    """IoU of each of ``parts`` between two per-point part-name sequences; a part
    in neither counts as 1 (ShapeNet convention)."""
    t, p = np.asarray(truth, dtype=object), np.asarray(predicted, dtype=object)
    out = {}
    for part in parts:
        inter = np.sum((t == part) & (p == part))
        union = np.sum((t == part) | (p == part))
        out[part] = 1.0 if union == 0 else float(inter / union)
    return out


def mean_iou(truth: Sequence[str], predicted: Sequence[str], parts: Sequence[str]) -> float:
    """mIoU of one object: the mean of :func:`part_iou` over its category's parts."""
    return float(np.mean(list(part_iou(truth, predicted, parts).values())))


def view_miou(segmenter: PartSegmenter, view: View) -> float:
    """mIoU of one synthetic view segmented with its category known."""
    seg = segmenter.segment(view.points, view.category, view.normals)
    predicted = [part for _, part in seg.point_parts()]
    truth = [view.part_names[i] for i in view.parts]
    return mean_iou(truth, predicted, view.part_names)
