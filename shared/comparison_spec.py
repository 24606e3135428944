"""A comparison: designs × operating points at one fidelity, optionally one of the paper's
tables (4, 7 or 8) so that our numbers stand beside the published ones."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationInfo, field_validator, model_validator

from shared.designs import TABLE_1, get_design
from shared.evaluation import DUCT_ANGLE_BOUNDS, HullSpec
from shared.fidelity import PRESETS
from shared.operating import MAX_ANGLE, MAX_POINTS, MAX_SPEED, MIN_SPEED, OperatingPoint
from shared.physics.tables import TableLayout, layout

#: Most designs, speeds and angles one comparison may ask for (each cell is an evaluation).
MAX_DESIGNS = 12
MAX_SPEEDS = 12
MAX_ANGLES = 12


@dataclass(frozen=True)
class Design:
    """A column of a comparison: a named hull, with a duct angle when it carries the propeller."""

    name: str
    hull: HullSpec
    duct_angle: float | None = None

    @classmethod
    def published(cls, name: str, duct_angle: float | None = None) -> Design:
        d = get_design(name)
        return cls(d.name, HullSpec.from_parameters(d.params, name=d.name), duct_angle)


class DesignRef(BaseModel):
    """A Table 1 name, or a labelled hull given by Eq. 1 parameters or an offset table."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    name: str = Field(min_length=1, max_length=40, pattern=r"^[A-Za-z0-9_. +-]+$")
    parameters: dict[str, float] | None = None
    offsets: tuple[tuple[float, float], ...] | None = None

    @model_validator(mode="after")
    def _resolvable(self) -> DesignRef:
        if self.parameters is None and self.offsets is None:
            if self.name.strip().upper() not in TABLE_1:
                raise ValueError(
                    f"{self.name!r} is not in Table 1 ({', '.join(TABLE_1)}); "
                    "give parameters or offsets for a hull of your own"
                )
        else:
            self.hull()
        return self

    def hull(self) -> HullSpec:
        if self.parameters is None and self.offsets is None:
            return HullSpec.from_parameters(get_design(self.name).params, name=self.name)
        return HullSpec(parameters=self.parameters, offsets=self.offsets, name=self.name)


class ComparisonSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    table: Literal["4", "7", "8"] | None = Field(
        default=None, description="the paper's Table 4, 7 or 8: its designs and points"
    )
    designs: list[str | DesignRef] | None = Field(
        default=None, min_length=1, max_length=MAX_DESIGNS, description="Table 1 names or hulls"
    )
    speeds: list[float] | None = Field(
        default=None, min_length=1, max_length=MAX_SPEEDS, description="m/s"
    )
    angles: list[float] | None = Field(
        default=None, min_length=1, max_length=MAX_ANGLES, description="angles of attack, deg"
    )
    duct_angle: float | None = Field(
        default=None,
        ge=DUCT_ANGLE_BOUNDS[0],
        le=DUCT_ANGLE_BOUNDS[1],
        description="evaluate with the ducted propeller at this θ, deg (P3; Table 8: 10)",
    )
    fidelity: str = Field(default="empirical", description="preset name")

    @field_validator("designs")
    @classmethod
    def _known_designs(cls, value: list[str | DesignRef] | None) -> list[str | DesignRef] | None:
        if value is None:
            return None
        for i, item in enumerate(value):
            if isinstance(item, str) and item.strip().upper() not in TABLE_1:
                raise ValueError(
                    f"designs[{i}] = {item!r} is not in Table 1 ({', '.join(TABLE_1)})"
                )
        names = [_name(v) for v in value]
        if len(set(names)) != len(names):
            raise ValueError("design names must not repeat")
        return value

    @field_validator("speeds")
    @classmethod
    def _speeds(cls, value: list[float] | None) -> list[float] | None:
        for i, s in enumerate(value or []):
            if not (math.isfinite(s) and MIN_SPEED < s <= MAX_SPEED):
                raise ValueError(f"speeds[{i}] = {s} is outside ({MIN_SPEED}, {MAX_SPEED}] m/s")
        return value

    @field_validator("angles")
    @classmethod
    def _angles(cls, value: list[float] | None) -> list[float] | None:
        for i, a in enumerate(value or []):
            if not (math.isfinite(a) and abs(a) <= MAX_ANGLE):
                raise ValueError(f"angles[{i}] = {a} is outside [-{MAX_ANGLE}, {MAX_ANGLE}] deg")
        return value

    @field_validator("fidelity")
    @classmethod
    def _fidelity(cls, value: str, info: ValidationInfo) -> str:
        if value not in PRESETS:
            raise ValueError(f"unknown fidelity {value!r}; choose one of {', '.join(PRESETS)}")
        return value

    @model_validator(mode="after")
    def _table_or_matrix(self) -> ComparisonSpec:
        if self.table is not None:
            given = [n for n in ("designs", "speeds", "angles") if getattr(self, n) is not None]
            if given:
                raise ValueError(f"table {self.table} fixes its designs and points; drop {given}")
            if self.duct_angle is not None and self.table != "8":
                raise ValueError(f"table {self.table} is of the bare hull; duct_angle is for 8")
        elif self.designs is None or self.speeds is None:
            raise ValueError("give a table, or designs and speeds")
        else:
            points = len(self.speeds) * len(self.angles or [0.0])
            if points > MAX_POINTS:
                # each design is one evaluation order, held to POST /evaluations' points
                raise ValueError(
                    f"a comparison evaluates each design at most at {MAX_POINTS} operating "
                    f"points (speeds x angles), this one at {len(self.speeds)} x "
                    f"{len(self.angles or [0.0])} = {points}"
                )
        if self.duct_angle is not None and any(a for a in self.angles or []):
            raise ValueError("the ducted propeller is evaluated at 0° only")
        return self

    def layout(self) -> TableLayout | None:
        """The paper table's layout; Table 8 defaults to θ = 10° (the paper gives none)."""
        if self.table is None:
            return None
        return layout(self.table, self.duct_angle if self.duct_angle is not None else 10.0)

    def resolve(self) -> tuple[list[Design], list[OperatingPoint]]:
        table = self.layout()
        if table is not None:
            designs = [Design.published(d, table.duct_angle) for d in table.designs]
            return designs, list(table.points)
        assert self.designs is not None and self.speeds is not None
        designs = [
            Design.published(item, self.duct_angle)
            if isinstance(item, str)
            else Design(item.name, item.hull(), self.duct_angle)
            for item in self.designs
        ]
        points = [
            OperatingPoint(speed=s, angle_of_attack=a)
            for s in self.speeds
            for a in (self.angles or [0.0])
        ]
        return designs, points


def _name(item: str | DesignRef) -> str:
    return item.strip().upper() if isinstance(item, str) else item.name
