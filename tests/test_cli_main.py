from conftest import run_cli

from lfcs import __version__


def test_version_and_help():
    r = run_cli("--version")
    assert r.code == 0 and __version__ in r.out
    r = run_cli("--help")
    assert r.code == 0 and "schema" in r.out


def test_unknown_command_is_usage_error():
    r = run_cli("no-such-command")
    assert r.code == 2 and "Traceback" not in r.err and "no-such-command" in r.err


def test_schema_check_detects_stale(tmp_path):
    assert run_cli("schema", "--dir", tmp_path).code == 0
    assert run_cli("schema", "--dir", tmp_path, "--check").code == 0
    victim = sorted(tmp_path.iterdir())[0]
    victim.write_text("{}\n")
    r = run_cli("schema", "--dir", tmp_path, "--check")
    assert r.code == 1 and victim.name in r.err
