"""The hypothesis experiment: summary statistics with censoring, verdicts, a tiny real run."""

from __future__ import annotations

import json

import numpy as np
import pytest

from ipmcfab.dynamics import load_robot
from ipmcfab.errors import OptimizerError
from ipmcfab.learning.experiment_report import results_to_markdown, write_results
from ipmcfab.learning.experiment_stats import (
    DOES_NOT_HOLD,
    HOLDS,
    UNDECIDED,
    bootstrap_fraction,
    compare_areas,
    compare_medians,
    judge,
)
from ipmcfab.learning.experiments import (
    BO_BEST,
    BO_KNOWN,
    PG,
    ExperimentRun,
    HypothesisDesign,
    HypothesisResults,
    run_hypotheses,
    summarize,
    verdicts,
)
from ipmcfab.learning.objective import GridOptimum
from ipmcfab.learning.robots import model_objective
from ipmcfab.learning.runner import RunResult


def _run(method: str, first_hit: int | None, budget: int, seed: int) -> ExperimentRun:
    score = np.full(budget, 0.5)
    if first_hit is not None:
        score[first_hit - 1 :] = 1.0
    result = RunResult(np.zeros((budget, 3)), score, np.zeros((budget, 3)), score, 0.0)
    return ExperimentRun("model", method, "none", 0, seed, budget, result)


def _results(runs: list[ExperimentRun]) -> HypothesisResults:
    design = HypothesisDesign(seeds=4, snrs=(float("inf"),), plant=False)
    optimum = GridOptimum(np.zeros(3), 1.0, 15.0, 1)
    return HypothesisResults(design, "LBBL", optimum, None, tuple(runs), 0.0)


def test_median_iqr_and_censoring_at_budget_plus_one() -> None:
    runs = [_run(PG, h, 100, s) for s, h in enumerate([10, 20, None, None])]
    runs += [_run(BO_BEST, h, 30, s) for s, h in enumerate([4, 6, 8, 10])]
    runs += [_run(BO_KNOWN, h, 30, s) for s, h in enumerate([3, 3, 5, None])]
    rows = {r.method: r for r in summarize(_results(runs))}
    pg = rows[PG]
    assert pg.reached_95 == 2
    assert pg.median_95 == pytest.approx(np.median([10, 20, 101, 101]))
    assert pg.iqr_95 == pytest.approx(tuple(np.percentile([10, 20, 101, 101], [25, 75])))
    assert rows[BO_BEST].median_95 == 7.0
    assert rows[BO_KNOWN].median_95 == 4.0
    assert pg.reached_95_ci is not None and pg.reached_95_ci.point == 0.5
    assert "95 % of best possible" in results_to_markdown(_results(runs))


def _many(method: str, hits: list[int | None], budget: int) -> list[ExperimentRun]:
    return [_run(method, h, budget, s) for s, h in enumerate(hits)]


def test_bootstrap_fraction_matches_the_binomial_interval() -> None:
    """Oracle: the normal approximation of a binomial proportion, p +- 1.96 sqrt(p q / n)."""
    reached = np.array([True] * 15 + [False] * 15)
    ci = bootstrap_fraction(reached)
    half = 1.96 * np.sqrt(0.25 / 30)
    assert ci.point == 0.5
    assert ci.low == pytest.approx(0.5 - half, abs=0.04)
    assert ci.high == pytest.approx(0.5 + half, abs=0.04)


def test_clearly_separated_methods_hold_and_reversed_do_not() -> None:
    """Constructed runs whose truth is known: BO reaches the level at 4-8, PG at 60-90 (of
    200), the known target at 3-5 and best observed at 10-14, 30 runs each."""
    rng = np.random.default_rng(0)
    runs = _many(PG, list(rng.integers(60, 91, 30)), 200)
    runs += _many(BO_BEST, list(rng.integers(10, 15, 30)), 50)
    runs += _many(BO_KNOWN, list(rng.integers(3, 6, 30)), 50)
    found = {v.statement: v for v in verdicts(_results(runs))}
    assert [v.outcome for v in found.values()] == [HOLDS, HOLDS, HOLDS]
    # Reversed: the "known" target now the slower one.
    runs = _many(PG, list(rng.integers(60, 91, 30)), 200)
    runs += _many(BO_BEST, list(rng.integers(3, 6, 30)), 50)
    runs += _many(BO_KNOWN, list(rng.integers(10, 15, 30)), 50)
    h2a = next(v for v in verdicts(_results(runs)) if v.name == "H2a")
    assert h2a.outcome == DOES_NOT_HOLD
    assert all(c.outcome == DOES_NOT_HOLD for comp in h2a.comparisons for c in comp.criteria)


def test_a_verdict_whose_interval_straddles_the_line_is_undecided() -> None:
    """Same distribution on both sides (B's runs are A's, shuffled): neither claim is true,
    and the runs cannot show it is false."""
    rng = np.random.default_rng(1)
    hits = [int(h) for h in rng.integers(5, 30, 30)]
    a = np.array([np.where(np.arange(40) + 1 >= h, 1.0, 0.5) for h in hits])
    b = a[rng.permutation(30)]
    crit = compare_medians(a, b, 0.95)
    assert crit.difference.low < 0 < crit.difference.high
    assert crit.outcome == UNDECIDED
    assert compare_areas(a, b).outcome == UNDECIDED


