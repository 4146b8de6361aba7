"""`ipmcfab` commands: dynamics."""

from __future__ import annotations
