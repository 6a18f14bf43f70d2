"""The ECP 220 test rig: Debian's kernel in qemu-system-x86_64 with real SocketCAN (vcan).

What it does, and why this way:
- The kernel is Debian's `linux-image-amd64` (its dependency, the versioned image package),
  fetched with `apt-get download` into build/cache/ecp220/ and unpacked with `dpkg-deb -x`;
  this machine's own kernel has no CAN, and a distribution kernel is what users run.
- The initramfs is built here from busybox-static, iproute2's `ip` (a dynamic binary: it is
  copied together with the libraries `ldd` names, because busybox's `ip` is not guaranteed to
  create vcan links), the can/can-raw/can-dev/vcan modules of that kernel (decompressed at
  build time: busybox insmod cannot read .ko.xz/.ko.zst) and the static ECP binaries.
- /init loads the modules, creates vcan0, prints "RIG READY" and runs the scenario script.
  The scenario's output travels over the second serial port (ttyS1) so kernel messages on the
  console (ttyS0) can never interleave with it; the console log is kept for diagnostics.
- Every scenario of one boot is a named section; `Rig.run` returns them parsed.
- TCG by default; KVM when a probe boot with KVM reaches "RIG READY" (cached per host
  kernel). ECP_RIG_ACCEL=tcg|kvm forces one.
Nothing here skips: if something is missing, it raises RigError saying what and how to fix it.
"""
from __future__ import annotations

import gzip
import io
import lzma
import os
import platform
import re
import shutil
import stat
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from .ecp_build import OUT as ECP_OUT
from .ecp_build import build_binaries
from .paths import BUILD, CACHE

RIG_CACHE = CACHE / "ecp220"
RIG_BUILD = ECP_OUT / "rig"
KERNEL_META = "linux-image-amd64"
CAN_MODULES = ("can", "can-raw", "can-dev", "vcan")
READY = "RIG READY"


class RigError(RuntimeError):
    pass


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(cmd, capture_output=True, text=True, **kw)
    except FileNotFoundError as e:
        raise RigError(f"{cmd[0]} not found: install it (make setup installs the rig's "
                       f"Debian packages)") from e


# ---------------------------------------------------------------------------------------------
# Kernel

@dataclass(frozen=True)
class Kernel:
    release: str          # e.g. 6.1.0-58-amd64
    vmlinuz: Path
    modules: Path         # .../lib/modules/<release>


def _image_package() -> str:
    """The versioned image package the meta package currently depends on."""
    for attempt in (0, 1):
        out = _run(["apt-cache", "depends", KERNEL_META])
        m = re.search(r"Depends:\s*(linux-image-\S+)", out.stdout)
        if m:
            return m.group(1)
        if attempt == 0:
            # A fresh machine may have no package lists yet.
            upd = _run(["apt-get", "update", "-qq"])
            if upd.returncode != 0:
                raise RigError(f"apt-get update failed (the rig needs Debian's package lists "
                               f"to find {KERNEL_META}):\n{upd.stderr}")
    raise RigError(f"apt-cache cannot resolve {KERNEL_META}: {out.stdout}{out.stderr}")


def ensure_kernel() -> Kernel:
    """Downloads and unpacks the kernel once; later runs use the cache without asking apt."""
    RIG_CACHE.mkdir(parents=True, exist_ok=True)
    marker = RIG_CACHE / "kernel-package.txt"
    if marker.exists():
        pkg = marker.read_text().strip()
        root = RIG_CACHE / pkg
        k = _find_kernel(root)
        if k:
            return k
    pkg = _image_package()
    root = RIG_CACHE / pkg
    debs = sorted(RIG_CACHE.glob(f"{pkg}_*.deb"))
    if not debs:
        dl = _run(["apt-get", "download", pkg], cwd=RIG_CACHE)
        debs = sorted(RIG_CACHE.glob(f"{pkg}_*.deb"))
        if dl.returncode != 0 or not debs:
            raise RigError(f"apt-get download {pkg} failed:\n{dl.stdout}{dl.stderr}")
    tmp = RIG_CACHE / f".{pkg}.unpack"
    shutil.rmtree(tmp, ignore_errors=True)
    x = _run(["dpkg-deb", "-x", str(debs[-1]), str(tmp)])
    if x.returncode != 0:
        raise RigError(f"dpkg-deb -x {debs[-1]} failed:\n{x.stderr}")
    shutil.rmtree(root, ignore_errors=True)
    tmp.rename(root)
    k = _find_kernel(root)
    if not k:
        raise RigError(f"{debs[-1]} holds no boot/vmlinuz-* and lib/modules/*")
    marker.write_text(pkg + "\n")
    return k


