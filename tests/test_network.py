import math

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import reference as ref
from emdamper import EHA, ROT, InputError, Parameters, evaluate, state_space, transfer_function
from emdamper.network import transfer_functions
from strategies import log_uniform, parameters
from tolerances import ALGEBRAIC, NUMERIC

F_HZ = np.logspace(-3, 5, 401)
PRESETS = [EHA.parameters, ROT.parameters]


def state_space_response(ss, s):
    """C (sI - A)^-1 B + D at each s, for the float matrices exactly (40 digits).

    The matrices' entries are taken as the exact binary numbers they are, so
    the only error left is the rounding of those entries: a float solve of
    ``(sI - A) x = B`` would lose the digits of that system's condition
    number (~5e7 over the decades of the strategies) and blur the check.
    """
    A, B, C, D = (mpmath.matrix(np.asarray(m).tolist()) for m in (ss.A, ss.B, ss.C, ss.D))
    out = []
    with mpmath.workdps(40):
        for si in s:
            system = mpmath.mpc(si) * mpmath.eye(A.rows) - A
            G = C * (mpmath.inverse(system) * B) + D
            out.append([[complex(G[i, j]) for j in range(G.cols)] for i in range(G.rows)])
    return np.array(out)


@pytest.mark.parametrize("p", PRESETS, ids=["EHA", "ROT"])
def test_closed_forms_match_model_formulas(p):
    s = ref.jw(F_HZ)
    assert_allclose(evaluate(p, "H_a", s), ref.H_a(s, *ref.values(p)), **ALGEBRAIC)
    assert_allclose(evaluate(p, "H_v", s), ref.H_v(s, *ref.values(p)), **ALGEBRAIC)
    assert_allclose(evaluate(p, "c_t", s, 2000.0), ref.c_t(s, 2000.0, *ref.values(p)), **ALGEBRAIC)


@given(parameters(), log_uniform(1e-3, 1e5))
def test_series_impedance_route(p, f_hz):
    s = ref.jw(f_hz)
    assert_allclose(evaluate(p, "H_v", s), ref.series_impedance(s, *ref.values(p)), rtol=1e-10)


@given(parameters(), log_uniform(1e-3, 1e5), st.one_of(st.just(0.0), log_uniform(1.0, 1e5)))
def test_state_space_route(p, f_hz, c_a):
    s = ref.jw([f_hz])

    open_loop = state_space(p)
    G = state_space_response(open_loop, s)
    # F = H_a F_a - H_v v: the v column is -H_v, the F_a column H_a.
    assert_allclose(G[:, 0, 0], -evaluate(p, "H_v", s), rtol=1e-10)
    assert_allclose(G[:, 0, 1], evaluate(p, "H_a", s), rtol=1e-10)
    for closure in ("free-end", "machine"):
        loop = state_space(p, c_a, closure)
        closed = state_space_response(loop, s)
        assert_allclose(closed[:, 0, 0], -evaluate(p, "c_t", s, c_a, closure), rtol=1e-10)


@given(parameters())
def test_dc_gains(p):
    # H_a(0) = 1/(1 + c_eq/c_1), H_v(0) = c_eq H_a(0): the paper's formulas at s = 0.
    g = 0.0 if math.isinf(p.c_1) else 1.0 / p.c_1
    assert_allclose(evaluate(p, "H_a", 0.0), 1.0 / (1.0 + p.c_eq * g), **ALGEBRAIC)
    assert_allclose(evaluate(p, "H_v", 0.0), p.c_eq / (1.0 + p.c_eq * g), **ALGEBRAIC)


@given(parameters())
def test_high_frequency_limits(p):
    # H_a ~ (c_m s) / (m_eq (1 + c_m/c_1) s^2) -> 0; H_v -> c_m c_1/(c_1 + c_m).
    tf = transfer_function(p, "H_v")
    g = 0.0 if math.isinf(p.c_1) else 1.0 / p.c_1
    assert_allclose(tf.numerator[0] / tf.denominator[0], p.c_m / (1.0 + p.c_m * g), **ALGEBRAIC)
    assert transfer_function(p, "H_a").numerator[0] == 0.0


@given(parameters(), log_uniform(1e-3, 1e5))
def test_passivity_of_the_uncontrolled_impedance(p, f_hz):
    value = evaluate(p, "H_v", ref.jw(f_hz))
    # Re H_v >= 0 up to rounding of the imaginary part.
    assert value.real >= -1e-12 * abs(value)


@given(parameters(rigid=False), log_uniform(1e-2, 1e4), log_uniform(0.1, 1e4))
def test_machine_closure_stays_passive(p, f_hz, c_a):
    value = evaluate(p, "c_t", ref.jw(f_hz), c_a, "machine")
    assert value.real >= -1e-12 * abs(value)


