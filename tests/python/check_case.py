#!/usr/bin/env python3
"""Check a slosh case file with numpy only.

Usage: check_case.py CASE.npz

Loads the arrays with numpy.load and meta.json with zipfile + json, then
asserts: every array's shape agrees with meta's n_fluid / n_boundary, masses,
densities and areas are positive and finite, boundary normals are unit
(1e-3), group indices name a group, and the total fluid mass equals
rho0 * liquid_volume within 1e-3 relative (the seed corrects the particle
masses so that this holds). Prints a one-line summary; exits 1 on failure.
"""
import json
import sys
import zipfile

import numpy as np


def fail(msg):
    print(f"check_case: FAIL: {msg}", file=sys.stderr)
    sys.exit(1)


def main(path):
    with zipfile.ZipFile(path) as z:
        bad = z.testzip()
        if bad is not None:
            fail(f"{path}: CRC mismatch in {bad}")
        meta = json.loads(z.read("meta.json"))
    if meta.get("format") != "slosh-case":
        fail(f"{path}: format {meta.get('format')!r}, expected 'slosh-case'")
    n, m = meta["n_fluid"], meta["n_boundary"]
    data = np.load(path)
    shapes = {
        "fluid_position": (n, 3),
        "fluid_density": (n,),
        "fluid_mass": (n,),
        "boundary_centroid": (m, 3),
        "boundary_normal": (m, 3),
        "boundary_tangent": (m, 3),
        "boundary_area": (m,),
        "boundary_group": (m,),
    }
    if "fluid_velocity" in data.files:
        shapes["fluid_velocity"] = (n, 3)
    a = {}
    for name, shape in shapes.items():
        if name not in data.files:
            fail(f"{path}: no array {name}")
        a[name] = data[name]
        if a[name].shape != shape:
            fail(f"{name}: shape {a[name].shape}, expected {shape}")
        if not np.all(np.isfinite(a[name])):
            fail(f"{name}: non-finite values")
    for name in ("fluid_mass", "fluid_density", "boundary_area"):
        if not np.all(a[name] > 0):
            fail(f"{name}: values <= 0 (first at {int(np.argmin(a[name] > 0))})")
    norm = np.linalg.norm(a["boundary_normal"].astype(np.float64), axis=1)
    if m and np.max(np.abs(norm - 1.0)) > 1e-3:
        fail(f"boundary_normal: not unit (worst |n| = {norm[np.argmax(np.abs(norm - 1))]})")
    if m and int(a["boundary_group"].max()) >= len(meta["group_names"]):
        fail("boundary_group: index beyond group_names")
    total = float(a["fluid_mass"].astype(np.float64).sum())
    expected = meta["rho0"] * meta["liquid_volume"]
    rel = abs(total - expected) / expected
    if rel > 1e-3:
        fail(f"total mass {total:.6g} kg vs rho0 * liquid_volume = {expected:.6g} kg (relative {rel:.2e} > 1e-3)")
    print(
        f"check_case: ok: {path}: {n} fluid particles, {m} boundary elements, "
        f"mass {total:.6g} kg (rho0 V = {expected:.6g} kg, rel {rel:.1e}), "
        f"groups {meta['group_names']}"
    )


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1])
