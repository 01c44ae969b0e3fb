"""reduce.rank0.on_rank0: rank 0 does the work, every rank raises its error."""

import pytest

from reduce.rank0 import on_rank0
from superelement.errors import MeshError


class _Comm:
    """A stand-in for one rank of a communicator: ``bcast`` returns rank 0's value."""

    def __init__(self, rank, root_value=None):
        self.rank, self.root_value, self.sent = rank, root_value, []

    def bcast(self, value, root=0):
        assert root == 0
        self.sent.append(value)
        return value if self.rank == 0 else self.root_value


def _fails():
    raise MeshError("plane x = 0.02 cuts cells")


def test_rank0_runs_the_action_and_reports_its_error():
    done = []
    comm = _Comm(0)
    on_rank0(comm, lambda: done.append(1), MeshError, MeshError)
    assert done == [1] and comm.sent == [None]
    with pytest.raises(MeshError, match="cuts cells"):
        on_rank0(_Comm(0), _fails, MeshError, MeshError)


def test_other_ranks_skip_the_action_and_raise_rank0s_error():
    with pytest.raises(OSError, match=r"^mesh: plane x = 0\.02 cuts cells$"):
        on_rank0(_Comm(1, "mesh: plane x = 0.02 cuts cells"), _fails, MeshError, OSError)
    done = []
    on_rank0(_Comm(1, None), lambda: done.append(1), MeshError, MeshError)  # rank 0 succeeded
    assert done == []


def test_exceptions_not_caught_stay_on_rank0():
    with pytest.raises(ZeroDivisionError):
        on_rank0(_Comm(0), lambda: 1 / 0, MeshError, MeshError)
