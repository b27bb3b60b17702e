"""Claims of 001's linear-quadratic designs (``nnfb design``): each converges to the optimum of
scipy's Riccati solution (the other design methods' claims are asserted in
``tests/test_design_*.py``)."""

from nnfbctl import claims
from nnfbctl.claims.declared import Check, claim

TOLERANCES = {"kleinman": (1e-10, "Kleinman 1968: Newton's method on the CARE, exact"),
              "howard": (1e-10, "Hewer 1971: policy iteration on the DARE, exact"),
              "hdp": (1e-8, "value iteration from P0 = 0 converges geometrically"),
              "qlearning": (1e-6, "from simulated data with exploration noise")}


def gap(method):
    """``(first, last)``: the relative distance of the first and the last iterate's value
    ``x0^T P_i x0`` from the optimum."""
    rows, optimum = claims.lq_designs()[method]
    return (abs(rows[0]["cost"] - optimum) / optimum, abs(rows[-1]["cost"] - optimum) / optimum)


@claim("lq_designs", source="001 linear-quadratic designs", runs="claims.lq_designs",
       setting="kleinman on plant=linear (CARE); howard, hdp and qlearning on "
               "plant=linear_discrete (DARE), each from its default or a stabilizing start",
       checks={**{method: Check(f"{method}: |x0' P x0 - x0' P* x0| / x0' P* x0 at the end",
                                "<=", tolerance, origin)
                  for method, (tolerance, origin) in TOLERANCES.items()},
               "iterated": Check("the first iterate's distance / the method's tolerance", ">",
                                 1e3, "each had to iterate")},
       figure="lq_designs")
def lq_designs(measure):
    for method, (tolerance, _) in TOLERANCES.items():
        first, last = gap(method)
        measure(method, last)
        measure("iterated", first / tolerance)
