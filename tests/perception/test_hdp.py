import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import gammaln, psi

from perception.hdp import Documents, OnlineHDP, doc_e_step, expect_log_sticks, to_doc
from perception.lda import OnlineLDA


def _corpus(n_docs, seed, vocab=40, topics=4, length=80):
    rng = np.random.default_rng(seed)
    phi = np.random.default_rng(99).dirichlet(np.full(vocab, 0.1), topics)
    docs = []
    for _ in range(n_docs):
        theta = rng.dirichlet(np.full(topics, 0.3))
        words = rng.choice(vocab, length, p=theta @ phi)
        docs.append(np.bincount(words, minlength=vocab))
    return docs


def test_expect_log_sticks_matches_monte_carlo():
    a, b = np.array([2.0, 1.5, 3.0]), np.array([1.0, 2.5, 0.5])
    rng = np.random.default_rng(0)
    w = rng.beta(a, b, size=(200000, 3))
    pieces = np.concatenate([w, np.ones((len(w), 1))], axis=1)
    pieces[:, 1:] *= np.cumprod(1 - w, axis=1)
    assert np.allclose(np.log(pieces).mean(axis=0), expect_log_sticks(a, b), atol=0.01)


def test_batched_e_step_equals_one_by_one():
    docs = [to_doc(d) for d in _corpus(5, 1)]
    model = OnlineHDP(40, K=20, T=8)
    batch = model.bound(docs)
    single = [model.bound([d])[0] for d in docs]
    assert np.allclose(batch, single)


def _softmax(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    log = x - x.max(axis=-1, keepdims=True)
    log -= np.log(np.exp(log).sum(axis=-1, keepdims=True))
    return log, np.exp(log)


def _wang_doc_e_step(eb, es, words, counts, alpha, T, max_iter, converge):
    """Wang et al.'s ``doc_e_step`` for one document under one model, written plainly:
    returns (bound, ϕ, ζ, iterations)."""
    eb = eb[:, words]  # (K, N)
    phi, es2, old = np.full((len(words), T), 1.0 / T), np.zeros(T), -1e100
    for it in range(1, max_iter + 1):
        log_v, v = _softmax(phi.T @ (eb * counts).T + (es if it > 3 else 0.0))
        word_term = (v @ eb).T
        log_z, phi = _softmax(word_term + (es2 if it > 3 else 0.0))
        s = (phi * counts[:, None]).sum(axis=0)
        a, b = 1.0 + s[:-1], alpha + np.cumsum(s[1:][::-1])[::-1]
        es2 = expect_log_sticks(a, b)
        dig = psi(a + b)
        bound = (
            np.sum((es - log_v) * v)
            + (T - 1) * np.log(alpha)
            + np.sum((1 - a) * (psi(a) - dig) + (alpha - b) * (psi(b) - dig))
            - np.sum(gammaln(a + b) - gammaln(a) - gammaln(b))
            + np.sum((es2 - log_z) * phi * counts[:, None])
            + np.sum(phi * counts[:, None] * word_term)
        )
        change, old = (bound - old) / abs(old), bound
        if (0 <= change <= converge and it > 3) or it == max_iter:
            return bound, v, phi, it
    raise AssertionError("unreachable")


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000), n_docs=st.integers(1, 4), n_models=st.integers(1, 3))
def test_compiled_e_step_matches_wang_et_al_per_document(seed, n_docs, n_models):
    """Every (document, model) pair of a batch, with its own words only, gives what
    the plain one-document step gives: bound, ϕ, ζ and iteration count."""
    rng = np.random.default_rng(seed)
    models = [OnlineHDP(40, K=6, T=4, seed=seed + i) for i in range(n_models)]
    for m in models:
        m.update([to_doc(d) for d in _corpus(4, seed + 50)], 20)
    eb = np.stack([m.elog_beta() for m in models])
    es = np.stack([m.elog_sticks() for m in models])
    docs = [to_doc(d * rng.integers(0, 2, 40)) for d in _corpus(n_docs, seed + 99)]
    est = doc_e_step(eb, es, Documents.of(docs), 1.0, 4, 30, 1e-4)
    for j, (words, counts) in enumerate(docs):
        for m in range(n_models):
            p = j * n_models + m
            bound, v, z, it = _wang_doc_e_step(eb[m], es[m], words, counts, 1.0, 4, 30, 1e-4)
            assert np.isclose(est.bound[p], bound, rtol=1e-10)
            assert est.iterations[p] == it
            assert np.allclose(est.var_phi[p], v, atol=1e-10)
            assert np.allclose(est.phi[est.offsets[p] : est.offsets[p + 1]], z, atol=1e-10)
            assert np.allclose(est.topic_counts[p], (z * counts[:, None]).sum(axis=0))


