"""Review 14b of issue 14: ``hil keygen`` advises the MAVProxy command that sends the key over
the link, and makes keys from passphrases MAVProxy cannot take.

1. tools/keygen_cmd.py prints "passphrase for MAVProxy 'signing setup' / QGroundControl".
   MAVProxy's ``signing setup PASSPHRASE`` sends SETUP_SIGNING, which carries the key in plain
   text (README: "anyone who can read the UDP traffic would learn it"); the README's MAVProxy
   steps say ``signing key PASSPHRASE`` (sets the key on MAVProxy's side only). A user follows
   what the tool prints. The hint must name ``signing key``, not ``signing setup``.
2. The README says "use ASCII, MAVProxy encodes it so" (MAVProxy 1.8.75
   ``mavproxy_signing.passphrase_to_key``: ``passphrase.encode('ascii')``), but ``hil keygen
   --passphrase-stdin`` takes any passphrase and hashes its UTF-8 bytes: a key no MAVProxy can
   be given (its ``signing key`` raises UnicodeEncodeError). It should refuse with one line,
   exit 2, and write no file.

Both fail on e150bc4.
"""

from __future__ import annotations

from tests.tools.test_signing_keygen import _keygen


def test_keygen_hint_names_signing_key_not_signing_setup(tmp_path, capsys, monkeypatch):
    rc, out, err = _keygen(tmp_path / "k.key", capsys, monkeypatch)
    assert rc == 0
    assert "signing setup" not in out + err
    assert "signing key" in out + err


def test_keygen_refuses_a_passphrase_mavproxy_cannot_encode(tmp_path, capsys, monkeypatch):
    path = tmp_path / "k.key"
    rc, out, err = _keygen(path, capsys, monkeypatch, stdin="grüße aus der wüste\n")
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and "ascii" in err.lower()
    assert not path.exists()
