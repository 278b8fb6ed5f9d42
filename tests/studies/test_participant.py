"""Participant IDs are codes with a digit; names and odd characters are refused."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from sapomdp.errors import UserError
from sapomdp.studies.participant import check_participant_id


@pytest.mark.parametrize("pid", ["P01", "s-017", "7", "pilot_3", "A" * 31 + "1"])
def test_codes_are_accepted(pid: str) -> None:
    assert check_participant_id(pid) == pid


@pytest.mark.parametrize(
    "pid", ["alice", "Bob", "P 01", "", "-P1", "P01/../x", "Zoë1", "A" * 32 + "1", "P1\n"]
)
def test_names_and_odd_ids_are_refused(pid: str) -> None:
    with pytest.raises(UserError, match="participant ID"):
        check_participant_id(pid)


@given(st.text(alphabet=st.characters(categories=["Lu", "Ll"]), min_size=1, max_size=20))
def test_a_word_of_letters_alone_is_refused(word: str) -> None:
    with pytest.raises(UserError):
        check_participant_id(word)
