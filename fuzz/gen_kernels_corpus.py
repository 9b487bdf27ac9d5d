#!/usr/bin/env python3
"""Writes the seed corpus of fuzz_kernels (fuzz/corpus/kernels/): a handful of inputs in the
byte layout decode() in fuzz/fuzz_kernels.c reads. Run from anywhere; rewrites the seeds."""
import os
import struct

out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "corpus", "kernels")
os.makedirs(out, exist_ok=True)

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, 1e20, -1e-30, 3.4028234e38, float("nan"), float("inf"),
           float("-inf"), 1e-45, 1.1754942e-38, 2.0, -3.0, 0.25]


def raw(f):
    return struct.pack("<f", f)


def case(name, gl=0, aos=0, tier=0, tame_mat=1, tame_vert=1, n=17, count=4, tex=2, flags=0,
         b3=0, b4=0, b5=0, b6=0, mats=(), verts="tame", pad=0x2d):
    b0 = gl | aos << 1 | tier << 2 | tame_mat << 4 | tame_vert << 5
    b2 = (count - 1) | tex << 2 | flags << 5
    d = bytes([b0, n, b2, b3, b4, b5, b6, 0])
    # decode() reads: GL modelview, eye and object planes; D3D world 0..blend (b5 & 3) and view;
    # then the texture matrix
    nmat = (3 if gl else 2 + (b5 & 3)) + 1
    for k in range(nmat):
        sel, vals = mats[k] if k < len(mats) else (0, [])
        d += bytes([sel])
        if sel in (1, 3):
            for v in vals:
                d += bytes([v & 0xff]) if tame_mat else raw(v)
    d += bytes([pad])
    for s in range(13):
        for i in range(n):
            if isinstance(verts, list):  # explicit vertices: verts[i] = [x, y, z, nx, ny, nz, ...]
                d += raw(verts[i][s] if s < len(verts[i]) else 0.0)
            elif verts == "tame":
                d += bytes([(i * 37 + s * 11 + 5) & 0xff])
            else:
                d += raw(SPECIAL[(i + 3 * s) % len(SPECIAL)])
    with open(os.path.join(out, name), "wb") as f:
        f.write(d)


rot = [16, 0, 0, 0, 0, 14, 8, 0, 0, -8, 14, 0, 4, -4, 40, 16]  # tame: int8 / 16
tex = [8, 0, 0, 0, 0, -8, 0, 0, 0, 0, 16, 0, 8, 8, 0, 16]
names = ["passthru", "normal", "position", "reflection", "spheremap", "sdk", "legacy"]
for t, nm in enumerate(names):
    case("d3d_%s_exact" % nm, b3=t, b4=0 if t >= 4 else 2, b5=0x0c, mats=[(1, rot), (1, rot)])
case("d3d_reflection_fast_aos", aos=1, tier=1, b3=3, b4=3, b5=0x04, mats=[(1, rot), (0, []), (1, tex)])
case("d3d_spheremap_approx", tier=2, b3=4, b5=0x08, b6=0x01, mats=[(1, rot)], n=70)
case("d3d_blend3_projected", b3=1, b4=7, b5=0x07, b6=0x10, mats=[(1, rot), (1, rot), (1, rot), (1, rot), (1, rot), (1, tex)])
case("d3d_specials_raw", tame_mat=0, tame_vert=0, b3=4, b5=0x04, verts="raw", n=33)
case("d3d_sdk_specials_aos", aos=1, tame_vert=0, b3=6, verts="raw", n=65, count=2)
case("gl_sphere_exact", gl=1, b3=0x1b, b4=0x00, b5=0x01, mats=[(1, rot)])   # S,T sphere
case("gl_reflection_fast", gl=1, tier=1, b3=0xad, b4=0x02, b5=0x02, mats=[(1, rot)])
case("gl_linear_specials", gl=1, tame_vert=0, b3=0x49, b4=0x02, verts="raw", n=9, mats=[(1, rot), (3, tex), (1, tex)])
case("n0", n=0)
case("n1_count1", n=1, count=1, b3=4)
# Mixed scales (issue 12, item 1): components 2^60 and more apart; the scalar reference against
# the oracle with a condition-following bound catches a normalization that loses the small ones.
mixed = [[1e-21, 0, 1e16, 1e20, 0, 0], [0, 0, 5, 1e16, 1e-18, 0], [0, 0, 5, 1e16, 1e-14, 0],
         [1e-21, 0, -1e16, 1e20, 0, 0]]
case("d3d_reflection_mixed_scale", tame_vert=0, b3=3, b5=0x08, verts=mixed, n=4, tex=0)
case("d3d_normal_normalized_mixed_scale", tame_vert=0, b3=1, b5=0x04, verts=mixed, n=4, tex=0)
case("gl_reflection_mixed_scale", gl=1, tame_vert=0, b3=0x6d, b4=0x01, verts=mixed, n=4, tex=0)
