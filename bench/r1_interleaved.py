#!/usr/bin/env python3
"""R1 against its peers, interleaved call by call in one process (issue 16).

On a shared host whose speed drifts by tens of per cent within a minute, the
ratio of two medians timed a minute apart (bench/compare.sh) mostly measures
the drift. This script times, round after round, one call each of

  * aperture.wiener(y, psf, K, prior="flat")   (the Rust R1 through Python,
    whose overhead over the Rust bench is about 1.0x, BENCHMARKS.md)
  * skimage.restoration.wiener(y, psf, K, reg=unit impulse)  (the same filter)
  * skimage.restoration.wiener(y, psf, K)       (its default Laplacian regulariser)
  * the scipy.fft workers=2 script of bench/peers_restore.py (the same filter)

on the inputs of bench/peers_restore.py (2048² image, 128² defocus PSF), and
prints the per-round peer / aperture ratios: median and 10th-90th percentile.
Both sides see the same host state in each round, so the ratio holds still;
each call starts 50 ms after the previous one ends, so that no call runs
beside another's idle-spinning worker threads.

Usage: PEERS_VENV/bin/python bench/r1_interleaved.py [ROUNDS]   (default 15)
(aperture must be installed in that venv: pip install ./python)
"""
import statistics
import sys
import time
import warnings

warnings.filterwarnings("ignore")

import numpy as np  # noqa: E402
import scipy.fft as sfft  # noqa: E402
from skimage import restoration  # noqa: E402

import aperture  # noqa: E402
from peers_restore import K_FLAT, blur_periodic, defocus_psf, otf_periodic  # noqa: E402
from peer_timing import scene  # noqa: E402


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 15
    psf = defocus_psf(1.0)
    y = blur_periodic(scene(2048), psf)
    shape = y.shape
    delta = np.ones((1, 1))

    def scipy_flat():
        h = otf_periodic(psf, shape, lambda a: sfft.rfft2(a, workers=2))
        return sfft.irfft2(np.conj(h) * sfft.rfft2(y, workers=2) / (np.abs(h) ** 2 + K_FLAT),
                           s=shape, workers=2)

    calls = {
        "aperture": lambda: aperture.wiener(y, psf, K_FLAT, prior="flat"),
        "skimage-flatreg": lambda: restoration.wiener(y, psf, K_FLAT, reg=delta, clip=False),
        "skimage-default": lambda: restoration.wiener(y, psf, K_FLAT, clip=False),
        "scipy.fft-w2-flat": scipy_flat,
    }
    ref = scipy_flat()
    got = calls["aperture"]()
    got = got[0] if isinstance(got, tuple) else got
    diff = float(np.max(np.abs(np.asarray(got) - ref)) / np.max(np.abs(ref)))
    print(f"# aperture vs scipy flat filter: max relative difference {diff:.2g}")
    for f in calls.values():
        f()  # warm-up
    times = {k: [] for k in calls}
    for _ in range(rounds):
        for k, f in calls.items():
            # let the previous call's worker threads (rayon's spin before
            # they sleep, scipy's pool) go idle, so no call pays for another
            time.sleep(0.05)
            t0 = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t0)
    ours = times["aperture"]
    print(f"# {rounds} rounds; aperture median {statistics.median(ours) * 1e3:.1f} ms")
    print("peer,median_ratio,p10,p90,peer_median_ms")
    for k in calls:
        if k == "aperture":
            continue
        r = sorted(p / a for p, a in zip(times[k], ours))
        q = statistics.quantiles(r, n=10) if len(r) > 1 else [r[0]] * 9
        print(f"{k},{statistics.median(r):.2f},{q[0]:.2f},{q[-1]:.2f},"
              f"{statistics.median(times[k]) * 1e3:.1f}")


if __name__ == "__main__":
    main()
