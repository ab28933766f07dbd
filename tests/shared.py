"""Where the read-only reference material lives: ``shared/`` beside the repository.

CI and every checkout lay it out as ``<parent>/shared`` next to ``<parent>/<repo>``;
``KEEPAWAY_SHARED`` overrides that.  A missing folder is an error, never a silent skip: the
conformance tests are the point of having the captures.
"""

from __future__ import annotations

import os
from pathlib import Path

SHARED = Path(os.environ.get("KEEPAWAY_SHARED") or Path(__file__).resolve().parents[2] / "shared")
CONFORMANCE = SHARED / "conformance"
SPEC = SHARED / "spec"

if not CONFORMANCE.is_dir():
    raise RuntimeError(f"conformance captures not found at {CONFORMANCE}; set KEEPAWAY_SHARED")
