"""Participant IDs: pseudonymous codes, never names.

An ID is 1–32 letters, digits, ``-`` or ``_``, starting with a letter or digit, and it must
contain at least one digit (``P01``, ``s-017``): a word of letters alone (``alice``) looks like
a name and is refused. The key linking IDs to people stays with the experimenter, outside the
study directory.
"""

from __future__ import annotations

import re

from sapomdp.errors import UserError

_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]{0,31}")


def check_participant_id(participant: str) -> str:
    """``participant`` if it is a valid ID (see the module docstring).

    Raises:
        UserError: not of the allowed form, or no digit in it.
    """
    if not _ID.fullmatch(participant):
        raise UserError(
            f"participant ID {participant!r} must be 1-32 letters, digits, - or _ "
            "(a pseudonymous code such as P01, never a name)"
        )
    if not any(ch.isdigit() for ch in participant):
        raise UserError(
            f"participant ID {participant!r} has no digit and looks like a name; "
            "use a code such as P01 (participant IDs only, never names)"
        )
    return participant
