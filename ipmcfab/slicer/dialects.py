"""Firmware dialects of the G-code writer, in one table.

Every flavour heats with M140/M190 and M104/M109 and moves with G0/G1; they differ in how a
fan, the motors and the heaters are switched off and in where the heater limits are set.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Dialect", "DIALECTS", "dialect"]


@dataclass(frozen=True)
class Dialect:
    """What differs between firmwares. ``limits`` is formatted with ``nozzle_c`` and ``bed_c``."""

    name: str
    firmware: str
    limits: str
    fan_off: str
    motors_off: str
    heaters_off: tuple[str, ...]


DIALECTS: dict[str, Dialect] = {
    "marlin": Dialect(
        name="marlin",
        firmware="Marlin",
        # Marlin refuses a target within HOTEND_OVERSHOOT (15 C) / BED_OVERSHOOT (10 C) of
        # the MAXTEMP; stock Configuration.h has HEATER_0_MAXTEMP 275 and BED_MAXTEMP 150.
        limits=(
            "stock Marlin caps at 275 C nozzle and 150 C bed: build with "
            "HEATER_0_MAXTEMP >= {nozzle_overshoot_c:g} and BED_MAXTEMP >= {bed_overshoot_c:g}"
        ),
        fan_off="M107",
        motors_off="M84",
        heaters_off=("M104 S0", "M140 S0"),
    ),
    "reprapfirmware": Dialect(
        name="reprapfirmware",
        firmware="RepRapFirmware",
        limits="config.g needs M143 H1 S{nozzle_overshoot_c:g} and M143 H0 S{bed_overshoot_c:g}",
        fan_off="M106 S0",
        motors_off="M18",
        heaters_off=("M104 S0", "M140 S0"),
    ),
    "klipper": Dialect(
        name="klipper",
        firmware="Klipper",
        limits=(
            "printer.cfg needs max_temp: {nozzle_overshoot_c:g} under [extruder] and "
            "max_temp: {bed_overshoot_c:g} under [heater_bed]"
        ),
        fan_off="M107",
        motors_off="M84",
        heaters_off=("TURN_OFF_HEATERS",),
    ),
}


def dialect(name: str) -> Dialect:
    """Return the dialect called ``name`` (``marlin``, ``reprapfirmware``, ``klipper``)."""
    try:
        return DIALECTS[name]
    except KeyError:
        known = ", ".join(DIALECTS)
        raise ValueError(f"unknown G-code flavor {name!r}: known flavors are {known}") from None
