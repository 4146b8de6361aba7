"""Dynamics: the electromechanical chain model, its simulators, a realistic plant, identification.

The model (``chain.py``) is the paper's RC actuators driving force transducers on a chain of
masses, springs and dampers with switchable leg friction (Eqs. 1-6, Table 1). Simulators: the
full-order reference (``reference.py``, Radau on Eq. 6) and the fast reduced model
(``fast.py``, batched over gaits); ``simulate_speeds`` / ``simulate`` are the entry points.
``RobotPlant`` adds stiction, degradation, scatter and noise. ``identify_step`` and
``identify_frequency`` fit parameters from measurements (Eqs. 7-8, Fig. 5b2).
"""

from ipmcfab.dynamics.calibration import (
    CALIBRATED_ALPHA,
    PAPER_LBBL_PHASES_DEG,
    PAPER_LBLBL_PHASES_DEG,
    PAPER_SPEED_CM_MIN,
    calibrate_alpha,
)
from ipmcfab.dynamics.chain import ChainModel, actuator_names, chain_model, model_for_robot
from ipmcfab.dynamics.plant import PlantOptions, RobotPlant
from ipmcfab.dynamics.simulate import Trajectory, simulate, simulate_speeds
from ipmcfab.dynamics.statespace import Eq6Matrices, eq6_matrices

__all__ = [
    "CALIBRATED_ALPHA",
    "PAPER_SPEED_CM_MIN",
    "PAPER_LBBL_PHASES_DEG",
    "PAPER_LBLBL_PHASES_DEG",
    "calibrate_alpha",
    "ChainModel",
    "chain_model",
    "model_for_robot",
    "actuator_names",
    "simulate_speeds",
    "simulate",
    "Trajectory",
    "PlantOptions",
    "RobotPlant",
    "Eq6Matrices",
    "eq6_matrices",
]