def _find_kernel(root: Path) -> Kernel | None:
    vmlinuz = sorted(root.glob("boot/vmlinuz-*"))
    if not vmlinuz:
        return None
    release = vmlinuz[-1].name[len("vmlinuz-"):]
    for base in (root / "lib" / "modules", root / "usr" / "lib" / "modules"):
        if (base / release).is_dir():
            return Kernel(release, vmlinuz[-1], base / release)
    return None


def _module_file(kernel: Kernel, name: str) -> Path:
    stems = {name, name.replace("-", "_")}
    for p in kernel.modules.rglob("*.ko*"):
        stem = p.name.split(".ko")[0]
        if stem in stems:
            return p
    raise RigError(f"module {name} not found under {kernel.modules}")


def _module_bytes(path: Path) -> bytes:
    data = path.read_bytes()
    if path.name.endswith(".ko.xz"):
        return lzma.decompress(data)
    if path.name.endswith(".ko.gz"):
        return gzip.decompress(data)
    if path.name.endswith(".ko.zst"):
        out = subprocess.run(["zstd", "-dc", str(path)], capture_output=True)
        if out.returncode != 0:
            raise RigError(f"cannot decompress {path} (is zstd installed?)")
        return out.stdout
    return data


def _module_depends(ko: bytes) -> list[str]:
    m = re.search(rb"(?:^|\x00)depends=([^\x00]*)\x00", ko)
    return [d for d in m.group(1).decode().split(",") if d] if m else []


def _modules_in_load_order(kernel: Kernel, wanted) -> list[tuple[str, bytes]]:
    order: list[tuple[str, bytes]] = []
    seen: set[str] = set()

    def visit(name: str, stack=()):
        key = name.replace("_", "-")
        if key in seen:
            return
        if key in stack:
            raise RigError(f"module dependency cycle: {' -> '.join(stack + (key,))}")
        ko = _module_bytes(_module_file(kernel, key))
        for dep in _module_depends(ko):
            visit(dep, stack + (key,))
        seen.add(key)
        order.append((key, ko))

    for w in wanted:
        visit(w)
    return order


# ---------------------------------------------------------------------------------------------
# Initramfs

def _host_tool(*names: str) -> Path:
    for n in names:
        for d in ("/usr/bin", "/bin", "/usr/sbin", "/sbin"):
            p = Path(d) / n
            if p.exists():
                return p
        w = shutil.which(n)
        if w:
            return Path(w)
    raise RigError(f"{names[0]} not found: install the Debian package that provides it")


def _is_static(path: Path) -> bool:
    out = _run(["ldd", str(path)])
    return "not a dynamic executable" in (out.stdout + out.stderr) or "statically linked" in (
        out.stdout + out.stderr)


def _shared_libs(path: Path) -> list[Path]:
    out = _run(["ldd", str(path)])
    if out.returncode != 0:
        raise RigError(f"ldd {path} failed: {out.stderr}")
    libs = []
    for line in out.stdout.splitlines():
        m = re.search(r"(/\S+)\s+\(0x", line)
        if m:
            libs.append(Path(m.group(1)))
    return libs


