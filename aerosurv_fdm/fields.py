"""Declaring mission fields: a default plus the bounds the validator enforces.

Why: every section of a mission is a frozen dataclass; the validator in `mission.py` reads
the type hints and this metadata, so a section owner declares a field once and gets strict
checking, error messages and documentation for free.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import field
from typing import Any, TypeVar

T = TypeVar("T")


def param(
    default: Any,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    choices: tuple[Any, ...] | None = None,
    doc: str = "",
) -> Any:
    """A dataclass field with validation metadata (lo/hi inclusive unless lo_open)."""
    meta = {"lo": lo, "hi": hi, "lo_open": lo_open, "choices": choices, "doc": doc}
    if isinstance(default, (list, dict)):
        frozen = tuple(default) if isinstance(default, list) else default
        return field(default_factory=lambda: frozen, metadata=meta)
    return field(default=default, metadata=meta)


def with_sections(cls: type[T]) -> type[T]:
    """Give every field of `cls` typed by a section (a dataclass) and left without a default that section's
    defaults: a mission names each of its sections once. Apply it under `@dataclass`."""
    for name, hint in typing.get_type_hints(cls).items():
        if dataclasses.is_dataclass(hint) and name not in cls.__dict__:
            setattr(cls, name, hint())
    return cls
