"""Nothing a test starts outlives it: not a child in a session of its own, not an orphan whose
parent is gone (the bench and soak tests start their children so)."""

from __future__ import annotations

import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

from tests.conftest import SUBREAPER, descendants, kill_descendants, run_in_group
from tests.soak import alive

# a parent that starts a sleeper in a new session, prints its pid and exits at once
ESCAPE = ("import subprocess, sys; p = subprocess.Popen([sys.executable, '-c', "
          "'import time; time.sleep(60)'], start_new_session=True, stdout=subprocess.DEVNULL, "
          "stderr=subprocess.DEVNULL); print(p.pid, flush=True)")


def test_the_test_process_reaps_orphans():
    assert SUBREAPER, "prctl(PR_SET_CHILD_SUBREAPER) failed: orphans would escape the tests"


def test_run_in_group_kills_what_escaped_into_a_new_session():
    code, out = run_in_group([sys.executable, "-c", ESCAPE], timeout=20)
    assert code == 0, out
    orphan = int(out.split()[0])
    assert not alive(orphan)


def test_an_orphan_in_a_new_session_is_still_found_and_killed():
    before = set(descendants())
    parent = subprocess.run([sys.executable, "-c", ESCAPE], capture_output=True, text=True,
                            timeout=20)
    orphan = int(parent.stdout.split()[0])
    deadline = time.monotonic() + 5
    while orphan not in descendants() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert orphan in descendants(), "the orphan left the test process's tree"
    killed = kill_descendants(keep=before)
    assert orphan in killed and not alive(orphan)
    assert not set(descendants()) - before


def test_run_in_group_calls_at_once_leave_each_other_alone():
    slow = [sys.executable, "-c", "import time; time.sleep(1.5); print('done')"]
    fast = [sys.executable, "-c", ESCAPE]
    with ThreadPoolExecutor(2) as pool:
        a = pool.submit(run_in_group, slow, 20)
        time.sleep(0.3)  # the slow one is running when the fast one ends and cleans up
        b = pool.submit(run_in_group, fast, 20)
        assert b.result()[0] == 0
        assert a.result() == (0, "done\n")
