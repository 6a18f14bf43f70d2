"""Well-known locations in the source tree."""
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
CACHE = BUILD / "cache"
EXAMPLES = ROOT / "examples"
TARGETS = ROOT / "targets"
HOST_TESTS = ROOT / "host_tests"

# The pytest-xdist worker running this process (gw0, gw1, ...), empty outside one. Build
# trees that a build wipes or rewrites by name (firmware, the ECP 220 binaries) are kept
# per worker: two workers would otherwise rebuild one directory under each other. Trees
# named by their content (the host controllers, the references) are shared.
WORKER = os.environ.get("PYTEST_XDIST_WORKER", "")


def per_worker(path: Path) -> Path:
    return path / f"worker-{WORKER}" if WORKER else path
