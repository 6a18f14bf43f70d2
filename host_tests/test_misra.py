"""Static analysis of the generated C: Cppcheck's MISRA C:2012 addon, clang -Weverything
and gcc -fanalyzer over every example x scalar x layout and the test plants that reach
the other printer paths. The deviations and the disabled clang warnings are read from
docs/misra.md, so what the page claims is what is tested: a finding it does not list
fails, and so does a listed deviation that no longer occurs anywhere."""
import fnmatch
import itertools
import re
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from conftest import REFUSED, ROOT, STRICT
from mptsc_gen import generate, load_spec

DOC = ROOT / "docs" / "misra.md"
PLANTS = ROOT / "host_tests" / "plants"
SCALARS = ("float", "double", "fixed")

# (label, plant file, overrides, GNU configuration too). Each variant is analysed as the
# portable C (nothing predefined: the runtime's plain branches; under codegen.layout auto,
# the layout the header picks then, the explicit layouts cover the other); the auto layouts
# and every_function also as a GNU compiler on an x86 host with fast fused multiply-adds
# sees them (the builtins, the asm barriers). Cppcheck's own exploration of every #if
# combination takes minutes a file on a busy machine and adds nothing these do not reach.
VARIANTS = [(f"{p.stem}-{sc}-{lay}", p, {"codegen.scalar": sc, "codegen.layout": lay}, lay == "auto")
            for p, sc, lay in itertools.product(sorted((ROOT / "examples").glob("*.yaml")), SCALARS,
                                                ("auto", "lockstep", "sequential"))
            if (p.stem, sc) not in REFUSED]
# every function the printers know, non-smooth costs
VARIANTS += [(f"{name}-{sc}", PLANTS / f"{name}.yaml", {"codegen.scalar": sc}, name == "every_function")
             for name in ("every_function", "pendulum_abs_cost", "pendulum_dead_zone")
             for sc in SCALARS]
# run-time parameters (set_params, the hoists it recomputes); hard and soft states side by side
VARIANTS += [(f"{name}-{sc}", PLANTS / f"{name}.yaml", {"codegen.scalar": sc}, False)
             for name in ("heater_runtime", "vanderpol_mixed") for sc in SCALARS]
# disturbance estimators: the update before the selection, the prediction after it
VARIANTS += [(f"{name}-{sc}", PLANTS / f"{name}.yaml", {"codegen.scalar": sc}, False)
             for name in ("ecp220_mismatch", "heater_mismatch") for sc in SCALARS]
# refinement rounds and pruning (rounds.py, the pruning check); the fast approximations
VARIANTS += [(f"vanderpol-{sc}-refine-pruned", ROOT / "examples" / "vanderpol.yaml",
              {"codegen.scalar": sc, "candidates.refine": 2, "codegen.pruning": True}, False) for sc in SCALARS]
VARIANTS += [("every_function-float-fast_math", PLANTS / "every_function.yaml",
              {"codegen.scalar": "float", "codegen.fast_math": True}, True)]
IDS = [v[0] for v in VARIANTS]

CPPCHECK = ["cppcheck", "--addon=misra", "--enable=style", "--std=c99", "-q",
            "--template={file}|{line}|{column}|{id}|{message}"]
FINDING = re.compile(r"^(?P<file>[^|\n]+)\|(?P<line>\d+)\|(?P<col>\d+)\|(?P<id>[\w.-]+)\|(?P<msg>.*)$", re.M)
MISRA = re.compile(r"^misra-c2012-(\d+\.\d+)$")


