"""C text shared by the printers of every scalar that imports nothing of the generator
(fixedpoint.py and lockstep.py sit below code.py in the import order)."""


def flag(cond: str) -> str:
    """A comparison stored as an int32_t 1 or 0. The casts give the ?: the essential type
    of its target (MISRA C:2012 10.3, 10.6); compilers fold the select away."""
    return f"(({cond}) ? (int32_t)1 : (int32_t)0)"
