"""Questionnaires asked in the terminal: the raw NASA-TLX after each condition and a
preference ranking at the end.

Raw TLX (Hart 2006): the six NASA-TLX subscales rated 0–100 without the pairwise weighting;
the score is their unweighted mean. Every scale runs from low to high workload — Performance
too, anchored "perfect" (0) to "failure" (100), as on the NASA form. An answer that is not a
whole number in 0..100 is refused and the question asked again; input that ends before an
answer (end of file) is a :class:`~sapomdp.errors.UserError`, so an interrupted questionnaire
is asked again when the session resumes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TextIO

from sapomdp.errors import UserError


@dataclass(frozen=True)
class TlxItem:
    """One subscale: its key in records, the name and question asked, the two anchors."""

    key: str
    name: str
    question: str
    low: str
    high: str


TLX_ITEMS: tuple[TlxItem, ...] = (
    TlxItem(
        "mental",
        "Mental demand",
        "How mentally demanding was the task?",
        "very low",
        "very high",
    ),
    TlxItem(
        "physical",
        "Physical demand",
        "How physically demanding was the task?",
        "very low",
        "very high",
    ),
    TlxItem(
        "temporal",
        "Temporal demand",
        "How hurried or rushed was the pace of the task?",
        "very low",
        "very high",
    ),
    TlxItem(
        "performance",
        "Performance",
        "How successful were you in accomplishing what you were asked to do?",
        "perfect",
        "failure",
    ),
    TlxItem(
        "effort",
        "Effort",
        "How hard did you have to work to accomplish your level of performance?",
        "very low",
        "very high",
    ),
    TlxItem(
        "frustration",
        "Frustration",
        "How insecure, discouraged, irritated, stressed and annoyed were you?",
        "very low",
        "very high",
    ),
)

TLX_KEYS: tuple[str, ...] = tuple(item.key for item in TLX_ITEMS)


def raw_tlx(ratings: dict[str, int]) -> float:
    """The raw TLX score: the mean of the six ratings, 0–100."""
    return sum(ratings[k] for k in TLX_KEYS) / len(TLX_KEYS)


def _read_answer(stdin: TextIO, stdout: TextIO, what: str) -> str:
    """One line of ``stdin``; echoed to ``stdout`` when it does not come from a terminal
    (scripted answers), so the transcript shows what was answered."""
    line = stdin.readline()
    if not line:
        raise UserError(f"questionnaire: the input ended before an answer to {what}")
    if not stdin.isatty():
        stdout.write(line if line.endswith("\n") else line + "\n")
    return line.strip()


def ask_rating(item: TlxItem, stdin: TextIO, stdout: TextIO) -> int:
    """Ask one subscale until the answer is a whole number in 0..100."""
    stdout.write(f"\n{item.name}: {item.question}\n")
    while True:
        stdout.write(f"  0 = {item.low} ... 100 = {item.high}; your rating (0-100): ")
        stdout.flush()
        text = _read_answer(stdin, stdout, item.name)
        if text.isdigit() and 0 <= int(text) <= 100:
            return int(text)
        stdout.write(f"  {text!r} is not a whole number from 0 to 100; please answer again.\n")


def ask_tlx(condition_label: str, stdin: TextIO, stdout: TextIO) -> dict[str, int]:
    """The six ratings for the condition the participant knows as ``condition_label``."""
    stdout.write(
        f"\nWorkload questionnaire (NASA-TLX) for condition {condition_label}: rate each "
        "scale for the trials you just did.\n"
    )
    return {item.key: ask_rating(item, stdin, stdout) for item in TLX_ITEMS}


def ask_ranking(labels: Sequence[str], stdin: TextIO, stdout: TextIO) -> tuple[str, ...]:
    """The participant's ranking of the conditions (``labels``, as shown to them), most
    preferred first; asked again until it names each label exactly once."""
    stdout.write(
        f"\nPreference: rank the conditions {', '.join(labels)} from most to least preferred.\n"
    )
    by_key = {label.casefold(): label for label in labels}
    while True:
        stdout.write(f"  the {len(labels)} labels separated by spaces, best first: ")
        stdout.flush()
        words = _read_answer(stdin, stdout, "the preference ranking").replace(",", " ").split()
        ranking = [by_key.get(w.casefold()) for w in words]
        if len(ranking) == len(labels) and None not in ranking and len(set(ranking)) == len(labels):
            return tuple(r for r in ranking if r is not None)
        stdout.write(f"  please name each of {', '.join(labels)} exactly once.\n")
