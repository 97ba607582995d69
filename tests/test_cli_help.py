"""The help a newcomer reads first: plain text (no reST markup), the top level a complete
sentence; and a typed error no command caught is one line, not a traceback."""

import re
import subprocess
import sys
import tempfile

import pytest

from remeshbench import cli
from remeshbench.errors import InvalidInputError

MARKUP = re.compile(r"``|:(func|class|meth|mod|attr|data|ref):`")


def help_text(*args):
    from remeshbench.bench.isolation import child_environment

    r = subprocess.run([sys.executable, "-m", "remeshbench", *args, "--help"], capture_output=True,
                       text=True, timeout=120, cwd=tempfile.gettempdir(), env=child_environment())
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_top_level_help_is_a_plain_complete_sentence():
    text = help_text()
    assert not MARKUP.search(text)
    body = " ".join(text.split())
    assert " ".join(cli.DESCRIPTION.split()) in body
    # complete sentences: capital or the program's name first, a full stop last, no dangling "and"
    for sentence in re.split(r"(?<=\.)\s+", cli.DESCRIPTION):
        assert sentence.endswith(".") and not sentence.rstrip(".").endswith((" and", " or"))
    assert cli.DESCRIPTION.startswith("remeshbench ")
    assert "COMMAND --help" in text


def _commands():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sorted(sub.choices)


@pytest.mark.parametrize("command", _commands())
def test_every_command_help_is_plain_text(command):
    text = help_text(command)
    assert not MARKUP.search(text), MARKUP.search(text).group(0)


def test_plain_text_drops_rest_roles_and_literals():
    assert cli.plain_text("``remeshbench run``: see :func:`~remeshbench.io.read_mesh` and "
                          ":class:`remeshbench.errors.MeshFileError`, `x`") == (
        "'remeshbench run': see read_mesh and remeshbench.errors.MeshFileError, 'x'")


def test_an_uncaught_typed_error_is_one_line(monkeypatch, capsys):
    import remeshbench.cli.evaluate as evaluate

    def broken(args):
        raise InvalidInputError("the reason, said plainly")

    monkeypatch.setattr(evaluate, "run", broken)
    assert cli.main(["evaluate", "a.obj", "b.obj"]) == 2
    err = capsys.readouterr().err
    assert err == "remeshbench evaluate: InvalidInputError: the reason, said plainly\n"


def test_remesh_help_lists_the_exit_codes():
    text = help_text("remesh")
    for code in range(5):
        assert re.search(rf"^  {code}  ", text, re.M)
    assert "--param KEY=VALUE" in text and "--mkdir" in text and "--memory-mb" in text
