"""The documentation: the README stays a front page, every relative link in it and in docs/
resolves, the README's test command is the one CI runs, and its Python API snippet works."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))

_FENCE = re.compile(r"^\s*(```|~~~)")
_LINK = re.compile(r"!?\[(?:[^\]\\]|\\.)*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1")


def _prose_lines(text: str) -> list[str]:
    """The lines outside fenced code blocks, inline code spans removed."""
    lines, fenced = [], False
    for line in text.splitlines():
        if _FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            lines.append(_CODE_SPAN.sub("", line))
    return lines


def _slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation but - and _ dropped, spaces to -."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link's text only
    text = text.strip().lower()
    text = "".join(ch for ch in text if ch.isalnum() or ch in " -_")
    return text.replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    """Every heading's anchor in a markdown file (repeats get -1, -2, ... as on GitHub)."""
    seen: dict[str, int] = {}
    out = set()
    fenced = False
    for line in path.read_text(encoding="utf-8").splitlines():
        if _FENCE.match(line):
            fenced = not fenced
            continue
        m = None if fenced else re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            slug = _slug(m.group(1))
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            out.add(slug if n == 0 else f"{slug}-{n}")
    return out


def _relative_links(path: Path) -> list[str]:
    links = []
    for line in _prose_lines(path.read_text(encoding="utf-8")):
        for target in _LINK.findall(line):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target, re.IGNORECASE):  # http:, mailto:, ...
                continue
            links.append(target)
    return links


def _code_blocks(text: str, lang: str) -> list[tuple[int, str]]:
    """(line index of the opening fence, body) of every ```lang block."""
    blocks, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        if lines[i].strip() == f"```{lang}":
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            blocks.append((i, "\n".join(lines[i + 1:j])))
            i = j
        i += 1
    return blocks


def test_readme_is_a_front_page():
    """The README is at most 250 lines: the reference lives in docs/."""
    n = len(README.read_text(encoding="utf-8").splitlines())
    assert n <= 250, f"README.md has {n} lines"


def test_every_relative_link_resolves():
    """Every relative link (and image) in README.md and docs/*.md names an existing file, and
    its #anchor, if any, a heading of that file."""
    assert DOCS, "no docs/*.md"
    broken = []
    for page in [README, *DOCS]:
        for target in _relative_links(page):
            file_part, _, anchor = target.partition("#")
            dest = (page.parent / file_part).resolve() if file_part else page
            if not dest.exists():
                broken.append(f"{page.relative_to(ROOT)}: {target} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
                broken.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert not broken, "\n".join(broken)


def test_docs_pages_are_linked_from_the_readme():
    """Every docs page is reachable from the front page."""
    linked = {(README.parent / t.partition("#")[0]).resolve() for t in _relative_links(README)}
    missing = [p.name for p in DOCS if p.resolve() not in linked]
    assert not missing, f"docs pages not linked from README.md: {missing}"


def test_readme_test_command_is_what_ci_runs():
    """The README's quick-start test command is, character for character, the last command of
    .ci/run (CI runs exactly what a newcomer is told to type)."""
    ci = [line.strip() for line in (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()]
    ci = [line for line in ci if line and not line.startswith("#")]
    text = README.read_text(encoding="utf-8")
    start = text.index("## Quick start")
    end = text.index("\n## ", start + 1)
    commands = [body.strip() for _, body in _code_blocks(text[start:end], "bash")]
    tests = [c for c in commands if "pytest" in c]
    assert len(tests) == 1, commands
    assert tests[0] == ci[-1]


def test_readme_api_snippet_holds_the_set_point_through_the_load_step():
    """The README's Python API snippet runs as printed, and the RC-SMFLC it builds holds the
    first-order lag at its set-point: 7.5 s after the load step took 0.5 off the input, y is
    back within 2 % of 5.0 with no model of the plant or of the load."""
    text = README.read_text(encoding="utf-8")
    start = text.index("## Python API")
    end = text.index("\n## ", start + 1)
    blocks = _code_blocks(text[start:end], "python")
    assert len(blocks) == 1, "one ```python block under the API heading"
    namespace: dict = {}
    exec(compile(blocks[0][1], "README.md (Python API)", "exec"), namespace)
    assert abs(namespace["y"] - 5.0) <= 0.02 * 5.0, namespace["y"]
    assert 0.0 <= namespace["u"] <= 10.0
    assert namespace["load"] == -0.5  # the loop ran past the load step
