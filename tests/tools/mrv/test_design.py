"""tools/mrv/design.py: the flight-image text carries exactly the tables tool's integers (the
independent generator, tools/mrv/tables.py, checked against its own oracles) for the design
CG, with DESIGN and a DIGEST that is the hash of the table definitions."""

from __future__ import annotations

import hashlib
import types

import fsw.apps.mrv.coefficients as checked_in
from tools.mrv import design


def _load(text: str) -> types.ModuleType:
    m = types.ModuleType("mrv_coefficients")
    exec(compile(text, "mrv_coefficients", "exec"), m.__dict__)
    return m


def test_default_design_carries_the_checked_in_tables():
    text = design.generate()
    m = _load(text)
    assert m.DESIGN == {"CTRL_CG": 0.69}
    assert (m.DATA, m.EXPONENTS, m.FIELDS, m.CHECKSUM) == (
        checked_in.DATA, checked_in.EXPONENTS, checked_in.FIELDS, checked_in.CHECKSUM)
    body = text[text.index("DIGEST = "):].split("\n", 2)[2]
    assert m.DIGEST == hashlib.sha256(body.rstrip("\n").encode()).hexdigest()


def test_other_cg_gives_other_tables():
    m = _load(design.generate({"CTRL_CG": 0.68}))
    assert m.SOURCE_CG_FRAC_PPM == 680000 and m.DESIGN == {"CTRL_CG": 0.68}
    assert m.DATA != checked_in.DATA


def test_cg_option_is_the_cg_design_parameter(monkeypatch, capsys, tmp_path):
    # the issue's `hil design mrv --cg`: an alias of --set control.cg_frac= (CTRL_CG), with the
    # usage errors of --set (exit 2, one line): out of CTRL_CG's range, on --check, on an app
    # whose tables take no CG
    from tools import cli
    seen = []
    monkeypatch.setattr(design, "generate", lambda values, **_: seen.append(values) or "x = 1\n")
    assert cli.main(["design", "mrv", "--cg", "0.70", "--out", str(tmp_path / "c.py")]) == 0
    assert seen == [{"CTRL_CG": 0.70}]
    for argv in (["design", "mrv", "--cg", "0.9"], ["design", "mrv", "--check", "--cg", "0.70"],
                 ["design", "rollout", "--cg", "0.70"]):
        capsys.readouterr()
        assert cli.main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert err and "\n" not in err and "Traceback" not in err, err
