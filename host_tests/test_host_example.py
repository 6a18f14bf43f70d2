"""The host example program in targets/host builds with the strict flags and works."""
import subprocess

from conftest import EXAMPLES, ROOT, STRICT
from mptsc_gen import generate, load_spec


def test_host_example_closed_loop(tmp_path):
    for name, text in generate(load_spec(EXAMPLES["vanderpol"])).items():
        (tmp_path / name).write_text(text)
    exe = tmp_path / "vdp"
    subprocess.run(["gcc", *STRICT, "-O2", "-I", str(tmp_path), str(ROOT / "targets/host/vanderpol_closed_loop.c"),
                    str(tmp_path / "vanderpol_mptsc.c"), "-o", str(exe)], check=True)
    proc = subprocess.run([str(exe)], capture_output=True, text=True)
    print(proc.stdout)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "bad 0" in proc.stdout
