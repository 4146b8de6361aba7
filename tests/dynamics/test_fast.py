"""The fast slow-manifold simulator against the full-order reference (ipmcfab/dynamics/fast.py).

The 50-random-gait comparison per chain runs in ``benchmarks/dynamics.py`` (about a minute of
Radau); here a few gaits per chain keep the suite within its time budget.
"""

from __future__ import annotations

import numpy as np
import pytest

from ipmcfab.dynamics.calibration import PAPER_LBBL_PHASES_DEG, PAPER_LBLBL_PHASES_DEG
from ipmcfab.dynamics.chain import ChainModel, model_for_robot
from ipmcfab.dynamics.fast import fast_speeds, fast_trajectories, peak_bytes, phi_functions
from ipmcfab.dynamics.reference import simulate_reference

FloatArray = np.ndarray


def speeds(
    model: ChainModel, phases: object, amplitude: object = 3.0, **kwargs: object
) -> FloatArray:
    """The fast simulator at the paper's 0.05 Hz for 60 s."""
    return fast_speeds(model, phases, amplitude, 0.05, 60.0, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("chain", "gaits"),
    [("LBBL", [(10.0, 200.0, 40.0, 300.0)]), ("LBLBL", [PAPER_LBLBL_PHASES_DEG])],
)
def test_fast_agrees_with_reference(chain: str, gaits: list[tuple[float, ...]]) -> None:
    """The LBBL paper gait is compared in test_calibration.py."""
    model = model_for_robot(chain)
    rng = np.random.default_rng(7)
    phases = np.vstack([*gaits, rng.uniform(0, 360, (1, model.n_actuators))])
    fast = speeds(model, phases)
    reference = np.array([simulate_reference(model, p, rtol=1e-7).speed_cm_min for p in phases])
    np.testing.assert_allclose(fast, reference, rtol=0.01)
    # Much tighter in fact; the loose bound is the requirement.
    assert np.max(np.abs(fast - reference)) < 2e-4 * np.max(np.abs(reference))


def test_batch_equals_single_runs_and_amplitude_forms() -> None:
    model = model_for_robot("LBBL")
    rng = np.random.default_rng(3)
    phases = rng.uniform(0, 360, (5, 4))
    amps = rng.uniform(1, 3, (5, 4))
    batch = speeds(model, phases, amps)
    single = [speeds(model, p, a)[0] for p, a in zip(phases, amps, strict=True)]
    np.testing.assert_allclose(batch, single, rtol=1e-12)
    per_actuator = speeds(model, phases, np.full(4, 2.0))
    scalar = speeds(model, phases, 2.0)
    np.testing.assert_allclose(per_actuator, scalar, rtol=1e-12)


def test_extrapolation_improves_on_a_single_grid() -> None:
    model = model_for_robot("LBBL")
    gait = np.array([[10.0, 200.0, 40.0, 300.0]])
    default = speeds(model, gait)[0]
    fine = speeds(model, gait, step_s=0.01, extrapolate=False)[0]
    single = speeds(model, gait, step_s=0.1, extrapolate=False)[0]
    # Richardson over 0.1/0.2 s lands closer to a 0.01 s run than 0.1 s alone does.
    assert abs(default - fine) < 0.2 * abs(single - fine)


def test_speed_is_linear_in_alpha_in_the_viscous_limit() -> None:
    """Exactly linear without the Coulomb bound; with it, the default robot's friction forces
    are ~1e-3 of their bounds, so any departure is far below the calibration's digits."""
    base = model_for_robot("LBBL", alpha_n_per_c=1.0)
    gait = np.array(PAPER_LBBL_PHASES_DEG)
    viscous = base.with_friction_coefficient(np.inf)
    one = speeds(viscous, gait)[0]
    three = speeds(viscous.with_alpha(3.0), gait)[0]
    assert abs(three / one - 3.0) < 1e-9
    bounded = speeds(base.with_alpha(3.0), gait)[0] / speeds(base, gait)[0]
    assert abs(bounded - 3.0) < 1e-6 * 3.0


def test_trajectory_follows_the_reference() -> None:
    model = model_for_robot("LBBL")
    gait = np.array(PAPER_LBBL_PHASES_DEG)
    fast = fast_trajectories(model, gait, np.full(4, 3.0), 0.05, 60.0)
    ref = simulate_reference(model, gait, time_s=fast.time_s[::20], rtol=1e-8)
    stroke = np.abs(ref.position_m).max()
    assert np.abs(fast.position_m[0, ::20] - ref.position_m).max() < 2e-3 * stroke
    np.testing.assert_allclose(fast.charge_c[0, ::20], ref.charge_c, atol=1e-6)


def test_phi_functions_are_continuous_and_exact() -> None:
    z = np.array([-0.0499999, -0.0500001, -0.3, -2.0])
    e, p1, p2, p3 = phi_functions(z)
    np.testing.assert_allclose(e, np.exp(z))
    np.testing.assert_allclose(p1, np.expm1(z) / z, rtol=1e-10)
    np.testing.assert_allclose(p2, (np.expm1(z) - z) / z**2, rtol=1e-9)
    np.testing.assert_allclose(p3, (np.expm1(z) - z - z**2 / 2) / z**3, rtol=1e-7)
    assert abs(p3[0] - p3[1]) < 1e-8


@pytest.mark.parametrize("chain", ["LBL", "LBBL", "LBBBBBBL"])
@pytest.mark.parametrize("trajectories", [False, True])
def test_memory_estimate_bounds_the_measured_peak(chain: str, trajectories: bool) -> None:
    """The guard's estimate is above what a run really allocates, and not wildly so."""
    import tracemalloc

    model = model_for_robot(chain)
    n_gaits = 1 if trajectories else 32
    phases = np.random.default_rng(0).uniform(0, 360, (n_gaits, model.n_actuators))
    amplitude = np.full(model.n_actuators, 3.0)
    run = fast_trajectories if trajectories else fast_speeds
    tracemalloc.start()
    try:
        run(model, phases, amplitude, 0.05, 300.0)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    estimate, chunk = peak_bytes(model, n_gaits, 0.05, 300.0, trajectories=trajectories)
    assert chunk == n_gaits
    assert peak <= estimate <= 2.0 * peak


def test_chunks_shrink_to_stay_within_the_memory_bound() -> None:
    """A one-hour run takes fewer gaits at a time instead of more memory; speeds do not change."""
    from ipmcfab.dynamics.drive import MAX_SIMULATION_BYTES

    model = model_for_robot("LBBL")
    n_bytes, chunk = peak_bytes(model, 4096, 0.05, 3600.0)
    assert chunk < 512 and n_bytes <= MAX_SIMULATION_BYTES
    gaits = np.random.default_rng(1).uniform(0, 360, (3, 4))
    together = speeds(model, gaits)
    alone = [speeds(model, g[None, :])[0] for g in gaits]
    np.testing.assert_allclose(together, alone, rtol=1e-12)
