"""The LDLᵀ with a dense tail (``spectral/_ldl_tail.py``) against LAPACK and CHOLMOD.

References: inertia from ``numpy.linalg.eigvalsh`` of the dense shifted matrix;
the backward error ``P (M - sI) Pᵀ - L D Lᵀ`` formed in extended precision
(``np.longdouble``) from the computed factors, against the a-posteriori bound
of ``SparseBlock.inertia_mu``.
"""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hinf_tracking as ht
from hinf_tracking.core import graphs
from hinf_tracking.core.topology import d_breve, kappa0
from hinf_tracking.spectral._lanczos import higham_gamma, m_matrix
from hinf_tracking.spectral._ldl import Ldl
from hinf_tracking.spectral._ldl_tail import (TailLdl, count_levels, dense_ldl, dense_tail,
                                              tail_factor)
from hinf_tracking.spectral.spectrum import BreveSpectrum


def _m_of(adj, h=1.0):
    """M = κ (I - D̆) of the largest follower component."""
    D = d_breve(adj, h)
    _, labels = csgraph.connected_components(D, directed=False)
    big = np.flatnonzero(labels == np.argmax(np.bincount(labels)))
    return m_matrix(D[big][:, big], kappa0(adj) + h)


def _random_m(n, degree, seed, signed=False):
    """A random sparse symmetric matrix with a stored diagonal: a pinned
    Laplacian (or one with random signs, weights and diagonal)."""
    rng = np.random.default_rng(seed)
    adj = graphs.erdos_renyi_adjacency(n, degree, 0.05, seed=seed)
    M = _m_of(adj)
    n = M.shape[0]
    if signed:
        M = M.tocoo()
        w = rng.uniform(0.2, 3.0, M.nnz) * rng.choice([-1.0, 1.0], M.nnz)
        off = sp.coo_matrix((np.where(M.row != M.col, w, 0.0), (M.row, M.col)), M.shape)
        off = sp.triu(off, 1)
        M = (off + off.T + sp.diags(rng.uniform(-2.0, 6.0, n))).tocsr()
    return sp.csr_matrix(M)


def _dense_factors(tl):
    """L (unit lower, permuted order) and d of the current factorisation, dense."""
    n, k = tl.n, tl.k
    L = np.eye(n)
    L[k:, k:] = tl._LT
    for lv in tl._levels:
        Lh, Lt = lv.Lh.tocoo(), lv.Lt.tocoo()
        L[lv.rows[Lh.row], lv.I[Lh.col]] = Lh.data
        L[k + lv.trows[Lt.row], lv.I[Lt.col]] = Lt.data
    return L, tl._d


def _bound_rows(tl):
    """The a-posteriori bound of ``inertia_mu`` on each row of |E| (without its
    term for forming M - sI)."""
    op, d, rows = tl.factors()
    gam = higham_gamma(np.asarray(rows, dtype=float) + 2.0)
    absd = np.abs(d)
    by_col = op @ (absd * (op.T @ gam))
    by_row = gam * (op @ (absd * (op.T @ np.ones(tl.n))))
    return np.minimum(by_col, by_row) * (1.0 + 2.0 * float(np.max(rows + 2)) * 2.3e-16)


def _check_factorisation(M, k, s):
    n = M.shape[0]
    ldl = Ldl(M)
    tl = TailLdl(M, ldl, k)
    assert tl.factor(s)
    A = (M - s * sp.identity(n)).toarray()[np.ix_(tl.perm, tl.perm)]
    L, d = _dense_factors(tl)
    # inertia: Sylvester on the computed factors against LAPACK's eigenvalues
    ev = np.linalg.eigvalsh(A)
    margin = float(np.max(_bound_rows(tl)))
    if np.min(np.abs(ev)) > margin:
        assert np.sum(d < 0) == np.sum(ev < 0)
    # the backward error of the computed factors is within the bound, row by
    # row (in long double: O(n³) without BLAS, so on small matrices only)
    if n <= 500:
        Ll = L.astype(np.longdouble)
        E = (Ll * d.astype(np.longdouble)) @ Ll.T - A.astype(np.longdouble)
        assert np.all(np.abs(E).sum(axis=1).astype(float) <= _bound_rows(tl) * 1.0001 + 1e-300)
    # solves
    b = np.random.default_rng(1).standard_normal((n, 2))
    x = tl.solve(b)
    res = (M - s * sp.identity(n)) @ x - b
    cond = np.max(np.abs(ev)) / np.min(np.abs(ev))
    assert np.max(np.abs(res)) <= 1e-10 * cond * np.max(np.abs(b))
    return tl, ev


