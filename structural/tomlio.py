"""Read TOML sections into frozen dataclasses, with units in the key names.

Each TOML key is spelled once, in the dataclass field it sets: ``interval: float =
key("interval_s", 1.0, default=0.01)``. The section's key table ``toml key -> (field,
factor to SI)`` (:func:`key_table`), the key lists of docstrings (:func:`toml_layout`) and
the key names in error messages (:func:`toml_name`) are derived from those fields. Unknown
keys are refused with a message naming them and listing the allowed ones, and values of the
wrong type are refused naming the key. Factor ``None`` copies the value as it is.

A field's allowed values are declared with it, in the key's own unit (``allowed=above(0)``),
so that one helper, :func:`check_keys`, checks every key and words its message with the key
as written and the value in that key's unit, and ``cavein config`` prints the same ranges
(:func:`describe_keys`). Rules across keys (``d_max > d_min``) stay in the dataclasses'
``__post_init__``, worded with :func:`refuse`.

It lives in ``structural/`` although every config reads with it (the run, strata, study and
moment settings of ``cavein.coupling.config`` as well as the ring's :mod:`cavein.structural.config`): the
ring package stands alone and imports nothing from ``coupling`` (issue 15), so the shared
reader sits on the side that both may import. It needs the standard library only.
"""
from __future__ import annotations

import dataclasses
import math
import numbers
import pathlib
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


TOML, FACTOR, ALLOWED = "toml key", "factor to SI", "allowed"

#: The unit of a key, read off the end of its name (longest first); no suffix: a pure number.
UNIT_SUFFIXES = (("_MPa_per_mm", "MPa/mm"), ("_MPa_per_m", "MPa/m"), ("_N_per_mm", "N/mm"), ("_N_per_m", "N/m"),
                 ("_kg_m3", "kg/m^3"), ("_J_m3", "J/m^3"), ("_m_s2", "m/s^2"), ("_m_s", "m/s"), ("_mm2", "mm^2"),
                 ("_mm", "mm"), ("_deg", "deg"), ("_kpa", "kPa"), ("_kPa", "kPa"), ("_MPa", "MPa"), ("_Pa", "Pa"),
                 ("_N", "N"), ("_m", "m"), ("_s", "s"))


@dataclass(frozen=True)
class Allowed:
    """The values a key allows, in the key's own unit: a number between ``low`` and ``high``
    (``ends``: which of them are allowed, ``"[]"``, ``"[)"``, ``"(]"`` or ``"()"``), a whole
    number, one of ``words``, a switch (true or false), or with ``sequence`` a list of such
    numbers (``increasing``: in increasing order; ``empty``: the list may be empty). ``note``
    says what the range means. Build one with :func:`above`, :func:`at_least`, :func:`within`,
    :func:`whole`, :func:`one_of`, :func:`switch`, :func:`listed`.

    Examples
    --------
    >>> within(0, 1, "[)").describe(""), above(0).describe("mm"), whole(1).describe("")
    ('in [0, 1)', '> 0 mm', 'a whole number >= 1')
    >>> within(0, 1, "[)").admits(1.0), one_of("a", "b").admits("b")
    (False, True)
    >>> listed(at_least(0)).describe("mm^2"), listed(at_least(0)).admits([2.0, 1.0])
    ('a list (may be empty), each >= 0 mm^2', True)
    """

    low: float | None = None
    high: float | None = None
    ends: str = "[]"
    integer: bool = False
    words: tuple[str, ...] = ()
    boolean: bool = False
    sequence: bool = False
    increasing: bool = True
    empty: bool = False
    note: str = ""

    def _number(self, value) -> bool:
        # numbers.Real and Integral: numpy's scalars too, for records built in Python.
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return False
        if self.integer and not isinstance(value, numbers.Integral):
            return False
        if not math.isfinite(value):
            return False
        if self.low is not None and not (value > self.low or (self.ends[0] == "[" and value == self.low)):
            return False
        return self.high is None or value < self.high or (self.ends[1] == "]" and value == self.high)

    def admits(self, value) -> bool:
        """Whether ``value`` (in the key's unit) is allowed."""
        if self.boolean:
            return isinstance(value, bool)
        if self.words:
            return isinstance(value, str) and value in self.words
        if self.sequence:
            items = list(value) if isinstance(value, (list, tuple)) else None
            return items is not None and (bool(items) or self.empty) and all(self._number(v) for v in items) and (
                not self.increasing or all(b > a for a, b in zip(items, items[1:])))
        return self._number(value)

    def describe(self, unit: str) -> str:
        """The range in words, e.g. ``"> 0 mm"``, ``"in [0, 1)"``, ``"'direct' or 'amg'"``."""
        unit = f" {unit}" if unit else ""
        if self.boolean:
            text = "true or false"
        elif self.words:
            text = " or ".join(repr(w) for w in self.words) if len(self.words) <= 3 else (
                "one of " + ", ".join(repr(w) for w in self.words))
        else:
            if self.low is not None and self.high is not None:
                text = f"in {self.ends[0]}{_number_text(self.low)}, {_number_text(self.high)}{self.ends[1]}{unit}"
            elif self.low is not None:
                text = f"{'>=' if self.ends[0] == '[' else '>'} {_number_text(self.low)}{unit}"
            elif self.high is not None:
                text = f"{'<=' if self.ends[1] == ']' else '<'} {_number_text(self.high)}{unit}"
            else:
                text = f"a number{(' in' + unit) if unit else ''}"
            if self.integer:
                text = "a whole number" + ("" if text.startswith("a number") else " " + text)
            if self.sequence:
                text = (f"a {'' if self.empty else 'non-empty '}list{' in increasing order' if self.increasing else ''}"
                        f"{' (may be empty)' if self.empty else ''}, each {text}")
        return text + (f" ({self.note})" if self.note else "")


