"""Typed exceptions shared by all layers.

The CLI maps them to exit codes (design contract): ``InputError`` -> 2,
``NumericalError`` (and subclasses) -> 3, ``Interrupted`` -> 128 + signal (130 after
SIGINT, 143 after SIGTERM). Anything else escaping is a bug.
"""

from __future__ import annotations

from typing import Any


class FvkError(Exception):
    """Base class of every error fvkfem raises on purpose."""


class InputError(FvkError):
    """Invalid input: a case key, a CLI argument or inconsistent parameters.

    ``path`` is the key path (e.g. ``"sheet.thickness"``), ``value`` the value given and
    ``allowed`` what is allowed; the message names all three.
    """

    def __init__(self, message: str, path: str | None = None, value: Any = None,
                 allowed: str | None = None):
        self.path = path
        self.value = value
        self.allowed = allowed
        super().__init__(message)


class NumericalError(FvkError):
    """A numerical failure, carrying what a user needs to diagnose it.

    Attributes: ``iterations`` done, last ``residual`` norm, free-form ``details``.
    """

    def __init__(self, message: str, iterations: int | None = None,
                 residual: float | None = None, **details: Any):
        self.iterations = iterations
        self.residual = residual
        self.details = details
        super().__init__(message)


class ConvergenceError(NumericalError):
    """An iterative solver (Newton, BVP collocation, eigensolver) did not converge."""


class ModelValidityError(NumericalError):
    """Parameters outside the model's validity (e.g. no axisymmetric solution exists)."""


class ResolutionError(NumericalError):
    """The discretisation cannot resolve the predicted features (e.g. wrinkles)."""


class BudgetExceeded(NumericalError):
    """A bounded side computation spent its time budget before it finished (``details``:
    ``budget_s``, ``spent_s``); the run's main result is not affected."""


class Interrupted(BaseException):
    """The run was stopped by a signal (SIGINT: Ctrl-C, SIGTERM: a scheduler or ``kill``).

    A BaseException, like KeyboardInterrupt, so no ``except Exception`` on the way swallows
    it. The CLI exits with status 128 + ``signum`` (130 after SIGINT, 143 after SIGTERM),
    distinct from a numerical failure; the run's summary says ``interrupted``.
    """

    def __init__(self, signum: int, message: str = ""):
        self.signum = int(signum)
        super().__init__(message or f"interrupted by signal {self.signum}")
