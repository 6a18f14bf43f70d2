"""The reference side of several inputs, product and star candidate sets, refinement
rounds, the move cost, per-state soft constraints and run-time parameters
(docs/design.md, Algorithm), ahead of the generator, which refuses these keys today.

The C++ reference is checked against `Semantics`, a NumPy evaluator of the same rules
written here from the design text: it shares nothing with the C++ and nothing with the
front end either (each test plant's f, stage and terminal are typed a second time below,
in NumPy). So a misreading of the plant file, a wrong candidate order, a refinement
midpoint towards the wrong neighbour, a penalty on the wrong state or a parameter that
does not reach the model shows up as a different pick. The Ipopt MPC with several inputs
is checked against a brute-force product grid and the SQP against Ipopt; closed loops of
the quadruple tank compare the reference's product and star sets with the converged MPC.
"""
import itertools
import math

import numpy as np
import pytest

from conftest import ROOT
from harness import independent, simulate
from harness.brute_force import grid_optimum
from harness.reference import BAD_INPUT, OK, Reference
from harness.validated import replaced_note

PLANTS = ROOT / "host_tests" / "plants"
QUADTANK = PLANTS / "quadtank_johansson.yaml"
HEATER_RT = PLANTS / "heater_runtime.yaml"
CSTR_MPC = PLANTS / "cstr_dompc_mpc.yaml"
INFEASIBLE, DIVERGED = 1, 3


# ---------------------------------------------------------------------------- NumPy semantics

class Semantics:
    """docs/design.md, Algorithm, items by items, in NumPy. `f(X, U, p)` and
    `stage(X, U, UP, r, p)` take (K, nx) states and (K, m) inputs; `inputs` are dicts
    with min, max, count, adaptive, order, slope; `bounds` (lo, hi) per state (None for
    none); `weights` per state: None for hard (or unconstrained), else the soft weight."""

    def __init__(self, *, f, stage, dt, n_p, inputs, bounds, weights=None, terminal=None, candidate_set="product",
                 refine=0):
        self.f, self.stage, self.terminal = f, stage, terminal
        self.dt, self.n_p = dt, n_p
        self.inputs, self.bounds = inputs, bounds
        self.weights = weights or [None] * len(bounds)
        self.set, self.refine = candidate_set, refine
        self.m = len(inputs)
        self.all_soft = all(w is not None for b, w in zip(bounds, self.weights) if b != (None, None))

    def clamp(self, j, v):
        return min(max(v, self.inputs[j]["min"]), self.inputs[j]["max"])

    def grid(self, j, u_prev, alpha):
        b = self.inputs[j]
        lo, hi, n = b["min"], b["max"], b["count"]
        up = self.clamp(j, u_prev)
        out = []
        for i in range(n):
            if b["adaptive"]:
                s = -1.0 + 2.0 * i / (n - 1)
                w = abs(s) ** b["order"]
                edge = (hi - up - alpha) if s >= 0 else (lo - up + alpha)
                out.append(self.clamp(j, up + alpha * s + edge * w))
            else:
                out.append(lo + i * (hi - lo) / (n - 1))
        return out

    def alphas(self, alpha):
        return [b["slope"] for b in self.inputs] if alpha is None else list(np.atleast_1d(alpha))

    def candidates(self, u_prev, alpha=None):
        u_prev = list(np.atleast_1d(u_prev))
        al = self.alphas(alpha)
        grids = [self.grid(j, u_prev[j], al[j]) for j in range(self.m)]
        if self.m == 1 or self.set == "product":
            return [list(c) for c in itertools.product(*grids)]
        centre = [self.clamp(j, u_prev[j]) for j in range(self.m)]
        out = [list(centre)]
        for j, g in enumerate(grids):
            b = self.inputs[j]
            for i, v in enumerate(g):
                if b["adaptive"] and b["count"] % 2 == 1 and i == (b["count"] - 1) // 2:
                    continue
                c = list(centre)
                c[j] = v
                out.append(c)
        return out

    def rollout(self, x0, U, u_prev, r, p):
        """J (with the soft penalties), V_hard, reported V, finite, for K inputs."""
        U = np.asarray(U, float)
        K = len(U)
        X = np.tile(np.asarray(x0, float), (K, 1))
        UP = np.tile(np.atleast_1d(np.asarray(u_prev, float)), (K, 1))
        total = np.zeros(K)
        hard, all_v, penalty = np.zeros(K), np.zeros(K), np.zeros(K)
        finite = np.ones(K, bool)
        with np.errstate(all="ignore"):
            for _ in range(self.n_p):
                X = X + self.dt * self.f(X, U, p)
                finite &= np.isfinite(X).all(axis=1)
                total = total + self.stage(X, U, UP, r, p)
                for i, ((lo, hi), w) in enumerate(zip(self.bounds, self.weights)):
                    if lo is None and hi is None:
                        continue
                    e = np.zeros(K)
                    if hi is not None:
                        e = e + np.maximum(X[:, i] - hi, 0.0)
                    if lo is not None:
                        e = e + np.maximum(lo - X[:, i], 0.0)
                    all_v = all_v + e
                    if w is None:
                        hard = hard + e
                    else:
                        penalty = penalty + w * e
            J = self.dt * total + (self.terminal(X, r, p) if self.terminal else 0.0) + penalty
        finite &= np.isfinite(J) & np.isfinite(all_v)
        return J, hard, (all_v if self.all_soft else hard), finite

    @staticmethod
    def _better(k, best, J, H):
        if best is None:
            return True
        fa, fb = H[k] == 0.0, H[best] == 0.0
        if fa != fb:
            return fa
        return J[k] < J[best] if fa else H[k] < H[best]

    def decide(self, x, r, u_prev, p=(), alpha=None):
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(r))):
            return {"index": -1, "status": 2}
        cand = self.candidates(u_prev, alpha)
        J, H, V, F = (np.array(a) for a in self.rollout(x, cand, u_prev, r, p))
        for _ in range(self.refine):
            best = self._pick(J, H, F)
            b = cand[0 if best is None else best]
            before = len(cand)
            new = []
            for j in range(self.m):
                column = [c[j] for c in cand[:before]]
                below = [v for v in column if v < b[j]]
                above = [v for v in column if v > b[j]]
                lower, upper = list(b), list(b)
                if below:
                    lower[j] = self.clamp(j, 0.5 * (b[j] + max(below)))
                if above:
                    upper[j] = self.clamp(j, 0.5 * (b[j] + min(above)))
                new += [lower, upper]
            cand += new
            j2, h2, v2, f2 = self.rollout(x, new, u_prev, r, p)
            J, H, V, F = (np.concatenate([a, n]) for a, n in ((J, j2), (H, h2), (V, v2), (F, f2)))
        best = self._pick(J, H, F)
        if best is None:
            return {"index": -1, "status": DIVERGED}
        return {"index": best, "u": cand[best], "status": OK if H[best] == 0.0 else INFEASIBLE,
                "cost": J[best], "violation": V[best], "candidates": cand}

    def _pick(self, J, H, F):
        best = None
        for k in range(len(J)):
            if F[k] and self._better(k, best, J, H):
                best = k
        return best


def agree(sem, ref, X, R, UP, P=None, alpha=None):
    """The reference's decide() against the NumPy semantics, row by row: the same
    candidate, status and u; J and V to rounding."""
    got = ref.decide(X, R, UP, P)
    mismatches = []
    for k in range(len(X)):
        p = () if P is None else P[k]
        want = sem.decide(X[k], R[k], UP[k], p, alpha)
        if got["index"][k] != want["index"] or got["status"][k] != want["status"]:
            mismatches.append((k, int(got["index"][k]), want["index"], int(got["status"][k]), want["status"]))
            continue
        if want["index"] >= 0:
            u = np.atleast_1d(got["u"][k])
            assert np.array_equal(u, np.array(want["u"])), (k, u, want["u"])
            assert got["cost"][k] == pytest.approx(want["cost"], rel=1e-10, abs=1e-12)
            assert got["violation"][k] == pytest.approx(want["violation"], rel=1e-10, abs=1e-12)
    return got, mismatches


