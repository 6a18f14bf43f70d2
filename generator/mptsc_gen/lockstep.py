"""The lock-step layout's passes over the lanes and its choice among them, as lines."""
from __future__ import annotations

from dataclasses import dataclass
from typing import List, Sequence, Tuple

from .code_flags import flag
from .naming import Naming
from .plan import Plan, violation_groups


@dataclass(frozen=True)
class LockstepPass:
    """Lock-step steps as `iterations` passes over the lanes, each advancing every lane by
    len(copies) steps (the lane's state stays in registers within a pass)."""

    comment: str
    iterations: int
    copies: Tuple[str, ...]


def lockstep_passes(n: int, k: int) -> Tuple[LockstepPass, ...]:
    """n steps, k per pass (the plan's steps_per_pass)."""
    passes = []
    if k:
        q, rem = divmod(n, k)
        if q:
            passes.append(LockstepPass(f"The other steps, {k} per pass: all candidates advance together; the "
                                       "lane loop has no branch and a constant trip count, so compilers vectorise it.",
                                       q, tuple(f"step {j + 1} of {k}" for j in range(k))))
        if rem:
            passes.append(LockstepPass(f"The last {rem} step(s).", 1, tuple(f"step {j + 1} of {rem}" for j in range(rem))))
    return tuple(passes)


@dataclass(frozen=True)
class LockstepSelection:
    """The lock-step layout's choice among the lanes, without a branch per candidate.

    Every lane gets two keys: its cost if feasible and its violation if finite, +inf (the
    largest value) otherwise. The least of each comes from a tree of pairwise minima, both
    at once; the best kind present (2 feasible, 1 finite but infeasible, 0 none) says which
    one counts; the winner is the lowest lane holding it."""

    arrays: Tuple[Tuple[str, str], ...]   # (C type, name) of the per-lane arrays
    locals: Tuple[str, ...]               # declarations
    prelude_lines: Tuple[str, ...]        # in the cost loop, before j
    lane_lines: Tuple[str, ...]           # in the cost loop, after j is known
    tree_lines: Tuple[str, ...]           # the least keys
    pick_lines: Tuple[str, ...]           # lo, then first = the lowest winning lane
    v_array: str                          # the chosen violation: ls_v[first], or a zero literal


def min_tree(npad: int, arrays: Sequence[Tuple[str, str]]) -> List[str]:
    """For each (source, work) array pair, work[0] = the least of source[0..npad): pairwise
    minima, halving the lanes each level, every pair of arrays in the same loops. Loops
    without a carried dependency vectorise; one running minimum would be a chain of npad
    dependent comparisons, which compilers may not reorder (IEEE min is not associative
    for them)."""
    lines: List[str] = []
    w, first = npad, True
    while w > 1:
        h = w // 2
        off = w - h
        body = []
        for src, work in arrays:
            a = src if first else work
            if off > h:              # odd: the middle lane goes on as it is
                lines.append(f"{work}[{h}] = {a}[{h}];")
            i, j = ("0", str(off)) if h == 1 else ("i", f"i + {off}")
            body.append(f"{work}[{i}] = ({a}[{j}] < {a}[{i}]) ? {a}[{j}] : {a}[{i}];")
        if h == 1:
            lines += body
        else:
            lines += [f"for (i = 0; i < {h}; ++i) {{"] + ["    " + ln for ln in body] + ["}"]
        w, first = off, False
    return lines


