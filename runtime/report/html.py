"""HTML rendering of a report: ``report.html`` beside ``report.md`` (``flexsym report --html``).

The Markdown is parsed by markdown-it-py (CommonMark with GFM tables, the parser the report
test checks every table with); figures stay separate PNG files referenced by relative path, so
the folder can be moved or served as it is.
"""
from __future__ import annotations

import html
from pathlib import Path

from ..errors import ConfigError

STYLE = """body { font: 15px/1.5 system-ui, sans-serif; max-width: 1100px; margin: 2em auto;
  padding: 0 1em; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 13px; }
th, td { border: 1px solid #bbb; padding: 3px 8px; text-align: right; }
th { background: #eee; } td:first-child, th:first-child { text-align: left; }
img { max-width: 100%; height: auto; display: block; margin: 1em 0; }
code { background: #f4f4f4; padding: 0 3px; }"""


def markdown_to_html(text: str, title: str) -> str:
    """A standalone HTML page of the Markdown ``text`` (CommonMark + tables).

    Parameters
    ----------
    text : str
        The report's Markdown.
    title : str
        The page title (escaped).

    Returns
    -------
    str
        ``<!DOCTYPE html>`` page; images keep their (relative) ``src``.

    Raises
    ------
    ConfigError
        When markdown-it-py is not installed.
    """
    try:
        from markdown_it import MarkdownIt
    except ImportError:
        raise ConfigError("--html needs markdown-it-py (pip install markdown-it-py)") from None
    body = MarkdownIt("commonmark").enable("table").render(text)
    return (f"<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>\n{STYLE}\n</style>\n</head>\n"
            f"<body>\n{body}</body>\n</html>\n")


def write_html(md_path) -> Path:
    """Write ``report.html`` beside the Markdown file ``md_path``; returns its path.

    Examples
    --------
    >>> write_html("report/CONFIG/report.md")            # doctest: +SKIP
    PosixPath('report/CONFIG/report.html')
    """
    from ..files import write_text_atomic
    md_path = Path(md_path)
    text = md_path.read_text(encoding="utf-8")
    first = next((ln[2:].strip() for ln in text.splitlines() if ln.startswith("# ")),
                 md_path.stem)
    return write_text_atomic(md_path.with_suffix(".html"), markdown_to_html(text, first))
