"""MkDocs hook: ``<!-- system-config-fields -->`` on a page becomes the table of every
`SystemConfig` field (name, type, default, its docstring), read from the source with ``ast`` so
the table cannot drift from the code and building the site imports nothing of the package."""

from __future__ import annotations

import ast
from pathlib import Path

MARKER = "<!-- system-config-fields -->"
SOURCE = Path(__file__).parents[1] / "ris_torchrl" / "envs" / "config.py"


def fields_table(source: str | None = None) -> str:
    """The Markdown table of the dataclass ``SystemConfig``'s fields, in their order."""
    tree = ast.parse(source if source is not None else SOURCE.read_text())
    body = next(node for node in tree.body if isinstance(node, ast.ClassDef) and node.name == "SystemConfig").body
    rows = ["| field | type | default | meaning |", "| --- | --- | --- | --- |"]
    for node, after in zip(body, body[1:] + [None]):
        if not (isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name)):
            continue
        default = ast.unparse(node.value) if node.value is not None else ""
        if default.startswith("field("):  # field(default_factory=lambda: [...]) -> the list
            factory = next((k.value for k in node.value.keywords if k.arg == "default_factory"), None)
            default = ast.unparse(factory.body) if isinstance(factory, ast.Lambda) else default
        doc = ""
        if isinstance(after, ast.Expr) and isinstance(after.value, ast.Constant) and isinstance(after.value.value, str):
            doc = " ".join(after.value.value.split())
        kind = ast.unparse(node.annotation).replace(" | ", " or ")  # a pipe would end the cell
        cells = [f"`{node.target.id}`", f"`{kind}`", f"`{default}`", doc.replace("|", "\\|")]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def on_page_markdown(markdown: str, **kwargs) -> str:
    return markdown.replace(MARKER, fields_table()) if MARKER in markdown else markdown
