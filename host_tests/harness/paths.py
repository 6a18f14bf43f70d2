"""Well-known locations in the source tree."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BUILD = ROOT / "build"
CACHE = BUILD / "cache"
EXAMPLES = ROOT / "examples"
TARGETS = ROOT / "targets"
HOST_TESTS = ROOT / "host_tests"
