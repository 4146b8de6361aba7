"""Learning tests run their small linear algebra on one BLAS thread (see learning/threads.py)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from ipmcfab.learning.threads import one_blas_thread


@pytest.fixture(autouse=True)
def _one_blas_thread() -> Iterator[None]:
    with one_blas_thread():
        yield
