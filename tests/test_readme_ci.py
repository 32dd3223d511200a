"""The README's two commands are the ones CI runs."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands():
    text = (ROOT / "README.md").read_text()
    return re.findall(r"^pip install[^\n]*$", text, flags=re.M)


def test_readme_has_exactly_two_commands_install_and_test():
    commands = _readme_commands()
    assert len(commands) == 2, commands
    assert commands[0] == "pip install -e . && rigidring demo"
    assert commands[1] == "pip install -e '.[test]' && pytest"


def test_ci_runs_readme_test_command_verbatim():
    ci = (ROOT / ".ci" / "run").read_text()
    assert _readme_commands()[1] in ci.splitlines()
