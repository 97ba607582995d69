"""Messages in the user's words: the datasets API names its parameters ``root=``, ``classes=``,
``splits=`` (a Python caller's words); on the command line they are ``--root``, ``--classes``,
``--splits``. Every ``datasets`` and ``run`` message and listing goes through :func:`cli_words`."""

from __future__ import annotations

import re

__all__ = ["cli_words"]

_API_PARAMETER = re.compile(r"(?<![\w-])(root|classes|splits)=")
_PASS_ROOT = re.compile(r"\b(pass|needs) root=")  # "pass root=" asks for a value: say which


def cli_words(text):
    """``text`` with the API's parameter spellings replaced by the CLI's flags (also inside a
    JSON-like structure of dicts and lists)."""
    if isinstance(text, str):
        return _API_PARAMETER.sub(r"--\1", _PASS_ROOT.sub(r"\1 --root DIR", text))
    if isinstance(text, dict):
        return {key: cli_words(value) for key, value in text.items()}
    if isinstance(text, list):
        return [cli_words(value) for value in text]
    return text
