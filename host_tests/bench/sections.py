"""Registered BENCHMARKS.md sections, in the order a new file lists them."""
from . import footprint, speed, timing

SECTIONS = {timing.NAME: timing, footprint.NAME: footprint, speed.NAME: speed}
