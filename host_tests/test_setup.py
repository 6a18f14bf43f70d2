"""A fresh machine passes `make test`: every program the tests start comes from a Debian
package `make setup` installs (or one every Debian system has). conftest.py records the
programs a session really starts and fails it for one missing from harness/programs.py."""
import subprocess

import pytest

from harness import programs


def _always_installed(package: str) -> bool:
    out = subprocess.run(["dpkg-query", "-W", "-f=${Essential} ${Priority}", package],
                         capture_output=True, text=True)
    return out.returncode == 0 and (out.stdout.startswith("yes") or out.stdout.split()[-1:] == ["required"])


def test_every_program_comes_from_a_package_make_setup_installs():
    apt = set(programs.apt_packages())
    assert "clang" in apt and "gcc" in apt          # the list is read, not empty
    missing = {prog: pkg for prog, pkg in programs.PROGRAMS.items()
               if pkg not in apt and not _always_installed(pkg)}
    assert not missing, f"packages to add to APT_PACKAGES in the Makefile: {sorted(set(missing.values()))}"


def _owners(path: str) -> set:
    out = subprocess.run(["dpkg", "-S", path], capture_output=True, text=True)
    owners = set()
    for line in out.stdout.splitlines() if out.returncode == 0 else []:
        if not line.startswith("diversion"):
            owners |= {o.strip() for o in line.split(":")[0].split(",")}
    return owners


def _depends(package: str, depth: int = 3) -> set:
    """The package and what it depends on, a few levels deep (gcc -> gcc-12)."""
    seen, todo = {package}, [package]
    for _ in range(depth):
        nxt = []
        for p in todo:
            out = subprocess.run(["dpkg-query", "-W", "-f=${Depends},${Pre-Depends}", p], capture_output=True, text=True)
            for dep in out.stdout.split(","):
                name = dep.strip().split(" ")[0].split(":")[0]
                if name and name not in seen:
                    seen.add(name)
                    nxt.append(name)
        todo = nxt
    return seen


@pytest.mark.parametrize("program", sorted(programs.PROGRAMS))
def test_the_listed_package_really_provides_the_program(program):
    """The table maps each program to the package that installs it on this machine (the
    owner of its path, or a package the listed one depends on: cc is gcc's alternative)."""
    import os
    import shutil
    path = shutil.which(program)
    assert path, f"{program} is not installed: run make setup"
    owners = set()
    for p in (path, os.path.realpath(path)):
        for q in (p, p.replace("/usr/bin/", "/bin/").replace("/usr/sbin/", "/sbin/")):
            owners |= _owners(q)
    listed = programs.PROGRAMS[program]
    assert owners & _depends(listed), f"{program} ({path}) belongs to {owners or 'no package'}, not {listed}"


def test_recording_sees_a_started_program():
    """The session check can fail: starting a program adds it to what conftest recorded."""
    import conftest
    subprocess.run(["true"], check=True)
    assert "true" in conftest._started


def test_files_that_read_the_replays_share_a_worker():
    """Every test file that reads harness.replay's per-process results is scheduled with
    the others that do (conftest.SHARED_PROCESS); one left out would run the replays again
    in its own worker."""
    import conftest
    from harness.paths import HOST_TESTS
    texts = {p.name: p.read_text() for p in HOST_TESTS.glob("test_*.py") if p.name != "test_setup.py"}
    readers = {name for name, text in texts.items() if "replay_result(" in text or "footprint as fpm" in text}
    assert readers == set(conftest.SHARED_PROCESS), readers ^ set(conftest.SHARED_PROCESS)
    assert {conftest.scheduling_unit(f"host_tests/{n}") for n in readers} == {"replays"}
    assert conftest.scheduling_unit("host_tests/test_misra.py") == "host_tests/test_misra.py"
