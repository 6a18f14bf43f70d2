"""Spec -> Model: the symbolic work, done once at generation time with SymPy.

* parameters are folded in exact rational arithmetic (0.01 stays 1/100 until printing);
* the explicit-Euler update x + dt*f(x, u) is formed with dt folded into the constants
  and restructured into the form with the fewest operations;
* terms that depend only on the input are hoisted out of the horizon loop (computed once
  per candidate), terms that depend only on the reference out of the candidate loop;
* common subexpressions are eliminated within each block.

The stage cost is accumulated unscaled over the horizon and multiplied by dt once per
candidate: J = dt * sum_l stage(x_l, u, r) + terminal(x_np, r) (docs/design.md, Cost).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Set, Tuple

import sympy as sp

from . import symbols
from .discretise import discretise
from .disturbance import disturbed
from .spec import Spec

Assignment = Tuple[sp.Symbol, sp.Expr]


@dataclass(frozen=True)
class Block:
    """Straight-line code: temporaries in order, then the outputs that use them."""

    assignments: Tuple[Assignment, ...]
    outputs: Tuple[sp.Expr, ...]

    def op_count(self) -> int:
        return sum(op_cost(e) for _, e in self.assignments) + sum(op_cost(e) for e in self.outputs)


@dataclass(frozen=True)
class Model:
    spec: Spec
    x: Tuple[sp.Symbol, ...]          # state symbols (current state inside a horizon step)
    us: Tuple[sp.Symbol, ...]         # the input symbols, in plant-file order
    r: Tuple[sp.Symbol, ...]          # reference symbols
    f: Tuple[sp.Expr, ...]            # continuous right-hand side, parameters folded
    dt: sp.Rational
    update: Tuple[sp.Expr, ...]       # discrete update x_{l+1}, before hoisting
    stage: sp.Expr                    # stage cost (not scaled by dt)
    terminal: Optional[sp.Expr]
    ref_hoists: Tuple[Assignment, ...]    # once per step: reference only
    cand_hoists: Tuple[Assignment, ...]   # once per candidate: input (and reference)
    update_block: Block                   # outputs: next state, in state order
    naive_block: Block                    # the update as written, x + dt*f (for the report)
    stage_block: Block                    # output: stage(x) for the current state
    terminal_block: Optional[Block]
    scale: Tuple[sp.Expr, ...] = ()       # x_i = scale_i * (the symbol x_i in the blocks); () = all 1
    # once per set_params: what depends on the run-time parameters alone (symbols kp<k>)
    param_hoists: Tuple[Assignment, ...] = ()

    def state_scale(self, k: int) -> sp.Expr:
        return self.scale[k] if self.scale else sp.Integer(1)

    @property
    def nx(self) -> int:
        return len(self.x)

    def jacobians(self):
        """df/dx (nx x nx), df/du (nx), dstage/dx, dstage/du, dterminal/dx: exact, for
        the C++ reference model and the Ipopt MPC's forward sensitivities."""
        fx = [[sp.diff(fi, xj) for xj in self.x] for fi in self.f]
        fu = [[sp.diff(fi, uj) for uj in self.us] for fi in self.f]
        lx = [sp.diff(self.stage, xj) for xj in self.x]
        lu = [sp.diff(self.stage, uj) for uj in self.us]
        tx = None if self.terminal is None else [sp.diff(self.terminal, xj) for xj in self.x]
        return fx, fu, lx, lu, tx


# ---------------------------------------------------------------------------- op costs

FUNCTION_COST = 12


def op_cost(e: sp.Expr) -> int:
    """Rough floating-point operation count of `e` as the printer will emit it."""
    if e.is_Atom:
        return 0
    if e.is_Add:
        return len(e.args) - 1 + sum(op_cost(a) for a in e.args)
    if e.is_Mul:
        args = [a for a in e.args if a not in (sp.S.NegativeOne, sp.S.One)]
        return max(len(args) - 1, 0) + sum(op_cost(a) for a in args) + (1 if len(args) < len(e.args) and len(args) == 1 else 0)
    if e.is_Pow:
        b, x = e.args
        if x.is_Integer:
            n = abs(int(x))
            return op_cost(b) + max(n - 1, 0) + (1 if x < 0 else 0)
        return op_cost(b) + op_cost(x) + FUNCTION_COST
    return FUNCTION_COST + sum(op_cost(a) for a in e.args)


