"""Markdown helpers of every report (the campaign's, the studies'): numbers, intervals and tables as
Markdown text, and a report as a standalone HTML page."""
from __future__ import annotations

import html
import math


def number(x, p: int = 3) -> str:
    """A number to ``p`` significant digits (exponent form below 1e-3 and from 1e5); "n/a" for NaN, the
    text of anything that is not a number."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(x):
        return "n/a"
    if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        return f"{x:.{p}e}"
    return f"{x:.{p}g}"


def finite_number(x, p: int = 3) -> str:
    """As :func:`number`, with "n/a" for infinities too."""
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    if not math.isfinite(x):
        return "n/a"
    return f"{x:.{p}e}" if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5) else f"{x:.{p}g}"


def interval_cell(iv: dict | None, p: int = 3) -> str:
    """A bootstrap interval (analysis.measures.stats.Interval as a dict): ``point [lo, hi]``."""
    if not iv:
        return "n/a"
    if iv.get("n_seeds", 0) < 2 or iv["lo"] != iv["lo"]:
        return f"{number(iv['point'], p)} (1 seed: no interval)"
    return f"{number(iv['point'], p)} [{number(iv['lo'], p)}, {number(iv['hi'], p)}]"


def markdown_table(header: list[str], rows: list[list]) -> list[str]:
    """The lines of a Markdown table (and a blank line after it)."""
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out + [""]


HTML_STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
              "td,th{border:1px solid #999;padding:3px 6px;font-size:90%}img{max-width:100%}")


def markdown_to_html(md: str, title: str = "iceshear report") -> str:
    """The report as a standalone HTML page (Python-Markdown with its tables extension)."""
    import markdown

    body = markdown.markdown(md, extensions=["tables", "sane_lists"], output_format="html")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{HTML_STYLE}</style></head><body>\n{body}\n</body></html>\n")