def test_bound_increases_after_warm_up():
    model = OnlineHDP(40, K=20, T=8)
    for d in _corpus(30, 2):
        model.update([to_doc(d)], 30)
    doc = Documents.of([to_doc(_corpus(1, 3)[0])])
    eb, es = model.elog_beta()[None], model.elog_sticks()[None]
    bounds = [
        doc_e_step(eb, es, doc, 1.0, 8, max_iter=i, var_converge=0.0).bound[0]
        for i in (4, 8, 16, 32)
    ]
    assert np.all(np.diff(bounds) >= -1e-8)


def test_update_is_eq_4_5_to_4_10():
    """One step from a known state: λ ← λ + ρ(−λ + η + |c| Σ_t ϕ ζ·counts), m likewise."""
    model = OnlineHDP(40, K=10, T=5, seed=3)
    doc = to_doc(_corpus(1, 4)[0])
    lam0, m0 = model.lam.copy(), model.m.copy()
    est, batch = model.e_step([doc])
    ss = np.zeros_like(lam0)
    ss[:, batch.words] = est.var_phi[0].T @ (est.phi * batch.counts[:, None]).T
    rho = (model.tau0 + 1) ** -model.kappa
    model.update([doc], 7)
    lam = lam0 + rho * (-lam0 + model.eta + 7 * ss)
    m = m0 + rho * (-m0 + 7 * est.var_phi[0].sum(axis=0))
    order = np.argsort(-lam.sum(axis=1), kind="stable")
    assert np.allclose(model.lam, lam[order]) and np.allclose(model.m, m[order])
    assert model.t0 == 2


def test_held_out_likelihood_comparable_to_gensim():
    """Our online HDP and gensim's HdpModel (same corpus, same hyper-parameters, one
    pass with chunks of 10) give comparable held-out per-word bounds, and both beat
    the unigram model fitted on the training set."""
    import gensim  # the ``test`` extra

    train, test = _corpus(300, 5), _corpus(40, 6)
    ours = OnlineHDP(40, K=30, T=8, kappa=0.6, tau0=1.0, eta=0.01, corpus_size=300)
    for i in range(0, 300, 10):
        ours.update([to_doc(d) for d in train[i : i + 10]], 300)
    n_words = sum(d.sum() for d in test)
    our_ll = ours.bound([to_doc(d) for d in test]).sum() / n_words

    bow = [[(w, int(c)) for w, c in enumerate(d) if c] for d in train]
    id2word = {i: str(i) for i in range(40)}
    g = gensim.models.HdpModel(
        bow,
        id2word,
        chunksize=10,
        kappa=0.6,
        tau=1.0,
        K=8,
        T=30,
        alpha=1,
        gamma=1,
        eta=0.01,
        random_state=0,
        max_chunks=30,
        outputdir=None,
    )
    test_bow = [[(w, int(c)) for w, c in enumerate(d) if c] for d in test]
    g_ll = g.evaluate_test_corpus(test_bow) / n_words

    unigram = np.sum(train, axis=0) + 0.5
    uni_ll = sum(d @ np.log(unigram / unigram.sum()) for d in test) / n_words
    assert our_ll > uni_ll and g_ll > uni_ll
    assert abs(our_ll - g_ll) < 0.25, (our_ll, g_ll, uni_ll)