def test_the_factor_of_an_expander_is_cholmods_with_a_dense_tail():
    adj = graphs.erdos_renyi_adjacency(1500, 6.0, 0.01, seed=1)
    M = _m_of(adj)
    ldl = Ldl(M)
    k = dense_tail(ldl.counts)
    assert M.shape[0] - k > 300           # most of L is a dense tail
    tl, ev = _check_factorisation(M, k, 0.37 * (kappa0(adj) + 1.0))
    # the same pivots as CHOLMOD's simplicial factor in the same order
    s = 0.37 * (kappa0(adj) + 1.0)
    assert ldl.factor(s)
    _, d_ref, _ = ldl.factors()
    np.testing.assert_allclose(np.sort(tl._d), np.sort(d_ref), rtol=1e-6, atol=1e-9)
    assert count_levels(tl.shifted(0.0), k, 1000) <= 1000


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(70, 260), degree=st.sampled_from([3.0, 6.0, 12.0]),
       seed=st.integers(0, 10_000), signed=st.booleans(),
       tail_share=st.floats(0.05, 0.95), s_pos=st.floats(0.0, 1.0))
def test_inertia_backward_error_and_solves_on_generated_matrices(n, degree, seed, signed,
                                                                 tail_share, s_pos):
    # every head/tail split, not only the one dense_tail picks: the factor,
    # its bound and its solves do not depend on where the tail starts
    M = _random_m(n, degree, seed, signed)
    n = M.shape[0]
    ev = np.linalg.eigvalsh(M.toarray())
    s = ev[0] + s_pos * (ev[-1] - ev[0])
    k = int(round((1.0 - tail_share) * n))
    ldl = Ldl(M)
    tl = TailLdl(M, ldl, k)
    if not tl.factor(s):                   # an exactly zero pivot: nothing to check
        return
    _check_factorisation(M, k, s)


def test_an_exactly_zero_pivot_is_reported_and_the_shift_is_cached():
    M = sp.csr_matrix(np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 1.0], [0.0, 1.0, 3.0]]))
    ldl = Ldl(M)
    for k in (0, 1, 2, 3):
        tl = TailLdl(M, ldl, k)
        assert tl.factor(0.5)
        assert tl.factor(0.5) and tl.shift == 0.5
        perm = tl.perm
        A = (M - 1.0 * sp.identity(3)).toarray()[np.ix_(perm, perm)]
        if A[0, 0] == 0.0:
            assert not tl.factor(1.0) and tl.shift is None


def test_dense_ldl_matches_a_reconstruction_and_stops_at_a_zero_pivot():
    rng = np.random.default_rng(3)
    for n in (5, 97, 250):
        S = rng.standard_normal((n, n))
        S = S + S.T + 0.5 * np.eye(n)
        A = np.asfortranarray(S.copy())
        d = np.empty(n)
        assert dense_ldl(A, d)
        L = np.tril(A, -1) + np.eye(n)
        np.testing.assert_allclose(L @ (d[:, None] * L.T), S, atol=1e-8 * n * np.abs(S).max())
        assert np.sum(d < 0) == np.sum(np.linalg.eigvalsh(S) < 0)
    Z = np.asfortranarray(np.array([[0.0, 1.0], [1.0, 0.0]]))
    assert not dense_ldl(Z, np.empty(2))


def test_meshes_keep_cholmod_and_expanders_get_the_tail():
    # a mesh's tail holds a small share of the flops and its head needs many
    # levels: CHOLMOD's simplicial code stays; an expander's tail is taken
    er = _m_of(graphs.erdos_renyi_adjacency(3050, 6.0, 0.01, seed=1))
    assert isinstance(tail_factor(er, Ldl(er)), TailLdl)
    side = 60
    path = sp.diags([-np.ones(side - 1), 2 * np.ones(side), -np.ones(side - 1)], [-1, 0, 1])
    grid = (sp.kron(path, sp.identity(side)) + sp.kron(sp.identity(side), path)
            + sp.identity(side ** 2)).tocsr()
    assert tail_factor(grid, Ldl(grid)) is None


