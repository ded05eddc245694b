"""Independent check of the sloshing modes of a half-full horizontal
cylinder with flat heads (docs/modes.md).

A prismatic tank with flat end walls has modes phi = cos(k x) psi(y, z),
k = j pi / L, whose cross-section part solves, in the half disc below the
free surface z = 0,

    -lap psi + k^2 psi = 0,   dpsi/dn = 0 on the shell,
    dpsi/dz = lambda psi on z = 0,   lambda = omega^2 / g.

This script solves that 2D problem with linear triangles on a body-fitted
Delaunay mesh of the half disc (a method independent of slosh-modes' cut
cells), at three resolutions, and extrapolates (Richardson, second order).
k = 0 gives the transverse modes (McIver: omega^2 R / g = 1.3557 for the
first); k = pi / L the first longitudinal mode.

Usage: python scripts/modes_cylinder_2d.py [R L g]   (default: the seed tank)
"""
import sys

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from scipy.spatial import Delaunay


def mesh(R, n):
    """Points on rings of the lower half disc (exact on the shell and the
    diameter) and their Delaunay triangles."""
    pts = [(0.0, 0.0)]
    for i in range(1, n + 1):
        r = R * i / n
        m = max(2, int(round(np.pi * i)))  # ~ equal spacing along the ring
        for t in np.linspace(np.pi, 2 * np.pi, m + 1):
            pts.append((r * np.cos(t), min(0.0, r * np.sin(t))))
    p = np.unique(np.round(np.array(pts), 15), axis=0)
    tri = Delaunay(p).simplices
    # Drop slivers Delaunay adds on the (straight) diameter.
    a = p[tri]
    area = 0.5 * np.abs(
        (a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1])
        - (a[:, 2, 0] - a[:, 0, 0]) * (a[:, 1, 1] - a[:, 0, 1])
    )
    return p, tri[area > 1e-14 * R * R]


def modes(R, k, n, nev=4):
    p, tri = mesh(R, n)
    N = len(p)
    rows, cols, kv = [], [], []
    for t in tri:
        x = p[t]
        B = np.array([[x[1, 0] - x[0, 0], x[2, 0] - x[0, 0]], [x[1, 1] - x[0, 1], x[2, 1] - x[0, 1]]])
        A = 0.5 * abs(np.linalg.det(B))
        G = np.linalg.solve(B.T, np.array([[-1, 1, 0], [-1, 0, 1]]))  # grads (2 x 3)
        Ke = A * G.T @ G + k * k * A / 12.0 * (np.ones((3, 3)) + np.eye(3))
        for a in range(3):
            for b in range(3):
                rows.append(t[a]); cols.append(t[b]); kv.append(Ke[a, b])
    K = sp.csc_matrix((kv, (rows, cols)), shape=(N, N))
    # Surface mass on the diameter z = 0 (linear elements on its segments).
    top = np.where(np.abs(p[:, 1]) < 1e-12)[0]
    top = top[np.argsort(p[top, 0])]
    mr, mc, mv = [], [], []
    for a, b in zip(top[:-1], top[1:]):
        h = p[b, 0] - p[a, 0]
        for i, j, v in ((a, a, h / 3), (b, b, h / 3), (a, b, h / 6), (b, a, h / 6)):
            mr.append(i); mc.append(j); mv.append(v)
    M = sp.csc_matrix((mv, (mr, mc)), shape=(N, N))
    # Shift-invert about a small negative shift: K + 0.1 M is definite.
    vals = sla.eigsh(K, k=nev + 1, M=M + 1e-14 * sp.eye(N), sigma=-0.1 / R, which="LM")[0]
    vals = np.sort(vals)
    return vals[vals > 1e-6 / R][:nev] if k == 0 else vals[:nev]


def extrapolated(R, k, ns=(40, 80, 160)):
    v = [modes(R, k, n)[0] for n in ns]
    rich = v[2] + (v[2] - v[1]) / 3.0
    order = np.log2(abs(v[1] - v[0]) / abs(v[2] - v[1]))
    return v, rich, order


if __name__ == "__main__":
    R, L, g = (0.175, 0.89, 9.81) if len(sys.argv) < 4 else map(float, sys.argv[1:4])
    v, rich, order = extrapolated(R, 0.0)
    print(f"transverse 1: omega^2 R / g = {[x * R for x in v]} -> {rich * R:.5f} (observed order {order:.2f}; McIver 1.3557)")
    k = np.pi / L
    v, rich, order = extrapolated(R, k)
    f = np.sqrt(g * np.array(v + [rich])) / (2 * np.pi)
    print(f"longitudinal 1 (k = pi / L = {k:.4f} 1/m): lambda = {v} -> {rich:.6f} 1/m, f = {f[-1]:.5f} Hz (observed order {order:.2f})")
    h = np.pi * R / 4
    w2 = g * k * np.tanh(k * h)
    print(f"equivalent depth pi R / 4 = {h:.4f} m: f = {np.sqrt(w2) / (2 * np.pi):.5f} Hz")
