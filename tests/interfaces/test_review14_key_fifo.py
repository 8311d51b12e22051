"""Review of issue 14 (key file checks): a key path that names a FIFO hangs instead of being
refused.

``interfaces.mavlink.signing.load_key`` opens the path (blocking O_RDONLY) before it checks
that it is a regular file; on a FIFO with no writer ``open`` never returns, so
``hil run --mavlink-key FIFO`` (and ``HIL_MAVLINK_KEY_FILE=FIFO``, and ``hil monitor --key``)
hang with no message, where a directory or a symlink gets the one-line refusal
(tests/tools/test_signing_keygen.py::test_missing_symlinked_and_directory_keys_are_refused).
Reproduced on 4e7521d: blocked until the watchdog fired. Fails on 4e7521d (InputHung).
"""

from __future__ import annotations

import os

import pytest

from interfaces.mavlink.signing import KeyFileError, load_key
from tests.fuzz.budget import bounded


def test_a_fifo_key_path_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "mav.key"
    os.mkfifo(fifo, 0o600)  # ours, mode 0600: only "not a regular file" is wrong with it
    with bounded(2.0), pytest.raises(KeyFileError, match="not a regular file"):
        load_key(str(fifo))
