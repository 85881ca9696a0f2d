"""report.md → a self-contained report.html, by markdown-it-py.

CommonMark with GitHub tables (consecutive tables stay separate tables, every cell escaped),
an id on every heading, a linked contents list after the title, and every figure embedded as
a base64 PNG read from beside the report, so the page is one file to send.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from markdown_it import MarkdownIt

__all__ = ["render_html", "markdown_to_html"]


def _slug(text: str, used: set) -> str:
    """An HTML id from a heading: lower case, words joined by '-', unique in the page."""
    base = re.sub(r"[^\w]+", "-", text.lower(), flags=re.UNICODE).strip("-") or "section"
    slug, n = base, 2
    while slug in used:
        slug, n = f"{base}-{n}", n + 1
    used.add(slug)
    return slug


def _markdown_parser():
    """CommonMark with GFM tables, raw HTML off (a cell or caption is text, never markup)."""
    md = MarkdownIt("commonmark", {"html": False}).enable("table")

    def image(self, tokens, idx, options, env):
        # embed the PNG written beside the report: the page stays one self-contained file
        token = tokens[idx]
        name = token.attrGet("src") or ""
        alt = html.escape(self.renderInlineAsText(token.children or [], options, env))
        try:
            data = base64.b64encode((env["out_dir"] / name).read_bytes()).decode("ascii")
        except OSError:
            return f"<em>figure {html.escape(name)} missing</em>"
        return f'<img alt="{alt}" src="data:image/png;base64,{data}">'

    md.add_render_rule("image", image)
    return md


def _contents_html(headings) -> str:
    """Nested list of links to the h2 and h3 headings."""
    out, open_sub = ['<nav class="contents"><h2>Contents</h2><ul>'], False
    for level, text, slug in headings:
        if level == 3 and not open_sub:
            out.append("<ul>")
            open_sub = True
        elif level == 2 and open_sub:
            out.append("</ul></li>")
            open_sub = False
        elif level == 2 and len(out) > 1:
            out.append("</li>")
        link = f'<a href="#{slug}">{html.escape(text)}</a>'
        out.append(f"<li>{link}" if level == 2 else f"<li>{link}</li>")
    out.append("</ul></li>" if open_sub else "</li>" if len(out) > 1 else "")
    out.append("</ul></nav>")
    return "".join(out)


def _markdown_html(markdown: str, out_dir: Path, contents: bool = False) -> str:
    """Markdown → HTML by markdown-it-py; headings get ids, ``contents`` adds a linked list of
    the h2/h3 headings after the first h1; images are embedded from ``out_dir``."""
    md = _markdown_parser()
    env = {"out_dir": Path(out_dir)}
    tokens = md.parse(markdown, env)
    used, headings, h1_close = set(), [], None
    for i, token in enumerate(tokens):
        if token.type == "heading_open":
            text = tokens[i + 1].content
            slug = _slug(text, used)
            token.attrSet("id", slug)
            level = int(token.tag[1])
            if level in (2, 3):
                headings.append((level, text, slug))
        elif token.type == "heading_close" and token.tag == "h1" and h1_close is None:
            h1_close = i
    if not contents or h1_close is None:
        return md.renderer.render(tokens, md.options, env)
    return (md.renderer.render(tokens[: h1_close + 1], md.options, env)
            + _contents_html(headings) + "\n"
            + md.renderer.render(tokens[h1_close + 1:], md.options, env))


_CSS = """body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
table{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:left}th{background:#f0f0f0}
img{max-width:100%;border:1px solid #ddd}figure{margin:1em 0}figcaption{font-size:0.9em;color:#555}
code{background:#f4f4f4;padding:0 3px}pre{background:#f6f6f6;padding:8px;overflow-x:auto}
nav.contents{background:#fafafa;border:1px solid #ddd;padding:0.2em 1em;font-size:0.92em}
nav.contents h2{font-size:1.1em}
h3{border-top:1px solid #ddd;padding-top:0.8em;margin-top:1.6em}"""


def markdown_to_html(markdown: str, out_dir=".", contents: bool = False) -> str:
    """An HTML fragment of ``markdown``: headings with ids, images embedded from ``out_dir``,
    and with ``contents`` a linked list of the h2/h3 headings after the first h1."""
    return _markdown_html(markdown, Path(out_dir), contents)


def render_html(markdown: str, out_dir, title: str = "rail_mbs reproduction report") -> str:
    """The whole page: ``markdown`` (report.md) with a contents list and embedded figures."""
    body = _markdown_html(markdown, Path(out_dir), contents=True)
    return "\n".join(["<!DOCTYPE html>", "<html lang=\"en\"><head><meta charset=\"utf-8\">",
                      f"<title>{html.escape(title)}</title>", f"<style>{_CSS}</style>",
                      "</head><body>", body.rstrip(), "</body></html>"]) + "\n"
