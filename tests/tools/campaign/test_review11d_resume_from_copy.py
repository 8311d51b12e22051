"""Review 11d: ``--resume`` with the campaign copy that ``hil campaign`` keeps in DIR deletes it.

``hil campaign`` copies its file into DIR as ``NAME.campaign.toml`` (the report, refly and
``hil campaign report`` read it there: ``spec.load_from_dir``), so resuming from that copy is
the natural command after the original file has moved on. campaign_cmd.py first unlinks every
``*.campaign.toml`` in DIR (the copy itself among them) and then copies the file over: reproduced
on 440f690, ``hil campaign DIR/nodup.campaign.toml --out DIR --resume`` ends in a traceback
(``FileNotFoundError`` in ``shutil.copyfile``), and DIR has lost its campaign file: ``hil
campaign report DIR`` and ``refly`` then refuse the directory ("no campaign there").

Here every row is already in the table (nothing is flown): the resume must end without an
exception, exit 0 or 1 (the criteria), and leave DIR's campaign file readable. Fails on 440f690
with FileNotFoundError.
"""

from __future__ import annotations

from tools import cli
from tools.campaign import engine, runlist, spec
from tools.campaign.results import ResultTable

FILE = """
[campaign]
scenario = "rv_roll_const_q"
runs = 1
set = { "run.duration_s" = 0.05 }
"""


def test_resume_from_the_copy_in_the_directory_keeps_it(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    copy = out / f"small{spec.COPY_SUFFIX}"
    copy.write_text(FILE)
    c = spec.load(copy)
    (row,) = runlist.build(c)
    table = ResultTable(out / "results.parquet")  # the finished row, as the engine records it
    table.append(engine.record(c, row, {"summary": {"completed": True}, "criteria": {}, "passed": True,
                                        "wall_s": 0.1, "worker": "w", "how": "inprocess",
                                        "timeseries_sha256": None}, []))
    rc = cli.main(["campaign", str(copy), "--out", str(out), "--resume"])
    assert rc in (0, 1)
    assert copy.read_text() == FILE
    assert spec.load_from_dir(out).scenario == "rv_roll_const_q"