# ---------------------------------------------------------------------------- test plants

TOY2 = """name: toy2
states:
  x1: {{min: -1.5, range: [-3.0, 3.0]}}
  x2: {{max: 0.8, range: [-2.0, 2.0]}}
inputs:
  a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}
  b: {{min: -0.5, max: 0.5, safe: 0.1{b}}}
parameters:
{params}dynamics:
  x1: x2 + 0.4*a*x1
  x2: -k*x1 - 0.2*x2**3 + b + 0.3*a*b
sample_time: 0.1
horizon: 1.0
cost:
  stage: {stage}
  terminal: 2*(x1 - x1_ref)**2
candidates: {{{candidates}}}
"""
TOY2_STAGE = "(x1 - x1_ref)**2 + 0.5*(x2 - x2_ref)**2 + 0.05*a**2"


def toy2_f(X, U, p):
    k = p[0] if len(p) else 0.7
    x1, x2, a, b = X[:, 0], X[:, 1], U[:, 0], U[:, 1]
    return np.column_stack([x2 + 0.4 * a * x1, -k * x1 - 0.2 * x2 ** 3 + b + 0.3 * a * b])


def toy2_stage(X, U, UP, r, p, move=False):
    g = p[1] if len(p) > 1 else 1.0
    out = g * (X[:, 0] - r[0]) ** 2 + 0.5 * (X[:, 1] - r[1]) ** 2 + 0.05 * U[:, 0] ** 2
    if move:
        out = out + 0.3 * (U[:, 0] - UP[:, 0]) ** 2 + 2.0 * (U[:, 1] - UP[:, 1]) ** 2
    return out


def toy2_terminal(X, r, p):
    return 2 * (X[:, 0] - r[0]) ** 2


TOY3 = """name: toy3
states:
  x1: {{min: -1.0, max: 1.0{s1}}}
  x2: {{min: -1.5, max: 1.5}}
  x3: {{max: 2.0{s3}}}
inputs:
  a: {{min: -1.0, max: 1.0{a}}}
  b: {{min: 0.0, max: 3.0, initial: 1.0{b}}}
  c: {{min: -2.0, max: 0.5{c}}}
dynamics:
  x1: x2 + 0.1*a
  x2: -x1 + a - 0.5*b*x2 + 0.2*c*x3
  x3: -0.5*x3 + b + 0.3*c**2
sample_time: 0.2
horizon: 1.0
cost:
  stage: (x1 - x1_ref)**2 + (x2 - x2_ref)**2 + 0.1*(x3 - x3_ref)**2 + 0.01*(a**2 + c**2)
candidates: {{{candidates}}}
constraints: {{{constraints}}}
"""


def toy3_f(X, U, p):
    x1, x2, x3 = X[:, 0], X[:, 1], X[:, 2]
    a, b, c = U[:, 0], U[:, 1], U[:, 2]
    return np.column_stack([x2 + 0.1 * a, -x1 + a - 0.5 * b * x2 + 0.2 * c * x3, -0.5 * x3 + b + 0.3 * c ** 2])


def toy3_stage(X, U, UP, r, p):
    return ((X[:, 0] - r[0]) ** 2 + (X[:, 1] - r[1]) ** 2 + 0.1 * (X[:, 2] - r[2]) ** 2
            + 0.01 * (U[:, 0] ** 2 + U[:, 2] ** 2))


def _grid_text(g):
    """(count, grid, order, slope) as an inputs.<u>.candidates mapping."""
    n, kind, order, slope = g
    return f", candidates: {{count: {n}, grid: {kind}, order: {order}, slope: {slope}}}"


def _input_dicts(boxes, grids):
    return [{"min": lo, "max": hi, "count": g[0], "adaptive": g[1] == "adaptive", "order": g[2], "slope": g[3]}
            for (lo, hi), g in zip(boxes, grids)]


def write(tmp_path, name, text):
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return p


def toy2(tmp_path, grids, candidate_set="product", refine=0, move=False, runtime=False):
    stage = TOY2_STAGE + (" + 0.3*(a - a_prev)**2 + 2*(b - b_prev)**2" if move else "")
    params = "  k: 0.7\n"
    if runtime:
        params = "  k: {value: 0.7, runtime: true, range: [0.2, 1.5]}\n  g: {value: 1.0, runtime: true}\n"
        stage = "g*" + stage
    text = TOY2.format(a=_grid_text(grids[0]), b=_grid_text(grids[1]), params=params, stage=stage,
                       candidates=f"set: {candidate_set}, refine: {refine}")
    path = write(tmp_path, f"toy2_{candidate_set}_{refine}_{int(move)}_{int(runtime)}", text)
    sem = Semantics(f=toy2_f, stage=lambda X, U, UP, r, p: toy2_stage(X, U, UP, r, p, move), terminal=toy2_terminal,
                    dt=0.1, n_p=10, inputs=_input_dicts([(-1.0, 2.0), (-0.5, 0.5)], grids),
                    bounds=[(-1.5, None), (None, 0.8)], candidate_set=candidate_set, refine=refine)
    return path, sem


def toy3(tmp_path, grids, candidate_set="product", refine=0, soft=(None, None), mode="mode: hard"):
    s1 = f", soft: {soft[0]}" if soft[0] else ""
    s3 = f", soft: {soft[1]}" if soft[1] else ""
    text = TOY3.format(s1=s1, s3=s3, a=_grid_text(grids[0]), b=_grid_text(grids[1]), c=_grid_text(grids[2]),
                       candidates=f"set: {candidate_set}, refine: {refine}", constraints=mode)
    tag = f"{candidate_set}_{refine}_{soft[0]}_{soft[1]}_{mode.replace(' ', '').replace(':', '').replace(',', '')}"
    path = write(tmp_path, f"toy3_{tag}", text)
    mode_weight = float(mode.split("weight:")[1]) if "soft" in mode else None
    weights = [soft[0] or mode_weight, mode_weight, soft[1] or mode_weight]
    sem = Semantics(f=toy3_f, stage=toy3_stage, dt=0.2, n_p=5,
                    inputs=_input_dicts([(-1.0, 1.0), (0.0, 3.0), (-2.0, 0.5)], grids),
                    bounds=[(-1.0, 1.0), (-1.5, 1.5), (None, 2.0)], weights=weights, candidate_set=candidate_set,
                    refine=refine)
    return path, sem


