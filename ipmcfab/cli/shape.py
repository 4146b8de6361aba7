"""`ipmcfab` commands: shape."""

from __future__ import annotations
