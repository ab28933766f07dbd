"""The .rcg written by server.gamelog, read back, and the .rcl lines."""

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

from protocol.sexp import parse1
from server.gamelog import Logs, read_rcg
from tests.test_monitor_show import capture_world
from tests.shared import CONFORMANCE

CONF = CONFORMANCE


def _world(tmp_path, **over):
    return capture_world(game_log_dir=str(tmp_path), text_log_dir=str(tmp_path), **over)


def test_rcg_written_and_read_back(tmp_path):
    w = _world(tmp_path, game_log_fixed=True, game_log_fixed_name="g", text_logging=False)
    logs = Logs(w)
    logs.record(w)  # before_kick_off: not logged
    w.change_play_mode("play_on")
    for t in range(5):
        w.time = t
        w.ball.x = t * 0.5
        logs.record(w)
    logs.record(w)  # same cycle twice: logged once
    paths = logs.close(w)
    assert paths == [str(tmp_path / "g.rcg")]
    text = Path(paths[0]).read_text()
    kinds = [k for k, _ in read_rcg(text)]
    assert kinds[:4] == ["header", "server_param", "player_param", "player_type"]
    assert kinds.count("player_type") == 18
    assert kinds.count("show") == 5
    assert kinds[-2:] == ["msg", "team"]
    lines = dict(read_rcg(text))
    assert lines["header"] == "ULG6"
    assert lines["playmode"] == "(playmode 0 play_on)"
    shows = [parse1(line) for k, line in read_rcg(text) if k == "show"]
    assert [s[1] for s in shows] == [0, 1, 2, 3, 4]
    assert shows[3][2] == [["b"], 1.5, 0, 0, 0]
    assert len(shows[0]) == 2 + 1 + 22
    unconnected = shows[0][2 + 1 + 1]  # (l 2): rcssserver's initial body, not zeros
    assert unconnected[0] == ["l", 2] and ["s", 8000, 1, 1, 130600] in unconnected
    assert "(result " in lines["msg"] and "Keepers_0-vs-Takers_0" in lines["msg"]


def test_rcg_lines_have_the_real_logs_shape(tmp_path):
    """Every line kind of ours also occurs in the real ULG6 keepaway log, with the same items."""
    real = read_rcg((CONF / "keepaway_3v2_hand.rcg").read_text())
    w = _world(tmp_path, game_log_fixed=True, game_log_fixed_name="g", text_logging=False)
    logs = Logs(w)
    w.change_play_mode("play_on")
    logs.record(w)
    logs.close(w)
    ours = read_rcg((tmp_path / "g.rcg").read_text())
    real_show = parse1([line for k, line in real if k == "show"][0])
    our_show = parse1([line for k, line in ours if k == "show"][0])
    assert len(real_show) == len(our_show)
    def shape(item):  # sub-list names and the number of bare numbers
        return [x[0] for x in item[1:] if isinstance(x, list)], sum(not isinstance(x, list) for x in item)

    for a, b in zip(real_show[2:], our_show[2:]):
        if a[0] == b[0] and a[2] != 0 and b[2] != 0:  # both enabled: same layout
            assert shape(a) == shape(b)
    assert shape(real_show[2]) == shape(our_show[2])
    real_sp = parse1([line for k, line in real if k == "server_param"][0])
    our_sp = parse1([line for k, line in ours if k == "server_param"][0])
    assert [i[0] for i in real_sp[1:]] == [i[0] for i in our_sp[1:]]


def test_unfixed_log_is_renamed_at_close(tmp_path):
    w = _world(tmp_path, game_log_dated=False, text_log_dated=False)
    logs = Logs(w)
    assert sorted(os.listdir(tmp_path)) == ["incomplete.rcg", "incomplete.rcl"]
    logs.recv_player(w, w.player("l", 1), "(dash 10)")
    logs.referee(w, "play_on")
    logs.close(w)
    assert sorted(os.listdir(tmp_path)) == ["Keepers_0-vs-Takers_0.rcg", "Keepers_0-vs-Takers_0.rcl"]
    assert (tmp_path / "Keepers_0-vs-Takers_0.rcl").read_text() == \
        "0,0\tRecv Keepers_1: (dash 10)\n0,0\t(referee play_on)\n"


def test_log_complete_after_sigterm(tmp_path):
    """A process that closes its logs in a SIGTERM handler leaves a complete .rcg."""
    script = textwrap.dedent(f"""
        import signal, sys, time
        sys.path.insert(0, {str(Path(__file__).resolve().parents[1])!r})
        from server.gamelog import Logs
        from tests.test_monitor_show import capture_world
        w = capture_world(game_log_dir={str(tmp_path)!r}, game_log_fixed=True,
                          game_log_fixed_name="g", text_logging=False)
        logs = Logs(w)
        def stop(*_):
            logs.close(w)
            sys.exit(0)
        signal.signal(signal.SIGTERM, stop)
        w.change_play_mode("play_on")
        while True:
            w.time += 1
            logs.record(w)
            if w.time == 300:
                print("ready", flush=True)
            time.sleep(0.0005 if w.time > 300 else 0)
    """)
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                            start_new_session=True)
    try:
        assert proc.stdout.readline().strip() == b"ready"
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    kinds = [k for k, _ in read_rcg((tmp_path / "g.rcg").read_text())]
    assert kinds.count("show") >= 300 and kinds[-2:] == ["msg", "team"]
