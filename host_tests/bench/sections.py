"""Registered BENCHMARKS.md sections, in the order a new file lists them."""
from . import footprint, timing

SECTIONS = {timing.NAME: timing, footprint.NAME: footprint}
