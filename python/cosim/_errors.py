"""The exceptions of cosim (raised by the extension module as well)."""

from __future__ import annotations

from typing import Optional


class CosimError(Exception):
    """Base class of cosim's errors."""


class ScenarioError(CosimError, ValueError):
    """A scenario or sweep file that is malformed or physically impossible.

    ``str(e)`` is the command line's one-line message,
    ``FILE:LINE:COL: message``.

    Attributes:
        message: what is wrong, naming the field and its valid range.
        file: the file (``"<scenario dict>"`` for a dict).
        line: line (1-based); ``None`` for a dict.
        col: column (1-based); ``None`` for a dict.
        field: dotted path of the field at fault (``"vehicle.body.mass_kg"``,
            ``"terrain.patches[1].mu"``); ``None`` for a syntax error.
        valid_range: the field's valid range as the message writes it, with
            its unit (``"(0, 1000000] kg"``); ``None`` where it has none.
    """

    def __init__(
        self,
        message: str,
        file: str,
        line: Optional[int] = None,
        col: Optional[int] = None,
        field: Optional[str] = None,
        valid_range: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.line = line
        self.col = col
        self.field = field
        self.valid_range = valid_range

    def __str__(self) -> str:
        if self.line is None:
            return f"{self.file}: {self.message}"
        return f"{self.file}:{self.line}:{self.col}: {self.message}"

    def __reduce__(self):  # picklable, e.g. across multiprocessing
        return (
            type(self),
            (self.message, self.file, self.line, self.col, self.field, self.valid_range),
        )


class InputError(CosimError, ValueError):
    """Other bad input: an unknown geometry name, a bad shard, arrays that
    do not match."""


class RunError(CosimError, RuntimeError):
    """A run that could not be completed: the physics diverged (the message
    names the step, time and cause) or the paper's model is singular on the
    trace."""
