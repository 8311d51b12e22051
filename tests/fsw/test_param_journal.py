"""The parameter journal's reader (fsw/param_journal.py): what ``hil replay`` trusts of a run's
``fsw_params.jsonl``."""

from __future__ import annotations

import pytest

from fsw.param_journal import ParamJournal, read


def test_each_process_gets_its_own_start_and_changes(tmp_path):
    path = tmp_path / "j.jsonl"
    first = ParamJournal(str(path))
    first.start({"CTRL_PD": 25.0})
    first.change(812, {"CTRL_PD": 27.0})
    first.close()
    second = ParamJournal(str(path))   # a restarted fsw appends after the first
    second.start({"CTRL_PD": 25.0})
    second.close()
    assert read(path) == [({"CTRL_PD": 25.0}, [(812, {"CTRL_PD": 27.0})]), ({"CTRL_PD": 25.0}, [])]


def test_a_line_cut_by_a_kill_mid_write_is_dropped_and_garbage_is_refused(tmp_path):
    path = tmp_path / "j.jsonl"
    path.write_text('{"start": {"A": 1.0}}\n{"tick": 3, "values": {"A": 2.0}}\n{"tick": 9, "val')
    assert read(path) == [({"A": 1.0}, [(3, {"A": 2.0})])]
    path.write_text('{"start": {"A": 1.0}}\nnot json\n{"tick": 3, "values": {"A": 2.0}}\n')
    with pytest.raises(ValueError, match=":2: not a JSON line"):
        read(path)
    path.write_text('{"tick": 3, "values": {"A": 2.0}}\n')
    with pytest.raises(ValueError, match=":1: not a parameter journal entry"):
        read(path)


def test_a_written_value_reads_back_exactly(tmp_path):
    """Floats go through JSON's repr: the replayed fsw gets the bits the run flew."""
    path = tmp_path / "j.jsonl"
    j = ParamJournal(str(path))
    j.start({"X": 0.1 + 0.2, "N": 3})
    j.close()
    (start, _), = read(path)
    assert start["X"] == 0.1 + 0.2 and type(start["N"]) is int


def test_a_failed_write_is_counted_and_the_next_line_starts_whole(tmp_path, monkeypatch):
    """A full disk (here: one write that fails, then one cut short) is counted, never raised,
    and the lines after it read back whole (fsw_stats.json ``param_journal_errors``; hil replay
    says so with its verdict)."""
    import os

    path = tmp_path / "j.jsonl"
    j = ParamJournal(str(path))
    j.start({"A": 1.0})
    real_write = os.write
    outcomes = iter(["fail", "cut"])

    def flaky(fd, data):
        how = next(outcomes, "ok")
        if how == "fail":
            raise OSError(28, "No space left on device")
        return real_write(fd, data[:5] if how == "cut" else data)

    monkeypatch.setattr(os, "write", flaky)
    j.change(3, {"A": 2.0})   # lost
    j.change(4, {"A": 3.0})   # cut after 5 bytes
    j.change(5, {"A": 4.0})   # whole, on a line of its own
    monkeypatch.setattr(os, "write", real_write)
    j.close()
    assert (j.errors, j.last_error) == (2, "5 of 35 bytes written")
    lines = [ln for ln in path.read_text().split("\n") if ln]
    assert lines[1] == '{"ti' and lines[2] == '{"tick": 5, "values": {"A": 4.0}}'
    with pytest.raises(ValueError, match=":3: not a JSON line"):  # a change lost mid-process: said
        read(path)
