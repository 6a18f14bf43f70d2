"""What the timings ran on, for reports: CPU, cores, virtualisation, load, tool versions."""
from __future__ import annotations

import os
import platform
import re
import subprocess
from pathlib import Path
from typing import Dict


def _lscpu() -> Dict[str, str]:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.TimeoutExpired):
        return {}
    info = {}
    for line in out.splitlines():
        if ":" in line:
            k, v = line.split(":", 1)
            info[k.strip()] = v.strip()
    return info


def cpu_name() -> str:
    """e.g. 'Intel(R) Xeon(R) Processor (family 6 model 167), 2 CPUs, KVM guest'."""
    info = _lscpu()
    name = info.get("Model name")
    if not name:
        try:
            m = re.search(r"^model name\s*:\s*(.+)$", Path("/proc/cpuinfo").read_text(), re.M)
            name = m.group(1) if m else platform.processor() or "unknown CPU"
        except OSError:
            name = platform.processor() or "unknown CPU"
    extra = []
    if info.get("CPU family") and info.get("Model"):
        extra.append(f"family {info['CPU family']} model {info['Model']}")
    text = name + (f" ({', '.join(extra)})" if extra else "")
    text += f", {os.cpu_count()} CPUs"
    if info.get("Hypervisor vendor"):
        text += f", {info['Hypervisor vendor']} guest"
    return text


def _version(cmd) -> str:
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=10).stdout.strip()
        return out.splitlines()[0] if out else "?"
    except (OSError, subprocess.TimeoutExpired):
        return "?"


def load_average() -> str:
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "?"


def description() -> Dict[str, str]:
    import casadi
    return {
        "CPU": cpu_name(),
        "OS": f"{platform.system()} {platform.release()}, Debian {Path('/etc/debian_version').read_text().strip()}"
              if Path("/etc/debian_version").exists() else f"{platform.system()} {platform.release()}",
        "compilers": f"{_version(['gcc', '--version'])}; {_version(['g++', '--version'])}",
        "Ipopt": f"{_version(['pkg-config', '--modversion', 'ipopt'])} (Debian coinor-libipopt-dev, linear solver MUMPS)",
        "CasADi": f"{casadi.__version__} (PyPI; sqpmethod + bundled qpOASES)",
        "Python": platform.python_version(),
        "load average at start (1, 5, 15 min)": load_average(),
    }