def rows(n, seed, boxes, ranges, outside=0.1):
    """Random (x, r, u_prev) rows; a share of u_prev outside its box (the grid clamps it)."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(lo, hi, n) for lo, hi in ranges])
    R = np.column_stack([rng.uniform(0.5 * lo, 0.5 * hi, n) for lo, hi in ranges])
    UP = np.column_stack([rng.uniform(lo, hi, n) for lo, hi in boxes])
    wide = rng.random(n) < outside
    for j, (lo, hi) in enumerate(boxes):
        UP[wide, j] = rng.uniform(lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo), int(wide.sum()))
    return X, R, UP


TOY2_BOXES, TOY2_RANGES = [(-1.0, 2.0), (-0.5, 0.5)], [(-2.5, 2.5), (-1.5, 1.5)]
TOY3_BOXES, TOY3_RANGES = [(-1.0, 1.0), (0.0, 3.0), (-2.0, 0.5)], [(-1.3, 1.3), (-1.8, 1.8), (-1.0, 2.5)]

# (count, grid, order, slope) per input: odd and even counts, adaptive and linear, orders
GRIDS2 = {
    "odd-adaptive+even-adaptive": [(5, "adaptive", 3, 0.0), (4, "adaptive", 2, 0.1)],
    "even-linear+odd-adaptive": [(4, "linear", 3, 0.0), (7, "adaptive", 1, 0.0)],
    "odd-linear+even-linear": [(5, "linear", 3, 0.0), (2, "linear", 3, 0.0)],
}
GRIDS3 = {
    "5a-4l-3a": [(5, "adaptive", 3, 0.0), (4, "linear", 3, 0.0), (3, "adaptive", 2, 0.2)],
    "4a-5a-2l": [(4, "adaptive", 3, 0.0), (5, "adaptive", 4, 0.0), (2, "linear", 3, 0.0)],
}
N_ROWS = 400


def _report(mismatches, n):
    print(f"\n{n - len(mismatches)} of {n} rows pick the same candidate as the NumPy semantics")
    for m in mismatches[:10]:
        print("  row %d: reference %d, NumPy %d, status %d vs %d" % m)


# ---------------------------------------------------------------------------- candidate sets

@pytest.mark.parametrize("grids", list(GRIDS2), ids=list(GRIDS2))
@pytest.mark.parametrize("candidate_set", ["product", "star"])
def test_two_input_candidate_sets_are_the_numpy_sets(tmp_path, grids, candidate_set):
    path, sem = toy2(tmp_path, GRIDS2[grids], candidate_set)
    ref = Reference(path)
    want_n = len(sem.candidates([0.0, 0.0]))
    assert ref.ncand == want_n == ref.plant.ncand
    rng = np.random.default_rng(3)
    for _ in range(50):
        up = [rng.uniform(-2.0, 3.0), rng.uniform(-1.0, 1.0)]
        alpha = [rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2)]
        got = ref.candidates(up, alpha)
        assert np.array_equal(got, np.array(sem.candidates(up, alpha))), (up, alpha)
    # the sizes of docs/design.md, Candidate set
    (n1, k1, *_), (n2, k2, *_) = GRIDS2[grids]
    skip = lambda n, k: int(k == "adaptive" and n % 2 == 1)  # noqa: E731
    assert want_n == (n1 * n2 if candidate_set == "product" else 1 + n1 - skip(n1, k1) + n2 - skip(n2, k2))


def test_product_order_is_row_major_first_input_slowest_and_star_starts_at_the_centre(tmp_path):
    path, _ = toy2(tmp_path, [(3, "linear", 3, 0.0), (2, "linear", 3, 0.0)])
    assert Reference(path).candidates([0.0, 0.0]).tolist() == [
        [-1.0, -0.5], [-1.0, 0.5], [0.5, -0.5], [0.5, 0.5], [2.0, -0.5], [2.0, 0.5]]
    path, _ = toy2(tmp_path, [(3, "adaptive", 3, 0.0), (3, "linear", 3, 0.0)], "star")
    # adaptive odd: its middle point is the centre, skipped; linear: all three points
    assert Reference(path).candidates([0.25, 9.0]).tolist() == [
        [0.25, 0.5], [-1.0, 0.5], [2.0, 0.5], [0.25, -0.5], [0.25, 0.0], [0.25, 0.5]]


# ---------------------------------------------------------------------------- decisions

@pytest.mark.parametrize("refine", [0, 1, 2, 3])
@pytest.mark.parametrize("grids", list(GRIDS2), ids=list(GRIDS2))
@pytest.mark.parametrize("candidate_set", ["product", "star"])
def test_two_inputs_decide_as_the_numpy_semantics(tmp_path, candidate_set, grids, refine):
    path, sem = toy2(tmp_path, GRIDS2[grids], candidate_set, refine)
    ref = Reference(path)
    assert ref.ncand_total == ref.ncand + 4 * refine
    X, R, UP = rows(N_ROWS, 11, TOY2_BOXES, TOY2_RANGES)
    got, mismatches = agree(sem, ref, X, R, UP)
    _report(mismatches, N_ROWS)
    assert not mismatches
    assert got["u"].shape == (N_ROWS, 2)
    status = set(got["status"].tolist())
    assert status == {OK, INFEASIBLE}, status       # both kinds of decision are exercised
    if refine:
        # the rounds matter: some picks are refinement candidates
        assert np.sum(got["index"] >= ref.ncand) > N_ROWS // 20


@pytest.mark.parametrize("refine", [0, 2])
@pytest.mark.parametrize("grids", list(GRIDS3), ids=list(GRIDS3))
@pytest.mark.parametrize("candidate_set", ["product", "star"])
def test_three_inputs_decide_as_the_numpy_semantics(tmp_path, candidate_set, grids, refine):
    path, sem = toy3(tmp_path, GRIDS3[grids], candidate_set, refine)
    ref = Reference(path)
    X, R, UP = rows(N_ROWS, 12, TOY3_BOXES, TOY3_RANGES)
    got, mismatches = agree(sem, ref, X, R, UP)
    _report(mismatches, N_ROWS)
    assert not mismatches
    assert set(got["status"].tolist()) == {OK, INFEASIBLE}
    for up in UP[:20]:
        assert np.array_equal(ref.candidates(up), np.array(sem.candidates(up)))


def test_refinement_midpoints_by_hand(tmp_path):
    """One round from a known best: for each input, the midpoints towards the nearest
    value below and above among the evaluated candidates; none beyond the box edge: b."""
    path, sem = toy2(tmp_path, [(3, "linear", 3, 0.0), (3, "linear", 3, 0.0)], "product", 1)
    ref = Reference(path)
    x, r, up = [0.0, 0.0], [2.4, 0.0], [0.0, 0.0]
    d = sem.decide(x, r, up)
    base, new = d["candidates"][:9], d["candidates"][9:]
    J, H, _, F = sem.rollout(x, base, up, r, ())
    b = base[sem._pick(J, H, F)]
    assert b[0] == 2.0                              # far right: the upper edge of a
    assert len(new) == 4
    assert new[0] == [1.25, b[1]]                   # towards 0.5, the nearest a below 2.0
    assert new[1] == b                              # nothing above 2.0: b itself
    below = max(v for v in (-0.5, 0.0, 0.5) if v < b[1]) if b[1] > -0.5 else None
    above = min(v for v in (-0.5, 0.0, 0.5) if v > b[1]) if b[1] < 0.5 else None
    assert new[2] == ([2.0, 0.5 * (b[1] + below)] if below is not None else b)
    assert new[3] == ([2.0, 0.5 * (b[1] + above)] if above is not None else b)
    ref.u_prev = up
    u, st = ref.step(x, r)
    assert (ref.index, st) == (d["index"], d["status"]) and list(u) == d["u"]


@pytest.mark.parametrize("refine", [0, 1, 3])
def test_one_input_with_refinement_decides_as_the_numpy_semantics(tmp_path, refine):
    text = (ROOT / "examples" / "vanderpol.yaml").read_text().replace(
        "candidates: {count: 11, grid: adaptive, order: 3, slope: 0.0}",
        f"candidates: {{count: 11, grid: adaptive, order: 3, slope: 0.0, refine: {refine}}}")
    assert f"refine: {refine}" in text
    ref = Reference(write(tmp_path, f"vdp_refine{refine}", text))

    def f(X, U, p):
        return np.column_stack([X[:, 1], -1.0 * (X[:, 0] ** 2 - 1) * X[:, 1] - X[:, 0] + U[:, 0]])

    def stage(X, U, UP, r, p):
        return (X[:, 0] - r[0]) ** 2 + 0.2 * (X[:, 1] - r[1]) ** 2

    sem = Semantics(f=f, stage=stage, dt=0.01, n_p=50, refine=refine, bounds=[(None, None), (-0.3, 0.3)],
                    inputs=[{"min": -1.0, "max": 1.0, "count": 11, "adaptive": True, "order": 3, "slope": 0.0}])
    X, R, UP = rows(N_ROWS, 13, [(-1.0, 1.0)], [(-2.5, 2.5), (-0.4, 0.4)])
    got, mismatches = agree(sem, ref, X, R, UP[:, 0])
    _report(mismatches, N_ROWS)
    assert not mismatches
    assert got["u"].shape == (N_ROWS,)


def test_star_and_product_with_one_input_are_its_grid(examples):
    """With one input both sets are the input's grid (no extra centre), and the reference
    decides exactly as the generated double C of the plant file (today's one-input
    controller)."""
    from harness.equivalence import random_rows
    from mptsc_gen import host
    path = examples["vanderpol"]
    plain = Reference(path)
    ctl = host.load(path, scalar="double")
    X, R, UP = random_rows(plain.spec, 3000, seed=14)
    want = ctl.decide(X, R, UP)
    for kind in ("product", "star"):
        ref = Reference(path, overrides={"candidates.set": kind})
        assert ref.ncand == 11 and ref.candidates(0.3) == plain.candidates(0.3)
        got = ref.decide(X, R, UP)
        assert np.array_equal(got["index"], want["index"]) and np.array_equal(got["status"], want["status"])
        assert np.array_equal(got["u"], plain.decide(X, R, UP)["u"])


# ---------------------------------------------------------------------------- move cost

@pytest.mark.parametrize("candidate_set,refine", [("product", 0), ("star", 2)])
def test_move_cost_sees_u_prev(tmp_path, candidate_set, refine):
    grids = GRIDS2["odd-adaptive+even-adaptive"]
    path, sem = toy2(tmp_path, grids, candidate_set, refine, move=True)
    ref = Reference(path)
    X, R, UP = rows(N_ROWS, 15, TOY2_BOXES, TOY2_RANGES)
    got, mismatches = agree(sem, ref, X, R, UP)
    _report(mismatches, N_ROWS)
    assert not mismatches
    # the same rows without the move cost pick differently: the term is in the cost
    _, plain = toy2(tmp_path, grids, candidate_set, refine, move=False)
    assert sum(plain.decide(x, r, up)["index"] != i for x, r, up, i in zip(X, R, UP, got["index"])) > N_ROWS // 10
    # u_prev reaches the cost unclamped: evaluate with two u_prev
    x, r, u = X[0], R[0], [0.3, 0.1]
    j1 = ref.evaluate(x, r, u, [0.3, 0.1])[0]
    j2 = ref.evaluate(x, r, u, [3.3, 0.1])[0]
    assert j2 - j1 == pytest.approx(0.1 * 10 * 0.3 * 9.0, rel=1e-9)   # dt n_p 0.3 (3.0)^2


def test_move_cost_names_are_checked(tmp_path):
    base = TOY2.format(a="", b="", params="  k: 0.7\n", stage=TOY2_STAGE, candidates="count: 3")
    for field, text, what in [
        ("dynamics", base.replace("x1: x2 + 0.4*a*x1", "x1: x2 + 0.4*a_prev*x1"), "cost.stage only"),
        ("terminal", base.replace("terminal: 2*(x1 - x1_ref)**2", "terminal: 2*(x1 - a_prev)**2"),
         "cost.stage only"),
        ("parameter", base.replace("  k: 0.7\n", "  k: 0.7\n  a_prev: 1.0\n"), "previous value of input"),
    ]:
        with pytest.raises(independent.PlantError, match=what):
            independent.read_plant(write(tmp_path, f"bad_{field}", text))


# ---------------------------------------------------------------------------- soft per state

SOFT_CASES = [
    ((5.0, None), "mode: hard"),         # x1 soft beside the hard x2, x3
    ((5.0, 0.5), "mode: hard"),          # two soft groups and a hard state
    ((5.0, 5.0), "mode: hard"),          # one group of two states
    ((None, 0.5), "mode: soft, weight: 3.0"),   # every state soft, one with its own weight
    ((None, None), "mode: soft, weight: 3.0"),  # today's soft mode
]


@pytest.mark.parametrize("soft,mode", SOFT_CASES, ids=[f"{s}-{m}" for s, m in SOFT_CASES])
def test_soft_states_beside_hard_ones_decide_as_the_numpy_semantics(tmp_path, soft, mode):
    grids = GRIDS3["5a-4l-3a"]
    path, sem = toy3(tmp_path, grids, "star", 1, soft=soft, mode=mode)
    ref = Reference(path)
    assert ref.plant.all_soft == sem.all_soft
    X, R, UP = rows(N_ROWS, 16, TOY3_BOXES, TOY3_RANGES)
    got, mismatches = agree(sem, ref, X, R, UP)
    _report(mismatches, N_ROWS)
    assert not mismatches
    status = set(got["status"].tolist())
    if sem.all_soft:
        assert status == {OK}
        assert np.any(got["violation"] > 0)    # the reported V is the total V
    else:
        assert status == {OK, INFEASIBLE}
    # the reported violation of an infeasible pick is V_hard only
    for k in np.flatnonzero(got["status"] == INFEASIBLE)[:20]:
        J, H, V, F = sem.rollout(X[k], [got["u"][k]], UP[k], R[k], ())
        assert got["violation"][k] == pytest.approx(H[0], rel=1e-10) and V[0] == H[0]


def test_soft_state_errors(tmp_path):
    path, _ = toy3(tmp_path, GRIDS3["5a-4l-3a"])
    text = path.read_text()
    for old, new, what in [
        ("x1: {min: -1.0, max: 1.0}", "x1: {min: -1.0, max: 1.0, soft: 0}", "states.x1.soft: the weight must be > 0"),
        ("x1: {min: -1.0, max: 1.0}", "x1: {min: -1.0, max: 1.0, soft: -2}", "must be > 0"),
        ("x2: {min: -1.5, max: 1.5}", "x2: {soft: 3.0}", "states.x2.soft: a soft state needs min or max"),
        ("constraints: {mode: hard}", "constraints: {mode: hard, weight: 2}", "belongs to mode soft"),
        ("constraints: {mode: hard}", "constraints: {mode: soft}", "constraints.weight: expected a number"),
    ]:
        assert old in text
        with pytest.raises(independent.PlantError, match=what):
            independent.read_plant(write(tmp_path, "bad_soft", text.replace(old, new)))


def test_cstr_soft_temperature_beside_hard_bounds_by_ipopt_and_grid():
    """do-mpc's CSTR problem (move cost, T_R <= 140 soft beside hard bounds): the
    reference against the NumPy semantics of the same file, and the Ipopt MPC, started
    from u_prev and from the grid's pick (the problem is not convex: each start may end in
    its own local minimum), never worse than the 201 x 201 grid."""
    from harness.ipopt_mpc import IpoptMpc
    ref = Reference(CSTR_MPC)
    plant = ref.plant
    assert [plant.weight_of(s) for s in plant.states] == [None, None, 100.0, None]
    assert not plant.all_soft and [s.name for s in plant.hard_states] == ["C_a", "C_b", "T_K"]
    rng = np.random.default_rng(17)
    n = 60
    X = np.column_stack([rng.uniform(0.3, 1.5, n), rng.uniform(0.3, 1.2, n), rng.uniform(125.0, 146.0, n),
                         rng.uniform(120.0, 139.0, n)])
    R = np.tile([0.8, 0.6, 134.14, 130.0], (n, 1))
    R[:, 1] = rng.uniform(0.4, 1.0, n)
    UP = np.column_stack([rng.uniform(5.0, 100.0, n), rng.uniform(-8500.0, 0.0, n)])
    sem = cstr_semantics(plant)
    got, mismatches = agree(sem, ref, X, R, UP)
    _report(mismatches, n)
    assert not mismatches
    mpc = IpoptMpc(CSTR_MPC)
    # states of magnitude 140: Ipopt holds a hard bound to ~1e-8 relative
    feasible = 1e-5
    worse, soft_active, from_grid = [], 0, 0
    for k in range(n):
        g = grid_optimum(ref, X[k], R[k], u_prev=UP[k])
        best = None
        for start in (UP[k], g.u):
            u, st, info = mpc.solve(X[k], R[k], start, UP[k])
            j, v, finite = ref.evaluate(X[k], R[k], u, UP[k])
            assert finite and info.cost == pytest.approx(j, rel=1e-9)
            if best is None or (v <= feasible, -j) > (best[2] <= feasible, -best[1]):
                best = (u, j, v, start is g.u)
        u, j, v, started_at_grid = best
        from_grid += started_at_grid
        soft_active += _soft_excess(ref, X[k], R[k], u) > 0
        bad = (v > feasible or j > g.cost + 1e-6 * abs(g.cost)) if g.feasible else v > g.violation * (1 + 1e-6)
        if bad:
            worse.append((k, u, j, v, g))
    print(f"\ncstr_mpc: {n} rows, T_R above 140 at Ipopt's pick in {soft_active}, "
          f"the better start was the grid's in {from_grid}")
    assert not worse, worse
    assert soft_active > 0


def _soft_excess(ref, x, r, u):
    traj = ref.trajectory(x, r, u)[1:]
    return float(np.sum(np.maximum(traj[:, 2] - 140.0, 0.0) + np.maximum(50.0 - traj[:, 2], 0.0)))


def cstr_semantics(plant):
    """The do-mpc CSTR of cstr_dompc_mpc.yaml, typed in NumPy from template_model.py."""
    K0_ab, K0_bc, K0_ad = 1.287e12, 1.287e12, 9.043e9
    E_ab, E_bc, E_ad = 9758.3, 9758.3, 8560.0
    H_ab, H_bc, H_ad = 4.2, -11.0, -41.85
    Rou, Cp, Cp_k, A_R, V_R, m_k, T_in, K_w = 0.9342, 3.01, 2.0, 0.215, 10.01, 5.0, 130.0, 4032.0
    C_A0 = (5.7 + 4.5) / 2.0

    def f(X, U, p):
        C_a, C_b, T_R, T_K = X.T
        F, Q = U.T
        K1 = K0_ab * np.exp(-E_ab / (T_R + 273.15))
        K2 = K0_bc * np.exp(-E_bc / (T_R + 273.15))
        K3 = K0_ad * np.exp(-E_ad / (T_R + 273.15))
        return np.column_stack([
            F * (C_A0 - C_a) - K1 * C_a - K3 * C_a ** 2,
            -F * C_b + K1 * C_a - K2 * C_b,
            (K1 * C_a * H_ab + K2 * C_b * H_bc + K3 * C_a ** 2 * H_ad) / (-Rou * Cp) + F * (T_in - T_R)
            + (K_w * A_R * (T_K - T_R)) / (Rou * Cp * V_R),
            (Q + K_w * A_R * (T_R - T_K)) / (m_k * Cp_k)])

    def stage(X, U, UP, r, p):
        return 200 * (X[:, 1] - r[1]) ** 2 + (U[:, 0] - UP[:, 0]) ** 2 + 0.01 * (U[:, 1] - UP[:, 1]) ** 2

    inputs = [{"min": i.min, "max": i.max, "count": 11, "adaptive": True, "order": 3, "slope": 0.0}
              for i in plant.inputs]
    return Semantics(f=f, stage=stage, terminal=lambda X, r, p: (X[:, 1] - r[1]) ** 2, dt=0.005, n_p=20,
                     inputs=inputs, bounds=[(0.1, 2.0), (0.1, 2.0), (50.0, 140.0), (50.0, 140.0)],
                     weights=[None, None, 100.0, None])


# ---------------------------------------------------------------------------- run-time parameters

@pytest.mark.parametrize("candidate_set", ["product", "star"])
def test_runtime_parameters_reach_model_and_cost(tmp_path, candidate_set):
    grids = GRIDS2["even-linear+odd-adaptive"]
    path, sem = toy2(tmp_path, grids, candidate_set, 1, runtime=True)
    ref = Reference(path)
    assert ref.npar == 2 and list(ref.params) == [0.7, 1.0]
    X, R, UP = rows(N_ROWS, 18, TOY2_BOXES, TOY2_RANGES)
    rng = np.random.default_rng(19)
    P = np.column_stack([rng.uniform(0.2, 1.5, N_ROWS), rng.uniform(0.1, 5.0, N_ROWS)])
    got, mismatches = agree(sem, ref, X, R, UP, P)
    _report(mismatches, N_ROWS)
    assert not mismatches
    # the parameters matter: the defaults pick differently on many rows
    plain = ref.decide(X, R, UP)
    assert np.sum(plain["index"] != got["index"]) > N_ROWS // 10


def test_runtime_parameters_change_between_steps_and_a_refused_call_keeps_the_old(tmp_path):
    path, sem = toy2(tmp_path, GRIDS2["odd-adaptive+even-adaptive"], "star", 2, runtime=True)
    ref = Reference(path)
    rng = np.random.default_rng(20)
    x, up, p = np.array([0.3, -0.2]), np.array([0.5, 0.0]), [0.7, 1.0]
    # k outside [0.2, 1.5] either side, or a value not finite (g has no range)
    bad = [[2.0, 1.0], [0.1, 1.0], [math.nan, 1.0], [0.7, math.inf], [0.7, math.nan]]
    refused = 0
    for k in range(60):
        if k % 4 == 1:
            assert ref.set_params(bad[(k // 4) % len(bad)]) == BAD_INPUT
            refused += 1
        elif k % 4 == 3:
            p = [rng.uniform(0.2, 1.5), rng.uniform(0.1, 4.0)]
            assert ref.set_params(p) == OK
        assert list(ref.params) == p
        r = [rng.uniform(-1, 1), 0.0]
        want = sem.decide(x, r, up, p)
        u, st = ref.step(x, r)
        assert (ref.index, st) == (want["index"], want["status"]) and list(u) == want["u"]
        assert ref.cost == pytest.approx(want["cost"], rel=1e-10)
        # the plant steps under the same parameters
        nxt = ref.plant_step(x, u)
        assert nxt == pytest.approx(list(x + 0.1 * toy2_f(x[None, :], np.array([u]), p)[0]), rel=1e-12, abs=1e-14)
        x, up = np.array(nxt), np.array(u)
    assert refused == 15
    with pytest.raises(ValueError, match="expected 2"):
        ref.set_params([1.0])
    ref.reset()
    assert list(ref.params) == [0.7, 1.0]
    # a row of decide with refused parameters: BAD_INPUT and the safe input
    d = ref.decide(np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), np.array([[9.0, 1.0]]))
    assert d["status"][0] == BAD_INPUT and list(d["u"][0]) == [0.0, 0.1]


def test_heater_with_runtime_ambient(tmp_path):
    """heater_runtime.yaml: Ta at run time; a refused Ta (outside [0, 40]) keeps the old;
    decisions under Ta = 35 are those of examples/heater.yaml with Ta: 35 folded."""
    ref = Reference(HEATER_RT)
    assert [p.name for p in ref.plant.runtime] == ["Ta"] and ref.plant.runtime[0].range == (0.0, 40.0)
    for bad in (40.5, -1.0, math.nan):
        assert ref.set_params([bad]) == BAD_INPUT and list(ref.params) == [20.0]
    assert ref.set_params([35.0]) == OK
    folded = (ROOT / "examples" / "heater.yaml").read_text().replace("Ta: 20.0", "Ta: 35.0")
    fixed = Reference(write(tmp_path, "heater35", folded))
    rng = np.random.default_rng(21)
    X = rng.uniform(0, 100, (500, 1))
    R = rng.uniform(20, 90, (500, 1))
    UP = rng.uniform(0, 12, 500)
    a, b = ref.decide(X, R, UP), fixed.decide(X, R, UP)
    assert np.array_equal(a["index"], b["index"])
    assert np.allclose(a["cost"], b["cost"], rtol=1e-12)
    assert not np.array_equal(a["index"], Reference(HEATER_RT).decide(X, R, UP)["index"])


PARAMETER_ERRORS = [
    ("  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}", "  Ta: {runtime: true}", "needs value"),
    ("  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}", "  Ta: {value: 20.0, runtime: yes please}",
     "expected true or false"),
    ("  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}", "  Ta: {value: 20.0, runtime: true, range: [40, 0]}",
     "low 40.0 > high 0.0"),
    ("  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}", "  Ta: {value: 50.0, runtime: true, range: [0, 40]}",
     "outside its range"),
    ("  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}", "  Ta: {value: 20.0, range: [0, 40]}",
     "belongs to a run-time parameter"),
    ("  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}", "  Ta: {value: 20.0, runtime: true, step: 1}",
     "unknown key"),
    ("  tau: 30.0", "  tau: Ta + 10", "is a run-time parameter; an expression parameter may use only compile-time"),
    ("  parameters: [[0.0, [20.0]], [120.0, [35.0]], [420.0, [5.0]]]", "  parameters: [[0.0, [20.0]], [120.0, [45.0]]]",
     "outside its range"),
    ("  parameters: [[0.0, [20.0]], [120.0, [35.0]], [420.0, [5.0]]]", "  parameters: [[0.0, [20.0, 1.0]]]",
     "expected a list of 1 numbers"),
    ("  parameters: [[0.0, [20.0]], [120.0, [35.0]], [420.0, [5.0]]]", "  parameters: [[10.0, [20.0]], [5.0, [21.0]]]",
     "after the previous entry"),
]


@pytest.mark.parametrize("old,new,what", PARAMETER_ERRORS, ids=[w for _, _, w in PARAMETER_ERRORS])
def test_runtime_parameter_errors(tmp_path, old, new, what):
    text = HEATER_RT.read_text()
    assert old in text
    with pytest.raises(independent.PlantError, match=what):
        independent.read_plant(write(tmp_path, "bad_rt", text.replace(old, new)))


def test_a_schedule_needs_runtime_parameters(tmp_path):
    text = (ROOT / "examples" / "heater.yaml").read_text().replace(
        "  reference: [[0.0, [60.0]], [300.0, [85.0]]]",
        "  reference: [[0.0, [60.0]], [300.0, [85.0]]]\n  parameters: [[0.0, [20.0]]]")
    with pytest.raises(independent.PlantError, match="needs run-time parameters"):
        independent.read_plant(write(tmp_path, "bad_schedule", text))


def test_heater_schedule_in_closed_loop():
    """simulation.parameters reaches controller and plant at its times: the harness's
    loop equals one written out by hand; the reference and the Ipopt MPC (same
    schedule) agree closely; without the schedule the loop is another."""
    from harness.scenario import Controller, run_scenario
    ref = Reference(HEATER_RT)
    plant = Reference(HEATER_RT)
    spec = ref.spec
    # the generator reads the file now too: its schedule is the front end's
    assert spec.simulation.parameters == independent.read_plant(HEATER_RT).simulation.parameters
    loop = simulate.run(ref, spec, plant.plant_step, plant_params=plant.set_params)
    sim = spec.simulation
    x, ref2, plant2 = list(sim.x0), Reference(HEATER_RT), Reference(HEATER_RT)
    U, P = [], []
    for k in range(simulate.steps_of(spec)):
        t = k * spec.sample_time
        p = [35.0] if 120.0 <= t < 420.0 else ([5.0] if t >= 420.0 else [20.0])
        assert ref2.set_params(p) == OK and plant2.set_params(p) == OK
        u, _ = ref2.step(x, sim.reference_at(t))
        x = plant2.plant_step(x, u)
        U.append(u)
        P.append(p)
    assert np.array_equal(loop.u, U) and np.array_equal(loop.params, P) and loop.x[-1, 0] == x[0]
    with pytest.raises(ValueError, match="plant_params"):
        simulate.run(ref, spec, plant.plant_step)
    mpc = run_scenario(HEATER_RT, Controller("ipopt"), timed=False)
    e = simulate.nrmse(mpc.x[:, 0], loop.x[:, 0])
    print(f"\nheater_rt: NRMSE T, MPTSC reference vs Ipopt (same Ta schedule) {e:.3f} % ({replaced_note(mpc)})")
    assert e < 1.0
    fixed = (ROOT / "examples" / "heater.yaml")
    plain = simulate.run(Reference(fixed), Reference(fixed).spec, Reference(fixed).plant_step)
    assert simulate.nrmse(plain.x[:, 0], loop.x[:, 0]) > 5 * e


# ---------------------------------------------------------------------------- front end errors

FRONT_END_ERRORS = [
    ("candidates: {{{candidates}}}", "candidates: {{set: grid}}", "candidates.set: 'grid'; one of product, star"),
    ("candidates: {{{candidates}}}", "candidates: {{refine: -1}}", "candidates.refine: expected a whole number"),
    ("candidates: {{{candidates}}}", "candidates: {{refine: 1.5}}", "candidates.refine: expected a whole number"),
    ("candidates: {{{candidates}}}", "candidates: {{count: 2000, refine: 0}}", "at most 100000"),
    ("candidates: {{{candidates}}}", "candidates: {{sets: star}}", "unknown key"),
    ("a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}", "a: {{min: -1.0, max: 2.0, candidates: {{count: 1}}}}",
     "inputs.a.candidates.count: expected a whole number in \\[2"),
    ("a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}", "a: {{min: -1.0, max: 2.0, candidates: {{set: star}}}}",
     "inputs.a.candidates: unknown key"),
    ("a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}", "a: {{min: -1.0, max: 2.0, candidates: {{grid: cubic}}}}",
     "inputs.a.candidates.grid: 'cubic'"),
    ("a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}", "a: {{min: -1.0, max: 2.0, initial: 3.0}}",
     "inputs.a.initial: 3.0 is outside the box"),
    ("a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}", "a: {{min: 2.0, max: 2.0}}", "inputs.a: min >= max"),
    ("a: {{min: -1.0, max: 2.0, initial: 0.5{a}}}", "a: {{min: -1.0, max: 2.0, saf: 0}}", "inputs.a: unknown key"),
    ("sample_time: 0.1", "sample_time: 0.1\nhorizn: 1.0", "unknown key\\(s\\) \\['horizn'\\]"),
]


@pytest.mark.parametrize("old,new,what", FRONT_END_ERRORS, ids=[w for _, _, w in FRONT_END_ERRORS])
def test_the_front_end_refuses_malformed_inputs_and_sets(tmp_path, old, new, what):
    assert old in TOY2
    text = TOY2.replace(old, new).format(a="", b="", params="  k: 0.7\n", stage=TOY2_STAGE, candidates="count: 3")
    with pytest.raises(independent.PlantError, match=what):
        independent.read_plant(write(tmp_path, "bad", text))


def test_simulation_u0_is_a_vector_with_several_inputs(tmp_path):
    text = QUADTANK.read_text()
    ok = write(tmp_path, "qt_u0", text.replace("  duration: 1200.0", "  u0: [3.0, 2.5]\n  duration: 1200.0"))
    assert independent.read_plant(ok).simulation.u0 == (3.0, 2.5)
    bad = write(tmp_path, "qt_u0_bad", text.replace("  duration: 1200.0", "  u0: 3.0\n  duration: 1200.0"))
    with pytest.raises(independent.PlantError, match="simulation.u0: expected a list of 2"):
        independent.read_plant(bad)


# ---------------------------------------------------------------------------- the quadruple tank

def quadtank_semantics(candidate_set="product", count=11):
    A1, A2, A3, A4, a1, a2, a3, a4, g = 28.0, 32.0, 28.0, 32.0, 0.071, 0.057, 0.071, 0.057, 981.0
    k1, k2, g1, g2 = 3.33, 3.35, 0.70, 0.60

    def f(X, U, p):
        h1, h2, h3, h4 = X.T
        v1, v2 = U.T
        s = lambda h: np.sqrt(2 * g * h)  # noqa: E731
        return np.column_stack([-a1 / A1 * s(h1) + a3 / A1 * s(h3) + g1 * k1 / A1 * v1,
                                -a2 / A2 * s(h2) + a4 / A2 * s(h4) + g2 * k2 / A2 * v2,
                                -a3 / A3 * s(h3) + (1 - g2) * k2 / A3 * v2,
                                -a4 / A4 * s(h4) + (1 - g1) * k1 / A4 * v1])

    def stage(X, U, UP, r, p):
        return (X[:, 0] - r[0]) ** 2 + (X[:, 1] - r[1]) ** 2

    inputs = [{"min": 0.0, "max": 10.0, "count": count, "adaptive": True, "order": 3, "slope": 0.0}] * 2
    return Semantics(f=f, stage=stage, dt=1.0, n_p=30, inputs=inputs, bounds=[(0.0, 20.0)] * 4,
                     candidate_set=candidate_set)


def quadtank_rows(n, seed):
    """Levels where 30 s of any input keep every tank from running dry (Euler then stays
    real), some above the 20 cm rim so that no input is feasible."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(4.0, 20.0, n), rng.uniform(4.0, 20.0, n), rng.uniform(4.0, 19.0, n),
                         rng.uniform(4.0, 19.0, n)])
    over = rng.random(n) < 0.3
    X[over, rng.integers(0, 2)] = rng.uniform(20.2, 21.0, int(over.sum()))
    R = np.column_stack([rng.uniform(8.0, 18.0, n), rng.uniform(8.0, 18.0, n), np.full(n, 1.8), np.full(n, 1.4)])
    return X, R, rng.uniform(0.0, 10.0, (n, 2))


