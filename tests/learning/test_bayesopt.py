"""BayesianOptimizer: the public ask/tell API, errors, reproducibility, the kernel hook."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from ipmcfab.errors import OptimizerError
from ipmcfab.learning import BayesianOptimizer, BestObserved, RandomSearch
from ipmcfab.learning.bayesopt import DEFAULT_ACQUISITION
from ipmcfab.learning.kernels import Kernel, Product, SquaredExponential
from ipmcfab.learning.space import circular_distance_deg
from ipmcfab.learning.testfunctions import best_after, by_name

OPTIMUM = np.array([300.0, 20.0])


def _speed(X: np.ndarray) -> np.ndarray:
    """A smooth periodic test objective with its maximum 2.0 at OPTIMUM (wraps near 0 deg)."""
    r = np.radians(np.atleast_2d(X) - OPTIMUM)
    return 1.0 + 0.6 * np.cos(r[:, 0]) + 0.4 * np.cos(r[:, 1])


def _run(opt: BayesianOptimizer, n: int) -> np.ndarray:
    xs = []
    for _ in range(n):
        x = opt.ask()
        opt.tell(x, float(_speed(x)[0]))
        xs.append(x)
    return np.array(xs)


def test_finds_periodic_optimum_with_known_target() -> None:
    opt = BayesianOptimizer(bounds=[(0, 360)] * 2, periodic=[True] * 2, target=1.9, seed=0)
    _run(opt, 20)
    x, y = opt.best
    assert y > 1.9  # reaching the target is what a known target asks for
    assert np.all(circular_distance_deg(x, OPTIMUM) < 45)


def test_expected_improvement_converges_to_the_optimum() -> None:
    opt = BayesianOptimizer([(0, 360)] * 2, [True] * 2, acquisition="ei", seed=0)
    _run(opt, 20)
    x, y = opt.best
    assert y > 0.995 * 2.0
    assert np.all(circular_distance_deg(x, OPTIMUM) < 10)


def test_same_seed_same_sequence_and_different_seed_differs() -> None:
    a = _run(BayesianOptimizer([(0, 360)] * 2, [True] * 2, seed=7), 6)
    b = _run(BayesianOptimizer([(0, 360)] * 2, [True] * 2, seed=7), 6)
    c = _run(BayesianOptimizer([(0, 360)] * 2, [True] * 2, seed=8), 6)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_tell_many_seeds_the_model() -> None:
    grid = np.stack(np.meshgrid(np.arange(0, 360, 45.0), np.arange(0, 360, 45.0)), -1)
    X = grid.reshape(-1, 2)
    opt = BayesianOptimizer([(0, 360)] * 2, [True] * 2, seed=0)
    opt.tell_many(X, _speed(X))
    assert opt.n_observations == 64
    mean, std = opt.predict(OPTIMUM[None])
    assert mean[0] == pytest.approx(2.0, abs=0.05)
    x = opt.ask()  # not a Sobol point: the GP is in charge with 64 observations
    assert float(_speed(x)[0]) > 1.9


def test_prior_mean_is_used_far_from_data() -> None:
    opt = BayesianOptimizer([(0, 1)], prior_mean=lambda X: 10 * X[:, 0], seed=0)
    opt.tell_many(np.array([[0.0], [0.05]]), np.array([0.0, 0.5]))
    mean, _ = opt.predict(np.array([[0.9]]))
    assert mean[0] == pytest.approx(9.0, abs=0.5)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"bounds": [(0, 360), (10, 10)]}, "lo >= hi"),
        ({"bounds": [(5, 1)]}, "lo >= hi"),
        ({"bounds": [(0, 1)], "periodic": [True, False]}, "periodic has 2"),
        ({"bounds": [(0, 1)], "acquisition": "thompson"}, "unknown acquisition"),
        ({"bounds": [(0, 1)], "target": "high"}, "target must be"),
        ({"bounds": [(0, 1)], "prior_scale": "free"}, "unknown prior_scale"),
        ({"bounds": [(0, 1)], "n_initial": 0}, "n_initial must be"),
        ({"bounds": [(0, 1)], "harmonic": True}, "periodic input"),
    ],
)
def test_bad_construction(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(OptimizerError, match=message):
        BayesianOptimizer(**kwargs)  # type: ignore[arg-type]


def test_bad_tell() -> None:
    opt = BayesianOptimizer([(0, 360)] * 3, [True] * 3)
    with pytest.raises(OptimizerError, match="3 values per point"):
        opt.tell([1.0, 2.0], 1.0)
    with pytest.raises(OptimizerError, match="NaN"):
        opt.tell([1.0, 2.0, 3.0], float("nan"))
    with pytest.raises(OptimizerError, match="NaN"):
        opt.tell([np.nan, 2.0, 3.0], 1.0)
    with pytest.raises(OptimizerError, match="no observations"):
        _ = opt.best
    bounded = BayesianOptimizer([(0, 1)])
    with pytest.raises(OptimizerError, match="outside its bounds"):
        bounded.tell([1.5], 1.0)
    opt.tell([370.0, -10.0, 0.0], 1.0)  # periodic inputs wrap
    np.testing.assert_allclose(opt.best[0], [10.0, 350.0, 0.0])


class _Recording(Kernel):
    """A kernel that reads the trial index from the last column (and records it)."""

    uses_trial_index = True

    def __init__(self, dim: int, seen: list[np.ndarray]) -> None:
        self.dim, self.seen = dim, seen

    @property
    def theta(self) -> np.ndarray:
        return np.zeros(0)

    @property
    def bounds(self) -> np.ndarray:
        return np.zeros((0, 2))

    def with_theta(self, theta: np.ndarray) -> _Recording:
        return self

    def __call__(self, A: np.ndarray, B: np.ndarray) -> np.ndarray:
        self.seen.append(A[:, self.dim])
        return 0.9 ** np.abs(A[:, None, self.dim] - B[None, :, self.dim])

    def diag(self, A: np.ndarray) -> np.ndarray:
        return np.ones(len(A))


def test_trial_index_column_reaches_a_time_aware_kernel() -> None:
    seen: list[np.ndarray] = []
    kernel = Product(
        SquaredExponential([0.2, 0.2], dims=[0, 1], periods=[1.0, 1.0]), _Recording(2, seen)
    )
    opt = BayesianOptimizer([(0, 360)] * 2, [True] * 2, kernel=kernel, seed=0)
    assert kernel.uses_trial_index
    _run(opt, 4)
    training = [s for s in seen if len(s) == 3 and np.all(s == np.arange(3))]
    candidates = [s for s in seen if len(s) > 3 and np.all(s == 3.0)]
    assert training and candidates


@pytest.mark.parametrize("name", ["cosines2", "vonmises2", "hartmann3"])
def test_the_default_beats_random_search(name: str) -> None:
    # Deterministic seeds; the default must beat random search's median best after 15
    # evaluations and come close to the optimum (random search stays below 0.9 on each).
    fn = by_name(name)
    bo = [best_after(BayesianOptimizer(fn.bounds, fn.periodic, seed=s), fn, 15) for s in range(3)]
    rs = [best_after(RandomSearch(fn.bounds, fn.periodic, seed=s), fn, 15) for s in range(3)]
    assert fn.normalised(float(np.median(bo))) > 0.95
    assert np.median(bo) > np.median(rs)


def test_the_paper_baselines_stay_available_by_name() -> None:
    # A target is the paper's T (Eq. 12): passing one selects PI; no target is the default.
    best = BayesianOptimizer([(0, 360)] * 2, [True] * 2, target=BestObserved(), seed=0)
    assert best.acquisition == "pi" and isinstance(best.target_rule, BestObserved)
    known = BayesianOptimizer([(0, 360)] * 2, [True] * 2, target=2.8, seed=0)
    assert known.acquisition == "pi" and known.target_rule(np.array([0.0])) == 2.8
    assert BayesianOptimizer([(0, 360)], [True]).acquisition == DEFAULT_ACQUISITION == "logei"
    ei = BayesianOptimizer([(0, 360)], [True], target=BestObserved(), acquisition="ei")
    assert ei.acquisition == "ei"


def test_with_a_prior_mean_the_first_ask_is_the_prior_maximiser() -> None:
    opt = BayesianOptimizer(
        [(0, 360)], [True], prior_mean=lambda X: np.cos(np.radians(X[:, 0] - 250))
    )
    assert opt.n_initial == 0
    assert circular_distance_deg(opt.ask(), np.array([250.0]))[0] < 1.0


def test_a_learned_scale_recovers_a_model_that_is_off_by_a_factor() -> None:
    # The plant is 10 m(x) + 2; the model m is right in shape only. With the scale learned the
    # GP predicts the plant far from the data; the fixed residual (paper Alg. 2) cannot.
    def model(X: np.ndarray) -> np.ndarray:
        return np.sin(2 * np.pi * X[:, 0]) + 0.5 * np.cos(2 * np.pi * X[:, 1])

    X = np.array([[0.05, 0.1], [0.3, 0.8], [0.55, 0.35], [0.8, 0.6], [0.15, 0.55]])
    y = 10 * model(X) + 2
    far = np.array([[0.25, 0.0], [0.7, 0.5]])  # the plant's best and worst region, unseen
    learned = BayesianOptimizer([(0, 1)] * 2, prior_mean=model, seed=0)
    fixed = BayesianOptimizer([(0, 1)] * 2, prior_mean=model, prior_scale="fixed", seed=0)
    for opt in (learned, fixed):
        opt.tell_many(X, y)
    gp = learned.model()
    assert gp.mean_scale_ == pytest.approx(10, rel=0.05)
    assert gp.mean_offset_ == pytest.approx(2, abs=0.3)
    truth = 10 * model(far) + 2
    np.testing.assert_allclose(learned.predict(far)[0], truth, atol=0.3)
    assert np.max(np.abs(fixed.predict(far)[0] - truth)) > 2.0


def test_a_family_of_prior_means_keeps_the_one_the_data_support() -> None:
    """Two candidate models, peaked 100 deg apart; the plant is 3 x the second one plus 1."""

    def peaked_at(centre: float) -> Callable[[np.ndarray], np.ndarray]:
        return lambda X: np.exp(2 * np.cos(np.radians(X[:, 0] - centre)))

    first, second = peaked_at(60.0), peaked_at(160.0)
    opt = BayesianOptimizer([(0, 360)], [True], prior_mean=[first, second], seed=0)
    # Before any trial the family's first model says where to start.
    assert circular_distance_deg(opt.ask(), np.array([60.0]))[0] < 1.0
    X = np.array([[60.0], [200.0], [300.0], [120.0]])
    opt.tell_many(X, 3 * second(X) + 1)
    opt.model()
    assert opt.chosen_prior == 1
    assert circular_distance_deg(opt.ask(), np.array([160.0]))[0] < 5.0
    # The same data told the other way round select the other model.
    other = BayesianOptimizer([(0, 360)], [True], prior_mean=[second, first], seed=0)
    other.tell_many(X, 3 * second(X) + 1)
    other.model()
    assert other.chosen_prior == 0
