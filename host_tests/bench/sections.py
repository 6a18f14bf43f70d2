"""Registered BENCHMARKS.md sections, in the order a new file lists them."""
from . import timing

SECTIONS = {timing.NAME: timing}
