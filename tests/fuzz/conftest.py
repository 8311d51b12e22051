"""Fixtures of the fuzz tests.

``mem_dir``: a private directory on a RAM file system (``/dev/shm``) when there is one, else
pytest's temporary directory. A fuzz target that reads a file (the scenario and campaign
loaders) gets a file written per input; on this machine writing one to ``/tmp`` costs ~1.6 ms
(7 ms under load), to ``/dev/shm`` ~0.01 ms, and the loaders read it with the same code either
way: the harness gets cheaper, the input and the path under test stay the same.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest

RAM_FS = Path("/dev/shm")


@pytest.fixture(scope="session")
def mem_dir(tmp_path_factory):
    if RAM_FS.is_dir() and os.access(RAM_FS, os.W_OK | os.X_OK):
        path = Path(tempfile.mkdtemp(prefix="hil-fuzz-", dir=RAM_FS))  # mode 0700
        yield path
        shutil.rmtree(path, ignore_errors=True)
    else:
        yield tmp_path_factory.mktemp("fuzz")