def test_an_oracle_on_the_tail_factor_counts_like_the_dense_route():
    adj = graphs.erdos_renyi_adjacency(3050, 6.0, 0.01, seed=4)
    D, kappa = d_breve(adj, 0.2), kappa0(adj) + 0.2
    spec = BreveSpectrum(D, kappa, progress=False)
    assert spec.route == "factor" and "dense (BLAS-3 LDLᵀ)" in spec.reason
    blk = [b for b in spec.blocks if b.route == "factor"][0]
    assert blk.tail_flops is not None and blk.tail_flops > 0.9 * blk.flops
    ev = np.sort(np.linalg.eigvalsh(D.toarray()))
    for x in (ev[100] + 0.5 * (ev[101] - ev[100]), 0.5 * (ev[1500] + ev[1501]), 0.1):
        i = spec.inertia(x)
        assert abs(ev - x).min() > i.margin
        assert i.negative == np.sum(ev < x) and i.positive == np.sum(ev > x)
        assert "AMD" in i.how
    w = spec.eigenvalues_in(ev[2000] - 1e-9, ev[2010] + 1e-9)
    assert w.complete and w.count == 11
    np.testing.assert_allclose(w.values, ev[2000:2011], atol=1e-10)


def test_a_matvec_block_keeps_its_factorisation_for_the_planner():
    adj = graphs.erdos_renyi_adjacency(1500, 6.0, 0.01, seed=2)
    D, kappa = d_breve(adj, 0.2), kappa0(adj) + 0.2
    spec = BreveSpectrum(D, kappa, dense_max=500, flop_budget=1e5, progress=False)
    assert spec.route == "matvec"
    assert all(b.factorisable for b in spec.blocks if b.route == "matvec")
    other = spec.on_factor_route()
    assert other is spec.on_factor_route()            # built once
    assert other.route == "factor" and other.is_affordable and spec.route == "matvec"
    ev = np.sort(np.linalg.eigvalsh(D.toarray()))
    x = 0.5 * (ev[700] + ev[701])
    assert other.count_below(x) == 701
    with pytest.raises(ht.ParameterError):
        spec.count_below(x)
    # over the fill budget: no factorisation to keep
    spec = BreveSpectrum(D, kappa, dense_max=500, fill_budget=1000, progress=False)
    assert spec.route == "matvec" and spec.on_factor_route() is None
    # not on the matvec route
    assert BreveSpectrum(D, kappa, dense_max=500, progress=False).on_factor_route() is None


def test_a_diagonal_entry_that_is_exactly_zero_is_kept():
    # D̆_jj = 1 makes M_jj = 0, which sparse arithmetic drops (found by a review:
    # TailLdl raised ValueError while CHOLMOD's Ldl counted correctly)
    adj = graphs.erdos_renyi_adjacency(400, 6.0, 0.01, seed=1)
    M = _m_of(adj).tolil()
    j = 11
    M[j, :] = 0.0
    M[:, j] = 0.0
    M[j, j] = 0.0
    M[j, 12] = M[12, j] = -1e-3
    M = sp.csr_matrix(M)
    M.eliminate_zeros()
    assert M[j, j] == 0.0 and M.diagonal().size == M.shape[0]
    for k in (M.shape[0] - 150, dense_tail(Ldl(M).counts)):
        for s in (0.37 * 21.0, -0.01):
            _check_factorisation(M, k, s)


def test_a_matrix_symmetric_to_rounding_is_read_from_its_lower_triangle():
    # CHOLMOD and LAPACK read the lower triangle; so does TailLdl (a review found
    # the head-tail coupling read from the upper one: a count that depended on k)
    M = sp.csr_matrix(np.array([[1.0, 1.0 + 5e-13, 0.0],
                                [1.0, 1.0, 0.5],
                                [0.0, 0.5, 2.0]]))
    s = -2.5e-13
    ref = Ldl(M)
    ref_count = None
    assert ref.factor(s)
    _, d_ref, _ = ref.factors()
    ref_count = int(np.sum(d_ref < 0))
    for k in range(4):
        tl = TailLdl(M, ref, k)
        assert tl.factor(s)
        assert int(np.sum(tl.factors()[1] < 0)) == ref_count


def test_no_solve_or_factors_after_a_failed_factorisation():
    M = sp.csr_matrix(np.array([[1.0, 1.0, 0.0], [1.0, 2.0, 1.0], [0.0, 1.0, 3.0]]))
    ldl = Ldl(M)
    tl = TailLdl(M, ldl, 0)
    zero = M.toarray()[tl.perm[0], tl.perm[0]]        # the first pivot vanishes at s = M_00
    assert tl.factor(0.5) and tl.factor(zero) is False and tl.shift is None
    with pytest.raises(RuntimeError):
        tl.solve(np.ones(3))
    with pytest.raises(RuntimeError):
        tl.factors()