@pytest.mark.parametrize("candidate_set", ["product", "star"])
def test_quadtank_decides_as_the_numpy_semantics(candidate_set):
    ref = Reference(QUADTANK, overrides={"candidates.set": candidate_set})
    X, R, UP = quadtank_rows(300, 22)
    _, mismatches = agree(quadtank_semantics(candidate_set), ref, X, R, UP)
    _report(mismatches, 300)
    assert not mismatches


_mpcs = {}
# Where no input keeps the levels in their box, the quadruple tank's J (cm^2 s) trades
# some 4e5 per cm of violation: the exact penalty needs a rho above that, beyond the
# default 1e5 chosen for the two examples (harness.ipopt_mpc.DEFAULT_PENALTY); with it,
# Ipopt returns an input of more violation and less J than the grid's least-violation one.
QUADTANK_PENALTY = 1e7


def quadtank_mpc(mode="converged"):
    from harness.ipopt_mpc import IpoptMpc
    if mode not in _mpcs:
        _mpcs[mode] = IpoptMpc(QUADTANK, mode=mode, penalty=QUADTANK_PENALTY)
    return _mpcs[mode]


def test_quadtank_ipopt_is_never_worse_than_the_product_grid():
    """Two inputs: converged Ipopt (tol 1e-8, cold from u_prev) against the best of the
    201 x 201 product grid: feasible and at most 1e-6 relative above where the grid has a
    feasible input, at most 1e-6 relative above its least violation where none is."""
    ref = Reference(QUADTANK)
    mpc = quadtank_mpc()
    X, R, UP = quadtank_rows(80, 23)
    worse, counts = [], {"feasible": 0, "infeasible": 0}
    for k in range(len(X)):
        g = grid_optimum(ref, X[k], R[k])
        u, st, info = mpc.solve(X[k], R[k], UP[k])
        assert u.shape == (2,) and np.all((0.0 <= u) & (u <= 10.0))
        j, v, finite = ref.evaluate(X[k], R[k], u)
        assert finite and info.cost == pytest.approx(j, rel=1e-12)
        if g.feasible:
            counts["feasible"] += 1
            bad = v > 1e-6 or j > g.cost + 1e-6 * abs(g.cost) + 1e-15
            assert bad or st == OK
        else:
            counts["infeasible"] += 1
            bad = v > g.violation * (1 + 1e-6)
        if bad:
            worse.append(f"row {k}: x {X[k]}, u {u} ({info.app_status_name}) J {j} V {v}; grid {g}")
    print(f"\nquadtank Ipopt vs 201x201 grid: {counts}")
    assert not worse, "\n".join(worse)
    assert counts["feasible"] >= 20 and counts["infeasible"] >= 5, counts


