"""The exceptions of the package. The C++ library raises them (python/src/module.cpp) with the
messages the command prints."""

import re

# The message of a bad input names "FILE:LINE: key 'KEY': ..." (input_error_message in
# src/sinterdem/core/error.cpp); the line or the key may be absent.
_LOCATED = re.compile(r"^(?P<file>.+?):(?:(?P<line>\d+):)? key '(?P<key>[^']*)': ")
_AT_LINE = re.compile(r"^(?P<file>.+?):(?P<line>\d+): ")


class InputError(ValueError):
    """Bad input, as `sinterdem run` or `check` reports it with exit code 2: a case file, a
    particle file, an override or an option. `file`, `line` and `key` name where, when the message
    says (else None)."""

    def __init__(self, message):
        super().__init__(message)
        self.message = message
        m = _LOCATED.match(message) or _AT_LINE.match(message)
        groups = m.groupdict() if m else {}
        self.file = groups.get("file")
        self.line = int(groups["line"]) if groups.get("line") else None
        self.key = groups.get("key")


class RunError(RuntimeError):
    """The simulation failed at run time (exit code 1 of the command): the message names the
    particle or wall, the quantity and the time; a run keeps the checkpoint of the last good state."""
