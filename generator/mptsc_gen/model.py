"""Spec -> Model: the symbolic work, done once at generation time with SymPy.

* parameters are folded in exact rational arithmetic (0.01 stays 1/100 until printing);
* the explicit-Euler update x + dt*f(x, u) is formed with dt folded into the constants
  and restructured into the form with the fewest operations;
* terms that depend only on the input are hoisted out of the horizon loop (computed once
  per candidate), terms that depend only on the reference out of the candidate loop;
* common subexpressions are eliminated within each block.

The stage cost is accumulated unscaled over the horizon and multiplied by dt once per
candidate: J = dt * sum_l stage(x_l, u, r) + terminal(x_np, r) (DESIGN section 3.2).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Set, Tuple

import sympy as sp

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
    u: sp.Symbol                      # the input symbol
    r: Tuple[sp.Symbol, ...]          # reference symbols
    f: Tuple[sp.Expr, ...]            # continuous right-hand side, parameters folded
    dt: sp.Rational
    update: Tuple[sp.Expr, ...]       # discrete update x_{l+1}, before hoisting
    stage: sp.Expr                    # stage cost (not scaled by dt)
    terminal: Optional[sp.Expr]
    ref_hoists: Tuple[Assignment, ...]    # once per step: reference only
    cand_hoists: Tuple[Assignment, ...]   # once per candidate: input (and reference)
    update_block: Block                   # outputs: next state, in state order
    stage_block: Block                    # output: stage(x) for the current state
    terminal_block: Optional[Block]

    @property
    def nx(self) -> int:
        return len(self.x)

    def jacobians(self):
        """df/dx (nx x nx), df/du (nx), dstage/dx, dstage/du, dterminal/dx: exact, for
        the C++ reference model and the Ipopt MPC's forward sensitivities."""
        fx = [[sp.diff(fi, xj) for xj in self.x] for fi in self.f]
        fu = [sp.diff(fi, self.u) for fi in self.f]
        lx = [sp.diff(self.stage, xj) for xj in self.x]
        lu = sp.diff(self.stage, self.u)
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


# ---------------------------------------------------------------------------- building

def build_model(spec: Spec) -> Model:
    x = spec.state_symbols()
    u = spec.input_symbols()[0]
    r = spec.reference_symbols()
    params = spec.parameter_values()
    dt = sp.Rational(repr(spec.sample_time))

    f = tuple(sp.sympify(e).subs(params) for e in spec.dynamics)
    update = tuple(_best_update_form(xi + dt * fi, x) for xi, fi in zip(x, f))

    stage = _stage_cost(spec, x, r, params)
    terminal = None if spec.cost.terminal is None else sp.sympify(spec.cost.terminal).subs(params)

    # Hoisting: state symbols vary inside the horizon loop, the input inside the
    # candidate loop; the reference is fixed for the whole step.
    hoister = _Hoister(varying=set(x))
    upd_h = [hoister.apply(e) for e in update]
    stage_h = hoister.apply(stage)
    term_h = None if terminal is None else hoister.apply(terminal)
    cand_hoists, ref_hoists = hoister.split(u=u, r=set(r))

    update_block = _cse_block(upd_h, "t")
    stage_block = _cse_block([stage_h], "c")
    terminal_block = None if term_h is None else _cse_block([term_h], "e")
    return Model(spec, x, u, r, f, dt, update, stage, terminal, tuple(ref_hoists), tuple(cand_hoists),
                 update_block, stage_block, terminal_block)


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


def _best_update_form(e: sp.Expr, states: Sequence[sp.Symbol]) -> sp.Expr:
    """Among equivalent forms of the update, the one with the fewest operations
    (ties: the first, i.e. the least rewritten)."""
    expanded = sp.expand(e, power_exp=False, power_base=False, log=False, deep=True)
    forms = [e, expanded]
    for s in states:
        forms.append(sp.collect(expanded, s))
    forms.append(sp.collect(expanded, list(states)))
    best = min(range(len(forms)), key=lambda k: (op_cost(forms[k]), k))
    return forms[best]


class _Hoister:
    """Replaces maximal non-trivial subexpressions free of the varying symbols by
    symbols h<k>, remembering each once."""

    def __init__(self, varying: Set[sp.Symbol]):
        self.varying = varying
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
            self.table[e] = sp.Symbol(f"h{len(self.order)}", real=True)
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

    def split(self, u: sp.Symbol, r: Set[sp.Symbol]):
        """(per-candidate hoists, per-step hoists). Per-candidate ones that contain
        reference-only parts get those parts hoisted once more, to the step level."""
        ref_level = _Hoister(varying={u})
        ref_level.order, ref_level.table = [], {}
        cand: List[Tuple[sp.Symbol, sp.Expr]] = []
        ref: List[Tuple[sp.Symbol, sp.Expr]] = []
        for e in self.order:
            sym = self.table[e]
            if u in e.free_symbols:
                cand.append((sym, ref_level.apply(e)))
            else:
                ref.append((sym, e))
        for k, e in enumerate(ref_level.order):
            ref.append((sp.Symbol(f"g{k}", real=True), e))
        # ref_level named its symbols h<k> too: rename them to g<k> in candidate hoists
        rename = {ref_level.table[e]: sp.Symbol(f"g{k}", real=True) for k, e in enumerate(ref_level.order)}
        cand = [(s, e.xreplace(rename)) for s, e in cand]
        return cand, ref


def _cse_block(exprs: Sequence[sp.Expr], prefix: str) -> Block:
    syms = sp.numbered_symbols(prefix, real=True)
    assignments, outputs = sp.cse(list(exprs), symbols=syms, order="canonical")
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
