"""aprsph render: the interpolated density of a uniform lattice is the lattice's density inside the box
(2D map, 3D slice and column), the grid equals a brute-force kernel sum at every pixel, and each kind of
picture is written (1D profile, APR levels beside the map)."""

import numpy as np
import pytest

import synthetic
from aprsph_report import render
from aprsph_report.kernels import KERNELS

SIDE = 12


def lattice(dim, side=SIDE, h_fact=1.2, levels=False):
    axes = [(np.arange(side) + 0.5) / side] * dim
    pos = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)
    n = len(pos)
    fields = {"Coordinates": pos, "Velocities": np.tile([0.3, 0.4, 0.0][:dim], (n, 1)),
              "Masses": np.full(n, 1.0 / n), "Density": np.ones(n), "SmoothingLength": np.full(n, h_fact / side),
              "InternalEnergy": np.ones(n)}
    if levels:
        fields["RefinementLevel"] = (np.linalg.norm(pos - 0.5, axis=1) < 0.25).astype(np.int8)
    return fields


def interior(grid, lo, hi, margin):
    """Pixels farther than margin from every edge of the box [0, 1]^2."""
    nx, ny = grid.shape
    cx = lo[0] + (np.arange(nx) + 0.5) * (hi[0] - lo[0]) / nx
    cy = lo[1] + (np.arange(ny) + 0.5) * (hi[1] - lo[1]) / ny
    keep = ((cx > margin) & (cx < 1 - margin))[:, None] & ((cy > margin) & (cy < 1 - margin))[None, :]
    return grid[keep]


@pytest.mark.parametrize("dim,mode", [(2, "slice"), (3, "slice"), (3, "column")])
def test_uniform_lattice_density_is_recovered_inside(tmp_path, dim, mode):
    path = tmp_path / "snap.h5"
    synthetic.write_snapshot(path, dim, lattice(dim), periodic=(0, 0, 0))
    snap = render.load_snapshot(path)
    grid, lo, hi, _ = render.interpolate(snap, "density", mode, None, 64)
    # Away from the walls by the quintic's support (3 h = 0.3) the sum over a lattice with h = 1.2 dx is
    # the density to the kernel's quadrature error: measured 1.3e-4 (2D), 1.4e-4 (3D slice), 7.2e-5 (3D
    # column); bound 3e-4. A normalisation or h^-dim factor off by 0.1% fails it.
    inside = interior(grid, lo, hi, 0.3)
    assert inside.size > 0
    assert np.max(np.abs(inside - 1.0)) < 3e-4


def test_periodic_box_has_no_false_edge(tmp_path):
    path = tmp_path / "snap.h5"
    synthetic.write_snapshot(path, 2, lattice(2), periodic=(1, 1, 1))
    grid, _, _, _ = render.interpolate(render.load_snapshot(path), "density", "slice", None, 64)
    # With the images across the walls every pixel sees the whole lattice (without them the corners
    # fall to a quarter); measured 1.3e-4 off everywhere, the interior's bound.
    assert np.max(np.abs(grid - 1.0)) < 3e-4
    walled = tmp_path / "walled.h5"
    synthetic.write_snapshot(walled, 2, lattice(2), periodic=(0, 0, 0))
    grid, _, _, _ = render.interpolate(render.load_snapshot(walled), "density", "slice", None, 64)
    assert np.min(grid) < 0.5


def test_velocity_map_is_the_speed_inside(tmp_path):
    path = tmp_path / "snap.h5"
    synthetic.write_snapshot(path, 2, lattice(2))
    grid, lo, hi, label = render.interpolate(render.load_snapshot(path), "velocity", "slice", None, 64)
    assert label == "|v|"
    # sum (m / rho) |v| W: |v| = 0.5 times the lattice's quadrature error (measured 6.5e-5), bound 1.5e-4.
    assert np.max(np.abs(interior(grid, lo, hi, 0.3) - 0.5)) < 1.5e-4


def test_slice_equals_brute_force_kernel_sum():
    rng = np.random.default_rng(7)
    x, y, dz = rng.random(40), rng.random(40), 0.1 * rng.random(40)
    m, h = rng.random(40), 0.05 + 0.1 * rng.random(40)
    f, support, norms = KERNELS["quintic"]
    lo, dx, shape = np.array([0.0, 0.0]), 1.0 / 32, (32, 24)
    grid = render.deposit(x, y, norms[3] * m / h ** 3, h, f, support, lo, dx, shape, dz=dz)
    cx, cy = (np.arange(32) + 0.5) * dx, (np.arange(24) + 0.5) * dx
    r = np.sqrt((cx[:, None, None] - x) ** 2 + (cy[None, :, None] - y) ** 2 + dz ** 2)
    brute = np.sum(m * norms[3] * f(np.minimum(r / h, support)) / h ** 3, axis=2)
    np.testing.assert_allclose(grid, brute, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("dim,field,mode", [(1, "density", "slice"), (2, "level", "slice"),
                                            (2, "density", "slice"), (3, "velocity", "column")])
def test_pictures_are_written(tmp_path, dim, field, mode):
    path, out = tmp_path / "snap.h5", tmp_path / "pic.png"
    synthetic.write_snapshot(path, dim, lattice(dim, side=8 if dim == 3 else SIDE, levels=True))
    line = render.render(path, out, field, mode, None, 48)
    assert out.stat().st_size > 1000 and out.read_bytes()[:4] == b"\x89PNG"
    assert line.startswith(f"wrote {out}")


def test_a_1d_profile_across_three_decades_is_drawn_on_a_log_axis(tmp_path):
    fields = lattice(1)
    fields["Density"] = np.where(fields["Coordinates"][:, 0] < 0.5, 1.0, 1e-3)
    path, out = tmp_path / "snap.h5", tmp_path / "pic.png"
    synthetic.write_snapshot(path, 1, fields)
    assert render.render(path, out, "density", "slice", None, 48).endswith("(log axis) (12 particles)")
    synthetic.write_snapshot(path, 1, lattice(1))
    assert "log axis" not in render.render(path, out, "density", "slice", None, 48)


def test_bad_input_is_one_line(tmp_path, capsys):
    assert render.main([str(tmp_path / "missing.h5"), "--out", str(tmp_path / "x.png")]) == render.EXIT_INPUT
    assert "no such file" in capsys.readouterr().err
