"""``collector_paused`` leaves the collector as it found it, whatever the block does."""

from __future__ import annotations

import gc

import pytest

from sacoplan.collector import collector_paused


@pytest.mark.parametrize("before", [True, False])
def test_the_collector_is_off_inside_and_as_before_after(before: bool) -> None:
    (gc.enable if before else gc.disable)()
    try:
        with collector_paused():
            assert not gc.isenabled()
            with collector_paused():  # nested: the inner one must not turn it back on
                pass
            assert not gc.isenabled()
        assert gc.isenabled() is before
        with pytest.raises(ZeroDivisionError), collector_paused():
            1 / 0  # noqa: B018
        assert gc.isenabled() is before
    finally:
        gc.enable()
