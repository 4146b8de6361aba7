"""ipmcfab: from a parametric IPMC actuator design to a printed, plated, moving soft robot.

The method follows Carrico, Hermans, Kim and Leang, "3D-Printing and Machine Learning Control
of Soft Ionic Polymer-Metal Composite Actuators", Sci. Rep. 9 (2019).
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("ipmcfab")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0"

__all__ = ["__version__"]
