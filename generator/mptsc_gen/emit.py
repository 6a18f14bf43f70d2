"""View -> text with Jinja2. Templates only place what the view decided."""
from __future__ import annotations

from functools import lru_cache

import jinja2

from .code_flags import flag
from .resources import templates_dir


@lru_cache(maxsize=1)
def environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        undefined=jinja2.StrictUndefined,     # a missing view field is a bug, not an empty string
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True,
        autoescape=False)
    env.globals["flag"] = flag
    return env


def render(template: str, **context) -> str:
    text = environment().get_template(template).render(**context)
    # generated files end with exactly one newline and carry no trailing blanks
    lines = [line.rstrip() for line in text.splitlines()]
    while lines and not lines[-1]:
        lines.pop()
    return "\n".join(lines) + "\n"
