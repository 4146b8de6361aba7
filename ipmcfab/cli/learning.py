"""`ipmcfab` commands: learning."""

from __future__ import annotations
