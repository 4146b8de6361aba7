"""`ipmcfab` commands: campaign."""

from __future__ import annotations
