"""Review 14c of issue 14: a key file given through a symbolic link is refused with a wrong reason.

``interfaces.mavlink.signing.load_key`` opens the key with ``O_NOFOLLOW`` (a sound choice: the
link could be re-pointed), and reports the kernel's ``ELOOP`` text: ``hil run --mavlink-key
~/.hil/mav.key`` where that file is a one-level link to the real key (as people keep keys)
says "Too many levels of symbolic links", a dangling link too. The common standard asks for a
clear one-line error; the README (MAVLink 2 signing: "A key file must be exactly 32 bytes, owned
by you and open to nobody else") does not say links are refused. Reproduced on main 8a9c7be:
the message is ``--mavlink-key: key file .../link.key: Too many levels of symbolic links``.
"""

from __future__ import annotations

import os

from interfaces.mavlink.signing import write_key
from tools.cli import main


def test_a_symlinked_key_file_is_refused_saying_it_is_a_symbolic_link(tmp_path, capsys):
    real = tmp_path / "real.key"
    write_key(str(real), bytes(range(32)))
    link = tmp_path / "link.key"
    os.symlink(real, link)
    rc = main(["run", "rv_roll_const_q", "--mavlink-key", str(link), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1, err
    assert "Too many levels" not in err and "symbolic link" in err, err
