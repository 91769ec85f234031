"""
Limits a command document must meet *before* it is parsed (no rclpy).

A YAML/JSON parser can be made to recurse without end (deeply nested brackets), to build a
400-digit integer that no float holds, or to spend seconds on a megabyte: each of these is
refused here in one linear scan, with the value and the limit, before the parser runs.
"""

from dataclasses import dataclass
import re

from vts_control.core.errors import VtsError

_LONG_NUMBER = re.compile(r'\d{%d,}')


class DocumentRejected(VtsError):
    """A document refused before parsing; the message names the value and the limit."""


@dataclass(frozen=True)
class DocumentLimits:
    """Size, nesting and number-length limits of a command document."""

    max_bytes: int = 64 * 1024
    max_depth: int = 8
    max_digits: int = 30
    max_lines: int = 2000


def check_document(text, limits=DocumentLimits()):
    """Refuse ``text`` (a str) that breaks a limit; return it unchanged otherwise."""
    size = len(text.encode('utf-8', 'surrogatepass'))
    if size > limits.max_bytes:
        raise DocumentRejected(f'document is {size} bytes, above the limit of '
                               f'{limits.max_bytes} bytes')
    lines = text.count('\n') + 1
    if lines > limits.max_lines:
        raise DocumentRejected(f'document has {lines} lines, above the limit of '
                               f'{limits.max_lines}')
    depth = deepest = 0
    for char in text:
        if char in '[{':
            depth += 1
            deepest = max(deepest, depth)
        elif char in ']}':
            depth -= 1
    indent = max((len(line) - len(line.lstrip(' ')) for line in text.splitlines()
                  if line.strip()), default=0)
    nesting = max(deepest, indent // 2)
    if nesting > limits.max_depth:
        raise DocumentRejected(f'document nests {nesting} levels deep, above the limit of '
                               f'{limits.max_depth}')
    match = re.compile(_LONG_NUMBER.pattern % (limits.max_digits + 1)).search(text)
    if match:
        raise DocumentRejected(f'document holds a number of {len(match.group())} digits, '
                               f'above the limit of {limits.max_digits}')
    return text