def above(low: float, note: str = "") -> Allowed:
    """A number > ``low``."""
    return Allowed(low=low, ends="(]", note=note)


def at_least(low: float, note: str = "") -> Allowed:
    """A number >= ``low``."""
    return Allowed(low=low, ends="[]", note=note)


def within(low: float, high: float, ends: str = "[]", note: str = "") -> Allowed:
    """A number between ``low`` and ``high``; ``ends`` as in :class:`Allowed`."""
    return Allowed(low=low, high=high, ends=ends, note=note)


def whole(low: int, high: int | None = None, note: str = "") -> Allowed:
    """A whole number in [``low``, ``high``] (no upper bound when ``high`` is None)."""
    return Allowed(low=low, high=high, ends="[]", integer=True, note=note)


def one_of(*words: str, note: str = "") -> Allowed:
    """One of ``words``."""
    return Allowed(words=tuple(words), note=note)


def switch(note: str = "") -> Allowed:
    """``true`` or ``false`` (a TOML boolean)."""
    return Allowed(boolean=True, note=note)


def listed(item: Allowed, increasing: bool = False, empty: bool = True, note: str = "") -> Allowed:
    """A list whose every value is allowed by ``item`` (a number range); ``increasing``: in
    increasing order; ``empty``: the list may be empty."""
    return dataclasses.replace(item, sequence=True, increasing=increasing, empty=empty, note=note or item.note)


def _number_text(value) -> str:
    return f"{value:.10g}" if isinstance(value, float) else str(value)


def key(toml: str, factor: float | None = 1.0, allowed: Allowed | None = None, **options) -> Any:
    """A dataclass field set by TOML key ``toml`` (its unit in the name), times ``factor`` to SI
    (``None``: the value as it is: words, flags, whole numbers, lists), allowing the values
    ``allowed`` (in the key's unit; a field whose default is None may also be left out).
    ``options`` go to :func:`dataclasses.field` (``default=``, ``default_factory=``)."""
    return dataclasses.field(metadata={TOML: toml, FACTOR: factor, ALLOWED: allowed}, **options)


def key_unit(toml: str) -> str:
    """The unit of TOML key ``toml``, from the end of its name (``""``: a pure number or a word).

    >>> key_unit("cell_mm"), key_unit("kn_N_per_m"), key_unit("max_speed_m_s"), key_unit("friction")
    ('mm', 'N/m', 'm/s', '')
    """
    for suffix, unit in UNIT_SUFFIXES:
        if toml.endswith(suffix):
            return unit
    return ""


def in_key_unit(value: Any, factor: float | None) -> Any:
    """An SI field value as the key's value (divided by ``factor``); lists as lists."""
    if isinstance(value, tuple):
        return [in_key_unit(v, factor) for v in value]
    if factor is None or value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return float(value) / factor


