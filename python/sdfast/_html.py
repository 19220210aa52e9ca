"""Reports as HTML tables in Jupyter: ``_repr_html_`` from a report's ``as_dict()`` (its
JSON-ready form), so that the notebook shows what ``--json`` writes. Arrays and dicts that a
function returns stay as they are; only the report classes carry this."""

from __future__ import annotations

import html
from typing import TYPE_CHECKING, Any

#: Items of a list shown before it is summarized.
_SHOWN = 12


def _cell(value: Any, depth: int) -> str:
    if isinstance(value, dict):
        return _table(value, depth + 1) if depth < 3 else f"{{{len(value)} keys}}"
    if isinstance(value, list):
        if value and all(isinstance(v, dict) for v in value) and depth < 3:
            return _rows(value, depth + 1)
        if len(value) > _SHOWN or any(isinstance(v, (list, dict)) for v in value):
            return f"[{len(value)} values]"
        return html.escape(", ".join(_scalar(v) for v in value))
    return html.escape(_scalar(value))


def _scalar(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _table(doc: dict[str, Any], depth: int = 0) -> str:
    body = "".join(f"<tr><th style='text-align:left'>{html.escape(str(k))}</th><td>{_cell(v, depth)}</td></tr>" for k, v in doc.items())
    return f"<table>{body}</table>"


def _rows(items: list[dict[str, Any]], depth: int) -> str:
    """A list of objects as one table: a row each, a column per key."""
    keys = list(dict.fromkeys(k for item in items for k in item))
    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = "".join("<tr>" + "".join(f"<td>{_cell(item.get(k), depth)}</td>" for k in keys) + "</tr>" for item in items)
    return f"<table><tr>{head}</tr>{body}</table>"


# Units of the reports' fields, by the name of their key in ``as_dict()``; Delta values and
# shares are fractions there, shown as percentages.
_SECONDS = {"t0", "t0_min", "t0_max", "tp_mean", "tp_min", "tp_max", "tp_mean_se", "time", "delay", "makespan",
            "free_makespan", "closest_time", "arrival", "idle_time", "idle_needed", "ideal", "simulated", "turn",
            "t0_mean", "free", "safe"}  # fmt: skip
_METRES = {"separation", "min_separation", "safety_distance", "standby", "start", "target", "via", "x", "reach"}
_PERCENT = {"delta_avg", "delta_min", "delta_max", "faster_share", "delta_avg_se", "delta", "saving"}
_SPEEDS = {"speed", "max_speed", "leader_speed", "min_speed", "return_speed"}
_JOULES = {"energy", "e0", "ep", "energy_saved"}


def _unit(key: str) -> str:
    for keys, unit in ((_SECONDS, " s"), (_METRES, " m"), (_SPEEDS, " m/s"), (_JOULES, " J")):
        if key in keys:
            return unit
    return ""


def _short(key: str, value: Any) -> str:
    """One field for a text repr: numbers to 6 figures with their unit, lists summarized."""
    if isinstance(value, bool) or value is None:
        return "-" if value is None else str(value)
    if isinstance(value, float):
        if key in _PERCENT:
            return f"{100 * value:.2f} %"
        return f"{value:.6g}{_unit(key)}"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, list):
        if value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value) and len(value) <= 3:
            return "(" + ", ".join(f"{v:.6g}" for v in value) + ")" + _unit(key)
        if value and all(isinstance(v, str) for v in value) and len(value) <= _SHOWN:
            return ", ".join(value)
        if value and all(isinstance(v, dict) for v in value):
            keys = list(dict.fromkeys(k for v in value for k in v))
            return f"{len(value)} entries ({', '.join(keys[:6])}{', ...' if len(keys) > 6 else ''})"
        return f"[{len(value)} values]"
    if isinstance(value, dict):
        return f"{{{', '.join(list(value)[:6])}{', ...' if len(value) > 6 else ''}}}"
    return str(value)


def text_report(name: str, doc: dict[str, Any]) -> str:
    """A report in a few lines: its name, then a field a line (nested reports one level deep,
    longer lists by their length)."""
    lines = [name]
    for key, value in doc.items():
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value) and len(value) <= _SHOWN:
            lines.append(f"  {key}:")
            for i, item in enumerate(value):
                label = item.get("name", i + 1)
                fields = [(k, v) for k, v in item.items() if k != "name" and not isinstance(v, (list, dict))]
                lines.append(f"    {label}: " + ", ".join(f"{k} {_short(k, v)}" for k, v in fields[:8]))
        elif isinstance(value, dict) and value and not all(isinstance(v, dict) for v in value.values()):
            inner = ", ".join(f"{k} {_short(k, v)}" for k, v in list(value.items())[:8])
            lines.append(f"  {key}: {inner}{', ...' if len(value) > 8 else ''}")
        else:
            lines.append(f"  {key}: {_short(key, value)}")
    return "\n".join(lines)


class HtmlReport:
    """Mixin of the report dataclasses: an HTML table of ``as_dict()`` in Jupyter, and a
    short text of it as the repr (units with the numbers; the dataclasses take
    ``repr=False``)."""

    if TYPE_CHECKING:

        def as_dict(self) -> dict[str, Any]: ...

    def _repr_html_(self) -> str:
        return f"<div><strong>{html.escape(type(self).__name__)}</strong>{_table(self.as_dict())}</div>"

    def __repr__(self) -> str:
        return text_report(type(self).__name__, self.as_dict())
