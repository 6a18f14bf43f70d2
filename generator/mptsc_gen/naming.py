"""The one place that decides emitted names.

Every global symbol, macro and header guard carries the plant prefix. A local made from
a user's name gets a role prefix (x_, xm_, n_, r_, u_, uprev_, up_, alpha_, best_u_, lim_,
limhi_, limlo_, prm_); no prefix of that set begins another, so two (role, name) pairs never
give one identifier. The generator's own locals and temporaries (h0, t3, acc0, i, best,
up, ...) contain no underscore after a role prefix, so they meet no user name either. The index macros
upper-case the user's name: names that differ only in case are refused (spec.py), and
so are state and input names with the endings the format macros append.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Optional, Tuple

C_KEYWORDS = frozenset("""
auto break case char const continue default do double else enum extern float for goto if
inline int long register restrict return short signed sizeof static struct switch typedef
union unsigned void volatile while _Alignas _Alignof _Atomic _Bool _Complex _Generic
_Imaginary _Noreturn _Static_assert _Thread_local _BitInt _Decimal32 _Decimal64 _Decimal128
alignas alignof bool constexpr false nullptr static_assert thread_local true typeof
typeof_unqual
""".split())

# Names the C library defines as macros or objects; a local or prefix spelled like them
# would be rewritten by the preprocessor or shadow the library.
C_LIBRARY_NAMES = frozenset("""
errno assert NULL EOF offsetof setjmp va_arg va_start va_end va_copy isfinite isnan isinf
fpclassify signbit HUGE_VAL INFINITY NAN main
""".split())

IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

# Characters that must not reach generated text: controls, and the invisible and
# direction-changing ones (a bidi override in a comment makes the code read differently
# from how it compiles; GCC's -Wbidi-chars rejects them).
_UNSAFE_CHARS = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u00ad\u061c\u180e\u200b-\u200f"
                           "\u2028-\u202e\u2060-\u206f\ufeff\ufff9-\ufffb]")


def comment_text(text: str) -> str:
    """Plant-file text made safe inside a C or C++ comment, on one line: nothing can close
    the comment (*/), open a nested one (/*), form a trigraph (??/ is a backslash under
    -std=c99) or continue a // comment onto the next line (a trailing backslash)."""
    text = " ".join(str(text).split())
    text = _UNSAFE_CHARS.sub(lambda m: f"<U+{ord(m.group()):04X}>", text)
    text = text.replace("*/", "* /").replace("/*", "/ *")
    while "??" in text:
        text = text.replace("??", "? ?")
    return text + "." if text.endswith("\\") else text


def comment_lines(text: str) -> Tuple[str, ...]:
    """Multi-line plant-file text (a description) as safe comment lines."""
    out = []
    for para in str(text).splitlines():
        line = comment_text(para)
        if line:
            out.append(line)
    return tuple(out)

# C11 7.31 (future library directions): external names with these beginnings are reserved.
_FUTURE_RESERVED = [
    (re.compile(r"^(is|to)[a-z]"), "<ctype.h> (C11 7.31.2)"),
    (re.compile(r"^(str|mem|wcs)[a-z]"), "<string.h>/<stdlib.h> (C11 7.31.12-13)"),
    (re.compile(r"^E[0-9A-Z]"), "<errno.h> (C11 7.31.3)"),
    (re.compile(r"^(SIG|SIG_)[A-Z]"), "<signal.h> (C11 7.31.6)"),
    (re.compile(r"^LC_[A-Z]"), "<locale.h> (C11 7.31.5)"),
    (re.compile(r"^u?int[a-z0-9_]*_t$"), "<stdint.h> (C11 7.31.10)"),
    (re.compile(r"^(atomic_|memory_order_|cnd_|mtx_|thrd_|tss_)"), "<stdatomic.h>/<threads.h>"),
]


# Endings the fixed-point format macros append to <NAME>_X_<STATE> and <NAME>_U_<INPUT>.
FORMAT_MACRO_ENDINGS = ("_FRAC", "_FROM_DOUBLE", "_TO_DOUBLE")


def reserved_ending(name: str) -> Optional[str]:
    """Why a state or input name would make one macro spell another (None if it cannot)."""
    for end in FORMAT_MACRO_ENDINGS:
        if name.upper().endswith(end):
            return (f"found '{name}', which ends like the format macros the header defines for every "
                    f"state and input (..._X_<name>{end}); allowed: a name not ending in "
                    + ", ".join(e.lower() for e in FORMAT_MACRO_ENDINGS))
    return None


def identifier_problem(name: str, role: str) -> Optional[str]:
    """Why `name` cannot be used as a C identifier for `role` (None if it can).

    role is "prefix" for the plant name (it begins external symbols) or "local" for
    states, inputs and parameters (emitted with a role prefix inside functions).
    """
    if not IDENTIFIER.fullmatch(name):
        return f"found '{name}', which is not a C identifier; allowed: a letter followed by letters, digits, '_'"
    if name in C_KEYWORDS:
        return f"found '{name}', a C keyword; allowed: any other identifier"
    if name.startswith("_"):
        return f"found '{name}', which begins with '_' (reserved in C); allowed: an identifier that begins with a letter"
    if "__" in name:
        return f"found '{name}', which contains '__' (reserved in C++ and by many toolchains); allowed: single underscores"
    if name in C_LIBRARY_NAMES:
        return f"found '{name}', a name of the C library; allowed: any other identifier"
    if role == "prefix":
        for pattern, where in _FUTURE_RESERVED:
            if pattern.match(name):
                return (f"found '{name}', which begins like names C reserves for {where}; every emitted "
                        f"symbol starts with it; allowed: a prefix such as 'plant_{name}' or '{name.capitalize()}'")
        if name.lower().startswith("mptsc"):
            return f"found '{name}', which would collide with the runtime's own 'mptsc_' names; allowed: another prefix"
    return None


@dataclass(frozen=True)
class Naming:
    """Emitted names for one plant."""

    prefix: str

    @property
    def upper(self) -> str:
        return self.prefix.upper()

    def sym(self, what: str) -> str:
        return f"{self.prefix}_{what}"

    def macro(self, what: str) -> str:
        return f"{self.upper}_{what.upper()}"

    @property
    def host_to_q(self) -> str:
        """The host shim's double -> Q conversion: static, but prefixed like every name in
        a file a user may compile beside another plant's."""
        return self.sym("host_to_q")

    def guard(self, filename: str) -> str:
        return re.sub(r"[^A-Za-z0-9]", "_", filename).upper() + "_"

    @staticmethod
    def state_local(name: str) -> str:
        return f"x_{name}"

    @staticmethod
    def measured_local(name: str) -> str:
        return f"xm_{name}"

    @staticmethod
    def ref_local(name: str) -> str:
        return f"r_{name}"

    @staticmethod
    def input_local(name: str) -> str:
        return f"u_{name}"

    @staticmethod
    def prev_local(name: str) -> str:
        """An input's u_prev as a move cost reads it."""
        return f"uprev_{name}"

    @staticmethod
    def up_local(name: str) -> str:
        """The clamped u_prev of one of several inputs (the grid's centre)."""
        return f"up_{name}"

    @staticmethod
    def alpha_local(name: str) -> str:
        """The slope of one of several inputs' adaptive grid."""
        return f"alpha_{name}"

    @staticmethod
    def best_input_local(name: str) -> str:
        return f"best_u_{name}"

    @staticmethod
    def seen_local(name: str) -> str:
        """An input's value in every candidate evaluated so far (refinement rounds)."""
        return f"seen_{name}"

    @staticmethod
    def round_local(name: str) -> str:
        """An input's value in the current refinement round's candidates."""
        return f"rnd_{name}"

    @staticmethod
    def round_base_local(name: str) -> str:
        """An input's value in the best candidate a refinement round starts from."""
        return f"rb_{name}"

    @staticmethod
    def disturbance_local(k: int) -> str:
        """The estimate of disturbance k over a step: no user name, so no role prefix,
        letters and a number like a temporary of a family that does not exist."""
        return f"dhat{k}"

    @staticmethod
    def next_local(name: str) -> str:
        return f"n_{name}"

    @staticmethod
    def param_local(name: str) -> str:
        """A run-time parameter as the step reads it."""
        return f"prm_{name}"

    @staticmethod
    def violation_local(k: int) -> str:
        """Violation accumulator k (plan.violation_groups): v, then vs1, vs2, ... (temporaries:
        no underscore, so no user's name meets them)."""
        return "v" if k == 0 else f"vs{k}"

    @staticmethod
    def bound_local(name: str, side: str = "") -> str:
        """The bound of a state's box: side "" (symmetric, |x| <= max), "max" or "min"."""
        return {"": "lim_", "max": "limhi_", "min": "limlo_"}[side] + name
