"""``hil keygen`` and the key file rules of MAVLink 2 signing (issue 14).

A key file holds exactly the 32-byte secret key (MAVLink 2 signing spec: ``secret_key[32]``),
is owned by the user and open to nobody else. The key of a passphrase is its SHA-256, as
MAVProxy's ``signing key`` and QGroundControl compute it; checked against the FIPS 180-2
test vectors, not against hashlib.
"""

from __future__ import annotations

import io
import os
import stat
import subprocess
import sys

import pytest

from interfaces.mavlink import signing as sig
from tests.tools.test_run_bench import ROOT, _env
from tools.cli import main

# FIPS 180-2, appendix B.1 and B.2
FIPS_ABC = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
FIPS_448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"
FIPS_448_DIGEST = "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"


def _keygen(path, capsys, monkeypatch, stdin: str | None = None, umask: int = 0o022):
    """Run ``hil keygen PATH`` in process under ``umask``; (exit status, stdout, stderr)."""
    argv = ["keygen", str(path)]
    if stdin is not None:
        monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
        argv.append("--passphrase-stdin")
    old = os.umask(umask)
    try:
        rc = main(argv)
    finally:
        os.umask(old)
    out, err = capsys.readouterr()
    return rc, out, err


def test_passphrase_key_is_sha256():
    assert sig.passphrase_key("abc").hex() == FIPS_ABC


def test_keygen_writes_32_bytes_mode_0600_whatever_the_umask(tmp_path, capsys, monkeypatch):
    path = tmp_path / "k"
    rc, out, err = _keygen(path, capsys, monkeypatch, umask=0o000)
    assert rc == 0, err
    assert stat.S_IMODE(os.stat(path).st_mode) == 0o600
    key = path.read_bytes()
    assert len(key) == 32 and sig.load_key(str(path)) == key
    passphrase = out.strip()
    assert len(passphrase) == 32  # 24 random bytes in URL-safe base64
    assert sig.passphrase_key(passphrase) == key  # what MAVProxy/QGC derive from it
    other = tmp_path / "k2"
    assert _keygen(other, capsys, monkeypatch)[0] == 0 and other.read_bytes() != key


def test_keygen_from_a_passphrase_on_stdin(tmp_path, capsys, monkeypatch):
    path = tmp_path / "k"
    rc, out, err = _keygen(path, capsys, monkeypatch, stdin=FIPS_448 + "\n")
    assert rc == 0, err
    assert path.read_bytes().hex() == FIPS_448_DIGEST
    assert out == ""  # a passphrase the user typed is never echoed


def test_keygen_refuses_to_overwrite_and_short_passphrases(tmp_path, capsys, monkeypatch):
    path = tmp_path / "k"
    path.write_bytes(b"x" * 32)
    rc, _, err = _keygen(path, capsys, monkeypatch)
    assert rc == 2 and "never overwritten" in err and len(err.strip().splitlines()) == 1
    assert path.read_bytes() == b"x" * 32
    rc, _, err = _keygen(tmp_path / "k3", capsys, monkeypatch, stdin="short\n")
    assert rc == 2 and "at least 12" in err
    assert not (tmp_path / "k3").exists()


def _key(tmp_path, data=b"k" * 32, mode=0o600):
    path = tmp_path / "key"
    path.write_bytes(data)
    path.chmod(mode)
    return str(path)


@pytest.mark.parametrize("mode", [0o644, 0o640, 0o604, 0o620, 0o602, 0o660])
def test_key_open_to_group_or_others_is_refused(tmp_path, mode):
    path = _key(tmp_path, mode=mode)
    with pytest.raises(sig.KeyFileError, match=f"mode {mode:04o} lets group or others at it; run: chmod 600"):
        sig.load_key(path)


@pytest.mark.parametrize("size", [0, 31, 33, 64])
def test_key_of_the_wrong_size_is_refused(tmp_path, size):
    with pytest.raises(sig.KeyFileError, match="exactly 32"):
        sig.load_key(_key(tmp_path, data=b"k" * size))


def test_missing_symlinked_and_directory_keys_are_refused(tmp_path):
    with pytest.raises(sig.KeyFileError, match="No such file"):
        sig.load_key(str(tmp_path / "none"))
    real = _key(tmp_path)
    link = tmp_path / "link"
    link.symlink_to(real)
    with pytest.raises(sig.KeyFileError):
        sig.load_key(str(link))
    with pytest.raises(sig.KeyFileError):
        sig.load_key(str(tmp_path))


def test_key_file_from_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv(sig.KEY_ENV, "/some/key")
    assert sig.key_path_from(None) == "/some/key"
    assert sig.key_path_from("/given") == "/given"
    monkeypatch.delenv(sig.KEY_ENV)
    assert sig.key_path_from(None) is None


def test_hil_run_checks_the_environment_key_before_starting(tmp_path, capsys, monkeypatch):
    path = _key(tmp_path, mode=0o644)
    monkeypatch.setenv(sig.KEY_ENV, path)
    assert main(["run", "rv_roll_const_q", "--duration", "0.1", "--out", str(tmp_path / "o"),
                 "--mavlink", "none"]) == 2
    assert not (tmp_path / "o").exists()  # refused before anything was made
    assert capsys.readouterr().err.strip().splitlines() == [
        f"hil: error: {sig.KEY_ENV}: key file {path}: mode 0644 lets group or others at it; run: chmod 600 {path}"]


def test_fsw_process_refuses_a_bad_key_in_one_line(tmp_path):
    path = _key(tmp_path, data=b"short")
    proc = subprocess.run([sys.executable, "-m", "fsw.main", "--app", "rv_roll", "--can", "virtual:x",
                           "--mavlink-key", path], cwd=ROOT, env=_env(), capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "holds 5 bytes, a MAVLink 2 key is exactly 32" in lines[0]
