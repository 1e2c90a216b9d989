"""The per-pixel work of the camera, compiled: the loops behind :meth:`repro.sensors.Camera.render`.

:func:`render_pixels` does, column by column and pixel by pixel, what
:func:`repro.sensors.camera.render_numpy` does with (H, W, K) arrays after the rays are cast
and the per-column quantities formed: the z-buffer over the surfaces (the nearest surface
that covers a row, the lowest index among equal depths), the choice between that surface and
the ceiling or floor plane, the wall textures (:func:`repro.sensors.camera._texture`), the
shading, the floor tiles and the ceiling lights, and the rounding to ``uint8``. Each number
is formed by the same floating-point operations, in the same order, as there (compiled
without fast-math, so without fused multiply-adds), with numpy's semantics where Python's or
C's differ: ``numpy.remainder`` on floats (:func:`remainder`), floor-mod on int64, NaN
propagating through ``numpy.min``, ``numpy.argmin`` taking the first of equal depths, and
``numpy.clip(numpy.rint(x), 0, 255).astype(numpy.uint8)``. So the image and the depths are
the same bits as the array form's (``tests/sensors/test_render_kernel.py`` compares the two).

What stays in numpy (in the caller): the trigonometric functions (numpy may use SIMD
implementations whose last bit differs from the C library's that compiled code calls), the
ray casting, the per-column depths and row bounds, the orientation shading (a matrix
product, which BLAS may form with fused multiply-adds) and the per-row plane depths. Where a
pixel's value would go through a conversion that numpy leaves to the platform (a NaN
colour to ``uint8``, a noise-texture cell beyond 2**31 to int64), the kernel reports it and
the caller renders that image with the array form instead.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["OK", "PLATFORM_DEFINED", "noise_texture", "remainder", "render_pixels",
           "texture"]

#: :func:`render_pixels` status: every pixel formed here
OK = 0
#: :func:`render_pixels` status: a pixel needs a conversion numpy leaves to the platform
PLATFORM_DEFINED = 1
#: floor(s / 0.08) and floor(z / 0.08) of a noise cell below this in magnitude: the int64
#: products with the hash constants cannot overflow
_NOISE_CELL_MAX = 2.0 ** 31


@njit(cache=True, error_model="numpy")
def remainder(a, b):
    """``numpy.remainder(a, b)`` for float64 ``b != 0``: numpy's ``npy_divmod`` modulus, i.e.
    ``fmod`` (exact) moved into the sign of ``b`` (one rounded addition), ``+0.0`` for a zero
    result with ``b > 0``, NaN for an infinite or NaN ``a``. The same bits as numpy's."""
    mod = np.fmod(a, b)
    if mod != 0.0:  # NaN too: then left as it is
        if (b < 0.0) != (mod < 0.0):
            mod += b
    else:
        mod = np.copysign(0.0, b)
    return mod


@njit(cache=True, error_model="numpy")
def noise_texture(s, z):
    """The ``noise`` texture's factor at (s, z) and whether it was formed here: ``0.55 + 0.45
    ((cell mod 1000) / 999)`` with ``cell = (floor(s/0.08) 73856093) xor (floor(z/0.08)
    19349663)`` in int64 and ``mod`` numpy's floor-mod. A cell index of 2**31 or more in
    magnitude (or NaN) is not formed (``(1.0, False)``): numpy's float-to-int64 conversion of
    an out-of-range value is the platform's, and its int64 products may wrap."""
    a = np.floor(s / 0.08)
    b = np.floor(z / 0.08)
    if not (abs(a) < _NOISE_CELL_MAX and abs(b) < _NOISE_CELL_MAX):
        return 1.0, False
    cell = (np.int64(a) * np.int64(73856093)) ^ (np.int64(b) * np.int64(19349663))
    m = cell % np.int64(1000)
    if m < 0:  # floor-mod, whatever the sign convention of the compiled %
        m += np.int64(1000)
    return 0.55 + 0.45 * (np.float64(m) / 999.0), True


@njit(cache=True, error_model="numpy")
def texture(kind, s, z):
    """Brightness factor of texture number ``kind`` (its index in
    :data:`repro.sensors.camera.TEXTURES`, -1 plain) at (s along, z up), and whether it was
    formed here (False only for a noise cell out of range, see :func:`noise_texture`): the
    expressions of :func:`repro.sensors.camera._texture`, bit for bit."""
    if kind == 0:  # stripes
        return (1.0 if remainder(np.floor(s / 0.12), 2.0) == 0.0 else 0.45), True
    if kind == 1:  # checker
        even = remainder(np.floor(s / 0.2) + np.floor(z / 0.2), 2.0) == 0.0
        return (1.0 if even else 0.5), True
    if kind == 2:  # bricks
        row = np.floor(z / 0.15)
        mortar = (remainder(z, 0.15) < 0.02
                  or remainder(s + 0.15 * remainder(row, 2.0), 0.3) < 0.02)
        return (0.55 if mortar else 1.0), True
    if kind == 3:
        return noise_texture(s, z)
    return 1.0, True


