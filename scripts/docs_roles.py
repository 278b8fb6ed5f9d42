"""A Griffe extension for the documentation site: Sphinx roles in docstrings as code.

The docstrings name other objects the Sphinx way (``:class:`~sapomdp.config.SAConfig```,
``:func:`load```), which Markdown would print raw (``:class:`` then the name). This extension
rewrites each role to a code span of the name it shows: the last component for ``~target``,
the whole target otherwise. mkdocs.yml names it under the mkdocstrings handler's
``extensions``.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

#: ``:role:`target``` or ``:py:role:`target```, with the target's optional ``~``.
ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj|const):`(~?)([^`]+)`")


def shown_name(match: re.Match[str]) -> str:
    """The code span a role shows: ``~a.b.C`` → `` `C` ``, ``a.b.C`` → `` `a.b.C` ``."""
    tilde, target = match.group(1), match.group(2).strip()
    return f"`{target.rsplit('.', 1)[-1] if tilde else target}`"


def without_roles(text: str) -> str:
    """``text`` with every Sphinx role rewritten as a Markdown code span."""
    return ROLE.sub(shown_name, text)


class SphinxRolesAsCode(griffe.Extension):
    """Rewrites the roles of every docstring Griffe loads (modules, classes, functions,
    attributes)."""

    def on_instance(self, *, obj: griffe.Object, **kwargs: Any) -> None:
        if obj.docstring is not None:
            obj.docstring.value = without_roles(obj.docstring.value)
