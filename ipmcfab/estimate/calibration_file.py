"""The calibration file ``ipmcfab calibrate`` writes and ``--calibration`` reads.

It is a TOML file holding the fitted constants (spec names and units, as in the material's
``[electromechanical]``), their covariance in ``ln`` of each value (the thickness exponent
in its own value), the correlations for reading, the measurements and what the fit predicts
for each, and one provenance line naming the dataset by name and SHA-256 (no date, so that the
same data give the same file byte for byte).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ipmcfab.errors import SpecError
from ipmcfab.estimate.constants import ConstantsCovariance, ElectromechanicalConstants
from ipmcfab.specs.base import load_toml

__all__ = [
    "Calibration",
    "CalibrationCheck",
    "load_calibration",
    "apply_calibration",
    "calibration_toml",
]

KIND = "calibration"


@dataclass(frozen=True)
class CalibrationCheck:
    """One measured figure beside what the calibrated constants give for it.

    record : the part (or robot, witness) measured. quantity : e.g. ``capacitance_mf``.
    fitted : True when some fitted constant depends on it (it informed the fit), False when
    it is a check the fit did not use (a prediction of the other constants).
    """

    record: str
    quantity: str
    measured: float
    predicted: float
    fitted: bool


@dataclass(frozen=True)
class Calibration:
    """Constants fitted to a dataset, their covariance and provenance (see module doc)."""

    dataset: str
    dataset_sha256: str
    material: str
    records: tuple[str, ...]
    values: Mapping[str, float]
    fitted: tuple[str, ...]
    tied: Mapping[str, str]
    covariance: ConstantsCovariance
    checks: tuple[CalibrationCheck, ...] = ()

    @property
    def provenance(self) -> str:
        """One line: how many records of which dataset (name and hash), no date."""
        return (
            f"calibrated: {len(self.records)} records of {self.dataset} "
            f"(sha256 {self.dataset_sha256[:16]}), fitted {', '.join(self.fitted)}"
        )

    @property
    def standard_errors(self) -> dict[str, float]:
        """Standard error of each fitted constant (in ln, absolute for the exponent)."""
        se = self.covariance.standard_errors
        return {n: float(s) for n, s in zip(self.covariance.names, se, strict=True)}

    @property
    def correlation(self) -> np.ndarray:
        """Correlation matrix of ``covariance.names``."""
        se = self.covariance.standard_errors
        scale = np.where(se > 0, se, 1.0)
        return np.asarray(self.covariance.matrix / np.outer(scale, scale))


def apply_calibration(
    constants: ElectromechanicalConstants, calibration: Calibration
) -> ElectromechanicalConstants:
    """Return ``constants`` with the calibration's values and covariance."""
    if calibration.material and constants.material and calibration.material != constants.material:
        raise SpecError(
            f"the constants fitted to {calibration.dataset} are those of material "
            f"{calibration.material!r}, not {constants.material!r}: calibrate that material",
            field="calibration",
        )
    import dataclasses

    updated = constants.with_values(**dict(calibration.values))
    return dataclasses.replace(
        updated, covariance=calibration.covariance, calibration=calibration.provenance
    )


def _float(value: float) -> str:
    if not math.isfinite(value):
        raise SpecError(f"calibration: cannot write the non-finite number {value}")
    return repr(float(value))


def _string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _array(values: Sequence[Any]) -> str:
    return "[" + ", ".join(_string(v) if isinstance(v, str) else _float(v) for v in values) + "]"


def calibration_toml(cal: Calibration) -> str:
    """Return the calibration as TOML text (see the module docstring)."""
    corr = cal.correlation
    lines = [
        "# Written by `ipmcfab calibrate`; read by `ipmcfab estimate --calibration FILE`.",
        "# [constants] are in the units of the material's [electromechanical] section;",
        "# [covariance] is of ln(value) (coupling_thickness_exponent: of its value).",
        f"kind = {_string(KIND)}",
        f"dataset = {_string(cal.dataset)}",
        f"dataset_sha256 = {_string(cal.dataset_sha256)}",
        f"material = {_string(cal.material)}",
        f"records = {_array(cal.records)}",
        f"fitted = {_array(cal.fitted)}",
        f"provenance = {_string(cal.provenance)}",
        "",
        "[constants]",
        *(f"{k} = {_float(v)}" for k, v in cal.values.items()),
        "",
        "[tied]",
        "# constants no measurement informs, set equal to another fitted constant",
        *(f"{k} = {_string(v)}" for k, v in cal.tied.items()),
        "",
        "[standard_error]",
        *(f"{k} = {_float(v)}" for k, v in cal.standard_errors.items()),
        "",
        "[covariance]",
        f"names = {_array(cal.covariance.names)}",
        "matrix = [",
        *(f"  {_array(row)}," for row in np.asarray(cal.covariance.matrix)),
        "]",
        "",
        "[correlation]",
        f"names = {_array(cal.covariance.names)}",
        "matrix = [",
        *(f"  {_array(np.round(row, 6))}," for row in corr),
        "]",
    ]
    for check in cal.checks:
        lines += [
            "",
            "[[check]]",
            f"record = {_string(check.record)}",
            f"quantity = {_string(check.quantity)}",
            f"measured = {_float(check.measured)}",
            f"predicted = {_float(check.predicted)}",
            f"fitted = {'true' if check.fitted else 'false'}",
        ]
    return "\n".join(lines) + "\n"


def load_calibration(path: str | Path) -> Calibration:
    """Read a calibration file; a missing or malformed one is a one-line SpecError naming the
    file (field ``calibration``, so the CLI names its ``--calibration``)."""
    try:
        data = load_toml(path)
    except SpecError as exc:
        raise SpecError(f"calibration {exc}", field="calibration") from None
    if data.get("kind") != KIND:
        raise SpecError(
            f"calibration {path}: not a file written by ipmcfab calibrate (kind = "
            f"{data.get('kind')!r}): write one with it",
            field="calibration",
        )
    try:
        cov = data["covariance"]
        covariance = ConstantsCovariance(
            names=tuple(str(n) for n in cov["names"]),
            matrix=np.array(cov["matrix"], dtype=float),
            source=str(data["provenance"]),
        )
        checks = tuple(
            CalibrationCheck(
                record=str(c["record"]),
                quantity=str(c["quantity"]),
                measured=float(c["measured"]),
                predicted=float(c["predicted"]),
                fitted=bool(c["fitted"]),
            )
            for c in data.get("check", [])
        )
        return Calibration(
            dataset=str(data["dataset"]),
            dataset_sha256=str(data["dataset_sha256"]),
            material=str(data.get("material", "")),
            records=tuple(str(r) for r in data["records"]),
            values={str(k): float(v) for k, v in data["constants"].items()},
            fitted=tuple(str(f) for f in data["fitted"]),
            tied={str(k): str(v) for k, v in data.get("tied", {}).items()},
            covariance=covariance,
            checks=checks,
        )
    except (KeyError, TypeError, ValueError) as exc:
        if isinstance(exc, SpecError):
            raise SpecError(f"{path}: {exc}", field="calibration") from None
        raise SpecError(
            f"{path}: malformed calibration file ({type(exc).__name__}: {exc}): write it "
            "again with ipmcfab calibrate",
            field="calibration",
        ) from None
