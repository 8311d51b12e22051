"""A key file given as a symbolic link is refused saying so, a dangling link too (review 14c
hole 7; ``interfaces.mavlink.signing.load_key`` opens with O_NOFOLLOW). Failed before the fix:
the message was the kernel's "Too many levels of symbolic links"."""

from __future__ import annotations

import os

import pytest

from interfaces.mavlink.signing import KeyFileError, load_key, write_key


@pytest.mark.parametrize("dangling", [False, True])
def test_symlinked_key_refused_as_a_symbolic_link(tmp_path, dangling):
    real = tmp_path / "real.key"
    if not dangling:
        write_key(str(real), bytes(range(32)))
    link = tmp_path / "link.key"
    os.symlink(real, link)
    with pytest.raises(KeyFileError, match="is a symbolic link") as err:
        load_key(str(link))
    assert "Too many levels" not in str(err.value) and "\n" not in str(err.value)
