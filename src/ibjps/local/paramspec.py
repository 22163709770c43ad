"""Parameters declared once, as data: name, type, unit, default, range and meaning.

A parameter is a field of a frozen dataclass declared with :func:`param`::

    controller_frequency: float = param(20.0, unit="Hz", gt=0, doc="how often a velocity command is ...")

:func:`specs` reads a class's fields back as :class:`ParamSpec` rows and :func:`check_fields` (called from
the class's ``__post_init__``) validates every field against its row, so a range is written once and the
check, the YAML file (:func:`params_yaml`), the CLI help (``ibjps params``), the docs page
(:func:`params_markdown`) and the ROS 2 parameter descriptors (:meth:`ParamSpec.ros2_descriptor`) all come
from it. A rule between two parameters (``min_vel_x <= max_vel_x``) stays hand-written in the class's
``__post_init__``; its row carries it as text (``constraint``) for the documentation.

The parameter classes: :class:`~ibjps.local.robot.FourWheelDiffDrive` (group ``robot``),
:class:`~ibjps.local.params.DWAParams` (``dwa``) and :class:`~ibjps.ros.node.NodeParams` (``node``).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
import sys
import textwrap
from dataclasses import dataclass

__all__ = ["ParamSpec", "check_fields", "param", "params_markdown", "params_yaml", "specs"]

_META = "ibjps.param"  # the key of a field's metadata that holds its declaration


@dataclass(frozen=True)
class _Kind:
    """What a field's annotation means for checking and for ROS."""

    number: bool  # a finite number (int or float), or a sequence of them
    integer: bool = False
    sequence: bool = False  # a tuple (a YAML / ROS list), converted to a tuple on the way in
    size: int | None = None  # required length of a sequence
    nullable: bool = False  # None allowed
    ros2_type: str = ""  # the rcl_interfaces/msg/ParameterType constant


#: the field annotations a parameter may have (as written under ``from __future__ import annotations``)
KINDS = {
    "float": _Kind(number=True, ros2_type="PARAMETER_DOUBLE"),
    "int": _Kind(number=True, integer=True, ros2_type="PARAMETER_INTEGER"),
    "str": _Kind(number=False, ros2_type="PARAMETER_STRING"),
    "bool": _Kind(number=False, ros2_type="PARAMETER_BOOL"),
    "tuple[str, ...]": _Kind(number=False, sequence=True, ros2_type="PARAMETER_STRING_ARRAY"),
    "tuple[float, float] | None": _Kind(number=True, sequence=True, size=2, nullable=True,
                                        ros2_type="PARAMETER_DOUBLE_ARRAY"),
}

_FLOAT_MAX = sys.float_info.max
_INT64 = (-(2 ** 63), 2 ** 63 - 1)


def param(default, *, unit: str, doc: str, gt=None, ge=None, lt=None, le=None, or_zero: bool = False,
          choices=None, constraint: str = ""):
    """A dataclass field declaring one parameter: its default, unit (``"1"`` for a plain number, ``""`` for
    a string or flag), meaning, and allowed values: bounds ``gt`` (>), ``ge`` (>=), ``lt`` (<), ``le`` (<=)
    (for a list of numbers, on each number), ``or_zero`` (0 is allowed besides the bounds), ``choices``
    (the only values allowed) and ``constraint`` (a rule with other parameters, as text: the class checks
    it itself)."""
    if not doc.strip():
        raise ValueError("a parameter needs a description")
    if (gt is not None and ge is not None) or (lt is not None and le is not None):
        raise ValueError("a parameter has at most one lower bound (gt or ge) and one upper bound (lt or le)")
    if or_zero and not ((gt is not None and gt >= 0) or (ge is not None and ge > 0)):
        raise ValueError("or_zero needs a lower bound that excludes 0")
    decl = dict(unit=unit, description=" ".join(doc.split()), gt=gt, ge=ge, lt=lt, le=le, or_zero=or_zero,
                choices=None if choices is None else tuple(choices), constraint=constraint)
    return dataclasses.field(default=default, metadata={_META: decl})


