"""The safety paths: no uncertified gain ever leaves synthesize.

Each certifier of :mod:`hinf_tracking.synthesis.certificates` is fed a valid solution
(from ``synthesize``) and then perturbed versions of it; every perturbation
must raise :class:`CertificateError`.  Finally the solver itself is made to
return bad points (``hinf_tracking.synthesis.lmi_design.solve`` monkeypatched) and
``synthesize`` must raise instead of returning.
"""

import numpy as np
import pytest

import hinf_tracking as ht
from hinf_tracking import certificates, lmi_design
from hinf_tracking.exceptions import CertificateError, InfeasibleError


@pytest.fixture(scope="module")
def prob():
    return ht.paper_example()


@pytest.fixture(scope="module")
def t2(prob):
    """A certified Theorem 2 solution at γ = 1, ε = 0.25."""
    return ht.synthesize(prob, gamma=1.0, eps=0.25)


@pytest.fixture(scope="module")
def spec(prob):
    """A certified spectrum solution at γ = 1."""
    return ht.synthesize(prob, gamma=1.0, method="spectrum")


# -- the valid points pass (so that the failures below are the perturbations') ----

def test_theorem2_solution_recertifies(prob, t2):
    F, margin, norms = certificates.certify_theorem2(prob, t2.P, t2.V, t2.eps, 1.0)
    np.testing.assert_allclose(F, t2.F, rtol=1e-12)
    np.testing.assert_allclose(norms, t2.mode_norms, rtol=1e-9)
    assert margin < 0                      # the LMIs hold strictly
    assert np.max(norms) < 1.0


def test_spectrum_solution_recertifies(prob, spec):
    d = spec.details
    F, margin, norms = certificates.certify_spectrum(prob, d["G"], d["W"], d["P_i"],
                                                     d["lambdas"], 1.0)
    np.testing.assert_allclose(F, spec.F, rtol=1e-12)
    assert margin < 0
    assert np.max(norms) < 1.0


# -- Theorem 2: perturbed P, V, ε, γ --------------------------------------------------

def _theorem2_perturbations():
    def not_pd(P, V, eps):
        return P - (np.linalg.eigvalsh(P)[0] + 1.0) * np.eye(len(P)), V, eps

    return {
        "P not positive definite": not_pd,
        "P scaled by 1.5": lambda P, V, eps: (1.5 * P, V, eps),
        "P scaled by 0.5": lambda P, V, eps: (0.5 * P, V, eps),
        "V doubled": lambda P, V, eps: (P, 2.0 * V, eps),
        "V sign flipped": lambda P, V, eps: (P, -V, eps),
        "eps too large": lambda P, V, eps: (P, V, 1e3),
        "eps too small": lambda P, V, eps: (P, V, 1e-6),
    }


@pytest.mark.parametrize("what", sorted(_theorem2_perturbations()))
def test_theorem2_perturbed_point_is_refused(prob, t2, what):
    P, V, eps = _theorem2_perturbations()[what](t2.P.copy(), t2.V.copy(), t2.eps)
    with pytest.raises(CertificateError, match="Theorem 2 LMIs fail the numpy re-check"):
        certificates.certify_theorem2(prob, P, V, eps, 1.0)


def test_theorem2_gamma_too_small_is_refused(prob, t2):
    with pytest.raises(CertificateError, match="gamma=0.2"):
        certificates.certify_theorem2(prob, t2.P, t2.V, t2.eps, 0.2)


def test_certificate_error_is_an_infeasible_error_with_status_and_hint(prob, t2):
    with pytest.raises(InfeasibleError) as info:
        certificates.certify_theorem2(prob, -t2.P, t2.V, t2.eps, 1.0)
    assert isinstance(info.value, CertificateError)
    assert info.value.status == "certificate failed"
    assert info.value.hint == certificates.HINT


# -- spectrum: perturbed G, W, P_i, λ's, γ --------------------------------------------

def _spectrum_perturbations():
    return {
        "G halved": lambda G, W, Ps, lams: (0.5 * G, W, Ps, lams),
        "W tripled": lambda G, W, Ps, lams: (G, 3.0 * W, Ps, lams),
        "P_i negated": lambda G, W, Ps, lams: (G, W, [-P for P in Ps], lams),
        "P_i paired with the wrong lambdas": lambda G, W, Ps, lams: (G, W, Ps[::-1], lams),
        "one P_i zero": lambda G, W, Ps, lams: (G, W, [0 * Ps[0]] + list(Ps[1:]), lams),
    }


@pytest.mark.parametrize("what", sorted(_spectrum_perturbations()))
def test_spectrum_perturbed_point_is_refused(prob, spec, what):
    d = spec.details
    args = _spectrum_perturbations()[what](np.array(d["G"]), np.array(d["W"]),
                                           [np.array(P) for P in d["P_i"]],
                                           np.array(d["lambdas"]))
    with pytest.raises(CertificateError, match="spectrum LMIs fail the numpy re-check"):
        certificates.certify_spectrum(prob, *args, 1.0)


def test_spectrum_gamma_too_small_is_refused(prob, spec):
    d = spec.details
    with pytest.raises(CertificateError, match="gamma=0.2"):
        certificates.certify_spectrum(prob, d["G"], d["W"], d["P_i"], d["lambdas"], 0.2)


# -- the mode check -------------------------------------------------------------------

