"""nuPlan bad input: a foreign traffic-light status is an error naming the file and the column."""

from __future__ import annotations

import shutil
import sqlite3

import pytest

from surround_aug.errors import DataFormatError
from surround_aug.io.nuplan import load_nuplan


def test_unknown_light_status_names_file_and_column(nuplan_fixture, tmp_path):
    db = tmp_path / nuplan_fixture.db.name
    shutil.copy(nuplan_fixture.db, db)
    con = sqlite3.connect(db)
    n = con.execute("SELECT COUNT(*) FROM traffic_light_status").fetchone()[0]
    assert n > 0  # the fixture has lights, so the edit below reaches the reader
    con.execute("UPDATE traffic_light_status SET status = 'purple'")
    con.commit()
    con.close()
    with pytest.raises(DataFormatError) as err:
        list(load_nuplan(db, maps_root=nuplan_fixture.maps_root))
    assert str(err.value) == (
        f"file '{db}', element 'traffic_light_status.status': unknown status 'purple' "
        "(expected green, yellow, red or unknown)"
    )
    # the original log reads
    assert len(list(load_nuplan(nuplan_fixture.db, maps_root=nuplan_fixture.maps_root))) > 0


def test_a_log_without_its_map_fails_naming_the_log_and_the_map(nuplan_fixture, tmp_path):
    with pytest.raises(DataFormatError) as err:
        list(load_nuplan(nuplan_fixture.db, maps_root=tmp_path / "no_maps"))
    msg = str(err.value)
    assert msg.startswith(f"file '{nuplan_fixture.db}', element 'log.map_version': its map is missing: ")
    assert str(tmp_path / "no_maps") in msg
