"""Online variational Bayes for LDA (Hoffman, Blei & Bach 2010), the fixed-topic
model behind the Local-LDA peer (Kasaei et al. 2016, online variational form
as in thesis Fig. 4.6c). Batched like :mod:`perception.hdp`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import gammaln, psi

from perception.hdp import Doc, pad_docs


def lda_e_step(
    elog_beta_doc: np.ndarray,
    counts: np.ndarray,
    alpha: float,
    max_iter: int = 100,
    tol: float = 1e-3,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """γ (B, K), the per-word responsibilities' numerator (B, K, N) and the
    per-document bound (B,), for E[log β] of shape (B, K, N)."""
    B, K, N = elog_beta_doc.shape
    exp_eb = np.exp(elog_beta_doc)
    gamma = np.ones((B, K))
    for _ in range(max_iter):
        elog_theta = psi(gamma) - psi(gamma.sum(axis=1, keepdims=True))
        exp_et = np.exp(elog_theta)
        phinorm = np.einsum("bk,bkn->bn", exp_et, exp_eb) + 1e-100
        new = alpha + exp_et * np.einsum("bn,bkn->bk", counts / phinorm, exp_eb)
        done = np.abs(new - gamma).mean() < tol
        gamma = new
        if done:
            break
    elog_theta = psi(gamma) - psi(gamma.sum(axis=1, keepdims=True))
    log_mix = np.logaddexp.reduce(elog_theta[:, :, None] + elog_beta_doc, axis=1)  # (B, N)
    bound = (
        np.sum(counts * log_mix, axis=1)
        + np.sum((alpha - gamma) * elog_theta, axis=1)
        + np.sum(gammaln(gamma), axis=1)
        - K * gammaln(alpha)
        + gammaln(K * alpha)
        - gammaln(gamma.sum(axis=1))
    )
    exp_et = np.exp(elog_theta)
    phinorm = np.einsum("bk,bkn->bn", exp_et, exp_eb) + 1e-100
    resp = exp_et[:, :, None] * exp_eb * (counts / phinorm)[:, None, :]
    return gamma, resp, bound


@dataclass
class OnlineLDA:
    """LDA with ``K`` fixed topics, updated by λ ← (1−ρ)λ + ρ(η + D/S·sstats)."""

    vocab_size: int
    K: int = 5
    alpha: float = 0.2
    eta: float = 0.01
    kappa: float = 0.6
    tau0: float = 1.0
    seed: int = 0
    lam: np.ndarray = field(init=False, repr=False)
    t0: int = field(init=False, default=1)

    def __post_init__(self) -> None:
        rng = np.random.default_rng(self.seed)
        self.lam = rng.gamma(100.0, 0.01, (self.K, self.vocab_size))

    def elog_beta(self) -> np.ndarray:
        return psi(self.lam) - psi(self.lam.sum(axis=1, keepdims=True))

    def bound(self, docs: list[Doc]) -> np.ndarray:
        ids, cnt = pad_docs(docs)
        return lda_e_step(self.elog_beta()[:, ids].transpose(1, 0, 2), cnt, self.alpha)[2]

    def update(self, docs: list[Doc], corpus_size: float) -> None:
        ids, cnt = pad_docs(docs)
        _, resp, _ = lda_e_step(self.elog_beta()[:, ids].transpose(1, 0, 2), cnt, self.alpha)
        ss = np.zeros_like(self.lam)
        for r, w in zip(resp, ids, strict=True):
            np.add.at(ss.T, w, r.T)
        rho = (self.tau0 + self.t0) ** -self.kappa
        self.lam = (1 - rho) * self.lam + rho * (self.eta + corpus_size / len(docs) * ss)
        self.t0 += 1
