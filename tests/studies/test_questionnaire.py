"""The terminal questionnaires re-ask invalid answers and fail on end of input."""

from __future__ import annotations

import io

import pytest

from sapomdp.errors import UserError
from sapomdp.studies.questionnaire import (
    TLX_ITEMS,
    TLX_KEYS,
    ask_ranking,
    ask_tlx,
    raw_tlx,
)


def test_six_items_and_invalid_answers_are_asked_again() -> None:
    assert TLX_KEYS == ("mental", "physical", "temporal", "performance", "effort", "frustration")
    answers = io.StringIO("50\n101\n-3\n 2.5\nnone\n\n40\n30\n20\n10\n0\n")
    out = io.StringIO()
    ratings = ask_tlx("B", answers, out)
    assert ratings == dict(zip(TLX_KEYS, [50, 40, 30, 20, 10, 0], strict=True))
    assert raw_tlx(ratings) == 25.0
    transcript = out.getvalue()
    assert "condition B" in transcript
    assert transcript.count("please answer again") == 5
    for item in TLX_ITEMS:
        assert item.question in transcript
    assert "0 = perfect ... 100 = failure" in transcript  # Performance runs to failure


def test_end_of_input_is_a_user_error() -> None:
    with pytest.raises(UserError, match="input ended before an answer to Temporal demand"):
        ask_tlx("A", io.StringIO("1\n2\n"), io.StringIO())


def test_ranking_names_each_label_once() -> None:
    out = io.StringIO()
    ranking = ask_ranking(["A", "B", "C"], io.StringIO("A B\nA A C\nA B D\nc, a b\n"), out)
    assert ranking == ("C", "A", "B")
    assert out.getvalue().count("exactly once") == 3
