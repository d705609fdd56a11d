#!/usr/bin/python3
"""The acceleration of a water column at its release against potential flow (doc/validation.md, "The release").

At the instant a rectangular column of width L and depth H is released (its face open, p = 0 there and on its top,
a wall behind it, the floor under it; the fluid at rest), its pressure is p = rho g (H - z) + phi with phi harmonic,
phi = 0 on the top, phi = -rho g (H - z) on the face, no flux through the floor and the back wall. With s the
distance from the back wall (s = L on the face), k_n = (2n - 1) pi / (2H):

    a_s = sum_n (2 g / (H k_n)) sinh(k_n s) / cosh(k_n L) cos(k_n z)
    a_z = -sum_n (2 g / (H k_n)) cosh(k_n s) / cosh(k_n L) sin(k_n z)

(a = g - grad p / rho; a_s toward the face). A column that spans the tank's width (SPHERIC Test 2's reservoir)
has the same field in every x-z plane. The run's acceleration at step K is (u^K - u^(K-1)) / dt, particle by
particle (by id), set against the exact field at the particles' starting positions (they have moved by about
a dt^2 K^2 / 2, far below d0). The column is the case's water block as the lattice fills it (L and H from the
particles' extent plus d0), its back wall the tank wall it touches.

Prints, for the face layer (the first column of particles behind the face, its top three rows left out), the
next three layers, the face's foot (z < 0.1 H) and the top layer: mean model / exact acceleration, and the RMS
error of |a| over all fluid particles and over those three layers or more inside the face and the top, in g.
With --min-face-ratio R / --max-face-ratio R exits 1 when the face layer's mean a_s over its exact value falls
outside [R_min, R_max]; --max-rms E / --max-interior-rms E when either RMS error exceeds E g.

  scripts/release_acceleration.py out/release/column-2d --step 6 --min-face-ratio 0.95 --max-face-ratio 1.05
"""
import argparse
import csv
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from check_hydrostatic import array, parameters  # noqa: E402

TERMS = 4000


def exact(s, z, L, H, g):
    """a_s and a_z of potential flow at the release (see the module's text), at distances s from the back wall."""
    k = (2 * np.arange(1, TERMS + 1) - 1) * np.pi / (2 * H)
    S, Z = s[:, None], z[:, None]
    # cosh(k s) / cosh(k L) and sinh(k s) / cosh(k L) without overflow (s <= L)
    e = np.exp(k * (S - L)) / (1 + np.exp(-2 * k * L))
    ch, sh = e * (1 + np.exp(-2 * k * S)), e * (1 - np.exp(-2 * k * S))
    c = 2 * g / (H * k)
    return np.sum(c * sh * np.cos(k * Z), axis=1), -np.sum(c * ch * np.sin(k * Z), axis=1)