def fusable(t: sp.Expr) -> bool:
    """A term of a sum that prints as a fused multiply-add: a product of at least two
    factors (a literal coefficient counts) or an integer power, and not a division. The
    cost models here and the printer (cprint) share this one definition."""
    if t.is_Pow:
        return t.exp.is_Integer and int(t.exp) >= 2
    if not t.is_Mul:
        return False
    coeff, rest = t.as_coeff_Mul()
    factors = sp.Mul.make_args(rest)
    if any(f.is_Pow and f.exp.is_Integer and f.exp.is_negative for f in factors):
        return False
    if coeff == -1 and len(factors) == 1:       # -x**n: fma(-x**(n-1), x, ...)
        f = factors[0]
        return f.is_Pow and f.exp.is_Integer and int(f.exp) >= 2
    return coeff not in (1, -1) or len(factors) >= 2


def _factor_count(t: sp.Expr) -> int:
    if t.is_Pow:
        return int(t.exp)
    coeff, rest = t.as_coeff_Mul()
    n = sum(int(f.exp) if (f.is_Pow and f.exp.is_Integer and f.exp > 0) else 1 for f in sp.Mul.make_args(rest))
    return n + (0 if coeff in (1, -1) else 1)


def fma_cost(e: sp.Expr) -> int:
    """Instructions of `e` as printed with fused multiply-adds on an FPU whose FMA
    overwrites its addend (ARMv7-M VFMA, x86 FMA3): a sum costs one instruction per
    extra term, the factors of each product but the last one multiplication each, plus
    one copy when the chain must start from a value that stays live (a lone atom)."""
    if e.is_Atom:
        return 0
    if e.is_Add:
        products = [t for t in e.args if fusable(t)]
        others = [t for t in e.args if not fusable(t)]
        ops = len(e.args) - 1 + sum(fma_cost(o) for o in others)
        for t in products:
            ops += _factor_count(t) - 2 + sum(fma_cost(f) for f in sp.Mul.make_args(t.as_coeff_Mul()[1])
                                             if not f.is_Atom and not f.is_Pow)
        if not others:
            ops += 1
        elif len(others) == 1 and others[0].is_Atom and products:
            ops += 1
        return ops
    if e.is_Mul:
        return max(_factor_count(e) - 1, 0) + sum(fma_cost(f) for f in sp.Mul.make_args(e.as_coeff_Mul()[1])
                                                   if not f.is_Atom and not f.is_Pow)
    if e.is_Pow:
        if e.exp.is_Integer:
            return abs(int(e.exp)) - 1 + (1 if e.exp < 0 else 0) + fma_cost(e.base)
        return FUNCTION_COST + fma_cost(e.base)
    return FUNCTION_COST + sum(fma_cost(a) for a in e.args)


FUNCTION_LATENCY = 8


def split_product(t: sp.Expr):
    """t = a * b as the printer fuses it (cprint._split): a literal coefficient times the
    rest, or all factors but the last times the last; a power base^(n-1) times base."""
    if t.is_Pow:
        return sp.Pow(t.base, int(t.exp) - 1, evaluate=False), t.base
    coeff, rest = t.as_coeff_Mul()
    factors = list(sp.Mul.make_args(rest))
    if coeff not in (1, -1):
        return coeff, sp.Mul(*factors, evaluate=False) if len(factors) > 1 else factors[0]
    if len(factors) == 1 and factors[0].is_Pow:  # -x**n
        p = factors[0]
        return sp.Mul(coeff, sp.Pow(p.base, int(p.exp) - 1, evaluate=False), evaluate=False), p.base
    head = sp.Mul(coeff, *factors[:-1], evaluate=False) if len(factors) > 2 or coeff == -1 else factors[0]
    return head, factors[-1]


