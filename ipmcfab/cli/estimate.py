"""`ipmcfab` commands: estimate."""

from __future__ import annotations