@given(parameters(rigid=True), log_uniform(1e-2, 1e4))
def test_continuity_as_c_1_grows(p, f_hz):
    # c_1 is in series: the admittance 1/H_v gains exactly 1/c_1, so the
    # leaky device tends to the rigid one at rate 1/c_1 (and never jumps).
    s = ref.jw(f_hz)
    rigid = 1.0 / evaluate(p, "H_v", s)
    for c_1 in (1e4, 1e8, 1e12):
        leaky = 1.0 / evaluate(
            Parameters(m_eq=p.m_eq, c_eq=p.c_eq, c_1=c_1, c_m=p.c_m, k_m=p.k_m), "H_v", s
        )
        assert abs(leaky - rigid - 1.0 / c_1) <= 1e-12 * (abs(rigid) + abs(leaky))


def test_rigid_coefficients_are_exact_not_a_stand_in():
    tf = transfer_function(ROT.parameters, "H_a")
    assert tf.denominator.tolist() == [5.6, 300.0, 200000.0]
    assert tf.numerator.tolist() == [0.0, 50.0, 200000.0]
    assert np.all(np.isfinite(transfer_function(ROT.parameters, "H_v").numerator))


def test_machine_closure_equals_extra_equivalent_damping():
    p = EHA.parameters
    s = ref.jw(F_HZ)
    stiffer = Parameters(m_eq=p.m_eq, c_eq=p.c_eq + 1500.0, c_1=p.c_1, c_m=p.c_m, k_m=p.k_m)
    assert_allclose(
        evaluate(p, "c_t", s, 1500.0, "machine"), evaluate(stiffer, "H_v", s), **ALGEBRAIC
    )


def test_free_end_closure_at_zero_gain_is_H_v():
    s = ref.jw(F_HZ)
    for p in PRESETS:
        assert_allclose(evaluate(p, "c_t", s, 0.0), evaluate(p, "H_v", s), **ALGEBRAIC)


@pytest.mark.parametrize("closure", ["free-end", "machine"])
@pytest.mark.parametrize("c_a", [0.0, 700.0, np.array([0.0, 0.0]), np.array([0.0, 300.0])])
def test_the_three_functions_at_once_are_the_three_calls(closure, c_a):
    # The shared route against transfer_function itself, coefficient by
    # coefficient: a family, a zero gain given as an array (c_t takes its
    # shape) and a gain that changes D(s) under the machine closure.
    p = Parameters(m_eq=[[3.0], [40.0]], c_eq=250.0, c_1=[[9e3], [math.inf]], c_m=50.0, k_m=2e5)
    together = transfer_functions(p, c_a, closure)
    alone = [transfer_function(p, q, c_a, closure) for q in ("H_a", "H_v", "c_t")]
    for one, other in zip(together, alone, strict=True):
        assert one.numerator.shape == other.numerator.shape
        assert one.denominator.shape == other.denominator.shape
        assert_allclose(one.numerator, other.numerator, rtol=1e-15, atol=0.0)
        assert_allclose(one.denominator, other.denominator, rtol=1e-15, atol=0.0)
    # As documented: for a scalar c_a = 0, c_t is H_v itself (not rebuilt);
    # an array of zeros is rebuilt, to take its shape.
    _, h_v, c_t = transfer_functions(p, 0.0, closure)
    assert c_t is h_v
    one = Parameters(m_eq=3.0, c_eq=250.0, c_1=9e3, c_m=50.0, k_m=2e5)
    _, h_v, c_t = transfer_functions(one, np.zeros(3), closure)
    assert c_t is not h_v and c_t.numerator.shape[:-1] == (3,)


def test_broadcasting_a_design_sweep():
    m = np.logspace(0, 2, 7)[:, None]
    p = Parameters(m_eq=m, c_eq=250.0, c_1=math.inf, c_m=50.0, k_m=2e5)
    s = ref.jw(np.logspace(-1, 3, 11))
    grid = evaluate(p, "H_a", s)
    assert grid.shape == (7, 11)
    for i in range(7):
        single = Parameters(m_eq=float(m[i, 0]), c_eq=250.0, c_1=math.inf, c_m=50.0, k_m=2e5)
        assert_allclose(grid[i], evaluate(single, "H_a", s), **ALGEBRAIC)


def test_poles_natural_frequency_and_damping_ratio():
    for p in PRESETS:
        ss = state_space(p)
        d2, d1, d0 = transfer_function(p, "H_a").denominator
        assert_allclose(
            np.sort_complex(ss.poles()), np.sort_complex(np.roots([d2, d1, d0])), **NUMERIC
        )
        assert_allclose(ss.natural_frequency(), math.sqrt(d0 / d2), **ALGEBRAIC)
        assert_allclose(ss.damping_ratio(), d1 / (2 * math.sqrt(d0 * d2)), **ALGEBRAIC)
    assert state_space(EHA.parameters).states == ("delta", "v_eq")
    assert state_space(EHA.parameters).inputs == ("v", "F_a")
    assert state_space(EHA.parameters).outputs == ("F",)
    for closure in ("free-end", "machine"):
        assert state_space(EHA.parameters, 100.0, closure).inputs == ("v",)


