"""How busy the cores are with other work, measured on this machine with real processes."""

from __future__ import annotations

import subprocess
import sys
import time

from errandbot.cores import Contention, cores


def test_other_processes_busy_on_every_core_are_counted() -> None:
    contention = Contention()
    spin = "import time\nend = time.time() + 30\nwhile time.time() < end: pass"
    busy = [subprocess.Popen([sys.executable, "-c", spin]) for _ in cores()]
    try:
        time.sleep(0.3)
        contention.others()  # from here on, the busy ones run the whole window
        time.sleep(1.5)
        others = contention.others()
    finally:
        for process in busy:
            process.kill()
            process.wait()
    assert others is not None and others > 0.7 * len(cores()), others