def test_quadtank_sensitivities_are_central_differences():
    mpc = quadtank_mpc()
    ref = Reference(QUADTANK)
    X, R, UP = quadtank_rows(10, 24)
    h = 1e-6
    for x, r, u in zip(X, R, UP):
        u = np.clip(u, 0.01, 9.99)
        roll = mpc.rollout(x, r, u)
        assert roll["cost"] == pytest.approx(ref.evaluate(x, r, u)[0], rel=1e-12)
        assert np.allclose(roll["x"], ref.trajectory(x, r, u), rtol=1e-12, atol=1e-12)
        assert roll["s"].shape == (31, 4, 2) and roll["dcost"].shape == (2,)
        for j in range(2):
            e = np.zeros(2)
            e[j] = h
            plus, minus = mpc.rollout(x, r, u + e), mpc.rollout(x, r, u - e)
            assert np.allclose(roll["s"][:, :, j], (plus["x"] - minus["x"]) / (2 * h), rtol=1e-5, atol=1e-7)
            assert roll["dcost"][j] == pytest.approx((plus["cost"] - minus["cost"]) / (2 * h), rel=1e-5, abs=1e-7)


def test_quadtank_sqp_agrees_with_ipopt():
    from harness.sqp_mpc import SqpMpc
    ref = Reference(QUADTANK)
    sqp = SqpMpc(QUADTANK, mode="converged", penalty=QUADTANK_PENALTY)
    ipopt = quadtank_mpc()
    X, R, UP = quadtank_rows(30, 25)
    for x, r, up in zip(X, R, UP):
        j, v, _ = ref.evaluate(x, r, up)
        assert sqp.evaluate(x, r, up) == pytest.approx((j, v), rel=1e-12, abs=1e-12)
        ui, si, _ = ipopt.solve(x, r, up)
        us, ss, _ = sqp.solve(x, r, up)
        assert ss == si, (x, r, up, ui, us, sqp.last)
        ji, vi, _ = ref.evaluate(x, r, ui)
        js, vs, _ = ref.evaluate(x, r, us)
        if si == OK:
            assert js == pytest.approx(ji, rel=1e-5, abs=1e-9)
        else:
            assert vs == pytest.approx(vi, rel=1e-5, abs=1e-9)


