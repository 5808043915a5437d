"""Online variational inference for the HDP (Wang, Paisley & Blei 2011; thesis §4.3.4).

Notation follows the thesis: corpus-level truncation ``K`` (topics
φ_k ~ Dir(λ_k), top-level sticks β'_k ~ Beta(u_k, v_k)), document-level
truncation ``T`` (document sticks π'_jt ~ Beta(a_jt, b_jt), indicators
c_jt ~ Mult(ϕ_jt) over the K topics, word assignments z_jn ~ Mult(ζ_jn) over
the T document atoms), Eq. 4.1–4.2.

:func:`doc_e_step` is the document-level coordinate ascent of Wang et al.
(their ``doc_e_step``) for every document of a batch under every one of
several models: the documents of a chunk under one model, one document under
every category's model (asking them all at once), or every keypoint under
every part's model. :meth:`OnlineHDP.update` applies the
natural-gradient step of Eq. 4.5–4.10 with ρ = (τ0 + t0)^−κ (Algorithm 4.1).

Choices where the thesis is silent or ambiguous (written down here):

* Eq. 4.7 prints "λ" as the prior of v_k; in Wang et al. it is the top-level
  concentration γ, which is used here.
* λ is stored including η (Eq. 4.5's form), so E[log φ_kw] = ψ(λ_kw) − ψ(Σ_w λ_kw).
* u, v are kept through the smoothed expected topic counts ``m`` of Wang et
  al.'s code: u = 1 + m_{1:K−1}, v = γ + Σ_{l>k} m_l; updating m by
  m ← (1−ρ) m + ρ |c| Σ_t ϕ_t is algebraically Eq. 4.6–4.7 with 4.9–4.10 and
  lets the topics be re-sorted by size after each step, as Wang et al. do.
  The sticks start at their prior (m = 0) and λ at a random Gamma draw.
* The document bound is Wang et al.'s, with the ζ entropy weighted by word
  counts (their code sums it over distinct words only).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import gammaln, psi

from perception.hdp_kernels import e_iteration, topic_word_counts

Doc = tuple[np.ndarray, np.ndarray]  # (word ids, counts)


def expect_log_sticks(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """E[log σ_k(π')] for stick-breaking weights with Beta(a, b) sticks; a, b
    have shape (..., n−1); returns (..., n) (the last stick takes the rest)."""
    dig = psi(a + b)
    elog_w = psi(a) - dig
    elog_1mw = psi(b) - dig
    out = np.zeros(a.shape[:-1] + (a.shape[-1] + 1,))
    out[..., :-1] = elog_w
    out[..., 1:] += np.cumsum(elog_1mw, axis=-1)
    return out


@dataclass(frozen=True)
class Documents:
    """Documents in CSR form: document ``j`` has the distinct words
    ``words[ptr[j]:ptr[j + 1]]`` with their ``counts``."""

    ptr: np.ndarray
    words: np.ndarray
    counts: np.ndarray

    @classmethod
    def of(cls, docs: list[Doc]) -> Documents:
        lengths = [len(w) for w, _ in docs]
        return cls(
            np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
            np.concatenate([np.asarray(w, dtype=np.int64) for w, _ in docs] or [np.zeros(0, int)]),
            np.concatenate([np.asarray(c, dtype=float) for _, c in docs] or [np.zeros(0)]),
        )

    @classmethod
    def from_counts(cls, dense: np.ndarray) -> Documents:
        """The rows of a (documents, vocabulary) count matrix."""
        rows, words = np.nonzero(dense)
        ptr = np.searchsorted(rows, np.arange(len(dense) + 1))
        return cls(ptr.astype(np.int64), words.astype(np.int64), dense[rows, words].astype(float))

    def __len__(self) -> int:
        return len(self.ptr) - 1


@dataclass
class EStep:
    """Document-level variational parameters of B (document, model) pairs, pair
    ``p`` = document ``p // L`` under model ``p % L``: ``var_phi`` ϕ (B, T, K);
    ``phi`` ζ, one row per distinct word, pair ``p``'s rows from ``offsets[p]``
    to ``offsets[p + 1]`` in its document's word order; ``topic_counts``
    Σ_n ζ_nt·count_n (B, T); the bound (B,) and the iterations each pair took."""

    var_phi: np.ndarray
    phi: np.ndarray
    offsets: np.ndarray
    topic_counts: np.ndarray
    bound: np.ndarray
    iterations: np.ndarray


def doc_e_step(
    elog_beta: np.ndarray,
    elog_sticks: np.ndarray,
    docs: Documents,
    alpha: float,
    T: int,
    max_iter: int = 100,
    var_converge: float = 1e-4,
) -> EStep:
    """Coordinate ascent on (a_j, b_j, ϕ_j, ζ_j) for every document under every
    model (Wang et al. 2011, §3; thesis Algorithm 4.1 step 2).

    ``elog_beta``: E[log φ_kw] of L models (L, K, V); ``elog_sticks``: their
    E[log β_k] (L, K). As in Wang et al., the first three iterations omit the
    stick terms, and a pair stops when its bound's relative gain lies in
    [0, var_converge] (here only after those three iterations); a stopped pair
    is not iterated again, so each pair answers as if it ran alone. The sweeps
    over ϕ and ζ are compiled (:func:`perception.hdp_kernels.e_iteration`); the
    sticks and the bound's Beta terms (a few numbers per pair) use scipy."""
    n_models, K, _ = elog_beta.shape
    pair_doc = np.repeat(np.arange(len(docs), dtype=np.int64), n_models)
    pair_model = np.tile(np.arange(n_models, dtype=np.int64), len(docs))
    offsets = np.concatenate([[0], np.cumsum(np.diff(docs.ptr)[pair_doc])]).astype(np.int64)
    B = len(pair_doc)
    phi = np.full((offsets[-1], T), 1.0 / T)
    elog_sticks_2nd = np.zeros((B, T))
    var_phi, topic_counts, terms = np.empty((B, T, K)), np.empty((B, T)), np.empty((B, 3))
    elog_beta_t = np.ascontiguousarray(elog_beta.transpose(0, 2, 1), dtype=float)
    sticks = np.ascontiguousarray(elog_sticks, dtype=float)
    old, bound = np.full(B, -1e100), np.empty(B)
    active, iters = np.ones(B, dtype=bool), np.full(B, max_iter)
    log_alpha = np.log(alpha)
    for it in range(1, max_iter + 1):
        e_iteration(
            elog_beta_t,
            sticks,
            docs.ptr,
            docs.words,
            docs.counts,
            pair_doc,
            pair_model,
            offsets,
            phi,
            elog_sticks_2nd,
            active,
            it > 3,
            var_phi,
            topic_counts,
            terms,
        )
        live = np.flatnonzero(active)
        s = topic_counts[live]
        a = 1.0 + s[:, :-1]
        b = alpha + np.flip(np.cumsum(np.flip(s[:, 1:], -1), axis=-1), -1)
        elog_sticks_2nd[live] = expect_log_sticks(a, b)
        dig = psi(a + b)
        value = (
            terms[live, 0]
            + (T - 1) * log_alpha
            + np.sum((1.0 - a) * (psi(a) - dig) + (alpha - b) * (psi(b) - dig), axis=1)
            - np.sum(gammaln(a + b) - gammaln(a) - gammaln(b), axis=1)
            + np.sum(elog_sticks_2nd[live] * s, axis=1)
            - terms[live, 1]
            + terms[live, 2]
        )
        change = (value - old[live]) / np.abs(old[live])
        old[live] = value
        stop = ((change >= 0) & (change <= var_converge) & (it > 3)) | (it == max_iter)
        bound[live[stop]], iters[live[stop]] = value[stop], it
        active[live[stop]] = False
        if not active.any():
            break
    return EStep(var_phi, phi, offsets, topic_counts, bound, iters)


def pad_docs(docs: list[Doc]) -> tuple[np.ndarray, np.ndarray]:
    """(B, N) word ids and counts, zero-padded to the longest document."""
    n = max((len(w) for w, _ in docs), default=0)
    ids = np.zeros((len(docs), max(n, 1)), dtype=np.int64)
    cnt = np.zeros((len(docs), max(n, 1)))
    for i, (w, c) in enumerate(docs):
        ids[i, : len(w)] = w
        cnt[i, : len(w)] = c
    return ids, cnt


def to_doc(bow: np.ndarray) -> Doc:
    """A dense count vector as (word ids, counts) of its non-zero entries."""
    ids = np.flatnonzero(bow)
    return ids, bow[ids].astype(float)


@dataclass
class OnlineHDP:
    """One HDP topic model over a vocabulary of ``vocab_size`` words.

    Defaults: α = γ = 1 and K = 100 as in thesis §4.4.2; T, η, τ0 as Wang et
    al.; κ = 0.6 (the thesis requires κ ∈ (0.5, 1]).

    ``corpus_average`` (off by default; used by :mod:`perception.parts`): the
    step for a corpus that grows while it is learned. Eq. 4.5–4.10 are written
    for a fixed corpus of D documents; with D = |c| growing and chunks of
    unequal size, ρ = (τ0 + t0)^−κ with the factor |c|/B of Eq. 4.8 weights a
    chunk's documents by ρ_t |c_t| / B_t Π_{s>t}(1 − ρ_s) — a 2-document
    remainder chunk late in training then counts as ~17 documents and the first
    taught view as ~0.02 (κ = 0.6, τ0 = 1), i.e. the model forgets what it was
    taught first. With the option, before each step the previous estimate
    (λ − η and m, statistics of |c_{t−1}| documents) is restated for the grown
    corpus (× |c_t| / |c_{t−1}|) and the step is ρ_t = B_t / |c_t|, the
    chunk's share of the corpus. This is κ = 1 (the thesis's upper end,
    Eq. 6.16 holds) with t0 counted in documents, and makes λ = η + Σ over
    every taught document of its expected word counts — the running average of
    the chunk estimates, i.e. batch VB's λ given the documents' ϕ, ζ (Eq. 4.5,
    4.8 with D = |c|). Repeated passes over a fixed corpus (|c_t| = |c_{t−1}|)
    replace a B/|c| share per step."""

    vocab_size: int
    K: int = 100
    T: int = 10
    alpha: float = 1.0
    gamma: float = 1.0
    eta: float = 0.01
    kappa: float = 0.6
    tau0: float = 1.0
    max_iter: int = 100
    var_converge: float = 1e-4
    seed: int = 0
    corpus_size: float = 1.0
    corpus_average: bool = False
    lam: np.ndarray = field(init=False, repr=False)
    m: np.ndarray = field(init=False, repr=False)
    t0: int = field(init=False, default=1)
    seen: float = field(init=False, default=0.0)
    last_order: np.ndarray | None = field(init=False, default=None, repr=False)
    last_stats: tuple | None = field(init=False, default=None, repr=False)

    def __post_init__(self) -> None:
        """λ starts at η + Gamma(1, 1)·100 D / (K V) as in Wang et al.'s code
        (D = ``corpus_size``, 1 when the corpus grows from nothing)."""
        rng = np.random.default_rng(self.seed)
        scale = 100.0 * self.corpus_size / (self.K * self.vocab_size)
        self.lam = self.eta + rng.gamma(1.0, 1.0, (self.K, self.vocab_size)) * scale
        self.m = np.zeros(self.K)

    # -- variational expectations -------------------------------------------------------
    @property
    def u(self) -> np.ndarray:
        return 1.0 + self.m[:-1]

    @property
    def v(self) -> np.ndarray:
        return self.gamma + np.flip(np.cumsum(np.flip(self.m[1:])))

    def elog_beta(self) -> np.ndarray:
        """E[log φ_kw] (K, V)."""
        return psi(self.lam) - psi(self.lam.sum(axis=1, keepdims=True))

    def elog_sticks(self) -> np.ndarray:
        """E[log β_k] (K,) from the top-level sticks."""
        return expect_log_sticks(self.u, self.v)

    def topic_weights(self) -> np.ndarray:
        """E[β_k] under q: the corpus-level topic proportions."""
        frac = self.u / (self.u + self.v)
        rest = np.concatenate([[1.0], np.cumprod(1 - frac)])
        return np.concatenate([frac, [1.0]]) * rest

    def n_topics(self, mass: float = 0.99) -> int:
        """Fewest topics carrying ``mass`` of E[β] — the number the model uses."""
        w = np.sort(self.topic_weights())[::-1]
        return int(np.searchsorted(np.cumsum(w), mass) + 1)

    def corpus_bound(self) -> float:
        """The corpus-level terms of the bound, E_q[log p(β') p(φ)] + H(q(β')) + H(q(φ))
        = −KL(q(β') ‖ Beta(1, γ)) − KL(q(φ) ‖ Dir(η)) (Eq. 4.3's bracket; Wang et
        al.'s corpus terms). Eq. 4.3 gives each of the |c| documents a 1/|c| share."""
        lam, eta, V = self.lam, self.eta, self.vocab_size
        sums = lam.sum(axis=1)
        elog = psi(lam) - psi(sums)[:, None]
        topics = (
            np.sum((eta - lam) * elog)
            + np.sum(gammaln(lam) - gammaln(eta))
            + np.sum(gammaln(eta * V) - gammaln(sums))
        )
        u, v, g = self.u, self.v, self.gamma
        dig = psi(u + v)
        sticks = (
            np.sum((1.0 - u) * (psi(u) - dig) + (g - v) * (psi(v) - dig))
            + (self.K - 1) * np.log(g)
            - np.sum(gammaln(u + v) - gammaln(u) - gammaln(v))
        )
        return float(topics + sticks)

    # -- inference --------------------------------------------------------------------
    def e_step(self, docs: list[Doc]) -> tuple[EStep, Documents]:
        """The document step for ``docs`` under this model; returns (EStep, the documents)."""
        batch = Documents.of(docs)
        est = doc_e_step(
            self.elog_beta()[None],
            self.elog_sticks()[None],
            batch,
            self.alpha,
            self.T,
            self.max_iter,
            self.var_converge,
        )
        return est, batch

    def bound(self, docs: list[Doc]) -> np.ndarray:
        """Per-document variational bound (the likelihood of Wang et al.)."""
        return self.e_step(docs)[0].bound

    def update(
        self,
        docs: list[Doc],
        corpus_size: float,
        previous: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> np.ndarray:
        """One stochastic natural-gradient step on a chunk (Eq. 4.5–4.10, Algorithm 4.1);
        ``corpus_size`` is |c|. Returns the chunk's document bounds.

        With ``corpus_average`` and ``previous`` (this chunk's statistics from an
        earlier sweep, as left in :attr:`last_stats`), the chunk's old share of
        λ − η and m is replaced by its new one: since then λ = η + Σ_j (Eq. 4.5's
        statistics), this is the exact coordinate-ascent step of the batch bound
        Eq. 4.4 for the chunk's documents (Algorithm 6.1's repeated use of a view)."""
        est, batch = self.e_step(docs)
        scale = corpus_size / len(docs)
        ss_beta = np.zeros_like(self.lam)
        # Σ_t ϕ_jtk Σ_n ζ_jnt I[w_jn = w] for every (k, w_jn), weighted by counts
        topic_word_counts(
            est.var_phi, est.phi, est.offsets, batch.ptr, batch.words, batch.counts, ss_beta
        )
        ss_sticks = est.var_phi.sum(axis=(0, 1))
        if self.corpus_average and previous is not None:
            self.lam = np.maximum(self.lam + ss_beta - previous[0], self.eta)
            self.m = np.maximum(self.m + ss_sticks - previous[1], 0.0)
        else:
            if self.corpus_average:
                if self.seen > 0 and corpus_size > self.seen:
                    grow = corpus_size / self.seen  # restate for the grown corpus
                    self.lam = self.eta + (self.lam - self.eta) * grow
                    self.m = self.m * grow
                rho = min(1.0, len(docs) / corpus_size)
                self.seen = max(self.seen, float(corpus_size))
            else:
                rho = (self.tau0 + self.t0) ** -self.kappa
            self.lam += rho * (-self.lam + self.eta + scale * ss_beta)  # Eq. 4.5, 4.8
            self.m += rho * (-self.m + scale * ss_sticks)  # Eq. 4.6-4.7, 4.9-4.10
        self.t0 += 1
        order = np.argsort(-self.lam.sum(axis=1), kind="stable")
        self.lam, self.m = self.lam[order], self.m[order]
        self.last_order = order
        self.last_stats = (ss_beta[order], ss_sticks[order])
        return est.bound

    def topic_proportions(self, docs: list[Doc]) -> np.ndarray:
        """Each document's expected topic mixture over the K corpus topics (B, K)."""
        est = self.e_step(docs)[0]
        mix = np.einsum("bt,btk->bk", est.topic_counts, est.var_phi)
        return mix / np.maximum(mix.sum(axis=1, keepdims=True), 1e-300)

    # -- persistence ------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Arrays that, with the hyper-parameters, restore the model exactly."""
        return {
            "lam": self.lam,
            "m": self.m,
            "t0": np.array(self.t0),
            "seen": np.array(self.seen),
        }

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        self.lam = np.array(state["lam"], dtype=float)
        self.m = np.array(state["m"], dtype=float)
        self.t0 = int(state["t0"])
        self.seen = float(state["seen"]) if "seen" in state else 0.0