def test_censoring_decides_only_what_it_can() -> None:
    never = np.full((30, 40), 0.5)
    early = np.where(np.arange(40) + 1 >= 10, 1.0, 0.5)[None, :].repeat(30, 0)
    # A never reaches, B always at 10 with the same budget: A is certainly not faster.
    assert compare_medians(never, early, 0.95).outcome == DOES_NOT_HOLD
    # Neither reaches: nothing is known about which would have been faster.
    assert compare_medians(never, never, 0.95).outcome == UNDECIDED
    # A reaches at 10 and B never: A is faster.
    assert compare_medians(early, never, 0.95).outcome == HOLDS


def test_a_censored_median_supports_no_claim() -> None:
    # BO never reaches 95 % in 30: budget + 1 = 31 is below half of PG's 101, yet H1 must not
    # hold; BO known reaches at 5 against PG's >100: that holds.
    runs = _many(PG, [None] * 30, 100) + _many(BO_BEST, [None] * 30, 30)
    runs += _many(BO_KNOWN, [5] * 30, 30)
    h1 = [v for v in verdicts(_results(runs)) if v.name == "H1"]
    assert h1[0].outcome != HOLDS
    assert h1[1].outcome == HOLDS


def test_bad_design() -> None:
    with pytest.raises(OptimizerError, match="seeds"):
        HypothesisDesign(seeds=0)
    with pytest.raises(OptimizerError, match="grid_step_deg"):
        HypothesisDesign(grid_step_deg=0.0)
    with pytest.raises(OptimizerError, match="gaits over 3 phases") as caught:
        HypothesisDesign(grid_step_deg=3.0).check_grids(3)
    assert caught.value.field == "grid_step_deg"
    HypothesisDesign(grid_step_deg=6.0).check_grids(3)  # 216,000 gaits: within the cap


TINY = HypothesisDesign(
    seeds=1,
    snrs=(float("inf"), 10.0),
    bo_evaluations=4,
    pg_evaluations=8,
    grid_step_deg=60.0,
    plant=False,
)


@pytest.mark.slow
def test_tiny_design_end_to_end(tmp_path: object) -> None:
    results = run_hypotheses(load_robot("LBBL"), TINY, jobs=1)
    assert len(results.runs) == TINY.n_runs() == 3 * 2 * 2
    for run in results.runs:
        assert len(run.result.score) == run.budget
        assert np.all(np.isfinite(run.result.score))
        # Scores are noise-free speeds of recommendations: recomputable independently.
        speeds = model_objective(load_robot("LBBL")).true_speed(run.result.recommended[-1:])
        assert run.result.score[-1] == pytest.approx(speeds[0])
    out = write_results(results, tmp_path / "hyp")  # type: ignore[operator]
    data = json.loads((out / "hypotheses.json").read_text())
    assert {r["method"] for r in data["summary"]} == {PG, BO_BEST, BO_KNOWN}
    assert (out / "fig6_convergence.png").stat().st_size > 10_000
    env = data["environment"]
    assert env["numpy"] == np.__version__ and env["cpu_count"] >= 1
    assert {"scipy", "ipmcfab", "platform"} <= set(env)


SMALL_WITH_PLANT = HypothesisDesign(
    seeds=2,
    plant_seeds=2,
    snrs=(float("inf"),),
    bo_evaluations=5,
    pg_evaluations=16,
    plant_evaluations=4,
    grid_step_deg=60.0,
    plant_grid_step_deg=120.0,
)


@pytest.mark.slow
def test_any_number_of_workers_gives_the_same_results() -> None:
    robot = load_robot("LBBL")
    one = run_hypotheses(robot, SMALL_WITH_PLANT, jobs=1)
    two = run_hypotheses(robot, SMALL_WITH_PLANT, jobs=2)
    assert len(one.runs) == len(two.runs) == SMALL_WITH_PLANT.n_runs()
    for a, b in zip(one.runs, two.runs, strict=True):
        assert (a.part, a.method, a.noise, a.initial, a.seed) == (
            b.part,
            b.method,
            b.noise,
            b.initial,
            b.seed,
        )
        np.testing.assert_array_equal(a.result.evaluated, b.result.evaluated)
        np.testing.assert_array_equal(a.result.score, b.result.score)
    assert one.plant_optimum is not None and two.plant_optimum is not None
    assert one.plant_optimum.speed_cm_min == two.plant_optimum.speed_cm_min
    # Verdicts on a small run: not exact numbers, but each outcome follows from its intervals,
    # and with two seeds a known-target BO is never shown to be slower than PG.
    for v in verdicts(two):
        for comp in v.comparisons:
            for c in comp.criteria:
                assert c.outcome == judge(c.difference, c.strict)
                assert c.difference.low <= c.difference.point <= c.difference.high
    h1_known = [v for v in verdicts(two) if v.name == "H1"][1]
    assert h1_known.outcome != DOES_NOT_HOLD


@pytest.mark.parametrize("jobs", [1, 2])
def test_interrupt_returns_the_finished_runs(jobs: int) -> None:
    design = HypothesisDesign(
        seeds=1, bo_evaluations=3, pg_evaluations=4, grid_step_deg=90.0, plant=False
    )

    def stop_after_two(done: int, total: int, label: str) -> None:
        if done == 2:
            raise KeyboardInterrupt

    results = run_hypotheses(load_robot("LBBL"), design, stop_after_two, jobs=jobs)
    assert results.interrupted and len(results.runs) == 2
