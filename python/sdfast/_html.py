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


class HtmlReport:
    """Mixin of the report dataclasses: an HTML table of ``as_dict()`` in Jupyter."""

    if TYPE_CHECKING:

        def as_dict(self) -> dict[str, Any]: ...

    def _repr_html_(self) -> str:
        return f"<div><strong>{html.escape(type(self).__name__)}</strong>{_table(self.as_dict())}</div>"
