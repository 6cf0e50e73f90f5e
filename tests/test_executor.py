"""The executor's contract in this process (workers=1): every item once, failures as said.

The Dask path is tested against a shared LocalCluster in test_sweep.py.
"""

import pytest

from slipwalk.errors import ParameterError
from slipwalk.sweep.executor import ItemFailed, map_unordered


def square_or_fail(x: int) -> int:
    if x == 3:
        raise ValueError("three is bad")
    return x * x


def test_serial_yields_every_item_with_its_index():
    out = list(map_unordered(square_or_fail, [5, 6, 7], workers=1, progress=False))
    assert out == [(0, 25), (1, 36), (2, 49)]


def test_serial_reads_items_lazily():
    seen = []

    def items():
        for i in range(10**9):
            seen.append(i)
            yield i

    it = map_unordered(abs, items(), workers=1, progress=False)
    assert [next(it) for _ in range(3)] == [(0, 0), (1, 1), (2, 2)]
    assert len(seen) == 3


def test_a_raising_item_stops_by_default():
    with pytest.raises(ValueError, match="three is bad"):
        list(map_unordered(square_or_fail, range(6), workers=1, progress=False))


def test_a_raising_item_is_yielded_as_failed_on_request():
    out = dict(map_unordered(square_or_fail, range(6), workers=1, on_error="yield"))
    assert out[3] == ItemFailed("ValueError: three is bad") and not out[3].worker_died
    assert [out[i] for i in (0, 1, 2, 4, 5)] == [0, 1, 4, 16, 25]


@pytest.mark.parametrize(
    "kwargs,field", [({"workers": 0}, "workers"), ({"on_error": "skip"}, "on_error")]
)
def test_bad_arguments_are_refused_at_the_call(kwargs, field):
    with pytest.raises(ParameterError, match=field):
        map_unordered(abs, [1], **kwargs)  # not iterated: refused before any work


def _sigint_disposition():
    import signal

    return signal.getsignal(signal.SIGINT) == signal.SIG_IGN


def test_processes_spawned_for_a_local_cluster_ignore_ctrl_c():
    """The terminal's Ctrl-C goes to the whole process group; the workers leave it to the
    main process (which shuts them down) instead of dying with a traceback each."""
    import multiprocessing
    import signal

    from slipwalk.sweep.executor import _spawned_ignore_ctrl_c

    ctx = multiprocessing.get_context("spawn")
    with _spawned_ignore_ctrl_c(), ctx.Pool(1) as pool:
        assert pool.apply(_sigint_disposition) is True
    with ctx.Pool(1) as pool:  # restored afterwards
        assert pool.apply(_sigint_disposition) is False
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # here: unchanged
