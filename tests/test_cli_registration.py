"""``finder.cli.main`` adds its sub-commands once, however often it runs in one process."""

from __future__ import annotations

from finder.cli import app, main


def test_sub_commands_are_registered_once(capsys):
    main(["parse", "the towel"])
    groups, commands = len(app.registered_groups), len(app.registered_commands)
    for _ in range(3):
        assert main(["parse", "the towel"]) == 0
    assert (len(app.registered_groups), len(app.registered_commands)) == (groups, commands)
    assert "target: towel" in capsys.readouterr().out
