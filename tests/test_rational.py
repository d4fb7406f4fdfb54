import numpy as np
from hypothesis import assume, given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from emdamper.rational import real_roots

coefficient = st.floats(-1e3, 1e3).filter(lambda c: abs(c) > 1e-3)


def sorted_real(roots):
    return np.sort(roots[np.isfinite(roots)])


@given(st.lists(st.floats(-50, 50), min_size=1, max_size=3, unique=True), coefficient)
def test_roots_of_polynomials_built_from_known_real_roots(roots, scale):
    roots = np.array(roots)
    # Skip near-multiple roots, whose conditioning limits any method.
    assume(len(roots) == 1 or np.min(np.diff(np.sort(roots))) >= 1e-2)
    coefficients = scale * np.poly(roots)
    padded = np.concatenate([np.zeros(4 - coefficients.size), coefficients])
    found = sorted_real(real_roots(padded))
    assert_allclose(found, np.sort(roots), rtol=1e-9, atol=1e-9)


def test_complex_roots_are_nan_and_batches_work():
    batch = np.array([[0.0, 1.0, 0.0, 1.0], [1.0, -6.0, 11.0, -6.0], [0.0, 0.0, 2.0, -4.0]])
    roots = real_roots(batch)
    assert np.isnan(roots[0]).all()
    assert_allclose(sorted_real(roots[1]), [1.0, 2.0, 3.0], rtol=1e-14)
    assert_allclose(sorted_real(roots[2]), [2.0], rtol=1e-14)


@given(
    st.lists(st.floats(-12, 12), min_size=3, max_size=3),
    st.lists(st.sampled_from([-1.0, 1.0]), min_size=3, max_size=3),
    coefficient,
)
def test_cubic_roots_many_decades_apart_keep_relative_accuracy(exponents, signs, scale):
    roots = np.array([s * 10.0**e for s, e in zip(signs, exponents, strict=True)])
    ratios = np.abs(roots[:, None] / roots[None, :])
    # Near-multiple roots are ill-conditioned for any method.
    assume(not np.any((ratios > 1 / 1.5) & (ratios < 1.5) & ~np.eye(3, dtype=bool)))
    coefficients = scale * np.poly(roots)
    found = sorted_real(real_roots(coefficients))
    assert found.size == 3
    assert_allclose(found, np.sort(roots), rtol=1e-10, atol=0)
