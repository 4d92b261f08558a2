"""Files written whole or not at all, under a temporary name unique to host and process."""

import os
import socket

import pytest

from analysis.core.files import temporary, write_atomic


def test_a_write_replaces_the_file_whole(tmp_path):
    target = tmp_path / "result.json"
    target.write_text("old")
    write_atomic(target, "new")
    assert target.read_text() == "new" and sorted(p.name for p in tmp_path.iterdir()) == ["result.json"]
    write_atomic(target, b"\x00bytes")
    assert target.read_bytes() == b"\x00bytes"


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "scan.json"
    target.write_text("finished before")
    with pytest.raises(RuntimeError):
        with temporary(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed mid-write")
    assert target.read_text() == "finished before"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.json"]


def test_the_temporary_name_is_unique_to_host_and_process(tmp_path):
    with temporary(tmp_path / "fits.json") as tmp:
        assert tmp.parent == tmp_path
        assert tmp.name == f"fits.json.{socket.gethostname()}.{os.getpid()}.tmp"
        tmp.write_text("{}")


def test_run_and_scan_records_carry_their_version_and_older_ones_still_read(tmp_path):
    from analysis.core import record as space

    record = {"params": {"rho": 1.4}, "status": {"stop_reason": "ku_stop"}}
    written = space.write_run(tmp_path, record)
    assert written["schema_version"] == space.RUN_SCHEMA
    assert space.read_run(tmp_path) == written == space.read_run(tmp_path / "run.json")
    (tmp_path / "run.json").write_text('{"params": {}, "status": {}}')  # before versions
    assert space.read_run(tmp_path)["params"] == {}
    (tmp_path / "run.json").write_text('{"schema_version": 99, "params": {}, "status": {}}')
    with pytest.raises(space.ResultError, match="newer than this code"):
        space.read_run(tmp_path)
    (tmp_path / "run.json").write_text('{"failed": true, "params": {}}')
    with pytest.raises(space.ResultError, match="lacks 'reason'"):
        space.read_run(tmp_path)
    scan = space.write_scan(tmp_path / "scan.json", {"bracket": [0.84, 0.845], "runs": []})
    assert space.read_scan(tmp_path / "scan.json") == scan and scan["schema_version"] == 3


def test_a_markdown_table_is_its_head_its_rule_and_one_line_per_row():
    from analysis.core.markdown import row, table

    assert table(["rho", "phi_c"], [["1.4", 0.843], [2.0, ""]]) == [
        "| rho | phi_c |",
        "|---|---|",
        "| 1.4 | 0.843 |",
        "| 2.0 |  |",
    ]
    assert table(["a"]) == ["| a |", "|---|"]
    assert row([1, "x"]) == "| 1 | x |"
