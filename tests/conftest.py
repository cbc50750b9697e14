"""Shared fixtures: tires are cached per session (building one is cheap, but not free)."""

from __future__ import annotations

from functools import cache

from fmu_tire import Tire, load_tire
from fmu_tire.table import TireTable


@cache
def tire(name: str, model: str | None = None) -> Tire:
    return Tire(load_tire(name, model=model))


@cache
def table(name: str, model: str | None = None) -> TireTable:
    return TireTable.build(load_tire(name, model=model))
