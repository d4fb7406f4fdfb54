import numpy as np
from numpy.testing import assert_allclose

from emdamper.simulation import QuadraticForm
from emdamper.simulation.forms import along, bilinear


def random_form(rng, shape=(), size=5):
    # Per-design weights and rows, one shared row, and a square.
    a, b = rng.normal(size=(*shape, size)), rng.normal(size=size)
    c = rng.uniform(1, 2, shape)
    square = rng.normal(size=(*shape, size))
    return QuadraticForm.product(a, b, c) + QuadraticForm.product(square, square, -0.5)


def direct(form, w):
    # p(w) = sum_t c_t (a_t . w)(b_t . w), evaluated term by term.
    return sum(c * np.sum(a * w, -1) * np.sum(b * w, -1) for c, a, b in form.terms)


def test_the_matrix_evaluates_the_products():
    rng = np.random.default_rng(1)
    form = random_form(rng, (4,))
    Q = form.matrix()
    assert Q.shape == (4, 5, 5)
    assert_allclose(Q, np.swapaxes(Q, -1, -2))
    w = rng.normal(size=(4, 5))
    assert_allclose(np.einsum("ki,kij,kj->k", w, Q, w), direct(form, w), rtol=1e-12)
    assert_allclose((-form).matrix(), -Q)
    assert_allclose(form.scaled(3.0).matrix(), 3.0 * Q)


def test_substitution_and_mean_match_the_matrix_algebra():
    rng = np.random.default_rng(2)
    form = random_form(rng, (3,))
    T = rng.normal(size=(5, 7))
    # w = T x: Q_x = T^T Q T.
    assert_allclose(form.substituted(T).matrix(), T.T @ form.matrix() @ T, rtol=1e-12, atol=1e-12)
    # E[w^T Q w] = tr(Q P) for a covariance P (one per design, and shared).
    root = rng.normal(size=(3, 5, 5))
    P = root @ np.swapaxes(root, -1, -2)
    expected = np.einsum("kij,kji->k", form.matrix(), P)
    assert_allclose(form.mean(P), expected, rtol=1e-12)
    assert_allclose(form.mean(P[0]), np.einsum("kij,ji->k", form.matrix(), P[0]), rtol=1e-12)


def test_bilinear_broadcasts_like_einsum():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(2, 3, 4, 4))
    for a, b in (
        (rng.normal(size=(2, 3, 4)), rng.normal(size=4)),
        (rng.normal(size=4), rng.normal(size=(3, 4))),
    ):
        assert_allclose(bilinear(a, P, b), np.einsum("...i,...ij,...j->...", a, P, b), rtol=1e-12)
    assert_allclose(bilinear(P[0, 0, 0], P[0, 0], P[0, 0, 1]), P[0, 0, 0] @ P[0, 0] @ P[0, 0, 1])


def test_along_a_record_matches_each_matrix():
    # Two forms sharing one row object, a square and an empty form, on the
    # first columns of a wider record (a strided view): each power must be
    # x_k^T Q x_k with its own matrix.
    rng = np.random.default_rng(4)
    shared = rng.normal(size=5)
    first = random_form(rng) + QuadraticForm.product(shared, shared, 2.0)
    second = QuadraticForm.product(shared, rng.normal(size=5), -1.5)
    wide = rng.normal(size=(200, 8))
    x = wide[:, :5]
    forms = {"first": first, "second": second, "none": QuadraticForm(())}
    result = along(forms, x)
    assert list(result) == ["first", "second", "none"]
    for name in ("first", "second"):
        expected = np.einsum("ki,ij,kj->k", x, forms[name].matrix(), x)
        assert_allclose(result[name], expected, rtol=1e-12, atol=1e-12)
        assert np.ptp(result[name]) > 1
    assert_allclose(result["none"], 0.0, atol=0)
