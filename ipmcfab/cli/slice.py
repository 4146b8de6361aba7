"""`ipmcfab` commands: slice."""

from __future__ import annotations