@pytest.mark.parametrize("controller", ["product 7x7", "star 11+11"])
def test_quadtank_closed_loop_against_ipopt(controller):
    """The quadruple tank's scenario (steps in h1, then h2) with the reference's product
    set of 7 x 7 and star set of 11 + 11 against the converged Ipopt MPC (both inputs
    continuous)."""
    from harness.scenario import Controller, cached_run
    mpc = cached_run(QUADTANK, Controller("ipopt"))
    ctl = Controller("mptsc-ref", count=7) if controller == "product 7x7" else \
        Controller("mptsc-ref", candidate_set="star")
    run = cached_run(QUADTANK, ctl)
    assert run.u.shape == (1200, 2) and mpc.u.shape == (1200, 2)
    e1, e2 = simulate.nrmse(mpc.x[:, 0], run.x[:, 0]), simulate.nrmse(mpc.x[:, 1], run.x[:, 1])
    print(f"\nquadtank {controller} ({run.label}) vs Ipopt: NRMSE h1 {e1:.3f} %, h2 {e2:.3f} % "
          f"({replaced_note(mpc)}), statuses {run.status_counts()}")
    assert run.status_counts() == {OK: 1200} and mpc.status_counts() == {OK: 1200}
    assert simulate.max_violation(independent.read_plant(QUADTANK), run.x) == 0.0
    # the references are reached
    for t, r in ((590, (14.0, 12.7)), (1199, (14.0, 11.0))):
        assert abs(run.x[t, 0] - r[0]) < 0.2 and abs(run.x[t, 1] - r[1]) < 0.2, (t, run.x[t])
    # 7 adaptive points per input leave the steps near u_prev coarse (about 0.26 V): the
    # product of 49 tracks worse than the star of 21 with 11 points per input
    limit = {"product 7x7": 5.0, "star 11+11": 1.5}[controller]
    assert e1 < limit and e2 < limit


