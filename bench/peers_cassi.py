"""Peer timing for the CASSI bench: one GAP-TV iteration on a 256 x 256 x 28 cube
(d = 2, Bernoulli(0.5) mask) in numpy + scikit-image, the same parts as
`cargo bench -p aperture-cassi --bench cassi`: forward, adjoint, and a 5-pass
Chambolle TV denoise of every band (skimage.restoration.denoise_tv_chambolle,
channel_axis=-1, i.e. band by band).

Usage: python bench/peers_cassi.py   (numpy, scikit-image)
"""
import time
import numpy as np
from skimage.restoration import denoise_tv_chambolle

N, L, D = 256, 28, 2
rng = np.random.default_rng(1)
mask = (rng.random((N, N)) < 0.5).astype(float)
x = rng.random((N, N, L))
W = N + D * (L - 1)


def forward(x):
    y = np.zeros((N, W))
    for k in range(L):
        y[:, D * k:D * k + N] += mask * x[:, :, k]
    return y


def adjoint(y):
    return np.stack([mask * y[:, D * k:D * k + N] for k in range(L)], axis=-1)


phi_sum = forward(np.ones((N, N, L)) * mask[:, :, None])
phi_sum[phi_sum == 0] = 1
y = forward(x)


def median_ms(f, n=7):
    t = []
    for _ in range(n):
        s = time.perf_counter()
        f()
        t.append(time.perf_counter() - s)
    return 1e3 * float(np.median(t))


def iteration():
    v = x + adjoint((y - forward(x)) / phi_sum)
    denoise_tv_chambolle(v, weight=0.1, max_num_iter=5, channel_axis=-1)


print(f"forward  {median_ms(lambda: forward(x)):.1f} ms")
print(f"adjoint  {median_ms(lambda: adjoint(y)):.1f} ms")
print(f"tv5      {median_ms(lambda: denoise_tv_chambolle(x, weight=0.1, max_num_iter=5, channel_axis=-1)):.1f} ms")
print(f"gap iter {median_ms(iteration):.1f} ms")
