"""User-facing failures.

A `TesseraError` is something the user can fix (a bad file, an unsupported renderer, a path
that cannot be written). The CLI prints it as one line and exits with status 2. Bugs are not
TesseraErrors: they assert and show a traceback, so they get reported and fixed.
"""

from __future__ import annotations

import os

EXIT_USER_ERROR = 2


class TesseraError(Exception):
    """A failure with a subject (usually a file) and a reason, shown as `subject: reason`."""

    def __init__(self, subject: str | os.PathLike | None, reason: str):
        self.subject = None if subject is None else os.fspath(subject)
        self.reason = reason
        super().__init__(self.one_line())

    def one_line(self) -> str:
        text = self.reason if self.subject is None else f"{self.subject}: {self.reason}"
        # One line, whatever the reason contains (driver logs are multi-line).
        return " ".join(text.split())
