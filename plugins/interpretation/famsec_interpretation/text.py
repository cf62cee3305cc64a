"""Command normalisation and word coverage against a phrase set's vocabulary.

A command is normalised before anything reads it: Unicode NFKC, case folded, every
character other than a letter, digit or apostrophe replaced by a space, runs of
whitespace collapsed to one space, ends stripped. So letter case, punctuation and extra
whitespace never change an interpretation.
"""

from __future__ import annotations

import difflib
import re
import unicodedata
from collections.abc import Iterable

import attrs

__all__ = ["STOPWORDS", "normalise", "words", "Coverage", "coverage"]

#: Function words that carry no mission meaning; they count neither as known nor unknown.
STOPWORDS = frozenset([
    "a", "an", "the", "to", "and", "or", "of", "for", "in", "on", "at", "by", "it",
    "its", "is", "are", "be", "been", "this", "that", "these", "those", "i", "me", "my",
    "we", "us", "our", "you", "your", "please", "just", "so", "then", "also", "very",
])

_NOT_WORD = re.compile(r"[^\w']+|_")
_WORD = re.compile(r"[^\W_]+(?:'[^\W_]+)*")


def normalise(command: str) -> str:
    """The canonical form of ``command`` (see the module docstring)."""
    text = unicodedata.normalize("NFKC", command).casefold()
    return " ".join(_NOT_WORD.sub(" ", text).split())


def words(text: str) -> list[str]:
    """Word tokens of normalised text (letters and digits, inner apostrophes kept)."""
    return _WORD.findall(text)


@attrs.frozen
class Coverage:
    """How much of a command the vocabulary covers.

    ``content`` are the command's non-stopword words, ``known`` those in the
    vocabulary, ``corrected`` maps a misspelt word to the vocabulary word it was read
    as, ``unknown`` the rest; ``fraction`` = (known + corrected) / content (0 when the
    command has no content words). ``text`` is the command with corrections applied.
    """

    content: tuple[str, ...]
    known: tuple[str, ...]
    corrected: tuple[tuple[str, str], ...]
    unknown: tuple[str, ...]
    fraction: float
    text: str


def coverage(text: str, vocabulary: Iterable[str], cutoff: float = 0.8,
             min_length: int = 4) -> Coverage:
    """Word coverage of normalised ``text``; words of at least ``min_length`` letters
    within ``cutoff`` similarity (difflib ratio) of a vocabulary word count as typos."""
    vocab = vocabulary if isinstance(vocabulary, (set, frozenset)) else set(vocabulary)
    pool = sorted(w for w in vocab if len(w) >= min_length)
    known, corrected, unknown, out = [], [], [], []
    content = []
    for w in words(text):
        fixed = w
        if w not in STOPWORDS:
            content.append(w)
            if w in vocab:
                known.append(w)
            else:
                close = difflib.get_close_matches(w, pool, n=1, cutoff=cutoff) \
                    if len(w) >= min_length else []
                if close:
                    corrected.append((w, close[0]))
                    fixed = close[0]
                else:
                    unknown.append(w)
        out.append(fixed)
    n = len(content)
    frac = (len(known) + len(corrected)) / n if n else 0.0
    return Coverage(tuple(content), tuple(known), tuple(corrected), tuple(unknown), frac,
                    " ".join(out))
