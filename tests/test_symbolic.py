import math

import numpy as np
import pytest

# A test extra: a missing one fails here instead of skipping the module.
import sympy
from hypothesis import given, settings
from numpy.testing import assert_allclose

from emdamper import evaluate
from emdamper.symbolic import derive
from strategies import log_uniform, parameters

DERIVATION = derive()


def numeric(expression, p, c_a=0.0):
    sym = DERIVATION.symbols
    values = {
        sym["m_eq"]: p.m_eq,
        sym["c_eq"]: p.c_eq,
        sym["c_m"]: p.c_m,
        sym["k_m"]: p.k_m,
        sym["c_a"]: c_a,
    }
    if math.isinf(p.c_1):
        expression = DERIVATION.rigid(expression)
    else:
        values[sym["c_1"]] = p.c_1
    return sympy.lambdify(sym["s"], expression.subs(values), "numpy")


def test_equations_of_motion_are_those_of_the_model():
    s = sympy.Symbol
    eqs = DERIVATION.equations_of_motion
    t = s("t")
    x, x1, xeq = (sympy.Function(n)(t) for n in ("x", "x1", "x_eq"))
    m_eq, c_eq, c_1, c_m, k_m = (
        DERIVATION.symbols[n] for n in ("m_eq", "c_eq", "c_1", "c_m", "k_m")
    )
    F, F_a = DERIVATION.symbols["F"], DERIVATION.symbols["F_a"]
    spring = k_m * (x - x1) + c_m * (x.diff(t) - x1.diff(t))
    assert sympy.simplify(eqs[0].lhs - eqs[0].rhs - (spring + F)) == 0
    assert (
        sympy.simplify(eqs[1].lhs - eqs[1].rhs - (c_1 * (x1.diff(t) - xeq.diff(t)) - spring)) == 0
    )
    third = m_eq * xeq.diff(t, 2) + c_eq * xeq.diff(t) - c_1 * (x1.diff(t) - xeq.diff(t)) - F_a
    assert sympy.simplify(eqs[2].lhs - eqs[2].rhs - third) == 0


@pytest.mark.slow
@settings(max_examples=40)
@given(parameters(), log_uniform(1e-2, 1e4), log_uniform(1.0, 1e4))
def test_symbolic_transfer_functions_match_the_closed_forms(p, f_hz, c_a):
    s = 2j * np.pi * f_hz
    assert_allclose(numeric(DERIVATION.H_a, p)(s), evaluate(p, "H_a", s), rtol=1e-9)
    assert_allclose(numeric(DERIVATION.H_v, p)(s), evaluate(p, "H_v", s), rtol=1e-9)
    assert_allclose(numeric(DERIVATION.c_t, p, c_a)(s), evaluate(p, "c_t", s, c_a), rtol=1e-9)
    assert_allclose(
        numeric(DERIVATION.c_t_machine, p, c_a)(s), evaluate(p, "c_t", s, c_a, "machine"), rtol=1e-9
    )


def test_rigid_limit_is_the_printed_formula():
    sym = DERIVATION.symbols
    s, m, c_eq, c_m, k = (sym[n] for n in ("s", "m_eq", "c_eq", "c_m", "k_m"))
    printed = (k + s * c_m) / (m * s**2 + (c_eq + c_m) * s + k)
    assert sympy.simplify(DERIVATION.rigid(DERIVATION.H_a) - printed) == 0
