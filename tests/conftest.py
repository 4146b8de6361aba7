"""Shared test configuration: hypothesis profiles.

``quick`` (default locally) keeps property tests fast; ``ci`` (chosen when CI=true, or with
HYPOTHESIS_PROFILE=ci) runs more examples. Both derandomise, so a failure is reproducible and
hypothesis prints the failing example and the seed to reproduce it.
"""

from __future__ import annotations

import os

from hypothesis import HealthCheck, settings

settings.register_profile(
    "quick",
    max_examples=15,
    deadline=None,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "ci",
    max_examples=40,
    deadline=None,
    derandomize=True,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
_default = "ci" if os.environ.get("CI") == "true" else "quick"
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", _default))