def value_text(value: Any) -> str:
    """A key's value as a user would write it: ``5`` for 5.000000000000001, words quoted."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return _number_text(value) if math.isfinite(value) else repr(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    return repr(value)


def _field(cls, field: str) -> dataclasses.Field:
    for item in dataclasses.fields(cls):
        if item.name == field and TOML in item.metadata:
            return item
    raise KeyError(f"{cls.__name__}.{field} is set by no TOML key")


def setting(instance, field: str) -> str:
    """``section.key = value`` of ``field`` of a config record, the value in the key's unit.

    >>> @dataclasses.dataclass(frozen=True)
    ... class Box:
    ...     SECTION = "domain"
    ...     width: float = key("width_mm", 1e-3, allowed=above(0), default=0.8)
    >>> setting(Box(), "width")
    'domain.width_mm = 800'
    """
    item = _field(type(instance), field)
    value = in_key_unit(getattr(instance, field), item.metadata[FACTOR])
    return f"{type(instance).SECTION}.{item.metadata[TOML]} = {value_text(value)}"


def refuse(instance, field: str, must: str) -> None:
    """Raise the out-of-range error of ``field``: the key as written, its value in its unit,
    and ``must``, what it must be."""
    raise ValueError(f"{setting(instance, field)} is out of range: must be {must}")


def check_keys(instance) -> None:
    """Check every key of a config record against its declared :class:`Allowed` range, in
    the key's unit; the first key out of range raises a ValueError naming it.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Box:
    ...     SECTION = "domain"
    ...     width: float = key("width_mm", 1e-3, allowed=above(0), default=0.8)
    ...     def __post_init__(self):
    ...         check_keys(self)
    >>> Box(width=-0.005)
    Traceback (most recent call last):
    ...
    ValueError: domain.width_mm = -5 is out of range: must be > 0 mm
    """
    for item in dataclasses.fields(instance):
        allowed = item.metadata.get(ALLOWED)
        if allowed is None:
            continue
        value = getattr(instance, item.name)
        if value is None and item.default is None:
            continue  # left out
        shown = in_key_unit(value, item.metadata[FACTOR])
        if not allowed.admits(shown):
            must = allowed.describe(key_unit(item.metadata[TOML]))
            if item.default is None and "left out" not in must:
                must += ", or left out"
            refuse(instance, item.name, must)


def key_table(cls) -> dict[str, tuple[str, float | None]]:
    """``toml key -> (field, factor to SI)`` of the fields of ``cls`` made by :func:`key`, in field order."""
    return {f.metadata[TOML]: (f.name, f.metadata[FACTOR]) for f in dataclasses.fields(cls) if TOML in f.metadata}


def toml_name(cls, field: str) -> str:
    """The full TOML name (``section.key``) of ``field`` of ``cls``, whose ``SECTION`` names its table.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Box:
    ...     SECTION = "domain"
    ...     width: float = key("width_mm", 1e-3, default=1.0)
    >>> toml_name(Box, "width"), key_table(Box)
    ('domain.width_mm', {'width_mm': ('width', 0.001)})
    """
    for name, (field_name, _) in key_table(cls).items():
        if field_name == field:
            return f"{cls.SECTION}.{name}"
    raise KeyError(f"{cls.__name__}.{field} is set by no TOML key")


def toml_layout(*classes, indent: int = 4, width: int = 96) -> str:
    """The ``[section] key, key, ...`` lines of ``classes``, for a docstring's key list."""
    column = indent + max(len(cls.SECTION) for cls in classes) + 3
    lines = []
    for cls in classes:
        words, line = list(key_table(cls)), " " * indent + f"[{cls.SECTION}]"
        line = line.ljust(column)
        for k, word in enumerate(words):
            piece = word + ("," if k < len(words) - 1 else "")
            if len(line) + len(piece) + 1 > width and line.strip():
                lines.append(line.rstrip())
                line = " " * column
            line += piece + " "
        lines.append(line.rstrip())
    return "\n".join(lines)


