"""pytest configuration shared by every suite in host_tests/."""
import sys
from pathlib import Path

HOST_TESTS = Path(__file__).resolve().parent
# host_tests/harness is the host-side toolbox (references, simulators, QEMU and VM rigs);
# it is not part of the installed generator, so tests import it from here.
if str(HOST_TESTS) not in sys.path:
    sys.path.insert(0, str(HOST_TESTS))