@njit(cache=True, error_model="numpy")
def _to_uint8(x):
    """``numpy.clip(numpy.rint(x), 0, 255).astype(numpy.uint8)`` for a non-NaN ``x``."""
    v = np.rint(x)
    if v <= 0.0:
        return np.uint8(0)
    if v >= 255.0:
        return np.uint8(255)
    return np.uint8(np.int64(v))


@njit(cache=True, error_model="numpy")
def render_pixels(D, lo, hi, s, shade, color, tex, d_plane, cosa, cos_az, sin_az, x0, y0,
                  eye, f, cy, ceiling_color, floor_color, lights, light_r2, light_color):
    """The image (H, W, 3) uint8, the depth of every pixel (H, W) and a status.

    Parameters
    ----------
    D, lo, hi : (W, M) depth of each surface along each column's optical-axis direction
        (``inf``: missed) and the rows it covers, ``lo <= r <= hi`` (NaN: none).
    s, shade : (W, M) position of each hit along its surface and its orientation shading.
    color : (M, 3) float surface colours; tex : (M,) int64 texture numbers (-1 plain).
    d_plane : (H,) depth of the ceiling (rows above the horizon) or floor in each row,
        finite (1e9 where the array form finds none).
    cosa, cos_az, sin_az : (W,) cosine of each column's angle to the optical axis (1 for the
        panorama), and the cosine and sine of its azimuth.
    x0, y0, eye, f, cy : camera position, eye height, vertical focal length, centre row.
    ceiling_color, floor_color, light_color : (3,) float colours; lights : (L, 2) float
        light centres; light_r2 : the light radius squared.

    Returns
    -------
    image, depth, status : status :data:`OK`, or :data:`PLATFORM_DEFINED` when some pixel
    needs a conversion that numpy leaves to the platform (image and depth then incomplete).

    The nearest covering surface of each pixel is found by a z-buffer over every surface of
    the column in index order, keeping the first of equal depths: what ``argmin`` over the
    candidate surfaces of :func:`repro.sensors.camera._candidates` finds wherever a surface
    is shown (where none covers a pixel the array form's index is another, unused one). Every
    value is the array form's, bit for bit.
    """
    W, M = D.shape
    H = d_plane.shape[0]
    n_lights = lights.shape[0]
    out = np.empty((H, W, 3), dtype=np.uint8)
    depth = np.empty((H, W))
    zbuf = np.empty(H)
    near = np.zeros(H, dtype=np.int64)
    top = H - 1.0
    for w in range(W):
        zbuf[:] = np.inf
        for m in range(M):
            l = lo[w, m]
            h = hi[w, m]
            if not (l <= top and h >= 0.0):  # no row r with l <= r <= h (or NaN)
                continue
            # the rows r (whole numbers) with l <= r <= h, within the image
            r0 = 0 if l <= 0.0 else np.int64(np.ceil(l))
            r1 = H - 1 if h >= top else np.int64(np.floor(h))
            dm = D[w, m]
            for r in range(r0, r1 + 1):
                if dm < zbuf[r]:  # strictly nearer: the first of equal depths stays
                    zbuf[r] = dm
                    near[r] = m
        ca = cosa[w]
        cw = cos_az[w]
        sw = sin_az[w]
        for r in range(H):
            dp = d_plane[r]
            ds = zbuf[r]
            if ds < dp:  # the surface
                k = near[r]
                z = eye + (cy - r) * ds / f
                t, formed = texture(tex[k], s[w, k], z)
                if not formed:
                    return out, depth, PLATFORM_DEFINED
                sh = t * shade[w, k] / (1.0 + 0.06 * ds)
                v0 = color[k, 0] * sh
                v1 = color[k, 1] * sh
                v2 = color[k, 2] * sh
                depth[r, w] = ds
            else:  # the ceiling (above the horizon) or the floor
                ceiling = r - cy < 0.0
                t_ray = dp / ca
                px = x0 + t_ray * cw
                py = y0 + t_ray * sw
                if ceiling:
                    ps = 1.0 / (1.0 + 0.04 * dp)
                    pc = ceiling_color
                else:
                    tiles = remainder(np.floor(px / 0.5) + np.floor(py / 0.5), 2.0)
                    ps = (0.85 + 0.15 * tiles) / (1.0 + 0.04 * dp)
                    pc = floor_color
                lit = False
                if ceiling and n_lights > 0:
                    dl = np.inf  # numpy.min(..., initial=inf): NaN propagates
                    for j in range(n_lights):
                        dx = px - lights[j, 0]
                        dy = py - lights[j, 1]
                        q = dx * dx + dy * dy
                        if q != q:
                            dl = q
                            break
                        if q < dl:
                            dl = q
                    lit = dl <= light_r2
                if lit:
                    v0 = light_color[0]
                    v1 = light_color[1]
                    v2 = light_color[2]
                else:
                    v0 = pc[0] * ps
                    v1 = pc[1] * ps
                    v2 = pc[2] * ps
                depth[r, w] = dp
            if v0 != v0 or v1 != v1 or v2 != v2:  # NaN to uint8: the platform's
                return out, depth, PLATFORM_DEFINED
            out[r, w, 0] = _to_uint8(v0)
            out[r, w, 1] = _to_uint8(v1)
            out[r, w, 2] = _to_uint8(v2)
    return out, depth, OK