def read_section(cls, table: Mapping[str, Any] | None, section: str,
                 keys: Mapping[str, tuple[str, float | None]] | None = None):
    """Build ``cls`` from the TOML ``table`` of ``[section]``; fields not given keep their defaults.

    ``keys`` is the section's key table, :func:`key_table` of ``cls`` when left out.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Box:
    ...     width: float = 1.0
    >>> read_section(Box, {"width_mm": 800}, "domain", {"width_mm": ("width", 1e-3)})
    Box(width=0.8)
    >>> read_section(Box, {"wide": 1}, "domain", {"width_mm": ("width", 1e-3)})
    Traceback (most recent call last):
    ...
    ValueError: unknown key 'domain.wide'; allowed keys in [domain]: width_mm
    """
    keys = key_table(cls) if keys is None else keys
    switches = {f.name for f in dataclasses.fields(cls) if isinstance(f.default, bool)}
    table = dict(table or {})
    values = {}
    for key, value in table.items():
        if key not in keys:
            raise ValueError(f"unknown key '{section}.{key}'; allowed keys in [{section}]: "
                             f"{', '.join(keys)}")
        field, factor = keys[key]
        values[field] = _convert(f"{section}.{key}", value, factor, switch=field in switches)
        if _whole_key(cls, field) and isinstance(values[field], float) and values[field].is_integer():
            # TOML's 5.0 is the whole number 5 (a count written with a point).
            values[field] = int(values[field])
    return cls(**values)


def _whole_key(cls, field: str) -> bool:
    """Whether ``field`` of ``cls`` takes a whole number (its :class:`Allowed` says so)."""
    if not dataclasses.is_dataclass(cls):
        return False
    allowed = next((f.metadata.get(ALLOWED) for f in dataclasses.fields(cls) if f.name == field), None)
    return allowed is not None and allowed.integer and not allowed.sequence


def _convert(name: str, value, factor, switch: bool = False):
    # A switch takes true or false only: any other value (the string "false" is truthy)
    # would silently turn it on.
    if switch and not isinstance(value, bool):
        raise ValueError(f"{name}: expected true or false (a TOML boolean, without quotes), got {value!r}")
    if factor is None:
        return tuple(value) if isinstance(value, list) else value
    if isinstance(value, list):
        return tuple(_convert(name, v, factor) for v in value)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return float(value) * factor


def describe_keys(cls, instance=None) -> list[dict[str, str]]:
    """One row per key of ``cls``: ``key`` (``section.key``), ``unit``, ``default`` and
    ``allowed`` as a user writes them, and with ``instance`` its ``value``; what
    ``cavein config`` prints.

    Examples
    --------
    >>> @dataclasses.dataclass(frozen=True)
    ... class Box:
    ...     SECTION = "domain"
    ...     width: float = key("width_mm", 1e-3, allowed=above(0), default=0.8)
    >>> describe_keys(Box, Box(width=0.5))
    [{'key': 'domain.width_mm', 'unit': 'mm', 'default': '800', 'allowed': '> 0 mm', 'value': '500'}]
    """
    rows = []
    for item in dataclasses.fields(cls):
        if TOML not in item.metadata:
            continue
        toml, factor, allowed = item.metadata[TOML], item.metadata[FACTOR], item.metadata.get(ALLOWED)
        default = item.default if item.default is not dataclasses.MISSING else item.default_factory()
        unit = key_unit(toml)
        text = allowed.describe(unit) if allowed is not None else "any"
        if default is None and "left out" not in text:
            text += ", or left out"
        row = {"key": f"{cls.SECTION}.{toml}", "unit": unit or "-",
               "default": "(left out)" if default is None else value_text(in_key_unit(default, factor)),
               "allowed": text}
        if instance is not None:
            value = getattr(instance, item.name)
            row["value"] = "(left out)" if value is None else value_text(in_key_unit(value, factor))
        rows.append(row)
    return rows


def reject_unknown_sections(document: Mapping[str, Any], allowed: set[str]) -> None:
    """Refuse top-level sections that are not in ``allowed``."""
    for name in document:
        if name not in allowed:
            raise ValueError(f"unknown section [{name}]; allowed: {', '.join(sorted(allowed))}")


def read_toml_file(path, what: str = "config file") -> dict:
    """The parsed TOML document of ``path``; a missing file or bad TOML is named in the error."""
    path = pathlib.Path(path)
    if path.is_dir():
        raise ValueError(f"{what} {path} is a directory, not a TOML file")
    if not path.is_file():
        raise FileNotFoundError(f"{what} {path} does not exist")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as error:
        raise ValueError(f"{what} {path} cannot be read: {getattr(error, 'strerror', None) or error}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: not valid TOML: {error}") from None
