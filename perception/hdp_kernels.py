"""Compiled (numba) loops of the HDP's document step (:func:`perception.hdp.doc_e_step`).

A batch is a list of *pairs* (document, model): the documents are stored once,
in CSR form (``ptr``, ``words``, ``counts``), and a pair reads its model's
E[log φ] transposed to (model, word, topic) so that a word's K values are
contiguous. ζ (``phi``) is ragged: pair ``p`` owns rows ``offsets[p]`` to
``offsets[p + 1]``, one per distinct word of its document. Only a document's
own words are visited: nothing is padded to the batch's longest document or to
the union of its words.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from perception.jit import njit


@njit(cache=True, parallel=True)
def e_iteration(
    elog_beta_t: np.ndarray,
    elog_sticks: np.ndarray,
    ptr: np.ndarray,
    words: np.ndarray,
    counts: np.ndarray,
    pair_doc: np.ndarray,
    pair_model: np.ndarray,
    offsets: np.ndarray,
    phi: np.ndarray,
    elog_sticks_2nd: np.ndarray,
    active: np.ndarray,
    with_sticks: bool,
    var_phi: np.ndarray,
    topic_counts: np.ndarray,
    terms: np.ndarray,
) -> None:
    """One coordinate-ascent sweep of Wang et al.'s ``doc_e_step`` for every active pair.

    Updates ϕ (``var_phi``, (B, T, K)) from ζ, then ζ (``phi``) from ϕ, in place;
    writes Σ_n ζ_nt c_n (``topic_counts``, (B, T)) and the bound's three
    ζ/ϕ-dependent sums (``terms``, (B, 3)): Σ (E[log β] − log ϕ) ϕ,
    Σ log ζ · ζ c and Σ ζ c · Σ_k ϕ E[log φ]. ``with_sticks``: include the
    E[log β] and E[log π] terms (off for the first three iterations).

    Pairs are independent and run on numba's threads, with the same result
    whatever their number."""
    n_topics, n_corpus = var_phi.shape[1], var_phi.shape[2]
    for p in prange(len(pair_doc)):
        if not active[p]:
            continue
        raw = np.zeros((n_topics, n_corpus))
        word_term, logit = np.empty(n_topics), np.empty(n_topics)
        m, start = pair_model[p], ptr[pair_doc[p]]
        n_words, row = ptr[pair_doc[p] + 1] - start, offsets[p]
        for j in range(n_words):
            c, w = counts[start + j], words[start + j]
            for t in range(n_topics):
                z = phi[row + j, t] * c
                for k in range(n_corpus):
                    raw[t, k] += z * elog_beta_t[m, w, k]
        entropy_phi = 0.0
        for t in range(n_topics):
            top = -np.inf
            for k in range(n_corpus):
                if with_sticks:
                    raw[t, k] += elog_sticks[m, k]
                top = max(top, raw[t, k])
            total = 0.0
            for k in range(n_corpus):
                total += np.exp(raw[t, k] - top)
            log_total = np.log(total)
            for k in range(n_corpus):
                log_v = raw[t, k] - top - log_total
                v = np.exp(log_v)
                var_phi[p, t, k] = v
                entropy_phi += (elog_sticks[m, k] - log_v) * v
        log_zeta_sum, word_sum = 0.0, 0.0
        topic_counts[p, :] = 0.0
        for j in range(n_words):
            c, w = counts[start + j], words[start + j]
            top = -np.inf
            for t in range(n_topics):
                acc = 0.0
                for k in range(n_corpus):
                    acc += var_phi[p, t, k] * elog_beta_t[m, w, k]
                word_term[t] = acc
                logit[t] = acc + elog_sticks_2nd[p, t] if with_sticks else acc
                top = max(top, logit[t])
            total = 0.0
            for t in range(n_topics):
                total += np.exp(logit[t] - top)
            log_total = np.log(total)
            for t in range(n_topics):
                log_z = logit[t] - top - log_total
                z = np.exp(log_z)
                phi[row + j, t] = z
                topic_counts[p, t] += z * c
                log_zeta_sum += log_z * z * c
                word_sum += z * c * word_term[t]
        terms[p, 0] = entropy_phi
        terms[p, 1] = log_zeta_sum
        terms[p, 2] = word_sum


@njit(cache=True)
def topic_word_counts(
    var_phi: np.ndarray,
    phi: np.ndarray,
    offsets: np.ndarray,
    ptr: np.ndarray,
    words: np.ndarray,
    counts: np.ndarray,
    out: np.ndarray,
) -> None:
    """Eq. 4.5's statistics of documents under one model (pair ``p`` = document
    ``p``): ``out[k, w] += Σ_t ϕ_tk ζ_nt c_n`` over every document's words."""
    n_topics, n_corpus = var_phi.shape[1], var_phi.shape[2]
    for p in range(len(ptr) - 1):
        start, row = ptr[p], offsets[p]
        for j in range(ptr[p + 1] - start):
            c, w = counts[start + j], words[start + j]
            for t in range(n_topics):
                z = phi[row + j, t] * c
                for k in range(n_corpus):
                    out[k, w] += var_phi[p, t, k] * z
