"""`ipmcfab` commands: build."""

from __future__ import annotations