def test_quadtank_one_iteration_mpcs_track_the_converged_one():
    """One Ipopt iteration per sample with the m x m Hessian (and one SQP iteration)
    warm started along the closed loop stays within 0.05 % NRMSE of the converged MPC; a
    Hessian without its cross terms misses by 0.2 %."""
    from harness.scenario import Controller, cached_run
    mpc = cached_run(QUADTANK, Controller("ipopt"))
    for kind in ("ipopt-1it", "sqp-1it"):
        run = cached_run(QUADTANK, Controller(kind))
        e1, e2 = simulate.nrmse(mpc.x[:, 0], run.x[:, 0]), simulate.nrmse(mpc.x[:, 1], run.x[:, 1])
        print(f"\nquadtank {kind} vs converged Ipopt: NRMSE h1 {e1:.4f} %, h2 {e2:.4f} % ({replaced_note(mpc)})")
        assert run.status_counts() == {OK: 1200}
        assert e1 < 0.05 and e2 < 0.05


NEW_PLANTS = [QUADTANK, CSTR_MPC, HEATER_RT, PLANTS / "tclab_hedengren_two_heaters.yaml", PLANTS / "cstr_dompc.yaml"]


@pytest.mark.parametrize("path", NEW_PLANTS, ids=[p.stem for p in NEW_PLANTS])
def test_the_new_models_and_their_users_compile_warning_free(tmp_path, path):
    """The printed headers of plants with several inputs, a move cost, a soft state and a
    run-time parameter, with the reference's and the Ipopt MPC's C ABIs."""
    import subprocess
    from harness.build import eigen_cflags, pkg_config
    from harness.reference import MODEL_DEFINES, REFERENCE_DIR
    for name, text in independent.model_files(independent.read_plant(path)).items():
        (tmp_path / name).write_text(text)
    ipopt = [f"-isystem{f[2:]}" if f.startswith("-I") else f for f in pkg_config("--cflags", "ipopt")]
    for source, extra in (("reference_capi.cpp", []), ("ipopt_capi.cpp", ipopt)):
        cmd = ["g++", "-std=c++17", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Wshadow", "-Werror", "-fsyntax-only",
               "-I", str(tmp_path), "-I", str(REFERENCE_DIR), *eigen_cflags(), *MODEL_DEFINES, *extra,
               str(REFERENCE_DIR / source)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-3000:]


