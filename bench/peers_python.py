#!/usr/bin/env python3
"""W1 and W2 through aperture's Python package, timed the way the peers are
(same workloads as ../shared/bench/peers_optics.py and benches/optics.rs):

- W1 `psf512`: clear circular pupil, 512 samples across, Q = 2, unit-sum PSF
  (`aperture.psf`, which also validates the design and checks the sampling);
- W2 `through_focus_41x256`: 41 planes W20 = linspace(-2, 2, 41) waves,
  circular pupil 256 across, Q = 2, PSF + 2D MTF per plane
  (`aperture.through_focus`, which returns the whole stack as numpy);
- R1 `wiener_2048`: the flat Wiener filter H*/(|H|² + K), K = 1e-3, on the
  2048² synthetic scene blurred periodically by the 128² defocus PSF
  (`aperture.wiener(image, psf, K, prior="flat")`; the inputs are
  bench/peers_restore.py's, which benches/restore.rs builds identically).

Prints `workload,library,median_s,notes` CSV lines (library `aperture-python`),
the format bench/compare.py reads. Run with a Python that has `aperture`
installed (`pip install ./python`).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np


def timeit(fn, repeats):
    fn()  # warm up (plans, page cache)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), min(times)


def design(aperture, samples):
    return aperture.Design.from_dict(
        {
            "optics": {"wavelength_nm": 550, "focal_length_mm": 100, "f_number": 10},
            "pupil": {"shape": "circle"},
            "sampling": {"pupil_samples": samples, "padding": 2},
        },
        name=f"w_{samples}",
    )


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="W1,W2,R1", help="workloads: W1,W2,R1")
    args = ap.parse_args(argv)
    only = {w.strip().upper() for w in args.only.split(",") if w.strip()}
    try:
        import aperture
    except ImportError as e:
        for wl, key in (("psf512", "W1"), ("through_focus_41x256", "W2"), ("wiener_2048", "R1")):
            if key in only:
                print(f"{wl},aperture-python,NaN,FAILED import aperture: {e}")
        return 0
    print(f"# aperture {aperture.__version__} python {sys.version.split()[0]} numpy {np.__version__}")
    if "W1" in only:
        d1 = design(aperture, 512)
        med, mn = timeit(lambda: aperture.psf(d1), 15)
        print(f"psf512,aperture-python,{med:.6f},aperture.psf(design) 512 samples Q=2 n=15 min={mn:.4g}", flush=True)
    if "W2" in only:
        d2 = design(aperture, 256)
        w20 = np.linspace(-2.0, 2.0, 41)
        med, mn = timeit(lambda: aperture.through_focus(d2, w20_waves=w20), 7)
        print(f"through_focus_41x256,aperture-python,{med:.6f},aperture.through_focus 41 planes, stack returned n=7 min={mn:.4g}", flush=True)
    if "R1" in only:
        from peer_timing import scene
        from peers_restore import K_FLAT, blur_periodic, defocus_psf

        psf = defocus_psf(1.0)
        y = blur_periodic(scene(2048), psf)
        med, mn = timeit(lambda: aperture.wiener(y, psf, K_FLAT, prior="flat"), 7)
        print(f"wiener_2048,aperture-python,{med:.6f},aperture.wiener(y, psf, {K_FLAT}, prior='flat') 2048² n=7 min={mn:.4g}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