def latency(e: sp.Expr, known: Dict[sp.Symbol, int] = None) -> int:
    """Length of the longest chain of dependent operations in `e` as printed (sums as
    a chain of fused multiply-adds, the slowest product last; products left to right);
    `known` gives the depth of temporaries. Inputs are ready at depth 0."""
    known = known or {}
    if e.is_Symbol:
        return known.get(e, 0)
    if e.is_Atom:
        return 0
    if e.is_Add:
        ready = []
        for t in e.args:
            if fusable(t):
                a, b = split_product(t)
                ready.append(max(latency(a, known), latency(b, known)))
        others = [t for t in e.args if not fusable(t)]
        ready.sort()
        if others:
            depth = max(latency(o, known) for o in others) + (len(others) - 1)
        else:
            depth = ready.pop(0) + 1        # the chain starts with a plain product
        for r in ready:
            depth = max(depth, r) + 1
        return depth
    if e.is_Mul:
        factors = [f for f in sp.Mul.make_args(e) if not f.is_Number]
        if not factors:
            return 0
        depth = latency(factors[0], known)
        for f in factors[1:]:
            depth = max(depth, latency(f, known)) + 1
        coeff = e.as_coeff_Mul()[0]
        return depth + (1 if coeff not in (1, -1) else 0)
    if e.is_Pow:
        if e.exp.is_Integer:
            return latency(e.base, known) + abs(int(e.exp)) - 1 + (1 if e.exp < 0 else 0)
        return latency(e.base, known) + FUNCTION_LATENCY
    return max((latency(a, known) for a in e.args), default=0) + FUNCTION_LATENCY


def chain_length(block: "Block") -> int:
    """Deepest dependency chain of one horizon step: from the states to a next state."""
    known: Dict[sp.Symbol, int] = {}
    for sym, e in block.assignments:
        known[sym] = latency(e, known)
    return max((latency(e, known) for e in block.outputs), default=0)


@dataclass(frozen=True)
class Form:
    """An update expression and the scaled variables it shares, defined before it."""

    expr: sp.Expr
    shared: Tuple[Assignment, ...] = ()

    def cost(self, states: Sequence[sp.Symbol], objective: str = "instructions") -> Tuple[int, ...]:
        """Sort key of the form inside the horizon loop (what will be hoisted out of it
        counts as a ready value): instructions with fused multiply-adds, then operations;
        for objective "latency" the dependency chain first."""
        hoister = _Hoister(varying=set(states) | {m for m, _ in self.shared})
        parts = [hoister.apply(rhs) for _, rhs in self.shared] + [hoister.apply(self.expr)]
        repl, outs = sp.cse(parts, order="canonical")
        exprs = [r for _, r in repl] + list(outs)
        key = (sum(fma_cost(x) for x in exprs), sum(op_cost(x) for x in exprs))
        if objective == "latency":
            known: Dict[sp.Symbol, int] = {}
            for sym, rhs in list(zip([m for m, _ in self.shared], parts[:len(self.shared)])) + list(repl):
                known[sym] = latency(rhs, known)
            key = (latency(outs[-1], known),) + key
        return key


def _share_scaled(e: sp.Expr, states: Sequence[sp.Symbol], name: sp.Symbol) -> Optional[Form]:
    """c*x*R1 + c*x*R2 + ... -> m*R1 + m*R2 with m = c*x computed once: the scaled state
    serves as a term and as a factor (e.g. -0.01*x1 and -0.01*x1**2*x2 in Van der Pol)."""
    counts: Dict[Tuple[sp.Expr, sp.Symbol], int] = {}
    for t in sp.Add.make_args(e):
        c, rest = t.as_coeff_Mul()
        if c in (1, -1):
            continue
        for f in sp.Mul.make_args(rest):
            base = f.base if f.is_Pow and f.exp.is_Integer and f.exp > 0 else f
            if base in states:
                counts[(c, base)] = counts.get((c, base), 0) + 1
    if not counts:
        return None
    (c, x), n = max(counts.items(), key=lambda kv: (kv[1], -list(states).index(kv[0][1])))
    if n < 2:
        return None
    m = name
    terms = []
    for t in sp.Add.make_args(e):
        tc, rest = t.as_coeff_Mul()
        factors = list(sp.Mul.make_args(rest))
        powers = [f for f in factors if (f.base if f.is_Pow else f) == x]
        if tc == c and powers:
            f = powers[0]
            k = int(f.exp) if f.is_Pow else 1
            others = [g for g in factors if g is not f]
            terms.append(sp.Mul(m, x ** (k - 1), *others))
        else:
            terms.append(t)
    return Form(sp.Add(*terms), ((m, c * x),))


