"""The README's table of the claims, written from their declarations.

    python -m nnfbctl.evidence.claims.table [README.md]

rewrites the table between :data:`BEGIN` and :data:`END` (``tests/test_claims.py`` fails while
the README's table differs from what the declarations give)."""

import sys
from pathlib import Path

from nnfbctl.evidence.claims.declared import all_claims

BEGIN = ("<!-- the claims: written from nnfbctl/evidence/claims/ by "
         "`python -m nnfbctl.evidence.claims.table`, checked by tests/test_claims.py -->")
END = "<!-- end of the claims -->"
HEADER = ("| runs | reproduces | claim checked by the tests (threshold and its origin) | figure |\n"
          "| --- | --- | --- | --- |")


def cell(text):
    return text.replace("|", "\\|")


def figure_cell(figure):
    if figure is None:
        return "-"
    path = f"docs/figures/{figure}.png"
    return f'[<img src="{path}" width="140">]({path})'


def row(claim):
    checks = "; ".join(check.text() for check in claim.checks.values())
    return (f"| `{claim.runs}` | {cell(claim.source)} | {cell(claim.setting)}: {cell(checks)} "
            f"| {figure_cell(claim.figure)} |")


def render(claims=None):
    claims = all_claims() if claims is None else claims
    return "\n".join([BEGIN, "", HEADER, *(row(c) for c in claims.values()), "", END])


def section(text):
    """The table as it stands in ``text`` (from :data:`BEGIN` to :data:`END`), or ``None``."""
    start, end = text.find(BEGIN), text.find(END)
    if start < 0 or end < start:
        return None
    return text[start:end + len(END)]


def rewrite(path):
    text = Path(path).read_text()
    current = section(text)
    if current is None:
        raise SystemExit(f"{path}: no table of claims (a line {BEGIN!r} and one {END!r})")
    Path(path).write_text(text.replace(current, render()))


if __name__ == "__main__":
    rewrite(sys.argv[1] if len(sys.argv) > 1 else "README.md")
