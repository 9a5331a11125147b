"""Typed exceptions shared by all layers.

The CLI maps them to exit codes (design contract): ``InputError`` -> 2,
``NumericalError`` (and subclasses) -> 3. Anything else escaping is a bug.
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