# ---------------------------------------------------------------------------- building

def build_model(spec: Spec, objective: str = "instructions") -> Model:
    """objective: what the update forms minimise -- "instructions" (one candidate at a
    time, MCUs) or "latency" (lock-step layout on hosts)."""
    x = spec.state_symbols()
    us = spec.input_symbols()
    r = spec.reference_symbols()
    params = spec.parameter_values()
    dt = sp.Rational(repr(spec.sample_time))

    # with a disturbance model, f holds the estimates d[k]: fixed over a step, like a reference
    f = disturbed(tuple(sp.sympify(e).subs(params) for e in spec.dynamics), spec.disturbance, us)
    if spec.integrator == "euler":
        scale = _state_scales(spec, x, f, dt) if objective == "latency" else ()
        forms = _update_forms(x, f, dt, scale, objective)
        naive = Block((), tuple(sp.Add(xi, sp.Mul(dt, e, evaluate=False), evaluate=False)
                                for xi, e in zip(x, disturbed(tuple(sp.sympify(e).subs(params) for e in spec.dynamics),
                                                              spec.disturbance, us))))
    else:
        # the stages as temporaries: the update forms, which would expand the nested f,
        # and the state scaling are Euler's
        scale = ()
        d = discretise(spec.integrator, x, f, dt)
        forms = [Form(e, d.stages if k == 0 else ()) for k, e in enumerate(d.outputs)]
        naive = Block(d.stages, d.outputs)
    scaled = _scaling(x, scale)
    update = tuple(fm.expr for fm in forms)
    shared = [a for fm in forms for a in fm.shared]

    stage = scaled(_stage_cost(spec, x, r, params))
    terminal = None if spec.cost.terminal is None else scaled(sp.sympify(spec.cost.terminal).subs(params))

    # Hoisting: state symbols vary inside the horizon loop, the input inside the
    # candidate loop; the reference is fixed for the whole step.
    hoister = _Hoister(varying=set(x) | {m for m, _ in shared})
    shared = [(m, hoister.apply(rhs)) for m, rhs in shared]     # a stage's input-only terms, per candidate
    upd_h = [hoister.apply(e) for e in update]
    stage_h = hoister.apply(stage)
    term_h = None if terminal is None else hoister.apply(terminal)
    cand_hoists, ref_hoists = hoister.split(us=set(us))
    ref_hoists, param_hoists = _param_split(ref_hoists, set(spec.runtime_symbols()))

    update_block = _cse_block(upd_h, "t", shared)
    stage_block = _cse_block([stage_h], "c")
    terminal_block = None if term_h is None else _cse_block([term_h], "e")
    # the update as a user writes it (x + dt * f(x, u), unevaluated), for the report
    return Model(spec, x, us, r, f, dt, update, stage, terminal, tuple(ref_hoists), tuple(cand_hoists),
                 update_block, naive, stage_block, terminal_block, scale, tuple(param_hoists))


def _param_split(ref_hoists, params: Set[sp.Symbol]):
    """(per-step hoists, per-set_params hoists): a step hoist of the run-time parameters
    alone moves to set_params whole; one that also reads the reference or u_prev gets its
    parameter-only parts hoisted there (docs/design.md, Run-time parameters)."""
    if not params:
        return list(ref_hoists), []
    step, once = [], []
    inner = _Hoister(varying=set(), prefix="kp")
    for sym, e in ref_hoists:
        if e.free_symbols <= params:
            once.append((sym, e))
        else:
            inner.varying = e.free_symbols - params
            step.append((sym, inner.apply(e)))
    once += [(inner.table[e], e) for e in inner.order]
    return step, once


def _numeric(e: sp.Expr) -> sp.Expr:
    """Irrational constants (a scale such as 5*sqrt(2)) as 30-digit floats; exact
    rationals stay exact, so a coefficient that scaling made exactly 1 stays 1."""
    return e.replace(lambda a: a.is_number and not a.is_Rational and not a.is_Float and a.is_real,
                     lambda a: a.evalf(30))


