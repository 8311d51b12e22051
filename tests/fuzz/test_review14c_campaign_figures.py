"""Review 14c of issue 14 (fuzzing): the campaign figures in tests/fuzz/README.md do not show
10^5 inputs for every target the issue names.

Issue 14: "a ``campaign`` profile runs at least 10^5 per target, and its figures (inputs,
coverage where measured, crashes found and fixed) go in the README". README (Fuzzing the
decoders): "The campaign figures (10^5 and more per byte-level target and for the campaign
loader ...; fewer for the sequence targets: stated)".

Read from the figures tables of tests/fuzz/README.md (the record the issue asks for; no run
here), the best campaign count per target of the issue's list: the scenario TOML loader
(2,500), ``fsw.main --param`` (5,000), ``parse_sets`` (3,000) and ``hil`` argument lists
(600 + 600) are no sequence targets and are far below 10^5; the plant node of the bench protocol
(5,000) has no 10^5 run by any runner; the keyed MAVLink receive path
(``test_fuzz_mavlink_signed.py``) and the udpin peer list have no campaign figure at all (the
atheris ``mavlink`` harness has no key). The codec row says "199,990 (100,000 per app ...)" for
four apps. This test fails until each target has a measured 10^5 (or the issue's requirement is
changed); it names the ones short of it.
"""

from __future__ import annotations

import re
from pathlib import Path


README = Path(__file__).with_name("README.md")
REQUIRED = 100_000  # issue 14: "at least 10^5 per target"

#: the issue's targets -> how their rows in the figures tables begin
TARGETS = {
    "CAN frame codecs": ("codec",),
    "localbus datagram parser": ("localbus `parse_datagram`",),
    "bench protocol, fsw node": ("fsw node",),
    "bench protocol, plant node": ("plant node",),
    "MAVLink receive path": ("MAVLink over", "MAVLink receive path"),
    "MAVLink receive path with a key": ("MAVLink signed", "MAVLink receive path with a signing key",
                                        "MAVLink keyed"),
    "scenario TOML loader": ("scenario loader",),
    "campaign TOML loader": ("campaign loader",),
    "--set parser": ("`parse_sets`",),
    "--param parser": ("`fsw.main --param`",),
    "hil argument lists": ("`hil`",),
}


def _figure_rows() -> list[tuple[str, int]]:
    """(target cell, inputs) of every row of the campaign figures tables (after their heading)."""
    text = README.read_text()
    text = text[text.index("## Campaign figures"):]
    rows = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 4 or cells[0] in ("target", "") or set(cells[0]) <= set("-"):
            continue
        counts = [int(n.replace(",", "")) for n in re.findall(r"\d[\d,]*", cells[2])]
        rows.append((cells[0], max(counts, default=0)))
    return rows


def test_every_issue_target_has_a_campaign_of_at_least_1e5_inputs():
    rows = _figure_rows()
    assert len(rows) > 10, "the figures tables were not found"
    short = {}
    for target, prefixes in TARGETS.items():
        best = max((n for cell, n in rows if cell.startswith(prefixes)), default=0)
        if best < REQUIRED:
            short[target] = best
    assert not short, f"campaign figures below 10^5 inputs (best row, 0 = none): {short}"