def test_two_input_plants_read_by_the_front_end():
    """The published two-input plants: their grids, sets and penalties as the files say."""
    qt = independent.read_plant(QUADTANK)
    assert (qt.nu, qt.ncand, qt.candidate_set, qt.refine) == (2, 121, "product", 0)
    assert [i.name for i in qt.inputs] == ["v1", "v2"] and [i.initial for i in qt.inputs] == [3.0, 3.0]
    star = independent.read_plant(QUADTANK, {"candidates.set": "star", "candidates.refine": 2})
    assert (star.ncand, star.ncand_total) == (21, 29)
    cstr = independent.read_plant(CSTR_MPC)
    assert cstr.ups == tuple(sp_symbols("up0 up1")) and cstr.stage.free_symbols >= set(cstr.ups)
    assert [g for g in cstr.penalty_groups()] == [(100.0, (2,))]
    heater = independent.read_plant(HEATER_RT)
    assert heater.simulation.parameters_at(0.0) == (20.0,) and heater.simulation.parameters_at(130.0) == (35.0,)
    assert heater.simulation.parameters_at(600.0) == (5.0,) and heater.f[0].free_symbols == {heater.x[0], heater.u,
                                                                                            heater.ps[0]}


def sp_symbols(names):
    import sympy as sp
    return sp.symbols(names, real=True)


def test_mpcs_score_as_the_reference_with_move_cost_soft_state_and_runtime_parameters():
    """The SQP's expression graph and the Ipopt MPC's rollout give the reference's J and
    V: the CSTR (move cost with the row's u_prev, soft T_R beside hard bounds) and the
    heater with Ta changed at run time (a refused Ta changes nothing)."""
    from harness.ipopt_mpc import IpoptMpc
    from harness.sqp_mpc import SqpMpc
    rng = np.random.default_rng(26)
    ref, sqp, mpc = Reference(CSTR_MPC), SqpMpc(CSTR_MPC), IpoptMpc(CSTR_MPC)
    soft = 0
    for _ in range(40):
        x = [rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.2), rng.uniform(125.0, 146.0), rng.uniform(120.0, 139.0)]
        r = [0.8, rng.uniform(0.4, 1.0), 134.14, 130.0]
        u = [rng.uniform(5.0, 100.0), rng.uniform(-8500.0, 0.0)]
        up = [rng.uniform(5.0, 100.0), rng.uniform(-8500.0, 0.0)]
        j, v, _ = ref.evaluate(x, r, u, up)
        assert sqp.evaluate(x, r, u, up) == pytest.approx((j, v), rel=1e-12, abs=1e-12)
        roll = mpc.rollout(x, r, u, up)
        excess = _soft_excess(ref, x, r, u)
        soft += excess > 0
        assert roll["cost"] + 100.0 * excess == pytest.approx(j, rel=1e-12)
        assert roll["violation"] == pytest.approx(v, rel=1e-12, abs=1e-15)
    assert soft > 5
    ref, sqp, mpc = Reference(HEATER_RT), SqpMpc(HEATER_RT, mode="converged"), IpoptMpc(HEATER_RT)
    for ta in (35.0, 2.5):
        for who in (ref, sqp, mpc):
            assert who.set_params([ta]) == OK and who.set_params([41.0]) == BAD_INPUT
            assert list(who.params) == [ta]
        for _ in range(20):
            x, r, u = [rng.uniform(0, 100)], [rng.uniform(20, 90)], rng.uniform(0, 12)
            j, v, _ = ref.evaluate(x, r, u)
            assert sqp.evaluate(x, r, u) == pytest.approx((j, v), rel=1e-12, abs=1e-12)
            assert mpc.rollout(x, r, u)["cost"] + 100.0 * v == pytest.approx(j, rel=1e-12)
            (ui, si, _), (us, ss, _) = mpc.solve(x, r, u), sqp.solve(x, r, u)
            assert si == ss == OK
            assert ref.evaluate(x, r, us)[0] == pytest.approx(ref.evaluate(x, r, ui)[0], rel=1e-5)