# ------------------------------------------------------------------------ docs/misra.md
def _table(section: str):
    """The rows (lists of cells) of the first table under the '## <section>' heading."""
    text = DOC.read_text()
    m = re.search(rf"^## {re.escape(section)}\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert m, f"{DOC}: no section '## {section}'"
    rows = [[c.strip() for c in ln.strip().strip("|").split("|")]
            for ln in m.group(1).splitlines() if ln.startswith("|")]
    return rows[2:]          # after the header and its --- line


def deviations():
    """{rule: [(file pattern, scalar or None)]} from the Deviations table."""
    out = {}
    for row in _table("Deviations"):
        assert re.fullmatch(r"\d+\.\d+", row[0]), f"{DOC}: a deviation row's rule is '{row[0]}'"
        assert row[1] in ("Advisory", "Required"), f"{DOC}: rule {row[0]}: category '{row[1]}'"
        assert all(row[2:6]), f"{DOC}: rule {row[0]}: every column (what, why, where, how) is needed"
        where = [(m[1], m[2]) for m in re.finditer(r"`([^`]+)`(?:\s*\((float|double|fixed)\))?", row[4])]
        assert where, f"{DOC}: rule {row[0]} names no file in Where"
        assert row[0] not in out, f"{DOC}: rule {row[0]} listed twice"
        out[row[0]] = where
    return out


def disabled_clang_warnings():
    rows = _table("Compiler warnings")
    flags = [re.fullmatch(r"`(-Wno-[\w-]+)`", r[0]) for r in rows]
    assert all(flags) and all(r[1] for r in rows), f"{DOC}: each row is `-Wno-...` | reason"
    return [f[1] for f in flags]


def deviated(rule: str, path: str, scalar: str, table) -> bool:
    name = Path(path).name
    return any(fnmatch.fnmatch(name, pat) and sc in (None, scalar) for pat, sc in table.get(rule, ()))


# ------------------------------------------------------------------------ the runner
GNU_HOST = ["-D__GNUC__=12", "-D__x86_64__", "-D__SSE2__", "-D__FP_FAST_FMAF", "-D__FP_FAST_FMA"]


def run_misra(directory: Path, sources, defines=()):
    """Cppcheck with the MISRA addon over `sources` in `directory`, in the one
    configuration `defines` give: ([(rule, file, line, col)], [other findings])."""
    assert shutil.which("cppcheck"), "cppcheck missing: run `make setup` (it is in APT_PACKAGES)"
    cmd = CPPCHECK + ["--max-configs=1", *defines] + [str(s) for s in sources]
    proc = subprocess.run(cmd, cwd=directory, capture_output=True, text=True)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"cppcheck exited with {proc.returncode}:\n{out}"
    # an addon that is missing or fails says so in a line of its own, with exit status 0
    # ("Did not find addon misra.py"): every line must be a finding
    stray = [ln for ln in out.splitlines() if ln.strip() and not FINDING.match(ln)]
    assert not stray, "cppcheck printed something that is not a finding:\n" + "\n".join(stray)
    findings, other = [], []
    for m in FINDING.finditer(out):
        rule = MISRA.match(m["id"])
        if rule:
            findings.append((rule[1], m["file"], int(m["line"]), int(m["col"])))
        elif m["id"] not in ("missingIncludeSystem", "checkersReport"):
            other.append(m.group(0))
    return findings, other


def test_the_runner_sees_a_violation(tmp_path):
    """The check can fail: a missing parenthesis, a boolean stored as an int and an
    unused macro are each reported through the same runner."""
    (tmp_path / "bad.c").write_text(
        "#include <stdint.h>\n"
        "#define BAD_UNUSED 1\n"
        "int32_t bad(int32_t a, int32_t b);\n"
        "int32_t bad(int32_t a, int32_t b)\n"
        "{\n"
        "    const int32_t f = a < b;\n"
        "    return (a * b) + (b * a) + f + a * b;\n"
        "}\n")
    findings, _ = run_misra(tmp_path, ["bad.c"])
    rules = {(r, ln) for r, _, ln, _ in findings}
    assert ("12.1", 7) in rules and ("10.3", 6) in rules and ("2.5", 2) in rules, findings


def test_the_runner_passes_compliant_code(tmp_path):
    (tmp_path / "good.c").write_text(
        "#include <stdint.h>\n"
        "int32_t good(int32_t a, int32_t b);\n"
        "int32_t good(int32_t a, int32_t b)\n"
        "{\n"
        "    return (a * b) + ((a < b) ? b : a);\n"
        "}\n")
    assert run_misra(tmp_path, ["good.c"])[0] == []


def test_the_deviation_table_parses():
    table = deviations()
    assert table and all(table.values())
    assert disabled_clang_warnings()


# ------------------------------------------------------------------------ the matrix
def _generate_and_check(variant, root: Path):
    """Generate one variant and analyse it."""
    label, plant, overrides, every = variant
    spec = load_spec(plant, overrides)
    d = root / label
    d.mkdir()
    for name, text in generate(spec).items():
        (d / name).write_text(text)
    source = f"{spec.name}_mptsc.c"
    findings, other = run_misra(d, [source])
    if every:
        more, other2 = run_misra(d, [source], GNU_HOST)
        findings += [f for f in more if f not in findings]
        other += other2
    return {"name": spec.name, "scalar": spec.codegen.scalar, "layout": spec.codegen.layout, "dir": d,
            "source": source, "findings": findings, "other": other}


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    """Every variant generated and analysed once, two at a time (two cores): one thread
    generates while the other waits on its Cppcheck."""
    root = tmp_path_factory.mktemp("misra")
    # the slow ones first, so that the two workers finish together
    order = sorted(VARIANTS, key=lambda v: (not v[3], v[0]))
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(_generate_and_check, order, itertools.repeat(root)))
    return {v[0]: r for v, r in zip(order, results)}


