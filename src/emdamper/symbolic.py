"""A symbolic derivation of the model from its Lagrangian, with sympy.

The equations of motion of the generalized model: kinetic energy ``T = m_eq xeq'^2/2``,
potential energy ``U = k_m (x - x1)^2/2``, dissipation function
``R = c_eq xeq'^2/2 + c_1 (x1' - xeq')^2/2 + c_m (x' - x1')^2/2`` and virtual
work ``dW = F_a d(x_eq) - F d(x)``. Lagrange's equation for each coordinate
``q`` in ``(x, x1, x_eq)``::

    d/dt (dT/dq') - dT/dq + dU/dq + dR/dq' = Q_q

Laplace-transforming the three equations (zero initial state) and solving
for ``F`` gives ``H_a``, ``H_v`` and ``c_t`` independently of the closed forms
in :mod:`emdamper.network`. sympy is needed only here (the ``symbolic``
extra).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # sympy is an optional extra, imported when a derivation runs
    import sympy

__all__ = ["Derivation", "derive"]


@dataclass(frozen=True)
class Derivation:
    """The result of :func:`derive`; every attribute is a sympy object.

    Attributes
    ----------
    symbols : dict
        ``s``, ``m_eq``, ``c_eq``, ``c_1``, ``c_m``, ``k_m``, ``c_a``, ``F_a``,
        ``F`` by name.
    equations_of_motion : list
        The three Lagrange equations in the time domain, as ``Eq`` objects.
    H_a, H_v, c_t : sympy.Expr
        Rational functions of ``s`` (``c_t`` for the free-end law
        ``F_a = -c_a v``).
    c_t_machine : sympy.Expr
        ``c_t`` for the machine-speed law ``F_a = -c_a v_eq``.

    """

    symbols: dict[str, sympy.Symbol]
    equations_of_motion: list[sympy.Eq]
    H_a: sympy.Expr
    H_v: sympy.Expr
    c_t: sympy.Expr
    c_t_machine: sympy.Expr

    def rigid(self, expression: sympy.Expr) -> sympy.Expr:
        """The limit ``c_1 -> oo`` of an expression (a leak-free transmission).

        Parameters
        ----------
        expression : sympy.Expr
            An expression in the derivation's symbols.

        Returns
        -------
        sympy.Expr
            Its limit, simplified.

        """
        import sympy

        return sympy.simplify(sympy.limit(expression, self.symbols["c_1"], sympy.oo))


def derive() -> Derivation:
    """Derive the equations of motion and transfer functions from the Lagrangian.

    Returns
    -------
    Derivation
        The symbols, the three equations of motion, and ``H_a``, ``H_v``,
        ``c_t`` under both closures, as rational functions of ``s``.

    Examples
    --------
    >>> d = derive()
    >>> import sympy
    >>> sym = d.symbols
    >>> sympy.simplify(d.H_a.subs(sym["s"], 0))
    c_1/(c_1 + c_eq)

    """
    import sympy

    t, s = sympy.symbols("t s")
    m_eq, c_eq, c_1, c_m, k_m, c_a = sympy.symbols("m_eq c_eq c_1 c_m k_m c_a", positive=True)
    force, actuator = sympy.symbols("F F_a")
    x, x1, xeq = (sympy.Function(n)(t) for n in ("x", "x1", "x_eq"))
    dx, dx1, dxeq = (q.diff(t) for q in (x, x1, xeq))

    kinetic = m_eq * dxeq**2 / 2
    potential = k_m * (x - x1) ** 2 / 2
    dissipation = c_eq * dxeq**2 / 2 + c_1 * (dx1 - dxeq) ** 2 / 2 + c_m * (dx - dx1) ** 2 / 2
    generalized_force = {x: -force, x1: 0, xeq: actuator}

    equations = []
    for q in (x, x1, xeq):
        dq = q.diff(t)
        lhs = kinetic.diff(dq).diff(t) - kinetic.diff(q) + potential.diff(q) + dissipation.diff(dq)
        equations.append(sympy.Eq(sympy.expand(lhs), generalized_force[q]))

    # Laplace transform with zero initial state: each derivative is a factor s.
    big_x, big_x1, big_xeq = sympy.symbols("X X1 X_eq")
    laplace = {}
    for q, big in ((x, big_x), (x1, big_x1), (xeq, big_xeq)):
        laplace[q.diff(t, 2)] = s**2 * big
        laplace[q.diff(t)] = s * big
        laplace[q] = big
    transformed = [eq.subs(laplace) for eq in equations]

    def solve_force(extra: dict[Any, Any]) -> Any:
        unknowns = [big_x1, big_xeq, force]
        solution = sympy.solve([e.subs(extra) for e in transformed], unknowns, dict=True)[0]
        return solution[force]

    velocity = sympy.Symbol("V")
    # x = V/s for a free-end speed V; F_a = 0 for H_v, V = 0 for H_a.
    h_v = sympy.factor(sympy.simplify(-solve_force({big_x: velocity / s, actuator: 0}) / velocity))
    h_a = sympy.factor(sympy.simplify(solve_force({big_x: 0}).diff(actuator)))
    c_t = sympy.factor(
        sympy.simplify(-solve_force({big_x: velocity / s, actuator: -c_a * velocity}) / velocity)
    )
    machine = [e.subs({actuator: -c_a * s * big_xeq, big_x: velocity / s}) for e in transformed]
    solved = sympy.solve(machine, [big_x1, big_xeq, force], dict=True)[0]
    c_t_machine = sympy.factor(sympy.simplify(-solved[force] / velocity))
    return Derivation(
        symbols={
            "s": s,
            "m_eq": m_eq,
            "c_eq": c_eq,
            "c_1": c_1,
            "c_m": c_m,
            "k_m": k_m,
            "c_a": c_a,
            "F_a": actuator,
            "F": force,
        },
        equations_of_motion=equations,
        H_a=h_a,
        H_v=h_v,
        c_t=c_t,
        c_t_machine=c_t_machine,
    )
