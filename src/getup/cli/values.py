"""Argument types of the command line shared by its commands."""

from __future__ import annotations

import argparse


def given(text: str) -> str:
    """A name or path as given (``--out``, ``--stages``, ``--model`` ...): an empty one
    (``--out ''``) is refused, never taken as the default."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"{text!r} is empty: give a name or a path (or leave "
                                         f"the flag out for its default)")
    return text