@dataclass(frozen=True)
class ParamSpec:
    """One parameter: its ``name``, ``group`` (``robot``, ``dwa``, ``node``), the class that holds it
    (``owner``), its ``type`` (the field's annotation), ``unit``, ``default``, ``description`` and allowed
    values (see :func:`param`)."""

    name: str
    group: str
    owner: str
    type: str
    unit: str
    default: object
    description: str
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    or_zero: bool = False
    choices: tuple | None = None
    constraint: str = ""

    @property
    def kind(self) -> _Kind:
        return KINDS[self.type]

    @property
    def has_range(self) -> bool:
        """True when some values of the right type are refused (bounds or choices)."""
        return self.choices is not None or any(b is not None for b in (self.gt, self.ge, self.lt, self.le))

    # ------------------------------------------------------------------ text
    def _bounds(self, error: bool) -> str:
        lo = (self.gt, "(", ">") if self.gt is not None else (self.ge, "[", ">=") if self.ge is not None else None
        hi = (self.lt, ")", "<") if self.lt is not None else (self.le, "]", "<=") if self.le is not None else None
        if lo and hi:
            return f"in {lo[1]}{lo[0]:g}, {hi[0]:g}{hi[1]}" if error else f"{lo[1]}{lo[0]:g}, {hi[0]:g}{hi[1]}"
        if error and lo == (0, "(", ">"):
            return "positive"
        if error and hi == (0, ")", "<"):
            return "negative"
        b = lo or hi
        if b is None:
            return ""
        text = f"{b[2]} {b[0]:g}"
        return f"0 or {text}" if self.or_zero else text

    def range_text(self) -> str:
        """The allowed values in a few words for tables (``> 0``, ``0 or >= 2``, ``[0, 1]``, ``one of: ...``);
        ``""`` when any value of the type is allowed."""
        parts = []
        if self.choices is not None:
            parts.append("one of: " + ", ".join(str(c) for c in self.choices))
        bounds = self._bounds(error=False)
        if bounds:
            parts.append(f"each {bounds}" if self.kind.sequence else bounds)
        if self.kind.size is not None:
            parts.insert(0, f"{self.kind.size} numbers" + (" or null" if self.kind.nullable else ""))
        if self.constraint:
            parts.append(self.constraint)
        return ", ".join(parts)

    # ------------------------------------------------------------------ checking
    def check(self, value, label: str, to_float: bool = False):
        """``value`` if it is an allowed value of this parameter (a list becomes a tuple; with ``to_float``
        a number or numeric string becomes a float), else ``ValueError`` naming ``label`` and the
        parameter: ``"DWA parameter sim_time must be positive, got -1"``."""
        where = f"{label} parameter {self.name}"
        kind = self.kind
        if kind.sequence:
            if value is None and kind.nullable:
                return None
            if isinstance(value, str):
                value = (value,)
            try:
                items = tuple(float(v) if kind.number else str(v) for v in value)
            except (TypeError, ValueError):
                raise ValueError(f"{where} must be a list of {'numbers' if kind.number else 'names'}, "
                                 f"got {value!r}") from None
            if kind.size is not None and len(items) != kind.size:
                raise ValueError(f"{where} must be {self.range_text()}, got {value!r}")
            for v in items if kind.number else ():
                try:
                    self._check_number(v, where, value)
                except ValueError:
                    raise ValueError(f"{where} must be {self.range_text()}, got {value!r}") from None
            return items
        if kind.number:
            if to_float and not kind.integer:
                try:
                    value = float(value)
                except (TypeError, ValueError):
                    raise ValueError(f"{where} must be a finite number, got {value!r}") from None
            self._check_number(value, where, value)
        if self.choices is not None and value not in self.choices:
            raise ValueError(f"{where} must be one of {', '.join(map(str, self.choices))}, got {value!r}")
        return value

    def _check_number(self, v, where: str, shown) -> None:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{where} must be a finite number, got {shown!r}")
        if self.kind.integer and int(v) != v:
            raise ValueError(f"{where} must be an integer, got {shown!r}")
        if self.or_zero and v == 0:
            return
        if ((self.gt is not None and not v > self.gt) or (self.ge is not None and not v >= self.ge)
                or (self.lt is not None and not v < self.lt) or (self.le is not None and not v <= self.le)):
            raise ValueError(f"{where} must be {self._bounds(error=True)}, got {shown!r}")

    def accepts(self, value) -> bool:
        """True when :meth:`check` takes ``value`` (rules with other parameters aside)."""
        try:
            self.check(value, "")
        except ValueError:
            return False
        return True

    # ------------------------------------------------------------------ ROS 2
    def ros2_descriptor(self) -> dict:
        """This parameter as the fields of ``rcl_interfaces/msg/ParameterDescriptor`` (plain data, no ROS
        import): ``name``, ``type`` (the ``ParameterType`` constant's name), ``description`` (with the
        unit), ``additional_constraints`` (the range in words), ``read_only``, ``floating_point_range`` /
        ``integer_range`` (a list of at most one ``{from_value, to_value, step}``), plus ``default`` (for
        ``declare_parameter``; not a descriptor field). A ROS range is closed at both ends: an open bound
        becomes the next representable value (``> 0`` is ``[5e-324, max]`` for a float, ``[1, ...]`` for
        an integer); ``0 or >= 2`` becomes its hull ``[0, ...]`` (the words say the rest); numbers
        without a bound get the whole finite range (a ROS value must be finite here too)."""
        kind = self.kind
        unit = f" [{self.unit}]" if self.unit and self.unit != "1" else ""
        out = {"name": self.name, "type": kind.ros2_type, "description": self.description + unit,
               "additional_constraints": self.range_text(), "read_only": False,
               "floating_point_range": [], "integer_range": [],
               "default": list(self.default) if isinstance(self.default, tuple) else self.default}
        if kind.number and not kind.sequence:
            if kind.integer:
                lo = _INT64[0] if self.gt is None and self.ge is None else (
                    math.floor(self.gt) + 1 if self.gt is not None else math.ceil(self.ge))
                hi = _INT64[1] if self.lt is None and self.le is None else (
                    math.ceil(self.lt) - 1 if self.lt is not None else math.floor(self.le))
                if self.or_zero:
                    lo, hi = min(lo, 0), max(hi, 0)
                out["integer_range"] = [{"from_value": int(lo), "to_value": int(hi), "step": 0}]
            else:
                lo = (math.nextafter(float(self.gt), math.inf) if self.gt is not None
                      else float(self.ge) if self.ge is not None else -_FLOAT_MAX)
                hi = (math.nextafter(float(self.lt), -math.inf) if self.lt is not None
                      else float(self.le) if self.le is not None else _FLOAT_MAX)
                if self.or_zero:
                    lo, hi = min(lo, 0.0), max(hi, 0.0)
                out["floating_point_range"] = [{"from_value": lo, "to_value": hi, "step": 0.0}]
        return out