def _scaling(x: Sequence[sp.Symbol], scale: Sequence[sp.Expr]):
    """e(x) -> e(scale * x): an expression of the plant's states in terms of the scaled
    ones (the identity without scaling)."""
    sub = {xi: d * xi for xi, d in zip(x, scale) if d != 1}
    if not sub:
        return lambda e: e
    states = set(x)

    def pull(p: sp.Expr) -> sp.Expr:
        # (d*z - r)**n -> d**n * (z - r/d)**n: the error of a scaled state is then a
        # subtraction (of a hoisted r/d), not a fused multiply-add that needs a copy of z
        a, moving = p.base, p.base.free_symbols & states
        if len(moving) == 1:
            (xi,) = moving
            d = a.coeff(xi)
            if xi in sub and d == sub[xi] / xi:
                return d ** p.exp * sp.expand(a / d) ** p.exp
        return p

    def is_power_of_sum(a: sp.Expr) -> bool:
        return a.is_Pow and a.base.is_Add and a.exp.is_Integer and a.exp > 0

    return lambda e: _numeric(e.xreplace(sub).replace(is_power_of_sum, pull))


def _update_forms(x, f, dt, scale, objective) -> List["Form"]:
    """The best form of each state's update z_i' = (x_i + dt f_i(x)) / scale_i at x = scale z."""
    sub = {xi: d * xi for xi, d in zip(x, scale) if d != 1}
    out = []
    for k, (xi, fi) in enumerate(zip(x, f)):
        e = xi + dt * fi
        if sub:
            # expanded before the irrational constants become floats, so that d z / d
            # cancels exactly
            e = _numeric(sp.expand((e / scale[k]).xreplace(sub), power_exp=False, power_base=False, log=False))
        out.append(_best_update_form(e, x, symbols.temporary("m", k), objective))
    return out


def _step_cost(x, forms: Sequence["Form"], objective: str) -> Tuple[int, ...]:
    keys = [fm.cost(x, objective) for fm in forms]
    return (max(k[0] for k in keys),) + tuple(sum(k[i] for k in keys) for i in range(1, len(keys[0])))


def _state_scales(spec: Spec, x, f, dt) -> Tuple[sp.Expr, ...]:
    """Scales for the lock-step layout's states (x_i = d_i z_i) that shorten the update's
    dependency chain: a term c x_i^p R (p >= 2) becomes (c d_i^p) z_i^p R, and with
    d_i = |c|^(-1/p) its coefficient is +-1, one multiplication less on the chain (Van der
    Pol: -0.01 x1^2 x2 -> -z1^2 x2 with x1 = 10 z1, so 1.01 - z1^2 is one fused
    multiply-add). Constrained states keep scale 1 (their violation is in their own
    units). Each state in turn takes the candidate scale that improves (chain,
    instructions, operations) most; () when none does."""
    n = len(x)
    expanded = [sp.expand(xi + dt * fi, power_exp=False, power_base=False, log=False) for xi, fi in zip(x, f)]
    options: List[List[sp.Expr]] = []
    for i, xi in enumerate(x):
        found: List[sp.Expr] = []
        if not spec.states[i].constrained:
            for e in expanded:
                for t in sp.Add.make_args(e):
                    c, rest = t.as_coeff_Mul()
                    p = sp.degree(rest, xi) if rest.is_polynomial(xi) else 0
                    if p >= 2 and c.is_Rational and c not in (1, -1):
                        d = sp.Pow(1 / abs(c), sp.Rational(1, int(p)))
                        if d not in found:
                            found.append(d)
        options.append(found)
    if not any(options):
        return ()
    scale = [sp.Integer(1)] * n
    best = _step_cost(x, _update_forms(x, f, dt, (), "latency"), "latency")
    for i in range(n):
        for d in options[i]:
            trial = list(scale)
            trial[i] = d
            cost = _step_cost(x, _update_forms(x, f, dt, tuple(trial), "latency"), "latency")
            if cost < best:
                best, scale = cost, trial
    return tuple(scale) if any(d != 1 for d in scale) else ()


def _stage_cost(spec: Spec, x, r, params) -> sp.Expr:
    if spec.cost.Q is not None:
        q = [[sp.Rational(repr(v)) for v in row] for row in spec.cost.Q]
        e = [xi - ri for xi, ri in zip(x, r)]
        n = len(x)
        terms = []
        for i in range(n):
            if q[i][i] != 0:
                terms.append(q[i][i] * e[i] ** 2)
            for j in range(i + 1, n):
                if q[i][j] != 0:
                    terms.append(2 * q[i][j] * e[i] * e[j])
        return sp.Add(*terms)
    return sp.sympify(spec.cost.stage).subs(params)


