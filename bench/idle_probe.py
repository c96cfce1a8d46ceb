#!/usr/bin/env python3
"""Does a peer's call run slower after an aperture call, or after idle time?

Times scikit-image's flat-regulariser Wiener (R1's peer, on the inputs of
bench/peers_restore.py) in four situations, round after round in one process:
after a 300 ms pause with no aperture call, right after an aperture call, and
after an aperture call followed by a 50 ms or a 500 ms pause. It prints the
median and minimum of each. On the shared 2-core host of BENCHMARKS.md
(session 20) the slow calls were the ones that followed a pause, with or
without aperture, so neither back-to-back nor paused interleaving is a
neutral way to time the peers there.

Usage: PEERS_VENV/bin/python bench/idle_probe.py [ROUNDS]   (default 12)
(aperture must be installed in that venv: pip install ./python)
"""
import os
import statistics
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "shared", "bench"))

import numpy as np  # noqa: E402
from skimage import restoration  # noqa: E402

import aperture  # noqa: E402
from peers_restore import K_FLAT, blur_periodic, defocus_psf  # noqa: E402
from peer_timing import scene  # noqa: E402


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 12
    psf = defocus_psf(1.0)
    y = blur_periodic(scene(2048), psf)
    delta = np.ones((1, 1))

    def peer():
        return restoration.wiener(y, psf, K_FLAT, reg=delta, clip=False)

    def ours():
        return aperture.wiener(y, psf, K_FLAT, prior="flat")

    def ms(f):
        t0 = time.perf_counter()
        f()
        return (time.perf_counter() - t0) * 1e3

    peer()
    ours()
    cases = {
        "after a 300 ms pause": [],
        "right after aperture": [],
        "after aperture + 50 ms pause": [],
        "after aperture + 500 ms pause": [],
    }
    for _ in range(rounds):
        time.sleep(0.3)
        cases["after a 300 ms pause"].append(ms(peer))
        ours()
        cases["right after aperture"].append(ms(peer))
        ours()
        time.sleep(0.05)
        cases["after aperture + 50 ms pause"].append(ms(peer))
        ours()
        time.sleep(0.5)
        cases["after aperture + 500 ms pause"].append(ms(peer))
    with open("/proc/loadavg") as f:
        load = f.read().split()[0]
    print(f"# {rounds} rounds, load average {load}")
    for name, v in cases.items():
        print(f"{name:32s} median {statistics.median(v):7.1f} ms  min {min(v):7.1f} ms")


if __name__ == "__main__":
    main()
