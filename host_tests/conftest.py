"""pytest configuration shared by every suite in host_tests/."""
import os
import sys
from pathlib import Path

import pytest

HOST_TESTS = Path(__file__).resolve().parent
ROOT = HOST_TESTS.parent
# host_tests/harness is the host-side toolbox (references, simulators, QEMU and VM rigs);
# it is not part of the installed generator, so tests import it from here.
if str(HOST_TESTS) not in sys.path:
    sys.path.insert(0, str(HOST_TESTS))
# compiled host controllers are cached under build/ (not in the user's home)
os.environ.setdefault("MPTSC_HOST_CACHE", str(ROOT / "build" / "host"))

EXAMPLES = {"vanderpol": ROOT / "examples" / "vanderpol.yaml", "ecp220": ROOT / "examples" / "ecp220.yaml"}
# examples that a scalar refuses by design, with the subexpression the message names
REFUSED = {("tclab2", "fixed"): "'T1**4'"}
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wdouble-promotion", "-Wshadow", "-Werror"]


@pytest.fixture(scope="session")
def examples():
    return EXAMPLES


_refs = {}


@pytest.fixture(scope="session")
def reference():
    """reference(example_name_or_path, overrides=None) -> harness.reference.Reference (cached)."""
    from harness.reference import Reference

    def get(plant, overrides=None):
        path = EXAMPLES.get(plant, plant)
        key = (str(path), tuple(sorted((overrides or {}).items())))
        if key not in _refs:
            _refs[key] = Reference(path, overrides=overrides)
        return _refs[key]
    return get


# ---------------------------------------------------------------------------- programs
# Every program a test starts must be installed by `make setup` (harness/programs.py):
# record what the session starts, and fail it when something unlisted ran.
import subprocess  # noqa: E402

_started = set()
_popen_init = subprocess.Popen.__init__


def _recording_init(self, args, *a, **kw):
    from harness.programs import external
    try:
        if isinstance(args, (str, bytes, os.PathLike)):
            argv0 = args.split()[0] if kw.get("shell") and isinstance(args, str) else args
        else:
            argv0 = list(args)[0]
        name = external(argv0)
        if name:
            _started.add(name)
    except Exception:   # recording must never change what the test does
        pass
    _popen_init(self, args, *a, **kw)


subprocess.Popen.__init__ = _recording_init


def pytest_configure(config):
    if config.pluginmanager.hasplugin("xdist"):
        config.pluginmanager.register(_Workers(), "mptsc-workers")


# Test files that share results held in one process go to one worker as one unit under
# `--dist loadfile`. The QEMU replays (harness.replay.replay_result) are measured by the
# Cortex-M and firmware replay tests and read again by the footprint table and the
# integrator comparison; split over two workers, the footprint table ran every replay a
# second time (280 s of a 28 min run).
SHARED_PROCESS = {name: "replays" for name in (
    "test_cortexm_replay.py", "test_firmware_replay.py", "test_footprint.py", "test_integrators.py")}


def scheduling_unit(test_file: str) -> str:
    """The unit of work a test file (a node id's path) goes to a worker in."""
    return SHARED_PROCESS.get(Path(test_file).name, test_file)


class _Workers:
    """pytest-xdist: the files that share a process scheduled together; each worker
    records what it started, and the controller checks the union once, after the last
    worker is down."""

    @pytest.hookimpl(optionalhook=True)
    def pytest_xdist_make_scheduler(self, config, log):
        if config.getoption("dist") != "loadfile":
            return None
        from xdist.scheduler import LoadFileScheduling

        class SharedProcessScheduling(LoadFileScheduling):
            def _split_scope(self, nodeid):
                return scheduling_unit(super()._split_scope(nodeid))

        return SharedProcessScheduling(config, log)

    @pytest.hookimpl(optionalhook=True)
    def pytest_testnodedown(self, node, error):
        _started.update(getattr(node, "workeroutput", {}).get("mptsc_programs", ()))


def pytest_sessionfinish(session, exitstatus):
    from harness.programs import unlisted
    worker = getattr(session.config, "workeroutput", None)
    if worker is not None:
        worker["mptsc_programs"] = sorted(_started)
        return
    missing = unlisted(_started)
    if missing:
        session.config.pluginmanager.get_plugin("terminalreporter").write_line(
            "ERROR: tests started programs that `make setup` does not install (add each to "
            f"host_tests/harness/programs.py and its package to APT_PACKAGES): {', '.join(sorted(missing))}",
            red=True)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED
