"""Tests of ipmcfab.dynamics (a package, so module names do not clash with tests/cli)."""
