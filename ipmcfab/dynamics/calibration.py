"""The force-per-charge constant alpha (Eq. 2), calibrated once to the paper's simulated speed.

The paper gives no value of alpha. It reports that its model of the LBBL robot crawls at
2.9 cm/min with the optimised gait of Table 2 (phases 0, 0, 270, 90 deg for body 1, body 2,
rear leg, front leg; Results, "Experiment results and discussion"). We choose alpha so that our
default model (``chain.py``) reproduces that, under these stated conditions: 3 V drive at
0.05 Hz, a 60 s run from rest (q = 0, nodes at rest), speed = mean node displacement / 60 s,
Table 1 parameters (bodies one and two, legs one and three), the same alpha for both bodies.

Derivation of the number. The model is linear in alpha: the leg frictions depend only on the
legs' charges, never on the displacements, and the forces are alpha q, so every displacement
(and the speed) is proportional to alpha. One reference run at alpha = 1 N/C (Radau,
rtol = 1e-11) gives 0.347118215349 cm/min, hence

    alpha = 2.9 / 0.347118215349 = 8.3545025 N/C.

:func:`ipmcfab.dynamics.simulate.calibrate_alpha` repeats that computation (this module is a
leaf of constants, so the chain model can import it); ``tests/dynamics/test_calibration.py``
checks that the stored constant still gives 2.9 cm/min in both simulators, and
``tests/dynamics/test_fast.py`` that the speed is linear in alpha.

The plant (``plant.py``) has two more fitted constants, kept here with their targets so that one
tool refits all three when the model changes (``python -m ipmcfab.dynamics.refit``; it rewrites
the ``FITTED_*`` / ``CALIBRATED_ALPHA`` lines below):

* the stiction band, fitted so that the nominal plant (no scatter, fresh actuators, no noise)
  crawls at the robot's measured 2.15 cm/min with the paper's LBBL gait (Results, Fig. 8);
* the charge scale of the wear, fitted so that the nominal plant running that gait 40 times
  in a row is at 0.5 / 2.15 = 0.233 of its first speed on the 40th trial (Conclusions: "less
  than a quarter of its initial achievable performance over the duration of optimization";
  Fig. 9: the robot reached about 0.5 cm/min, against 2.15 cm/min fresh).

None of them is a validation of the number it was fitted to.
"""

from __future__ import annotations

__all__ = [
    "CALIBRATED_ALPHA",
    "PAPER_SPEED_CM_MIN",
    "PAPER_LBBL_PHASES_DEG",
    "PAPER_LBLBL_PHASES_DEG",
    "PAPER_MEASURED_SPEED_CM_MIN",
    "WEAR_TARGET_RATIO",
    "WEAR_TARGET_TRIAL",
    "FITTED_STICTION_BAND_FRAC",
    "FITTED_ALPHA_CHARGE_SCALE_C",
    "CAPACITANCE_TO_ALPHA_SCALE",
]

#: Force per transferred charge of a body actuator (N/C), calibrated as in the module docstring.
CALIBRATED_ALPHA = 8.3545025
#: The paper's simulated LBBL speed with the optimised gait (cm/min; Results).
PAPER_SPEED_CM_MIN = 2.9
#: Table 2's optimised LBBL gait: body 1, body 2, rear leg (leg 1), front leg (Table 1 leg 3).
PAPER_LBBL_PHASES_DEG = (0.0, 0.0, 270.0, 90.0)
#: Table 2's optimised LBLBL gait: body 1, body 2, leg 1, leg 2, leg 3 (paper: 2.3 cm/min).
PAPER_LBLBL_PHASES_DEG = (0.0, 30.0, 270.0, 0.0, 110.0)
#: The real LBBL robot's speed with that gait (cm/min; Results, "Experiment results").
PAPER_MEASURED_SPEED_CM_MIN = 2.15
#: Speed on the last trial of a 40-trial campaign / speed on the first: 0.5 / 2.15 (Fig. 9's
#: converged 0.5 cm/min against the fresh 2.15; Conclusions: "less than a quarter").
WEAR_TARGET_RATIO = 0.5 / 2.15
#: The trial (1-based) at which :data:`WEAR_TARGET_RATIO` is met: the paper's campaigns ran
#: about 40 evaluations per direction (Fig. 9).
WEAR_TARGET_TRIAL = 40
#: Plant stiction band as a fraction of the bodies' reference force, fitted to 2.15 cm/min.
FITTED_STICTION_BAND_FRAC = 0.0011475376
#: Charge (C) over which a body's alpha decays by 1/e, fitted to :data:`WEAR_TARGET_RATIO`.
FITTED_ALPHA_CHARGE_SCALE_C = 7.3117591
#: C's charge scale / alpha's. assumption: capacitance wears three times slower than the
#: coupling (the ratio of the plant's earlier 30 C and 10 C scales); only their product is fitted.
CAPACITANCE_TO_ALPHA_SCALE = 3.0
