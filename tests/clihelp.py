"""Helpers shared by the CLI tests: run ``ibjps`` in-process and check the one-line user-error contract."""

from __future__ import annotations

from ibjps import cli


def run(capsys, *argv):
    code = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def assert_user_error(code, err, *fragments):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("ibjps: error: ")
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], lines[0]
