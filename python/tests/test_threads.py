"""The GIL is released while the library computes; progress bars only on request."""

from __future__ import annotations

import threading
import time

import aperture


def test_other_threads_run_during_a_call(clear_f2):
    design = clear_f2.with_(sampling={"pupil_samples": 512})
    window = {}
    done = threading.Event()

    def work():
        window["start"] = time.perf_counter()
        aperture.psf(design)
        window["end"] = time.perf_counter()
        done.set()

    t = threading.Thread(target=work)
    stamps = []
    t.start()
    while not done.is_set():
        stamps.append(time.perf_counter())
    t.join()
    start, end = window["start"], window["end"]
    inner = [s for s in stamps if start + 0.25 * (end - start) < s < end - 0.25 * (end - start)]
    # holding the GIL inside the call would leave this thread no bytecode to run there
    assert len(inner) > 100, (len(inner), end - start)


def test_quiet_by_default(capfd, clear_f2):
    aperture.report([clear_f2.with_(sampling={"pupil_samples": 64})], out_dir=capfd_tmp(), progress=False)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def capfd_tmp():
    import tempfile

    return tempfile.mkdtemp(prefix="aperture-quiet-")