@functools.cache
def _rows(cls) -> tuple[ParamSpec, ...]:
    out = []
    for f in dataclasses.fields(cls):
        decl = f.metadata.get(_META)
        if decl is None:
            raise TypeError(f"{cls.__name__}.{f.name} is not declared with ibjps.local.paramspec.param()")
        if f.type not in KINDS:
            raise TypeError(f"{cls.__name__}.{f.name}: parameter type {f.type!r} is not one of {', '.join(KINDS)}")
        out.append(ParamSpec(name=f.name, group="", owner=cls.__name__, type=f.type, default=f.default, **decl))
    return tuple(out)


def specs(cls, group: str) -> list[ParamSpec]:
    """The :class:`ParamSpec` of every field of the parameter dataclass ``cls``, in field order, in group
    ``group``. A field not declared with :func:`param`, or with a type :data:`KINDS` does not know, is a
    ``TypeError``."""
    return [dataclasses.replace(row, group=group) for row in _rows(cls)]


def check_fields(obj, label: str, to_float: bool = False) -> None:
    """Validate every field of the frozen parameter dataclass ``obj`` against its :class:`ParamSpec`
    (replacing a value :meth:`ParamSpec.check` converts, e.g. a list into a tuple; with ``to_float`` a
    number into a float). Call it first in ``__post_init__``; ``label`` starts the error message
    (``"DWA"``: "DWA parameter x must be ...")."""
    for spec in _rows(type(obj)):
        value = getattr(obj, spec.name)
        checked = spec.check(value, label, to_float)
        if checked is not value:
            object.__setattr__(obj, spec.name, checked)


# --------------------------------------------------------------------------- text generated from the rows
def format_value(v) -> str:
    """A default as YAML writes it: ``null``, ``true``, ``[0.6, 0.3]``, ``ibjps``, ``0.1``."""
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, tuple):
        return "[" + ", ".join(format_value(x) for x in v) + "]"
    if isinstance(v, str):
        return v
    return repr(v)


def _tag(spec: ParamSpec) -> str:
    bits = [b for b in (spec.unit, spec.range_text()) if b]
    return f"[{'; '.join(bits)}] " if bits else ""


def params_yaml(rows, header: list[str], titles: dict[str, str], width: int = 110) -> str:
    """A YAML file of ``name: default`` for ``rows``, each after comment lines with its unit, range and
    meaning, a ``# --- title`` line before each group (``titles``: group -> title)."""
    out = [f"# {line}" if line else "#" for line in header]
    group = None
    for spec in rows:
        if spec.group != group:
            group = spec.group
            out += ["", f"# --- {titles.get(group, group)}"]
        out += [f"# {line}" for line in textwrap.wrap(_tag(spec) + spec.description, width)]
        out.append(f"{spec.name}: {format_value(spec.default)}")
    return "\n".join(out) + "\n"


def _md(text: str) -> str:
    """reST-flavoured docstring text as Markdown table-cell text."""
    text = re.sub(r":(?:meth|func|class|mod|attr):`~?([^`]+)`", r"`\1`", text).replace("``", "`")
    return text.replace("|", "\\|")


def params_markdown(rows, intro: str, titles: dict[str, str]) -> str:
    """A Markdown page of ``rows``: ``intro``, then a table per group (``## title``) of name, default, unit,
    range and meaning."""
    out = [intro.rstrip()]
    group = None
    for spec in rows:
        if spec.group != group:
            group = spec.group
            out += ["", f"## {titles.get(group, group)}", "", "| name | default | unit | range | meaning |",
                    "|---|---|---|---|---|"]
        default = "`" + (format_value(spec.default) or '""') + "`"
        out.append(f"| `{spec.name}` | {default} | {_md(spec.unit)} | {_md(spec.range_text()) or 'any'} "
                   f"| {_md(spec.description)} |")
    return "\n".join(out) + "\n"