def test_poles_are_complex_even_when_real():
    # An overdamped device has real poles; numpy would return them as floats.
    p = Parameters(m_eq=1.0, c_eq=1e4, c_1=math.inf, c_m=1.0, k_m=1e3)
    poles = state_space(p).poles()
    assert poles.dtype == np.complex128
    assert np.all(poles.imag == 0.0)


def test_state_space_of_a_family_is_each_device_state_space():
    m = np.array([1.0, 5.6, 40.0])
    family = Parameters(m_eq=m, c_eq=[100.0, 300.0, 900.0], c_1=2e4, c_m=50.0, k_m=2e5)
    for c_a, closure in ((None, "free-end"), (500.0, "free-end"), (500.0, "machine")):
        ss = state_space(family, c_a, closure)
        assert ss.A.shape == (3, 2, 2)
        for i in range(3):
            one = Parameters(m_eq=m[i], c_eq=[100.0, 300.0, 900.0][i], c_1=2e4, c_m=50.0, k_m=2e5)
            single = state_space(one, c_a, closure)
            for name in ("A", "B", "C", "D"):
                assert_allclose(getattr(ss, name)[i], getattr(single, name), **ALGEBRAIC)
            assert_allclose(ss.natural_frequency()[i], single.natural_frequency(), **ALGEBRAIC)
            assert_allclose(ss.damping_ratio()[i], single.damping_ratio(), **ALGEBRAIC)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (
            lambda: transfer_function(EHA.parameters, "H_x"),
            "quantity = 'H_x' is not allowed: quantity must be one of H_a, H_v, c_t",
        ),
        (
            lambda: transfer_function(EHA.parameters, "c_t", -1.0),
            "c_a = -1.0 N s/m is not allowed: c_a must be finite and >= 0",
        ),
        (
            lambda: transfer_function(EHA.parameters, "c_t", 1.0, "wheel"),
            "closure = 'wheel' is not allowed: closure must be one of free-end, machine",
        ),
        (
            lambda: state_space(EHA.parameters, math.nan),
            "c_a = nan N s/m is not allowed: c_a must be finite and >= 0",
        ),
    ],
)
def test_bad_arguments(call, message):
    # Each refusal names the parameter, its value, its unit and what is allowed.
    with pytest.raises(InputError) as raised:
        call()
    assert str(raised.value) == message


def test_a_gain_beyond_what_the_numerics_honour_is_refused():
    # c_a = 1e200 squared overflowed and the features reported no active band.
    from emdamper.network import MAX_GAIN, check_gain

    assert check_gain(MAX_GAIN) == MAX_GAIN
    for gain in (1e200, [10.0, 2e12]):
        with pytest.raises(InputError) as refused:
            check_gain(gain)
        largest = float(max(np.atleast_1d(gain)))
        assert str(refused.value) == (
            f"c_a = {largest!r} N s/m is not allowed: c_a must be at most 1e+12 N s/m"
        )


def test_coefficient_helpers_give_floats_even_from_integers():
    # The polynomial helpers promise float64 coefficients whatever the input
    # (integer products would wrap around silently).
    from emdamper.network import _stack, _times_mass_branch

    stacked = _stack(1, np.array([2, 3]), 4)
    assert stacked.dtype == np.float64
    np.testing.assert_array_equal(stacked, [[1.0, 2.0, 4.0], [1.0, 3.0, 4.0]])
    # (2 s + 3)(5 s + 7) = 10 s^2 + 29 s + 21, from integer inputs.
    product = _times_mass_branch(np.array([0, 2, 3]), 5, 7)
    assert product.dtype == np.float64
    np.testing.assert_array_equal(product, [10.0, 29.0, 21.0])
    big = _times_mass_branch(np.array([0, 2**62, 2**62]), 4, 4)  # int64 would overflow
    np.testing.assert_allclose(big, [2.0**64, 2.0**65, 2.0**64])


def test_evaluate_takes_no_damping_law_unless_given():
    # c_t with the default gain is the uncontrolled impedance H_v.
    s = 2j * np.pi * np.logspace(-1, 3, 9)
    np.testing.assert_array_equal(
        evaluate(EHA.parameters, "c_t", s), evaluate(EHA.parameters, "H_v", s)
    )


@pytest.mark.parametrize("closure", ["free-end", "machine"])
def test_h_v_ignores_a_damping_law_and_c_t_without_one_is_h_v(closure):
    # H_v is the uncontrolled impedance whatever c_a and closure are given;
    # c_t with the default gain (none) is H_v.
    for p in (EHA.parameters, ROT.parameters):
        plain = transfer_function(p, "H_v")
        given = transfer_function(p, "H_v", 700.0, closure)
        np.testing.assert_array_equal(given.numerator, plain.numerator)
        np.testing.assert_array_equal(given.denominator, plain.denominator)
        default = transfer_function(p, "c_t")
        np.testing.assert_array_equal(default.numerator, plain.numerator)
        np.testing.assert_array_equal(default.denominator, plain.denominator)
        with_law = transfer_function(p, "c_t", 700.0, closure)
        assert not np.array_equal(with_law.numerator, plain.numerator)  # the law shows in c_t
