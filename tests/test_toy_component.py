"""Adding a controller with a claim, done once in the tests: a toy law ``tau = Kv r`` (the
example of docs/design.md, "Adding a plant or a controller") built as its factory would build
it, put through the checks the conformance walk applies to every component, and given a claim
that the claim machinery evaluates, renders into the README's table and fails when its
threshold is not met."""

import dataclasses

import jax.numpy as jnp
import numpy as np
import pytest
from test_conformance import (
    assert_batch_runs,
    assert_batches_and_differentiates_at_one_stage,
    assert_shapes_and_roles,
    pair_with_gain,
    run,
    run_batch,
)

from nnfbctl.config.build import build
from nnfbctl.controllers.base import NO_STATE, FilteredErrorController, tracking_errors
from nnfbctl.evidence.claims import table
from nnfbctl.evidence.claims.declared import Check, Claim
from nnfbctl.evidence.claims.measures import final_rms
from nnfbctl.kernel.linalg import mv
from nnfbctl.kernel.pytree import component


@component
class ToyLaw(FilteredErrorController):
    Kv: jnp.ndarray
    Lam: jnp.ndarray

    @classmethod
    def create(cls, Kv, Lam):
        return cls(Kv, Lam)

    def initial_state(self):
        return NO_STATE

    def control(self, t, meas, ref, z):
        e, edot, r = tracking_errors(meas, ref, self.Lam)
        return mv(self.Kv, r), NO_STATE, {}


@pytest.fixture(scope="module")
def toy_setups():
    """Three runs of the default arm and reference with the toy law at Kv = 20, 25, 30 (the
    gains as the build step hands them to a factory: matrices)."""
    setups = []
    for kv in (20, 25, 30):
        setup = build(pair_with_gain("twolink", "pd", "none", kv))
        controller = ToyLaw.create(setup.controller.Kv, setup.controller.Lam)
        setups.append(dataclasses.replace(setup, controller=controller))
    return setups


def test_the_toy_law_passes_the_checks_of_every_component(toy_setups):
    assert_shapes_and_roles(toy_setups[0], "toy_law")
    assert_batch_runs(toy_setups, run_batch(toy_setups), "toy_law")
    assert_batches_and_differentiates_at_one_stage(toy_setups)


def toy_claim(toy_setups, factor):
    def measure(record):
        toy, pd = (run(setup, t_final=2.0, final_window=1.0) for setup in (
            toy_setups[0], build(pair_with_gain("twolink", "pd", "none", 20))))
        record("like_pd", final_rms(toy, seconds=1.0) / final_rms(pd, seconds=1.0))

    return Claim(name="toy_law_vs_pd", source="000", runs="experiment=toy_law_vs_pd",
                 setting="the toy law against PD, the same Kv = 20", measure=measure,
                 checks={"like_pd": Check("toy / PD RMS error over the last second, each "
                                          "joint", "<=", factor, "the same law: 1")})


def test_the_toy_claim_is_evaluated_rendered_and_can_fail(toy_setups):
    [measured] = toy_claim(toy_setups, 1.0 + 1e-9).evaluate()
    assert measured.holds
    np.testing.assert_allclose(measured.value, 1.0, rtol=1e-9)  # tau = Kv r is PD's law
    [too_strict] = toy_claim(toy_setups, 0.5).evaluate()
    assert not too_strict.holds and "claimed <= 0.5" in str(too_strict)
    row = table.row(toy_claim(toy_setups, 1.0))
    assert row.startswith("| `experiment=toy_law_vs_pd` | 000 | the toy law against PD")
    assert "toy / PD RMS error over the last second, each joint <= 1 (the same law: 1)" in row
