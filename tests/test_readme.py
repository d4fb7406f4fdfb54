"""The README's and the user guide's examples run, and the set-up block is what CI extracts."""

import glob
import re
import shlex
from pathlib import Path

import pytest

from emdamper.cli import main

ROOT = Path(__file__).parent.parent
README = (ROOT / "README.md").read_text()
# The guide's pages in the order of its table of contents: later examples
# use what earlier ones made, as a reader going through them would.
GUIDE = [
    ROOT / "docs" / "guide" / f"{page}.md"
    for page in re.findall(
        r"^   ([\w-]+)$", (ROOT / "docs" / "guide" / "index.rst").read_text(), flags=re.M
    )
]


def blocks(language):
    texts = [README, *(page.read_text() for page in GUIDE)]
    return [b for text in texts for b in re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)]


@pytest.mark.slow
def test_python_examples_run_in_order():
    # The examples build on each other, as a reader would run them.
    namespace: dict[str, object] = {}
    for index, block in enumerate(blocks("python")):
        exec(compile(block, f"README example {index}", "exec"), namespace)


def test_setup_block_has_the_two_commands():
    after = README.split("<!-- setup-commands -->", 1)[1]
    commands = re.search(r"```\n(.*?)```", after, flags=re.S).group(1).strip().splitlines()
    assert len(commands) == 2
    assert commands[0].endswith("emdamper report")
    assert "[test]" in commands[1]
    assert commands[1].endswith("pytest")


@pytest.mark.slow
def test_cli_examples_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "my_damper.toml").write_text(
        "[parameters]\nm_eq=10\nc_eq=500\nc_1=1e4\nc_m=20\nk_m=1e5\n"
    )
    guide = (ROOT / "docs" / "guide" / "command-line.md").read_text()
    example = guide.split("```\nemdamper report --output paper-figures", 1)[1].split("```", 1)[0]
    lines = ["emdamper report --output paper-figures", *example.strip().splitlines()]
    for line in lines:
        # expand wildcards as a shell would
        words = shlex.split(line.split("#")[0])
        argv = [m for w in words for m in (sorted(glob.glob(w)) if "*" in w else [w])]
        if argv[:3] == ["python3", "-m", "emdamper"]:
            argv = argv[2:]
        assert argv[0] == "emdamper"
        assert main(argv[1:]) == 0, line
    capsys.readouterr()
