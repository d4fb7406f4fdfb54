"""Named tolerance classes, passed as keywords: ``assert_allclose(a, b, **NUMERIC)``.

* ALGEBRAIC — two algebraically identical expressions in floating point.
* NUMERIC — an iterative or root-finding result against an exact one.
* SIMULATION — time stepping against a closed form.
* PUBLISHED — against a value quoted to a few digits in a publication.
"""

ALGEBRAIC = {"rtol": 1e-12, "atol": 0.0}
NUMERIC = {"rtol": 1e-9, "atol": 0.0}
SIMULATION = {"rtol": 1e-6, "atol": 0.0}
PUBLISHED = {"rtol": 2e-2, "atol": 0.0}
