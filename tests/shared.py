"""The captures of the real rcssserver 19.0.0 the conformance tests judge against.

They ship with the repository, xz-compressed, in ``tests/data/conformance/`` (see its README).
``CONFORMANCE`` is a folder of the plain files, unpacked once into a cache keyed by the
archives' contents, so that tests read them as ordinary text files.
"""

from __future__ import annotations

import hashlib
import lzma
import os
import tempfile
from pathlib import Path

DATA = Path(__file__).resolve().parent / "data" / "conformance"


def _unpacked(src: Path) -> Path:
    """A folder holding every ``src/*.xz`` decompressed; made once per content, atomically."""
    archives = sorted(src.glob("*.xz"))
    if not archives:
        raise RuntimeError(f"no conformance captures in {src}")
    digest = hashlib.sha256(b"".join(a.name.encode() + a.read_bytes() for a in archives))
    dest = Path(tempfile.gettempdir()) / f"keepaway-conformance-{digest.hexdigest()[:16]}"
    if dest.is_dir():
        return dest
    part = Path(tempfile.mkdtemp(prefix=dest.name + ".", dir=dest.parent))
    for a in archives:
        (part / a.stem).write_bytes(lzma.decompress(a.read_bytes()))
    try:
        os.rename(part, dest)
    except OSError:  # another process unpacked the same archives first
        for f in part.iterdir():
            f.unlink()
        part.rmdir()
    return dest


CONFORMANCE = _unpacked(DATA)
