"""tools/heartbeat.py: the output passes through, a line comes after a silence, the status passes on."""

from tools import heartbeat


def test_a_silence_gets_its_own_line_and_the_exit_status_passes_on(monkeypatch, capfd):
    monkeypatch.setattr(heartbeat, "SILENCE", 0.3)
    status = heartbeat.run("demo", ["sh", "-c", "echo first; printf '...'; sleep 1; echo second; exit 3"])
    lines = capfd.readouterr().out.splitlines()
    assert status == 3
    assert lines[0] == "first"
    # the row of dots is ended before the heartbeat, which stands on a line of its own
    assert lines[1] == "..."
    assert lines[2].startswith("[demo] still running: ") and lines[2].endswith(" s")
    assert "second" in lines[3:-1]
    assert lines[-1].startswith("[demo] FAILED (exit status 3) in ")


def test_a_talkative_command_gets_no_heartbeat(monkeypatch, capfd):
    monkeypatch.setattr(heartbeat, "SILENCE", 0.5)
    status = heartbeat.run("demo", ["sh", "-c", "for i in 1 2 3 4; do echo $i; sleep 0.2; done"])
    out = capfd.readouterr().out
    assert status == 0
    assert "still running" not in out
    assert out.splitlines() == ["1", "2", "3", "4", out.splitlines()[-1]]
    assert out.splitlines()[-1].startswith("[demo] done in ")
