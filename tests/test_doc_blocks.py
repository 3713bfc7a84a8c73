"""The figures the docs quote are what the tools print today (tools/doc_blocks.py), and the
docs' TOML is TOML."""

from __future__ import annotations

import importlib.util
import re
import shlex
import sys
import tomllib

import pytest

from rcsmflc.resources import ROOT

_spec = importlib.util.spec_from_file_location("doc_blocks", ROOT / "tools" / "doc_blocks.py")
doc_blocks = importlib.util.module_from_spec(_spec)
sys.modules["doc_blocks"] = doc_blocks  # its dataclass looks itself up there
_spec.loader.exec_module(doc_blocks)

ALL_BLOCKS = [b for path in doc_blocks.FILES for b in doc_blocks.blocks(path)]


def _toml_blocks():
    for path in doc_blocks.FILES:
        lines = path.read_text(encoding="utf-8").splitlines()
        for i, line in enumerate(lines):
            if line.strip() == "```toml":
                j = next(k for k in range(i + 1, len(lines)) if lines[k].startswith("```"))
                yield pytest.param("\n".join(lines[i + 1:j]), id=f"{path.name}:{i + 1}")


@pytest.mark.parametrize("text", list(_toml_blocks()))
def test_every_toml_block_in_the_docs_parses(text):
    """A ```toml block in README.md or docs/ is valid TOML, as a user who copies it expects."""
    tomllib.loads(text)


def test_a_moved_figure_is_stale_and_another_cpus_last_digit_is_not():
    """The comparison fails on a figure that moved (0.896 s quoted, 0.798 s measured) or on
    changed words, and passes a difference in the 12th digit."""
    quoted = "| rover.xml | 0 / 0.896 / 0 | 0.081 |"
    assert doc_blocks.differences(quoted, "| rover.xml | 0 / 0.798 / 0 | 0.081 |")
    assert doc_blocks.differences(quoted, "| rover.urdf | 0 / 0.896 / 0 | 0.081 |")
    assert not doc_blocks.differences("0.8960000000001 and 3.7e-07",
                                      "0.8960000000002 and 3.7000000001e-07")


def test_every_generated_block_names_a_tool_of_the_checkout():
    """Each generated block's command runs a script of tools/ that exists, so `doc_blocks.py
    --write` can regenerate every block."""
    assert ALL_BLOCKS, "no generated blocks found"
    for block in ALL_BLOCKS:
        argv = shlex.split(block.command)
        assert argv[0] == "python" and (ROOT / argv[1]).is_file(), block.where


@pytest.mark.slow
@pytest.mark.parametrize("block", [b for b in ALL_BLOCKS if b.cheap],
                         ids=lambda b: f"{b.where} {b.command.split()[1]}")
def test_a_quoted_figure_is_what_its_tool_prints_today(block):
    """Rerun, the block's tool prints the same text with every number within 2 % (or 1e-4) of
    the one quoted: no figure in the docs has gone stale."""
    assert doc_blocks.differences(block.body, doc_blocks.output(block.command)) == []


def _results_section(text: str) -> str:
    start = text.index("\n## Results\n")
    end = text.index("\n## ", start + 1)
    return text[start:end]


def test_every_decimal_figure_of_the_readmes_results_is_one_docs_results_md_holds():
    """README's Results quote docs/results.md, whose tables its tools print: a decimal figure
    (17.2, 0.96, 1.8e-6, ...) the README gives that results.md does not hold has gone stale."""
    readme = _results_section((ROOT / "README.md").read_text(encoding="utf-8"))
    results = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    held = {float(n) for n in re.findall(r"\d+\.\d+(?:e-?\d+)?", results)}
    quoted = {float(n) for n in re.findall(r"\d+\.\d+(?:e-?\d+)?", readme)}
    assert quoted, "no figures found in README's Results"
    assert sorted(quoted - held) == []
