"""`tessera bench` refuses bad arguments in one line, exit 2, before any GL work or long run."""

import pytest

from tessera.cli import main


@pytest.mark.parametrize("extra, words", [
    (["--configs", "lighting+bloom"], "--configs: unknown technique 'bloom'"),
    (["--configs", "base,,lighting"], "empty configuration"),
    (["--techniques", "lighting"], "use --configs"),
    (["--out", "{tmp}/missing/r.json"], "folder {tmp}/missing does not exist"),
    (["--csv", "{tmp}"], "is a folder"),
])
def test_refused_in_one_line(tmp_path, capsys, extra, words):
    extra = [e.format(tmp=tmp_path) for e in extra]
    assert main(["bench", "--quiet", *extra]) == 2
    err = capsys.readouterr().err
    assert words.format(tmp=tmp_path) in err and err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize("extra", [["--frames", "0"], ["--duration", "-1"], ["--duration", "nan"],
                                   ["--warmup", "x"], ["--warmup", "-0.5"], ["--soak", "0"], ["--size", "0x10"], ["--timing", "stopwatch"]])
def test_bad_numbers_are_one_line_usage_errors(capsys, extra):
    assert main(["bench", *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"tessera: {extra[0]}: ") and err.count("\n") == 1 and "usage:" not in err


def test_an_interrupted_run_writes_its_complete_rounds_and_exits_130(tmp_path, capsys, monkeypatch):
    import json

    from test_bench_schema import sample_document
    from tessera.commands import bench

    document = sample_document(rounds=2)
    document["settings"]["repeat_requested"] = 5
    document["warnings"] = ["interrupted: 2 of 5 rounds complete; the partial round was dropped"]
    monkeypatch.setattr(bench, "measure", lambda args, plan: document)
    out = tmp_path / "r.json"
    assert main(["bench", "--quiet", "--repeat", "5", "--out", str(out)]) == 130
    captured = capsys.readouterr()
    assert json.loads(out.read_text())["settings"]["repeat"] == 2
    assert captured.err == "tessera: interrupted after 2 of 5 rounds; the complete rounds were kept and written\n"
    assert "warning: interrupted: 2 of 5 rounds complete" in captured.out