def snapshot(run, k):
    with h5py.File(os.path.join(run, "snapshots", "particles_%05d.h5" % k), "r") as f:
        order = np.argsort(f["id"][:])
        return {name: f[name][:][order] for name in ("id", "kind", "position", "velocity")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--step", type=int, default=1, help="the step K whose acceleration is read (snapshot K and K - 1)")
    ap.add_argument("--min-face-ratio", type=float)
    ap.add_argument("--max-face-ratio", type=float)
    ap.add_argument("--max-rms", type=float)
    ap.add_argument("--max-interior-rms", type=float)
    args = ap.parse_args()
    prm = parameters(os.path.join(args.run, "parameters.xml"))
    dim = int(prm["Dimension"])
    d0 = float(prm["Scene/Particle Spacing"])
    g = abs(array(prm["Scene/Gravity/Acceleration"])[dim - 1])
    lo, hi = array(prm["Scene/Water/Lower Corner"]), array(prm["Scene/Water/Upper Corner"])
    tank_lo = array(prm["Scene/Tank/Lower Corner"])
    tank_hi = [a + b for a, b in zip(tank_lo, array(prm["Scene/Tank/Size"]))]
    with open(os.path.join(args.run, "steps.csv")) as f:
        rows = list(csv.DictReader(f))
    dt = float(rows[args.step - 1]["dt"])
    start, before, now = snapshot(args.run, 0), snapshot(args.run, args.step - 1), snapshot(args.run, args.step)
    if not (np.array_equal(start["id"], now["id"]) and np.array_equal(before["id"], now["id"])):
        sys.exit("release_acceleration: the snapshots do not hold the same particles")
    fluid = now["kind"] == 0
    x0 = start["position"][fluid]
    a = (now["velocity"][fluid] - before["velocity"][fluid]) / dt
    z = x0[:, dim - 1]
    # the back wall: the tank wall the block touches along x; s runs from it to the face
    at_low, at_high = abs(lo[0] - tank_lo[0]) < 1e-9, abs(hi[0] - tank_hi[0]) < 1e-9
    if at_low == at_high:
        sys.exit("release_acceleration: the water block must touch exactly one x wall of the tank (its back), "
                 "the other side being its face")
    toward = 1.0 if at_low else -1.0
    xs = x0[:, 0]
    s = xs - xs.min() + 0.5 * d0 if toward > 0 else xs.max() - xs + 0.5 * d0
    L = s.max() + 0.5 * d0
    H = z.max() - z.min() + d0
    z = z - z.min() + 0.5 * d0
    a_s, a_z = toward * a[:, 0], a[:, dim - 1]
    e_s, e_z = exact(s, z, L, H, g)
    layer = np.round((L - s) / d0 - 0.5).astype(int)  # 0: the face layer
    row = np.round((H - z) / d0 - 0.5).astype(int)  # 0: the top layer
    print("%s: step %d (dt %.3g s), %dD column L = %.4f m, H = %.4f m, d0 = %g m, %d fluid particles" %
          (args.run, args.step, dt, dim, L, H, d0, int(fluid.sum())))
    print("| particles | n | a_s model | a_s exact | ratio | a_z model | a_z exact |")
    print("|---|---|---|---|---|---|---|")

    def line(name, sel):
        ms, xs_, mz, xz = a_s[sel].mean(), e_s[sel].mean(), a_z[sel].mean(), e_z[sel].mean()
        print("| %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f |" % (name, sel.sum(), ms, xs_, ms / xs_, mz, xz))
        return ms / xs_

    face = line("face layer", (layer == 0) & (row > 2))
    for c in (1, 2, 3):
        line("layer %d behind it" % c, (layer == c) & (row > 2))
    line("face layer, z < 0.1 H", (layer == 0) & (z < 0.1 * H))
    line("layer 1, z < 0.1 H", (layer == 1) & (z < 0.1 * H))
    line("top layer (away from the face)", (row == 0) & (layer > 2))
    err = np.sqrt(np.mean((a_s - e_s) ** 2 + (a_z - e_z) ** 2)) / g
    inner = (layer > 2) & (row > 2)
    err_in = np.sqrt(np.mean((a_s[inner] - e_s[inner]) ** 2 + (a_z[inner] - e_z[inner]) ** 2)) / g
    print("RMS |a - a_exact| / g: %.4f over all fluid, %.4f three layers in from the face and the top" % (err, err_in))
    bad = []
    if args.min_face_ratio is not None and not face >= args.min_face_ratio:
        bad.append("face layer's a_s ratio %.3f < %g" % (face, args.min_face_ratio))
    if args.max_face_ratio is not None and not face <= args.max_face_ratio:
        bad.append("face layer's a_s ratio %.3f > %g" % (face, args.max_face_ratio))
    if args.max_rms is not None and not err <= args.max_rms:
        bad.append("RMS error %.4f g > %g g" % (err, args.max_rms))
    if args.max_interior_rms is not None and not err_in <= args.max_interior_rms:
        bad.append("interior RMS error %.4f g > %g g" % (err_in, args.max_interior_rms))
    if bad:
        print("FAIL: " + "; ".join(bad))
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