INIT = r"""#!/bin/busybox sh
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mount -t tmpfs tmpfs /tmp
echo 1 > /proc/sys/kernel/printk 2>/dev/null
exec 3>/dev/ttyS1
fail() { echo "RIG FAIL $*" >&3; poweroff -f; }
for m in $(cat /etc/rig/modules); do
    insmod /lib/modules/rig/$m.ko || fail "insmod $m"
done
LD_LIBRARY_PATH=/lib/x86_64-linux-gnu:/lib64 /sbin/ip link add dev vcan0 type vcan \
    || fail "ip link add vcan0 type vcan"
LD_LIBRARY_PATH=/lib/x86_64-linux-gnu:/lib64 /sbin/ip link set vcan0 up || fail "ip link set up"
echo "RIG READY uptime=$(cut -d' ' -f1 /proc/uptime) kernel=$(uname -r) nproc=$(nproc)" >&3
cd /tmp
sh /etc/rig/scenario.sh >&3 2>&3
echo "RIG DONE rc=$?" >&3
sync
poweroff -f
"""


def _cpio_newc(entries: list[tuple[str, int, bytes | str]]) -> bytes:
    """A newc cpio archive; entries are (path, mode, data or symlink target)."""
    buf = io.BytesIO()
    ino = 1

    def put(name: str, mode: int, data: bytes):
        nonlocal ino
        nb = name.encode() + b"\0"
        hdr = "070701" + "".join(f"{v:08x}" for v in (
            ino, mode, 0, 0, 1, 0, len(data), 0, 0, 0, 0, len(nb), 0))
        buf.write(hdr.encode() + nb)
        buf.write(b"\0" * ((4 - (110 + len(nb)) % 4) % 4))
        buf.write(data)
        buf.write(b"\0" * ((4 - len(data) % 4) % 4))
        ino += 1

    dirs: set[str] = set()
    for path, mode, data in entries:
        parts = path.split("/")[:-1]
        for i in range(1, len(parts) + 1):
            d = "/".join(parts[:i])
            if d and d not in dirs:
                dirs.add(d)
                put(d, stat.S_IFDIR | 0o755, b"")
        payload = data.encode() if isinstance(data, str) else data
        put(path, mode, payload)
    put("TRAILER!!!", 0, b"")
    return buf.getvalue()


def build_initramfs(kernel: Kernel, scenario: str, binaries: dict) -> Path:
    busybox = _host_tool("busybox")
    if not _is_static(busybox):
        raise RigError(f"{busybox} is dynamically linked: install busybox-static")
    ip = _host_tool("ip")
    entries: list[tuple[str, int, bytes | str]] = [
        ("init", stat.S_IFREG | 0o755, INIT),
        ("bin/busybox", stat.S_IFREG | 0o755, busybox.read_bytes()),
        ("sbin/ip", stat.S_IFREG | 0o755, ip.read_bytes()),
        ("etc/rig/scenario.sh", stat.S_IFREG | 0o644, scenario),
    ]
    # Applet links made here rather than by `busybox --install`, whose links may point at
    # /proc/self/exe before /proc exists.
    applets = _run([str(busybox), "--list-full"]).stdout.split()
    if "bin/sh" not in applets:
        raise RigError(f"{busybox} --list-full names no bin/sh")
    for a in applets:
        if a.strip("/") not in ("bin/busybox", "sbin/ip"):
            entries.append((a.strip("/"), stat.S_IFLNK | 0o777, "/bin/busybox"))
    for d in ("proc", "sys", "dev", "tmp"):
        entries.append((d, stat.S_IFDIR | 0o755, b""))
    for lib in _shared_libs(ip):
        entries.append((str(lib).lstrip("/"), stat.S_IFREG | 0o755, lib.resolve().read_bytes()))
    mods = _modules_in_load_order(kernel, CAN_MODULES)
    for name, ko in mods:
        entries.append((f"lib/modules/rig/{name}.ko", stat.S_IFREG | 0o644, ko))
    entries.append(("etc/rig/modules", stat.S_IFREG | 0o644,
                    "\n".join(n for n, _ in mods) + "\n"))
    for name, path in binaries.items():
        if not _is_static(path):
            raise RigError(f"{path} is not static: the initramfs has no C library for it")
        entries.append((f"bin/{name}", stat.S_IFREG | 0o755, path.read_bytes()))
    RIG_BUILD.mkdir(parents=True, exist_ok=True)
    out = RIG_BUILD / "initramfs.cpio.gz"
    # Level 1: the archive is rebuilt per boot, and compressing harder costs more than
    # the guest saves unpacking it.
    out.write_bytes(gzip.compress(_cpio_newc(entries), compresslevel=1, mtime=0))
    return out


