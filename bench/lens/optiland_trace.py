"""optiland's numpy backend tracing ~1 M rays through its Cooke triplet
(the prescription of examples/cooke_triplet.toml) at 14° (Hy = 0.7 of the
20° field), 550 nm: the peer of `cargo bench -p aperture-lens --bench lens`
(a 1128² uniform grid cut to the circle, 997,448 rays, 14°).

Prints rays per wall-clock second and per CPU second (process time), the
fairer figure on a loaded machine.

Usage: python bench/lens/optiland_trace.py   (optiland==0.6.3 installed)
"""

import time
import warnings

warnings.filterwarnings("ignore")

from optiland.samples.objectives import CookeTriplet  # noqa: E402

lens = CookeTriplet()
lens.trace(Hx=0.0, Hy=0.7, wavelength=0.55, num_rays=64, distribution="uniform")  # warm-up
best_wall, best_cpu, n = float("inf"), float("inf"), 0
for _ in range(3):
    w0, c0 = time.perf_counter(), time.process_time()
    rays = lens.trace(Hx=0.0, Hy=0.7, wavelength=0.55, num_rays=1128, distribution="uniform")
    best_wall = min(best_wall, time.perf_counter() - w0)
    best_cpu = min(best_cpu, time.process_time() - c0)
    n = len(rays.x)
print(f"optiland {n} rays: {n / best_wall / 1e6:.3f} M rays/s wall, {n / best_cpu / 1e6:.3f} M rays per CPU-second")
