"""Review 15d: a parameter journal line cut short (``fsw/param_journal.py``) and then a restarted
fsw appending after it.

``read`` drops a cut line only when it is the file's last; ``ParamJournal`` opens for append
and does not end a cut line first. So when the fsw that was cut short mid-line is followed by a
new fsw process (a planned restart, ``fault.fsw_restart_s``, starts one and its start line is
appended), the new start line is glued onto the cut one and the whole journal is refused
(``ValueError``, which ``hil replay`` turns into a usage error): the run cannot be replayed at
all, where losing the one cut change was the intent. A line is cut by a write the kernel took
only in part (a disk filling up, ENOSPC on the tail of the line; a single ``write`` to a
regular file is not split by a signal), so this is the rare case (today an ENOSPC also kills
the fsw: ``test_review15d_journal_write_failure.py``; a fix that lets the fsw fly on with a
failing journal makes cut lines followed by more appends the normal case of a full disk), but the campaign journal was
given the same guard today (``tools/campaign``: "torn journal line ended before the next
append", review 11e hole 7).

Failed on h-review15d's base (6eb5fc4): ``read`` raises ``:2: not a JSON line``.
"""

from __future__ import annotations

from fsw.param_journal import ParamJournal, read


def test_a_restarted_fsw_after_a_cut_line_keeps_the_journal_readable(tmp_path):
    path = tmp_path / "fsw_params.jsonl"
    # the first fsw: its start line and a change cut mid-line (as in the module's own test)
    path.write_text('{"start": {"CTRL_PD": 25.0}}\n{"tick": 812, "values": {"CTRL')
    second = ParamJournal(str(path))  # the restarted fsw, as fsw.main --param-journal opens it
    second.start({"CTRL_PD": 25.0})
    second.change(1500, {"CTRL_PD": 26.0})
    second.close()
    # seed 000 pd 25 rad/s: the first process's cut change is lost, the second's are whole
    assert read(path) == [({"CTRL_PD": 25.0}, []), ({"CTRL_PD": 25.0}, [(1500, {"CTRL_PD": 26.0})])]