def lockstep_selection(plan: Plan, naming: Naming, finite_check: str, feasible_expr: str) -> LockstepSelection:
    npad, ncand = plan.npad, plan.ncand
    m_npad, m_ncand = naming.macro("NPAD"), naming.macro("NCAND")
    cost_t = naming.sym("cost_t")
    s = plan.scalar
    inf = s.inf
    hard = feasible_expr != "1"          # otherwise every finite candidate counts as feasible
    finite = flag(finite_check) if finite_check else "1"   # fixed point has no NaN or Inf
    if npad > ncand:                     # padding lanes are out of the running
        finite = f"{flag(f'i < {m_ncand}')} & {finite}" if finite_check else flag(f"i < {m_ncand}")
    lane = [f"const int32_t finite = {finite};"]
    keys = [("ls_kj", "ls_mj")] + ([("ls_kv", "ls_mv")] if hard else [])
    if hard:
        lane += [f"const int32_t feasible = finite & {feasible_expr};",
                 f"ls_kj[i] = feasible ? j : {inf};", f"ls_kv[i] = finite ? v : {inf};"]
    else:
        lane += [f"ls_kj[i] = finite ? j : {inf};"]
    lane.append("ls_cost[i] = j;")
    arrays = tuple((cost_t, name) for pair in keys for name in pair) + ((cost_t, "ls_cost"),)
    key = "((top == 2) ? ls_kj[i] : ls_kv[i])" if hard else "ls_kj[i]"
    if s.fixed_point:
        # a saturated cost may equal the +inf stand-in INT64_MAX: explicit ranks (2
        # feasible, 1 infeasible), the best present, and only lanes of that rank compete
        lane += ["ls_rank[i] = finite + feasible;" if hard else "ls_rank[i] = 2 * finite;",
                 "top = (ls_rank[i] > top) ? ls_rank[i] : top;"]
        arrays += (("int32_t", "ls_rank"),)
        pick = ["lo = (top == 2) ? ls_mj[0] : ls_mv[0];" if hard else "lo = ls_mj[0];"]
        hit = f"((ls_rank[i] == top) & ({key} == lo))"   # clang wants '&' under '?:' parenthesised
        local_top = "int32_t top = 0;"
    else:
        # a feasible (finite) candidate has a finite cost: the least feasible key is below
        # +inf exactly when there is one, and only a lane of the winning kind can equal it
        # typed constants: the ?: then has the essential type of top (MISRA C:2012 10.6)
        pick = [f"top = (ls_mj[0] < {inf}) ? (int32_t)2 : " +
                (f"((ls_mv[0] < {inf}) ? (int32_t)1 : (int32_t)0);" if hard else "(int32_t)0;"),
                "lo = (top == 2) ? ls_mj[0] : ls_mv[0];" if hard else "lo = ls_mj[0];"]
        hit = f"({key} == lo)"
        local_top = "int32_t top;"
    pick += [f"for (i = 0; i < {m_npad}; ++i) {{",
             f"    const int32_t k = {hit} ? i : {m_ncand};",
             "    first = (k < first) ? k : first;", "}"]
    groups = violation_groups(plan.spec)
    constrained = bool(groups)
    # float and double keep twice the violation in the sequential layout (d + |d|) and the
    # violation itself in the lanes: the selection doubles it to match
    doubled = not s.fixed_point
    zero = "0" if s.fixed_point else s.lit(0.0)
    # the reported violation: V_hard in v, or the total V when every state is soft (the
    # lanes hold each accumulator as it was before the cost loop added them up)
    if hard:
        # the chosen lane is finite, so its violation key is V_hard as the sequential layout
        # reports it: doubled in float, with the fixed-point limit flag's LSB added
        reported = ["ls_kv[first]"]
    else:
        reported = [f"ls_{g.name}[first]" for g in (groups if not plan.spec.hard_states else groups[:1])
                    for _ in range(2 if doubled else 1)]
    return LockstepSelection(
        arrays=arrays, prelude_lines=tuple(
            f"{g.name} += {g.name};" + ("   /* twice the violation, as the sequential layout keeps it */"
                                        if k == 0 else "") for k, g in enumerate(groups)) if doubled else (),
        locals=(local_top, f"int32_t first = {m_ncand};", f"{cost_t} lo;"),
        lane_lines=tuple(lane), tree_lines=tuple(min_tree(npad, keys)), pick_lines=tuple(pick),
        v_array=" + ".join(reported) if constrained else zero)
