"""Host-side tools beside the generator pipeline: references, simulators, rigs.

The generator (mptsc_gen) never imports this package; this package uses the generator.
"""