def test_online_lda_fits_better_than_uniform():
    train, test = _corpus(100, 7), _corpus(20, 8)
    lda = OnlineLDA(40, K=4)
    for i in range(0, 100, 10):
        lda.update([to_doc(d) for d in train[i : i + 10]], 100)
    per_word = lda.bound([to_doc(d) for d in test]).sum() / sum(d.sum() for d in test)
    assert per_word > np.log(1 / 40)


def _stats(model: OnlineHDP, docs) -> np.ndarray:
    """Σ_j Σ_t ϕ_jtk ζ_jnt·counts (Eq. 4.5's statistics) of ``docs`` under ``model``."""
    est, batch = model.e_step(docs)
    ss = np.zeros_like(model.lam)
    for j in range(len(docs)):
        rows, entries = slice(*est.offsets[j : j + 2]), slice(*batch.ptr[j : j + 2])
        zeta = est.phi[rows] * batch.counts[entries, None]
        ss[:, batch.words[entries]] += est.var_phi[j].T @ zeta.T
    return ss


def test_corpus_average_keeps_every_taught_document():
    """With ``corpus_average`` λ − η is the sum of every chunk's statistics, however the
    chunks are sized (κ = 1 with t0 counted in documents), whereas the default
    schedule with |c| growing over-weights the last, small chunk."""
    docs = [to_doc(d) for d in _corpus(23, 7)]
    chunks = [docs[:10], docs[10:20], docs[20:]]
    model = OnlineHDP(40, K=10, T=5, seed=1, corpus_average=True)
    seen, total = 0, np.zeros_like(model.lam)
    for chunk in chunks:
        ss = _stats(model, chunk)  # stats under the model the update will see
        seen += len(chunk)
        model.update(chunk, seen)
        total = total[model.last_order] + ss[model.last_order]
    assert np.allclose(model.lam - model.eta, total)
    assert np.isclose((model.lam - model.eta).sum(), sum(d[1].sum() for d in docs))
    assert np.isclose(model.m.sum(), 23 * model.T)
    default = OnlineHDP(40, K=10, T=5, seed=1)
    seen = 0
    for chunk in chunks:
        seen += len(chunk)
        default.update(chunk, seen)
    assert not np.isclose((default.lam - default.eta).sum(), sum(d[1].sum() for d in docs))


def test_corpus_average_revisit_replaces_a_chunks_share():
    """A second sweep with ``previous`` swaps the chunk's old statistics for new ones."""
    docs = [to_doc(d) for d in _corpus(12, 8)]
    model = OnlineHDP(40, K=10, T=5, seed=2, corpus_average=True)
    model.update(docs, 12)
    old = model.last_stats
    ss = _stats(model, docs)
    model.update(docs, 12, old)
    order = model.last_order
    assert np.allclose(model.lam - model.eta, ss[order])
    assert np.allclose(model.m.sum(), 12 * model.T)


def test_corpus_average_state_round_trip():
    model = OnlineHDP(40, K=10, T=5, corpus_average=True)
    model.update([to_doc(d) for d in _corpus(5, 9)], 5)
    other = OnlineHDP(40, K=10, T=5, corpus_average=True)
    other.load_state(model.state())
    assert other.seen == 5 and np.allclose(other.lam, model.lam)


def test_corpus_bound_is_minus_kl_and_zero_at_the_prior():
    model = OnlineHDP(40, K=10, T=5)
    model.lam[:] = model.eta
    assert np.isclose(model.corpus_bound(), 0.0, atol=1e-8)
    model.update([to_doc(d) for d in _corpus(5, 10)], 5)
    assert model.corpus_bound() < 0