# ---------------------------------------------------------------------------------------------
# QEMU

@dataclass
class Section:
    name: str
    rc: int
    files: dict = field(default_factory=dict)     # file name -> text

    def lines(self, fname: str, prefix: str = "") -> list[str]:
        return [l for l in self.files.get(fname, "").splitlines() if l.startswith(prefix)]


@dataclass
class Boot:
    accel: str
    boot_s: float          # qemu start -> RIG READY (host wall clock)
    guest_uptime_s: float  # guest uptime at RIG READY
    total_s: float
    sections: dict
    data: str
    console: str


def scenario_script(sections: dict[str, str]) -> str:
    """Each section runs in its own directory; every *.log it writes is printed afterwards."""
    out = ["set -u"]
    for name, body in sections.items():
        if not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise ValueError(f"section name {name!r}")
        out.append(f"""
mkdir -p /tmp/{name} && cd /tmp/{name}
( {body.strip()}
) > _shell.log 2>&1
rc=$?
echo "=== BEGIN {name} rc=$rc"
for f in *.log; do echo "--- $f"; cat "$f"; done
echo "=== END {name}"
cd /tmp""")
    return "\n".join(out) + "\n"


def parse_sections(data: str) -> dict:
    sections = {}
    cur, fname = None, None
    for line in data.splitlines():
        line = line.rstrip("\r")
        m = re.match(r"=== BEGIN (\w+) rc=(\d+)$", line)
        if m:
            cur = Section(m.group(1), int(m.group(2)))
            fname = None
            continue
        if cur is None:
            continue
        if line == f"=== END {cur.name}":
            sections[cur.name] = cur
            cur = None
            continue
        m = re.match(r"--- (\S+)$", line)
        if m:
            fname = m.group(1)
            cur.files[fname] = ""
            continue
        if fname is not None:
            cur.files[fname] += line + "\n"
    return sections


def _qemu_cmd(kernel: Kernel, initrd: Path, accel: str, data_path: Path,
              console_path: Path) -> list[str]:
    qemu = shutil.which("qemu-system-x86_64")
    if not qemu:
        raise RigError("qemu-system-x86_64 not found: install qemu-system-x86")
    cpu = "host" if accel == "kvm" else "max"
    return [qemu, "-accel", accel, "-cpu", cpu, "-smp", "2", "-m", "512",
            "-nodefaults", "-no-user-config", "-display", "none", "-no-reboot",
            "-kernel", str(kernel.vmlinuz), "-initrd", str(initrd),
            "-append", "console=ttyS0 quiet loglevel=3 panic=-1 mitigations=off",
            "-serial", f"file:{console_path}", "-serial", f"file:{data_path}"]


def _boot(kernel: Kernel, initrd: Path, accel: str, timeout: float) -> tuple[str, str, float,
                                                                           float, bool]:
    with tempfile.TemporaryDirectory(dir=BUILD) as td:
        data_p, cons_p = Path(td) / "data.log", Path(td) / "console.log"
        cmd = _qemu_cmd(kernel, initrd, accel, data_p, cons_p)
        t0 = time.monotonic()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        ready_at = None
        timed_out = False
        while proc.poll() is None:
            if ready_at is None and data_p.exists() and READY in data_p.read_text(errors="replace"):
                ready_at = time.monotonic() - t0
            if time.monotonic() - t0 > timeout:
                timed_out = True
                proc.kill()
                break
            time.sleep(0.05)
        out = proc.communicate()[0] or ""
        total = time.monotonic() - t0
        data = data_p.read_text(errors="replace") if data_p.exists() else ""
        console = (cons_p.read_text(errors="replace") if cons_p.exists() else "") + out
        if ready_at is None and READY in data:
            ready_at = total
        return data, console, ready_at if ready_at is not None else -1.0, total, timed_out


