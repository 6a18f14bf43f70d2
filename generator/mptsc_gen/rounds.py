"""Refinement rounds in C (docs/design.md, Refinement rounds).

After the candidate set, R rounds of 2m candidates each: around the best candidate so
far b (candidate 0 while none has a finite prediction), for input j in order, b with
coordinate j replaced by the midpoint of b_j and the nearest value of coordinate j below,
then above, among every candidate evaluated before the round (b itself where there is
none). The step keeps every evaluated candidate's inputs (seen_<u>, one value per
rollout) for that search: a few dozen values on an MCU, scanned once per round and input.
Those arrays and the round's candidates (rnd_<u>) are the step's workspace in the
controller struct, not locals: every step writes an entry before it reads it (a round
reads the rollouts before it, and its candidates after its first index set them), but
gcc's -fanalyzer cannot follow those stores through the candidate loop and reports the
locals as read uninitialised; zeroing locals each step makes gcc call memset, which the
fixed-point controllers on the small cores must not need. Out of the stack they also
shrink the step's stack need by the same bytes.

The rounds run one candidate at a time in both layouts, in the candidate loop of a
sequential body: that loop continues past the set to the rollouts of the rounds, and a
round's candidates are computed when its first index comes up. The lock-step layout runs
the set in lanes, copies their inputs to seen_<u>, then such a loop from the first round's
index, in the lock-step forms of the model: the arithmetic of the lanes, so that a
round's copy of the best (where it has no neighbour) scores exactly as the original and
loses the tie by index, as the semantics say.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from .code import InputCode
from .naming import Naming
from .plan import Plan


@dataclass(frozen=True)
class RoundsCode:
    refine: int                       # R
    per_round: int                    # 2m
    m_refine: str                     # <NAME>_REFINE
    m_nrollouts: str                  # <NAME>_NROLLOUTS: the set and the rounds
    member_lines: Tuple[str, ...]     # in the controller struct: the evaluated inputs, the round's candidates
    setup_lines: Tuple[str, ...]      # in the candidate loop: a round's candidates at its first index
    store_lines: Tuple[str, ...]      # in the candidate loop: this candidate's inputs into seen_<u>
    lane_copy_lines: Tuple[str, ...]  # lock-step: the set's inputs from the lanes into seen_<u>
    round_inputs: Tuple[str, ...]     # per input: its value for a round's candidate i

    def input_expr(self, j: int, set_expr: str, m_ncand: str) -> str:
        """Input j of candidate i: the set's (a table row) or a round's."""
        return f"(i < {m_ncand}) ? {set_expr} : {self.round_inputs[j]}"


def rounds_code(plan: Plan, naming: Naming, inputs: Sequence[InputCode],
                midpoint: Sequence[str]) -> Optional[RoundsCode]:
    """`midpoint[j]`: input j's clamped midpoint of the C values {b} and {v}, as a format."""
    if not plan.refine:
        return None
    real_t = naming.sym("real_t")
    lo_all, hi_all = plan.scalar.below_all, plan.scalar.above_all
    ncand, total = naming.macro("NCAND"), naming.macro("NROLLOUTS")
    k = plan.per_round
    seen_m = [naming.seen_local(i.name) for i in inputs]
    rnd_m = [naming.round_local(i.name) for i in inputs]
    seen = [f"ctl->{s}" for s in seen_m]
    rnd = [f"ctl->{r}" for r in rnd_m]
    base = [naming.round_base_local(i.name) for i in inputs]
    members = [f"{real_t} {s}[{total}];   /**< step workspace: {i.name} of every candidate evaluated */"
               for s, i in zip(seen_m, inputs)]
    members += [f"{real_t} {r}[{k}];   /**< step workspace: {i.name} of the current round's candidates */"
                for r, i in zip(rnd_m, inputs)]

    setup = [f"if ((i >= {ncand}) && (((i - {ncand}) % {k}) == 0)) {{",
             "    /* A refinement round: around the best candidate so far (candidate 0 while none",
             "     * is finite), each input's midpoints to its nearest evaluated values below and",
             "     * above; the candidate itself where there is none. */"]
    setup += [f"    const {real_t} {b} = (best >= 0) ? {i.best} : {s}[0];" for b, i, s in zip(base, inputs, seen)]
    setup += [f"    {real_t} below;", f"    {real_t} above;", "    int32_t c;"]
    for j, (inp, s, b) in enumerate(zip(inputs, seen, base)):
        # the nearest value below b_j starts below every input (INT32_MIN, -inf: inputs are
        # clamped into their box) and is a max. Selects of one comparison each, which the
        # compilers predicate rather than branch, so the scan's work does not depend on the
        # values (with '&&' and 'if', Van der Pol's 5 + 3 rounds spread 1.13 % of a step's
        # instructions over 1,000 states on the M4F; gcc made '&' of two flags a branch too)
        setup += [f"    below = {lo_all};", f"    above = {hi_all};",
                  "    for (c = 0; c < i; ++c) {",
                  f"        const {real_t} e = {s}[c];",
                  f"        const {real_t} e_lo = (e < {b}) ? e : {lo_all};",
                  f"        const {real_t} e_hi = (e > {b}) ? e : {hi_all};",
                  "        below = (e_lo > below) ? e_lo : below;",
                  "        above = (e_hi < above) ? e_hi : above;",
                  "    }"]
        for q, side in ((2 * j, "below"), (2 * j + 1, "above")):
            for kk, (r, bk) in enumerate(zip(rnd, base)):
                if kk == j:
                    mid = midpoint[j].format(b=b, v=side)
                    none = lo_all if side == "below" else hi_all
                    setup.append(f"    {r}[{q}] = ({side} != {none}) ? {mid} : {b};")
                else:
                    setup.append(f"    {r}[{q}] = {bk};")
    setup.append("}")
    return RoundsCode(
        refine=plan.refine, per_round=k, m_refine=naming.macro("REFINE"), m_nrollouts=total,
        member_lines=tuple(members), setup_lines=tuple(setup),
        store_lines=tuple(f"{s}[i] = {i.local};" for s, i in zip(seen, inputs)),
        lane_copy_lines=(f"for (i = 0; i < {ncand}; ++i) {{",) +
        tuple(f"    {s}[i] = ls_{i.local}[i];" for s, i in zip(seen, inputs)) + ("}",),
        round_inputs=tuple(f"{r}[(i - {ncand}) % {k}]" for r in rnd))
