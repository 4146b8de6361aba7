"""`ipmcfab` commands: protocol."""

from __future__ import annotations
