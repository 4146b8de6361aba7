"""The model prior with stiction: linear in alpha, signed, cached, and refused when malformed."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from ipmcfab.dynamics import PlantOptions, RobotPlant, model_for_robot
from ipmcfab.errors import OptimizerError
from ipmcfab.learning import model_prior as model_prior_module
from ipmcfab.learning.bayesopt import BayesianOptimizer
from ipmcfab.learning.model_prior import (
    MODEL_PRIOR_RESIDUAL_VARIANCE,
    ModelSource,
    model_prior,
    prior_means,
    prior_speeds,
)
from ipmcfab.learning.runner import make_optimizer
from ipmcfab.learning.transfer import SimulationPrior

GAITS = np.array([[30.0, 300.0, 150.0], [90.0, 10.0, 200.0], [0.0, 270.0, 90.0]])


def test_speeds_with_stiction_scale_with_alpha_and_flip_with_the_sign() -> None:
    """Forces, the stiction band and so every velocity are proportional to alpha."""
    model = model_for_robot("LBBL")
    right = prior_speeds(ModelSource(model), GAITS)
    tenth = prior_speeds(ModelSource(model.with_alpha(model.alpha_n_per_c / 10)), GAITS)
    np.testing.assert_allclose(tenth, 0.1 * right, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(prior_speeds(ModelSource(model, sign=-1.0), GAITS), -right)
    # Without scatter it is the plant's own law on the nominal robot, stiction included.
    nominal = RobotPlant(model, PlantOptions(scatter_frac=0.0, degradation=False))
    expected = [nominal.expected_speed(np.r_[0.0, g]) for g in GAITS]
    np.testing.assert_allclose(prior_speeds(ModelSource(model, scatter_frac=0.0), GAITS), expected)


def test_scatter_draws_change_the_speeds_reproducibly() -> None:
    model = model_for_robot("LBBL")
    drawn = ModelSource(model, scatter_frac=0.1, seed=3)
    first = prior_speeds(drawn, GAITS)
    np.testing.assert_array_equal(first, prior_speeds(drawn, GAITS))
    nominal = prior_speeds(ModelSource(model, scatter_frac=0.0), GAITS)
    assert not np.allclose(first, nominal, rtol=1e-3)


def test_the_prior_is_built_once_and_its_optimum_is_the_first_trial() -> None:
    source = ModelSource(model_for_robot("LBBL"), n_gaits=64)
    prior = model_prior(source)
    assert model_prior(source) is prior  # cached per source
    opt = make_optimizer("bo-residual", [(0.0, 360.0)] * 3, [True] * 3, 0, model=source)
    assert isinstance(opt, BayesianOptimizer)
    assert opt.residual_variance == MODEL_PRIOR_RESIDUAL_VARIANCE
    first = opt.ask()
    sample = 360.0 * np.random.default_rng(0).uniform(size=(2000, 3))
    # The first trial is the prior mean's maximiser: no random gait beats it in the prior.
    assert prior.mean(first[None])[0] >= prior.mean(sample).max() - 1e-6


def test_equal_sources_share_one_prior(monkeypatch: pytest.MonkeyPatch) -> None:
    """prior_means copies its source and the optimiser makes a fresh ModelSource per run: an
    equal source, even of an equal but distinct model, must reuse the prior, not refit it."""
    built = []
    fit = model_prior_module.fit_simulation_prior

    def counting_fit(*args: Any, **kwargs: Any) -> SimulationPrior:
        built.append(1)
        return fit(*args, **kwargs)

    monkeypatch.setattr(model_prior_module, "fit_simulation_prior", counting_fit)
    # A seed no other test uses, so that nothing cached before this test serves it.
    for _ in range(2):
        prior_means(ModelSource(model_for_robot("LBBL"), n_gaits=16, seed=9173))
    assert len(built) == 1
    copy = ModelSource(model_for_robot("LBBL"), n_gaits=16, seed=9173)
    assert model_prior(copy) is model_prior(
        ModelSource(model_for_robot("LBBL"), n_gaits=16, seed=9173)
    )
    # A source that differs in one model number is a different prior.
    model = model_for_robot("LBBL")
    prior_means(ModelSource(model.with_alpha(model.alpha_n_per_c / 10), n_gaits=16, seed=9173))
    assert len(built) == 2


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"sign": 2.0}, "sign"),
        ({"n_gaits": 1}, "n_gaits"),
        ({"scatter_frac": -0.1}, "scatter_frac"),
    ],
)
def test_malformed_sources_are_refused_naming_the_field(
    change: dict[str, float], field: str
) -> None:
    with pytest.raises(OptimizerError) as caught:
        ModelSource(model_for_robot("LBBL"), **change)  # type: ignore[arg-type]
    assert caught.value.field == field


def test_a_residual_variance_must_be_positive() -> None:
    with pytest.raises(OptimizerError, match="residual_variance must be > 0"):
        BayesianOptimizer([(0.0, 360.0)], [True], prior_mean=np.sin, residual_variance=0.0)
