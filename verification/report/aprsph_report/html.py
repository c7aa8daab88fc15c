"""Render the report blocks as one static HTML page (report.html) with PNGs linked by relative path."""

from html import escape
from urllib.parse import quote

from .document import FLAGGED, Heading, Image, Links, Para, Table

STYLE = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.9em}
th,td{border:1px solid #bbb;padding:0.2em 0.5em;text-align:left;vertical-align:top}
th{background:#eee}td.flag{background:#fdd;color:#900;font-weight:bold}
figure{margin:1em 0}img{max-width:100%}figcaption{font-size:0.9em;color:#555}
p.links a{margin-right:0.8em}"""


def cell(text, tag="td"):
    text = str(text)
    flag = ' class="flag"' if tag == "td" and text in FLAGGED else ""
    return f"<{tag}{flag}>{escape(text)}</{tag}>"


def table(block):
    if not block.rows:
        return "<p><em>(none)</em></p>"
    head = "<tr>" + "".join(cell(h, "th") for h in block.headers) + "</tr>"
    body = "\n".join("<tr>" + "".join(cell(c) for c in row) + "</tr>" for row in block.rows)
    return f"<table>\n<thead>{head}</thead>\n<tbody>\n{body}\n</tbody>\n</table>"


def href(target):
    """A link target: '#anchor' as it is, a relative path percent-encoded (slashes kept)."""
    return escape(target if target.startswith("#") else quote(target), quote=True)


def render_block(block):
    if isinstance(block, Heading):
        ident = f' id="{escape(block.anchor, quote=True)}"' if block.anchor else ""
        return f"<h{block.level}{ident}>{escape(block.text)}</h{block.level}>"
    if isinstance(block, Links):
        links = " ".join(f'<a href="{href(target)}">{escape(label)}</a>' for label, target in block.links)
        return f'<p class="links">{escape(block.text)} {links}</p>'
    if isinstance(block, Para):
        return f"<p>{escape(block.text)}</p>" if block.text else ""
    if isinstance(block, Table):
        return table(block)
    if isinstance(block, Image):
        return (f'<figure><img src="{href(block.path)}" alt="{escape(block.caption, quote=True)}">'
                f"<figcaption>{escape(block.caption)}</figcaption></figure>")
    raise TypeError(f"unknown block {block!r}")


def render(blocks):
    """The whole HTML page."""
    body = "\n".join(part for part in (render_block(b) for b in blocks) if part)
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>aprsph verification report</title>\n<style>\n{STYLE}\n</style>\n</head>\n"
            f"<body>\n{body}\n</body>\n</html>\n")