def _best_update_form(e: sp.Expr, states: Sequence[sp.Symbol], name: sp.Symbol, objective: str) -> Form:
    """Among equivalent forms of the update, the one with the fewest instructions with
    fused multiply-adds, then the fewest operations -- or, for objective "latency" (the
    lock-step layout, where independent candidates fill the pipeline and the serial chain
    of the horizon is the limit), the shortest dependency chain first. Ties: the least
    rewritten form."""
    expanded = sp.expand(e, power_exp=False, power_base=False, log=False, deep=True)
    forms = [Form(e), Form(expanded)]
    for s in states:
        forms.append(Form(sp.collect(expanded, s)))
    forms.append(Form(sp.collect(expanded, list(states))))
    shared = _share_scaled(expanded, states, name)
    if shared is not None:
        forms.append(shared)
    best = min(range(len(forms)), key=lambda k: (*forms[k].cost(states, objective), k))
    return forms[best]


class _Hoister:
    """Replaces maximal non-trivial subexpressions free of the varying symbols by
    symbols h<k>, remembering each once."""

    def __init__(self, varying: Set[sp.Symbol], prefix: str = "h"):
        self.varying = varying
        self.prefix = prefix
        self.table: Dict[sp.Expr, sp.Symbol] = {}
        self.order: List[sp.Expr] = []

    @staticmethod
    def _trivial(e: sp.Expr) -> bool:
        if e.is_Atom:
            return True
        # a negated symbol prints as a subtraction: hoisting it saves nothing
        return e.is_Mul and len(e.args) == 2 and e.args[0] == sp.S.NegativeOne and e.args[1].is_Symbol

    def _symbol(self, e: sp.Expr) -> sp.Expr:
        if self._trivial(e):
            return e
        if e not in self.table:
            self.table[e] = symbols.temporary(self.prefix, len(self.order))
            self.order.append(e)
        return self.table[e]

    def apply(self, e: sp.Expr) -> sp.Expr:
        if not (e.free_symbols & self.varying):
            return self._symbol(e)
        if e.is_Add or e.is_Mul:
            fixed = [a for a in e.args if not (a.free_symbols & self.varying)]
            moving = [self.apply(a) for a in e.args if a.free_symbols & self.varying]
            if fixed:
                return e.func(self._symbol(e.func(*fixed)), *moving)
            return e.func(*moving)
        if not e.args:
            return e
        return e.func(*[self.apply(a) for a in e.args])

    def split(self, us: Set[sp.Symbol]):
        """(per-candidate hoists, per-step hoists). Per-candidate ones (that read an
        input) with parts that do not get those parts hoisted once more, to the step level
        (references, previous inputs)."""
        ref_level = _Hoister(varying=set(us))
        ref_level.order, ref_level.table = [], {}
        cand: List[Tuple[sp.Symbol, sp.Expr]] = []
        ref: List[Tuple[sp.Symbol, sp.Expr]] = []
        for e in self.order:
            sym = self.table[e]
            if e.free_symbols & set(us):
                cand.append((sym, ref_level.apply(e)))
            else:
                ref.append((sym, e))
        for k, e in enumerate(ref_level.order):
            ref.append((symbols.temporary("g", k), e))
        # ref_level named its symbols h<k> too: rename them to g<k> in candidate hoists
        rename = {ref_level.table[e]: symbols.temporary("g", k) for k, e in enumerate(ref_level.order)}
        cand = [(s, e.xreplace(rename)) for s, e in cand]
        return cand, ref


