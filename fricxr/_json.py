"""JSON read from files with a bound on nesting: a crafted ``[[[[...]]]]`` would exhaust the stack.

fricxr writes at most :data:`MAX_DEPTH` levels (attribute values nested deeper are
refused when writing); text nested deeper is refused before it is parsed.
"""

from __future__ import annotations

import json
import re

import numpy as np

MAX_DEPTH = 100
#: nesting of Python containers accepted in an attribute value (each adds up to three JSON levels)
MAX_VALUE_DEPTH = 30

_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.S)


class JSONDepthError(Exception):
    """JSON text nested deeper than :data:`MAX_DEPTH` (not a ValueError: the readers' handlers for
    undecodable values must not swallow it; they turn it into a ReadError)."""


def depth(text: str) -> int:
    """Greatest nesting of ``[`` and ``{`` in JSON text (strings skipped), in O(len(text))."""
    bare = _STRING.sub("", text).encode("utf-8", "surrogatepass")
    codes = np.frombuffer(bare, dtype=np.uint8)
    steps = (np.isin(codes, (ord("["), ord("{"))).astype(np.int64)
             - np.isin(codes, (ord("]"), ord("}"))).astype(np.int64))
    return int(np.cumsum(steps).max(initial=0))


def loads(text):
    """``json.loads`` that refuses text nested deeper than :data:`MAX_DEPTH` (:class:`JSONDepthError`)."""
    if isinstance(text, (bytes, bytearray)):
        text = bytes(text).decode("utf-8")
    if isinstance(text, str) and text.count("[") + text.count("{") > MAX_DEPTH and depth(text) > MAX_DEPTH:
        raise JSONDepthError(f"the JSON text is nested deeper than {MAX_DEPTH} levels")
    return json.loads(text)
