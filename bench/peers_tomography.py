#!/usr/bin/env python3
"""Python reference timings for the tomography workloads (the counterpart of
crates/aperture-tomography/benches/tomography.rs, criterion group `tomography`).

  T1  radon_400_400  skimage.transform.radon, 400² image, 400 angles over [0, 180)
  T2  fbp_400_400    skimage.transform.iradon (ramp, linear), the sinogram of T1
  T3  sart10_160     10 sweeps of skimage.transform.iradon_sart, 160² at 160 angles

Input (the Rust bench builds the same): a disc of radius 0.4·n and value 0.5
centred at pixel (n/2, n/2), plus 0.4 in a disc of radius 0.08·n centred
0.1·n to the right of and 0.05·n above the centre; zero outside the
inscribed circle.  Timing and output as bench/peers_restore.py (shared
bench/peer_timing.py); a copy in $BENCH_RESULTS/peers_tomography.csv.

Usage: PEERS_VENV/bin/python bench/peers_tomography.py [--only T1,T2,T3]
"""
import argparse
import os
import platform
import warnings

warnings.filterwarnings("ignore")

import numpy as np
from peer_timing import ROWS, record  # noqa: E402 (the shared timing)

RESULTS = os.environ.get("BENCH_RESULTS", os.path.join(os.getcwd(), "bench-results"))


def phantom(n):
    c = n // 2
    i = np.arange(n, dtype=float)[:, None] - c
    j = np.arange(n, dtype=float)[None, :] - c
    img = np.where(i * i + j * j < (0.4 * n) ** 2, 0.5, 0.0)
    img += np.where((j - 0.1 * n) ** 2 + (i + 0.05 * n) ** 2 < (0.08 * n) ** 2, 0.4, 0.0)
    return img


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", default="T1,T2,T3")
    only = {t.strip().upper() for t in ap.parse_args().only.split(",") if t.strip()}
    import skimage
    from skimage.transform import iradon, iradon_sart, radon

    print(f"# python {platform.python_version()}; scikit-image {skimage.__version__}; numpy {np.__version__}")
    print(f"# cpus {os.cpu_count()}; loadavg {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print("workload,library,median_s,notes")
    img = phantom(400)
    theta = np.linspace(0.0, 180.0, 400, endpoint=False)
    sino = radon(img, theta=theta)
    if "T1" in only:
        record("radon_400_400", "scikit-image", lambda: radon(img, theta=theta), "circle=True")
    if "T2" in only:
        record("fbp_400_400", "scikit-image", lambda: iradon(sino, theta=theta, filter_name="ramp"),
               "ramp, linear")
    if "T3" in only:
        small = phantom(160)
        th160 = np.linspace(0.0, 180.0, 160, endpoint=False)
        s160 = radon(small, theta=th160)

        def sart10():
            rec = None
            for _ in range(10):
                rec = iradon_sart(s160, theta=th160, image=rec)
            return rec

        record("sart10_160", "scikit-image", sart10, "relaxation 0.15")
    os.makedirs(RESULTS, exist_ok=True)
    with open(os.path.join(RESULTS, "peers_tomography.csv"), "w") as f:
        f.write("workload,library,median_s,notes\n" + "\n".join(ROWS) + "\n")


if __name__ == "__main__":
    main()