def _source_line(d: Path, name: str, line: int) -> str:
    try:
        return (d / name).read_text().splitlines()[line - 1].strip()[:160]
    except (OSError, IndexError):
        return ""


@pytest.mark.parametrize("label", IDS)
def test_misra_findings_are_all_documented_deviations(analysed, label):
    r = analysed[label]
    # the addon ran: every variant has at least the documented API macros (2.5)
    assert r["findings"], f"{label}: no MISRA finding at all; did the addon run?"
    table = deviations()
    sc = r["scalar"]
    bad = [f for f in r["findings"] if not deviated(f[0], f[1], sc, table)]
    assert not bad, f"{label}: findings not in {DOC.name}:\n" + "\n".join(
        f"  rule {rule} {file}:{line}:{col}: {_source_line(r['dir'], file, line)}" for rule, file, line, col in bad)


def test_every_listed_deviation_still_occurs(analysed):
    table = deviations()
    seen = {(rule, pat, sc) for r in analysed.values() for rule, file, _, _ in r["findings"]
            for pat, sc in table.get(rule, ())
            if fnmatch.fnmatch(Path(file).name, pat) and sc in (None, r["scalar"])}
    stale = [(rule, pat, sc) for rule, where in table.items() for pat, sc in where if (rule, pat, sc) not in seen]
    assert not stale, f"{DOC.name} lists deviations that no variant has any more: {stale}"


# ------------------------------------------------------------------------ compilers
def _layouts(r):
    if r["layout"] != "auto":
        return [[]]
    return [[f"-D{r['name'].upper()}_LOCKSTEP={k}"] for k in (0, 1)]


def _compile(cmd, cwd):
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))}\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.mark.parametrize("label", IDS)
def test_clang_weverything(analysed, label):
    assert shutil.which("clang"), "clang missing: run `make setup`"
    r = analysed[label]
    for flags in _layouts(r):
        _compile(["clang", "-std=c99", "-Weverything", *disabled_clang_warnings(), "-Werror", *flags, "-O2",
                  "-c", r["source"], "-o", "/dev/null"], r["dir"])


@pytest.mark.parametrize("label", IDS)
def test_gcc_fanalyzer(analysed, label):
    r = analysed[label]
    for flags in _layouts(r):
        _compile(["gcc", *STRICT, "-fanalyzer", *flags, "-O2", "-c", r["source"], "-o", "/dev/null"], r["dir"])
