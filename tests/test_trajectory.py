"""The trajectory CSV (``lfcs run --out``): the status column written and read back, files
written before it, bad rows as errors naming the file."""

import numpy as np
import pytest

from lfcs.errors import InputError, LfcsError
from lfcs.io.trajectories.trajectory import (TRAJECTORY_COLUMNS, read_trajectory, tracked_rows,
                                             write_trajectory)
from lfcs.localization.records import LOST, STATUSES, TRACKING, UNCONFIRMED, Estimate

OLD_HEADER = "t,x,y,theta,cov_xx,cov_xy,cov_xt,cov_yy,cov_yt,cov_tt,n_extracted,n_matched,nis,lost"


def _est(t, status=TRACKING, x=1.0):
    return Estimate(float(t), x, 2.0, 0.25, np.diag([1e-4, 2e-4, 3e-5]), 5, 3, 1.5,
                    status != TRACKING, 3, confirmed=status != UNCONFIRMED)


def test_status_round_trip(tmp_path):
    path = tmp_path / "t.csv"
    statuses = [UNCONFIRMED, UNCONFIRMED, TRACKING, LOST, TRACKING]
    assert write_trajectory(path, [_est(k, s) for k, s in enumerate(statuses)]) == 5
    lines = path.read_text().splitlines()
    assert lines[0] == ",".join(TRAJECTORY_COLUMNS) and lines[0].endswith(",lost,status")
    assert lines[1].endswith(",1,unconfirmed") and lines[3].endswith(",0,tracking")
    cols = read_trajectory(path)
    assert list(cols["status"]) == statuses
    np.testing.assert_array_equal(cols["lost"], [1, 1, 0, 1, 0])
    np.testing.assert_array_equal(tracked_rows(cols), [False, False, True, False, True])
    assert cols["cov_yy"][0] == 2e-4 and cols["n_matched"].dtype == np.int64
    # numpy scalars (a pose taken from arrays) are written as plain numbers
    write_trajectory(path, [_est(0)._replace(x=np.float64(0.1), n_matched=np.int64(4))])
    assert path.read_text().splitlines()[1].startswith("0.0,0.1,2.0,0.25,")
    assert read_trajectory(path)["n_matched"][0] == 4


def test_the_status_follows_the_lost_flag_and_confirmation():
    assert [_est(0, s).status for s in STATUSES] == list(STATUSES)
    est = _est(0)._replace(lost=True)
    assert est.status == LOST and est._replace(confirmed=False).status == UNCONFIRMED


def test_files_before_the_status_column_still_read(tmp_path):
    old = tmp_path / "old.csv"
    old.write_text(OLD_HEADER + "\n0.0,1,2,0,1e-4,0,0,1e-4,0,1e-5,5,3,1.5,1\n"
                                "0.5,1,2,0,1e-4,0,0,1e-4,0,1e-5,5,3,1.5,0\n")
    assert list(read_trajectory(old)["status"]) == [LOST, TRACKING]
    truth = tmp_path / "truth.csv"
    truth.write_text("t,x,y,theta\n0.0,1,2,0\n0.5,1,2,0\n")
    assert list(read_trajectory(truth)["status"]) == [TRACKING, TRACKING]


@pytest.mark.parametrize("row, needle", [
    ("0.0,1,2,0,1e-4,0,0,1e-4,0,1e-5,5,3,1.5,0,tracked", "line 2: status 'tracked' is not one of"),
    ("0.0,1,2,0,1e-4,0,0,1e-4,0,1e-5,5,3,1.5,0,lost", "line 2: lost=0 disagrees with status"),
    ("0.0,1,2,0,1e-4,0,0,1e-4,0,1e-5,5,3,1.5,tracking", "line 2: 14 values, the header has 15"),
    ("0.0,1,2,x,1e-4,0,0,1e-4,0,1e-5,5,3,1.5,0,tracking", "line 2: theta 'x' is not a finite")])
def test_bad_rows_name_the_file(tmp_path, row, needle):
    path = tmp_path / "bad.csv"
    path.write_text(",".join(TRAJECTORY_COLUMNS) + "\n" + row + "\n")
    with pytest.raises(InputError, match=needle) as err:
        read_trajectory(path)
    assert str(path) in str(err.value)


class _Row:
    """Anything with an estimate's fields writes (a status of its own is checked)."""

    def __init__(self, est, **kw):
        self.__dict__.update(est._asdict(), **kw)


def test_an_unknown_status_or_a_nan_is_never_written(tmp_path):
    path = tmp_path / "t.csv"
    with pytest.raises(LfcsError, match="unknown track status 'maybe'"):
        write_trajectory(path, [_est(0), _Row(_est(1), status="maybe")])
    write_trajectory(path, [_Row(_est(0), lost=True)])           # no status: from lost
    assert list(read_trajectory(path)["status"]) == [LOST]
    path.unlink()
    with pytest.raises(LfcsError, match="not finite"):
        write_trajectory(path, [_est(0, x=float("nan"))])
    assert not path.exists() and set(STATUSES) == {"tracking", "unconfirmed", "lost"}


def test_a_tum_trajectory_holds_the_tracked_rows_only(tmp_path):
    """TUM has no status column: the rows not tracked are left out, never shown as tracked."""
    path = tmp_path / "t.tum"
    statuses = [UNCONFIRMED, TRACKING, LOST, TRACKING]
    write_trajectory(path, [_est(k, s) for k, s in enumerate(statuses)])
    cols = read_trajectory(path)
    np.testing.assert_array_equal(cols["t"], [1.0, 3.0])
    assert list(cols["status"]) == [TRACKING, TRACKING]
