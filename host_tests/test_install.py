"""`pip install .` gives a working mptsc-gen that finds its templates, runtime and schema
without the source tree."""
import os
import re
import shutil
import subprocess
import sys
import zipfile

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("install")
    # build from a copy of the files git would clone, as a user's fresh clone would
    src = tmp / "src"
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, text=True, check=True).stdout.split()
    for rel in listed:
        if (ROOT / rel).is_file():
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, src / rel)
    wheels = tmp / "wheels"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-v", "--no-deps", "-w", str(wheels), str(src)],
                           check=True, capture_output=True, text=True)
    wheel = next(wheels.glob("mptsc_gen-*.whl"))
    site = tmp / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(site), str(wheel)],
                   check=True, capture_output=True)
    return wheel, site, build.stdout + build.stderr


def test_the_build_names_every_data_folder(installed):
    """A data folder whose name is an identifier must be in pyproject's packages: setuptools
    otherwise prints a 40-line warning per folder on every install (a new user's first
    `make demo`)."""
    *_, log = installed
    absent = sorted(set(re.findall(r"Package '([\w.]+)' is absent from the `packages` configuration", log)))
    assert not absent, f"add to [tool.setuptools] packages in pyproject.toml: {absent}"


def test_wheel_carries_templates_runtime_and_schema(installed):
    wheel, *_ = installed
    names = zipfile.ZipFile(wheel).namelist()
    for want in ["mptsc_gen/templates/c/mptsc.c.j2", "mptsc_gen/templates/c/mptsc.h.j2",
                 "mptsc_gen/templates/cxx/model.hpp.j2", "mptsc_gen/templates/host/host_shim.c.j2",
                 "mptsc_gen/runtime/mptsc_runtime.h", "mptsc_gen/schema/plant-v1.schema.json",
                 "mptsc_gen/targets_data/cortex-m4f/target.toml", "mptsc_gen/targets_data/host/target.toml",
                 "mptsc_gen/targets_data/rv32imac/target.toml", "mptsc_gen/cmake/mptscConfig.cmake",
                 "mptsc_gen/cmake/mptscConfigVersion.cmake"]:
        assert want in names, want


def test_installed_cli_works_from_another_folder(installed, tmp_path):
    _, site, _ = installed
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(site))
    where = subprocess.run([sys.executable, "-c", "import mptsc_gen, mptsc_gen.resources as r; "
                            "print(mptsc_gen.__file__); print(r.templates_dir()); print(r.targets_dir())"],
                           cwd=elsewhere, env=env, capture_output=True, text=True, check=True).stdout
    assert all(str(site) in line for line in where.splitlines()[:3]), where
    plant = ROOT / "examples" / "vanderpol.yaml"
    script = site / "bin" / "mptsc-gen"
    proc = subprocess.run([sys.executable, str(script), str(plant), "-o", "out"], cwd=elsewhere, env=env,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = elsewhere / "out"
    assert sorted(p.name for p in out.iterdir()) == ["mptsc_runtime.h", "vanderpol_mptsc.c", "vanderpol_mptsc.h"]
    from mptsc_gen import generate, load_spec
    expected = generate(load_spec(plant))
    for name, text in expected.items():
        assert (out / name).read_text() == text


def test_installed_cmake_package_is_found_and_generates(installed, tmp_path):
    _, site, _ = installed
    env = dict(os.environ, PYTHONPATH=str(site))
    cmake_dir = subprocess.run([sys.executable, str(site / "bin" / "mptsc-gen"), "--cmake-dir"], env=env,
                               capture_output=True, text=True, check=True).stdout.strip()
    assert cmake_dir == str(site / "mptsc_gen" / "cmake")
    assert shutil.which("cmake"), "cmake is not installed (Debian package cmake); run `make setup`"
    project = tmp_path / "project"
    project.mkdir()
    (project / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.16)\nproject(p C)\nfind_package(mptsc 0.1 REQUIRED)\n"
        f"mptsc_add_controller(ctl PLANT {ROOT / 'examples' / 'heater.yaml'} SCALAR fixed)\n"
        "add_executable(app app.c)\ntarget_link_libraries(app PRIVATE ctl)\n")
    (project / "app.c").write_text('#include "heater_mptsc.h"\nint main(void)\n{\n    heater_ctl_t c;\n'
                                   "    heater_init(&c);\n    return 0;\n}\n")
    build = tmp_path / "build"
    for cmd in (["cmake", "-S", str(project), "-B", str(build), f"-Dmptsc_DIR={cmake_dir}",
                 f"-DMPTSC_GEN_PYTHON={sys.executable}"], ["cmake", "--build", str(build)]):
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (build / "ctl" / "heater_mptsc.c").is_file() and (build / "app").is_file()
    # a newer version than the one installed is refused
    (project / "CMakeLists.txt").write_text((project / "CMakeLists.txt").read_text().replace("mptsc 0.1", "mptsc 9"))
    proc = subprocess.run(["cmake", "-S", str(project), "-B", str(tmp_path / "b3"), f"-Dmptsc_DIR={cmake_dir}"],
                          env=env, capture_output=True, text=True)
    assert proc.returncode != 0 and "version: 0.1.0" in proc.stderr, proc.stderr
