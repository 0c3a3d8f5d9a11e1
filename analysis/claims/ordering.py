"""A row of ensemble means as the page prints it, with the order the data have between
neighbours (C6, C13): a typed-in "<" would claim an order the numbers may not show."""
from __future__ import annotations


def relation(a: float | None, b: float | None, fmt: str) -> str:
    """"<", ">" or "=" between two means; "≈" where they differ below the printed digits (a
    sign there would rest on digits the page does not show); "," where one is missing."""
    if a is None or b is None:
        return ","
    if a == b:
        return "="
    if fmt.format(a) == fmt.format(b):
        return "≈"
    return "<" if a < b else ">"


def ordered_row(row: dict, fmt: str = "{:.3g}") -> str:
    """"name value rel name value …" over the row's items in their order."""
    items = list(row.items())
    text = lambda v: "–" if v is None else fmt.format(v)
    out = f"{items[0][0]} {text(items[0][1])}" if items else ""
    for (_, a), (n, b) in zip(items, items[1:]):
        rel = relation(a, b, fmt)
        out += (", " if rel == "," else f" {rel} ") + f"{n} {text(b)}"
    return out