def test_mode_norm_above_gamma_is_refused(prob, t2):
    worst = float(np.max(t2.mode_norms))
    assert certificates.mode_certificate(prob, t2.F, worst * 1.001).max() == \
        pytest.approx(worst, rel=1e-9)
    with pytest.raises(CertificateError, match="exceeds the certified gamma"):
        certificates.mode_certificate(prob, t2.F, 0.9 * worst)


def test_unstable_gain_is_refused(prob):
    F = np.array([[0.0], [0.0], [-3.0]])         # destabilises every mode
    assert np.all(np.isinf(ht.mode_norms(prob, F)[0]))
    with pytest.raises(CertificateError, match="not Schur stable"):
        certificates.mode_certificate(prob, F, 1e6)


def test_one_unstable_mode_is_refused(prob):
    # the paper's F scaled up until some, but not all, modes leave the unit disk
    F0 = np.array(ht.PAPER_PRINTED["F"])
    for c in np.linspace(1.0, 6.0, 51):
        norms = ht.mode_norms(prob, c * F0)[0]
        if np.any(np.isinf(norms)) and np.any(np.isfinite(norms)):
            break
    else:
        pytest.fail("no scaling of the paper's F with a partly unstable mode family")
    with pytest.raises(CertificateError, match="not Schur stable"):
        certificates.mode_certificate(prob, c * F0, 1e6)


# -- the solver returns a bad point: synthesize must not return it -----------------------

class _TamperedSolve:
    """``lmi_design.solve`` that solves honestly, then negates every variable's value
    (a point that fails every LMI re-check), for the γ's `tamper` selects."""

    def __init__(self, monkeypatch, tamper=lambda gamma: True):
        self.real = lmi_design.solve
        self.tamper = tamper
        self.tampered, self.honest = [], []
        monkeypatch.setattr(lmi_design, "solve", self)

    def __call__(self, pproblem, solver, options, gamma=float("nan")):
        rec = self.real(pproblem, solver, options, gamma)
        if rec.ok and np.isfinite(gamma) and self.tamper(gamma):
            for var in pproblem.variables.values():
                var.value = -np.array(var.value, dtype=float)
            self.tampered.append(gamma)
        elif rec.ok and np.isfinite(gamma):   # (γ = inf: the stabilisability test)
            self.honest.append(gamma)
        return rec


def test_theorem2_bad_solver_point_raises_certificate_error(prob, monkeypatch):
    spy = _TamperedSolve(monkeypatch)
    with pytest.raises(CertificateError, match="Theorem 2 LMIs fail the numpy re-check"):
        ht.synthesize(prob, gamma=1.0, eps=0.25)
    assert spy.tampered == [1.0]            # the solver did return a (bad) point


def test_spectrum_bad_solver_point_raises_certificate_error(prob, monkeypatch):
    spy = _TamperedSolve(monkeypatch)
    with pytest.raises(CertificateError, match="spectrum LMIs fail the numpy re-check"):
        ht.synthesize(prob, gamma=1.0, method="spectrum")
    assert spy.tampered == [1.0]


def test_theorem2_certificate_of_a_given_gain_refuses_a_bad_point(prob, monkeypatch):
    spy = _TamperedSolve(monkeypatch)
    with pytest.raises(CertificateError):
        ht.theorem2_certificate(prob, ht.PAPER_PRINTED["F"], 1.0, 0.25)
    assert spy.tampered == [1.0]


def test_gamma_search_with_only_bad_points_raises(prob, monkeypatch):
    spy = _TamperedSolve(monkeypatch)
    with pytest.raises(InfeasibleError, match="no certified gamma found"):
        ht.synthesize(prob, eps=0.25)
    assert len(spy.tampered) >= 1 and not spy.honest


def test_gamma_search_never_returns_a_tampered_gamma(prob, monkeypatch):
    # the optimum is about 0.715 at ε = 0.25; honest from 0.75 up, bad points
    # below: the search must end on an honest γ, above the optimum
    spy = _TamperedSolve(monkeypatch, tamper=lambda gamma: gamma < 0.75)
    d = ht.synthesize(prob, eps=0.25, rtol=1e-2)
    assert spy.tampered, "the search never probed below 0.75, the test proves nothing"
    assert d.gamma >= 0.75 and d.gamma in spy.honest
    assert d.gamma not in spy.tampered
    # and what came back is certified by the numpy re-check
    F, _, norms = certificates.certify_theorem2(prob, d.P, d.V, d.eps, d.gamma)
    np.testing.assert_allclose(F, d.F, rtol=1e-12)
    assert np.max(norms) <= d.gamma


def test_mode_norms_above_gamma_are_tolerated_only_where_an_lmi_covers_the_mode():
    """The exact norm's tolerance GAMMA_RTOL is granted to modes an LMI covers; a mode
    outside the λ's of the LMIs rests on its exact norm alone (a review found an LMI
    at one benign λ accepted at a γ 5e-10 below the network norm)."""
    from hinf_tracking.synthesis.certificates import mode_certificate

    prob = ht.paper_example()
    F = ht.PAPER_PRINTED["F"]
    norms, _ = ht.ModeFamily(prob, F).norms()
    lam = np.asarray(prob.eigenvalues)
    worst = float(lam[int(np.argmax(norms))])
    gamma = float(np.max(norms)) * (1 - 5e-10)
    mode_certificate(prob, F, gamma)                                  # every mode covered
    mode_certificate(prob, F, gamma, covered=(worst, worst))
    others = [x for x in lam if abs(x - worst) > 1e-6]
    with pytest.raises(ht.CertificateError, match="outside the λ's the LMIs cover"):
        mode_certificate(prob, F, gamma, covered=(min(others), min(others)))