@dataclass(frozen=True)
class FirstStep:
    """The first prediction step, specialised: every candidate starts from the same
    measured state, so whatever in it does not depend on the input is computed once per
    control step (hoists, in terms of x0) instead of once per candidate."""

    x0: Tuple[sp.Symbol, ...]          # the measured state
    hoists: Tuple[Assignment, ...]     # per control step
    block: Block                       # per candidate: next states, then the given monomials

    def restricted(self, live: Sequence[int]) -> "FirstStep":
        """Without what only the next values of states outside `live` read (a horizon of one
        sample needs no next state that neither a cost term nor a constraint reads)."""
        nx = len(self.x0)
        needed = set()
        for k, e in enumerate(self.block.outputs):
            if k >= nx or k in live:
                needed |= e.free_symbols
        kept = []
        for sym, rhs in reversed(self.block.assignments):
            if sym in needed:
                kept.append((sym, rhs))
                needed |= rhs.free_symbols
        hoists = []
        for sym, rhs in reversed(self.hoists):
            if sym in needed:
                hoists.append((sym, rhs))
                needed |= rhs.free_symbols
        return FirstStep(self.x0, tuple(reversed(hoists)), Block(tuple(reversed(kept)), self.block.outputs))


def inline(e: sp.Expr, assignments: Sequence[Assignment]) -> sp.Expr:
    """e with the block temporaries it uses replaced by their definitions."""
    for sym, rhs in reversed(list(assignments)):
        e = e.xreplace({sym: rhs})
    return e


def first_step(model: "Model", monomials: Sequence[sp.Expr], stage_temps: Sequence[Assignment]) -> FirstStep:
    x0 = tuple(sp.Dummy(f"x0_{k}") for k in range(len(model.spec.states)))
    # the measurement is in the plant's units; the blocks may work on scaled states
    at_x0 = {xk: _numeric(x0k / model.state_scale(k)) for k, (xk, x0k) in enumerate(zip(model.x, x0))}
    nxt = [inline(e, model.update_block.assignments).xreplace(at_x0) for e in model.update_block.outputs]
    at_x1 = dict(zip(model.x, nxt))
    mons = [inline(m, stage_temps).xreplace(at_x1) for m in monomials]
    hoister = _Hoister(varying=set(model.us) | {sym for sym, _ in model.cand_hoists}, prefix="f")
    exprs = [hoister.apply(e) for e in nxt + mons]
    once = _cse_block(hoister.order, "fq")
    hoists = list(once.assignments)
    alias = {}
    for e, out in zip(hoister.order, once.outputs):
        if out.is_Symbol:          # the hoist is a shared temporary already: no second name
            alias[hoister.table[e]] = out
        else:
            hoists.append((hoister.table[e], out))
    exprs = [e.xreplace(alias) for e in exprs]
    return FirstStep(x0, tuple(hoists), _cse_block(exprs, "p"))


def _cse_block(exprs: Sequence[sp.Expr], prefix: str, shared: Sequence[Assignment] = ()) -> Block:
    syms = symbols.temporaries(prefix)
    n = len(shared)
    assignments, outputs = sp.cse([rhs for _, rhs in shared] + list(exprs), symbols=syms, order="canonical")
    assignments = list(assignments) + [(m, rhs) for (m, _), rhs in zip(shared, outputs[:n])]
    outputs = outputs[n:]
    # Integer powers of a compound base print as repeated products; give the base a
    # name so it is computed once (c*c, never (a - b)*(a - b)).
    lifted: Dict[sp.Expr, sp.Symbol] = {}
    extra: List[Assignment] = []

    def rule(p):
        if p.exp.is_Integer and abs(int(p.exp)) >= 2 and not p.base.is_Symbol:
            if p.base not in lifted:
                lifted[p.base] = next(syms)
                extra.append((lifted[p.base], p.base))
            return sp.Pow(lifted[p.base], p.exp, evaluate=False)
        return p

    def lift(e):
        return e.replace(lambda p: p.is_Pow, rule)

    body = [(s, lift(e)) for s, e in assignments]
    outs = tuple(lift(e) for e in outputs)
    return Block(tuple(_topological(body + extra)), outs)


def _topological(assignments: List[Assignment]) -> List[Assignment]:
    """Order temporaries so each is defined before it is used (stable otherwise)."""
    defined: Set[sp.Symbol] = set()
    names = {s for s, _ in assignments}
    pending = list(assignments)
    out: List[Assignment] = []
    while pending:
        for k, (s, e) in enumerate(pending):
            if (e.free_symbols & names) <= defined:
                out.append((s, e))
                defined.add(s)
                del pending[k]
                break
        else:  # pragma: no cover - cse never produces cycles
            raise RuntimeError("cyclic temporaries")
    return out
