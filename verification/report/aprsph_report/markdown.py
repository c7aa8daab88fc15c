"""Render the report blocks as GitHub-flavoured Markdown (report.md)."""

from .document import FLAGGED, Heading, Image, Links, Para, Table


def cell(text):
    """A table cell: pipes and angle brackets escaped, newlines flattened, failures in bold."""
    text = str(text).replace("|", "\\|").replace("<", "&lt;").replace(">", "&gt;").replace("\n", " ")
    return f"**{text}**" if text in FLAGGED else text


def table(block):
    lines = ["| " + " | ".join(cell(h) for h in block.headers) + " |",
             "|" + "|".join("---" for _ in block.headers) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in block.rows]
    return "\n".join(lines)


def render_block(block):
    if isinstance(block, Heading):
        return "#" * block.level + " " + block.text
    if isinstance(block, Para):
        return block.text
    if isinstance(block, Links):
        # Markdown viewers make their own heading ids, so only links to files are kept as links.
        return block.text + " " + ", ".join(f"[{label}]({target})" if not target.startswith("#") else label
                                            for label, target in block.links)
    if isinstance(block, Table):
        return table(block) if block.rows else "_(none)_"
    if isinstance(block, Image):
        return f"![{block.caption}]({block.path})\n\n_{block.caption}_"
    raise TypeError(f"unknown block {block!r}")


def render(blocks):
    """The whole Markdown document."""
    return "\n\n".join(render_block(b) for b in blocks if not (isinstance(b, Para) and not b.text)) + "\n"
