"""Files replaced atomically: written to a temporary file of a unique name beside the target,
flushed to disk, given the permissions of the file it replaces, then renamed over it. A reader sees
the old file or the new one; a failed write leaves the old file whole; concurrent writers do not
step on each other's temporaries."""

from __future__ import annotations

import contextlib
import os
import tempfile
from typing import IO, Iterator


def mode_for(target: str) -> int:
    """The permissions of the file at ``target``, or 0644 as the umask allows for a new one."""
    try:
        return os.stat(target).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)  # the only way to read it; set back at once
        os.umask(umask)
        return 0o644 & ~umask


@contextlib.contextmanager
def replaced(target: str, mode: str = "wb") -> Iterator[IO]:
    """``with replaced(path) as handle: handle.write(...)``: ``path`` is replaced when the block
    ends without an exception, and untouched otherwise."""
    folder = os.path.dirname(os.path.abspath(target))
    fd, partial = tempfile.mkstemp(dir=folder, prefix=os.path.basename(target) + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, mode) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(partial, mode_for(target))
        os.replace(partial, target)
    except BaseException:
        if os.path.exists(partial):
            os.remove(partial)
        raise
