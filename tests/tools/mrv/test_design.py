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