def _kvm_usable(kernel: Kernel, initrd: Path) -> bool:
    """Some hosts expose /dev/kvm but hang a guest (broken nested virtualisation): trust KVM
    only after it booted our kernel to RIG READY once; the verdict is cached per host kernel."""
    if not os.access("/dev/kvm", os.R_OK | os.W_OK):
        return False
    verdict = RIG_CACHE / f"kvm-{platform.release()}.txt"
    if verdict.exists():
        return verdict.read_text().strip() == "yes"
    data, _, ready, _, _ = _boot(kernel, initrd, "kvm", timeout=15.0)
    ok = ready >= 0 and "RIG DONE" in data
    verdict.write_text("yes\n" if ok else "no\n")
    return ok


class Rig:
    def __init__(self):
        self.kernel = ensure_kernel()
        self.binaries = build_binaries()
        forced = os.environ.get("ECP_RIG_ACCEL", "").strip()
        if forced not in ("", "tcg", "kvm"):
            raise RigError(f"ECP_RIG_ACCEL={forced!r}: use tcg or kvm")
        if forced:
            self.accel = forced
        else:
            probe = build_initramfs(self.kernel, "true\n", self.binaries)
            self.accel = "kvm" if _kvm_usable(self.kernel, probe) else "tcg"

    def run(self, sections: dict[str, str], timeout: float = 300.0) -> Boot:
        initrd = build_initramfs(self.kernel, scenario_script(sections), self.binaries)
        data, console, ready, total, timed_out = _boot(self.kernel, initrd, self.accel, timeout)
        log_dir = RIG_BUILD / "last"
        log_dir.mkdir(parents=True, exist_ok=True)
        (log_dir / "data.log").write_text(data)
        (log_dir / "console.log").write_text(console)
        tail = "\n".join(console.splitlines()[-30:])
        if ready < 0:
            fail = re.search(r"RIG FAIL .*", data)
            raise RigError(f"the rig VM did not get to '{READY}' "
                           f"({fail.group(0) if fail else 'no message'}; accel={self.accel}, "
                           f"{'timed out after ' if timed_out else 'exited after '}{total:.1f} s)."
                           f" Console tail:\n{tail}")
        if "RIG DONE" not in data:
            raise RigError(f"the rig VM stopped before the scenario ended "
                           f"({'timeout ' + str(timeout) + ' s' if timed_out else 'exited'}); "
                           f"logs in {log_dir}. Console tail:\n{tail}")
        m = re.search(r"RIG READY uptime=([\d.]+)", data)
        sections_out = parse_sections(data)
        missing = [s for s in sections if s not in sections_out]
        if missing:
            raise RigError(f"sections {missing} produced no output; logs in {log_dir}")
        return Boot(self.accel, ready, float(m.group(1)) if m else -1.0, total, sections_out,
                    data, console)


def main(argv=None) -> int:
    """Ad-hoc use: boot the rig once and run shell commands inside it, e.g.
    cd host_tests && ../.venv/bin/python -m harness.ecp_rig \\
        "ecp220_plant --duration 2 > plant.log & ecp220_ctl --duration 1 --ref '0,1,0' > ctl.log"
    Every *.log the commands write in their working directory is printed."""
    import argparse
    ap = argparse.ArgumentParser(prog="python -m harness.ecp_rig", description=main.__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("commands", help="busybox sh commands run inside the VM, vcan0 up")
    ap.add_argument("--timeout", type=float, default=300.0)
    args = ap.parse_args(argv)
    try:
        boot = Rig().run({"adhoc": args.commands}, timeout=args.timeout)
    except RigError as e:
        print(f"rig: {e}")
        return 1
    sec = boot.sections["adhoc"]
    for name, text in sec.files.items():
        print(f"--- {name}\n{text}", end="")
    print(f"rig: accel={boot.accel} boot={boot.boot_s:.2f} s total={boot.total_s:.2f} s "
          f"rc={sec.rc} (logs in {RIG_BUILD / 'last'})")
    return sec.rc


if __name__ == "__main__":
    raise SystemExit(main())
