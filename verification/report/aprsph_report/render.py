"""Command line: python3 -m aprsph_report.render SNAPSHOT --out PNG [--field density|velocity|level]
[--slice|--column] [--z Z] [--pixels N]: a quick picture of one snapshot. 1D: the field against x (each
particle); 2D: a map by SPH kernel interpolation to a grid; 3D: a slice through z (default the box's
middle) or the column through z. With APR the particles are also drawn coloured by refinement level."""

import argparse
import sys
from pathlib import Path

import numpy as np

from .disc import column_density
from .kernels import KERNELS, column_kernel, kernel_name
from .load import LoadError, load_snapshot

FIELDS = ("density", "velocity", "level")
PIXELS = 256
LOG_RANGE = 100.0  # a 1D density profile whose max/min exceeds this is drawn on a log axis
# SPLASH's minimum smoothing length on a grid, half a pixel, so every particle reaches a pixel centre
# (Price 2007, PASA 24, 159), as in the report's disc images (disc.H_MIN_PIXELS).
H_MIN_PIXELS = 0.5
# Without periodic walls the picture spans this central share of the particles in each axis, so that a
# few ejected particles do not shrink the gas to a dot.
EXTENT_QUANTILE = 0.995
EXIT_OK, EXIT_INPUT = 0, 2


def particle_values(snap, field):
    """The field per gas particle: Density, |Velocities| or RefinementLevel (0 without APR)."""
    if field == "density":
        return np.asarray(snap.get("Density"), dtype=float)
    if field == "velocity":
        return np.linalg.norm(np.asarray(snap.get("Velocities"), dtype=float).reshape(snap.n, -1), axis=1)
    if "RefinementLevel" in snap.fields:
        return np.asarray(snap.fields["RefinementLevel"], dtype=float)
    return np.zeros(snap.n)


def levels(snap):
    """RefinementLevel, or None when the run has no APR (or nothing is refined)."""
    lev = snap.fields.get("RefinementLevel")
    if lev is None or np.max(lev, initial=0) == 0:
        return None
    return np.asarray(lev, dtype=int)


def extent(snap, pos):
    """(lo, hi) of the picture in x and y: the box when both axes are periodic, else the particles'
    central EXTENT_QUANTILE with a 5% margin."""
    if snap.periodic[:2].all():
        return np.asarray(snap.box_lo[:2], dtype=float), np.asarray(snap.box_hi[:2], dtype=float)
    tail = 0.5 * (1.0 - EXTENT_QUANTILE)
    lo, hi = np.quantile(pos[:, :2], tail, axis=0), np.quantile(pos[:, :2], 1.0 - tail, axis=0)
    pad = 0.05 * np.maximum(hi - lo, 1e-12)
    return lo - pad, hi + pad


def deposit(x, y, weights, h, value_of_q, support, lo, dx, shape, dz=None):
    """sum_j weights_j f(q_j) on the pixel centres lo + (i + 1/2) dx, q = sqrt(|R - R_j|^2 + dz_j^2) / h_j:
    a slice through a 3D run, particle by particle (only those within their support of the slice); the
    norm and h^-3 are in the weights. Maps and columns use the report's vectorised disc.column_density."""
    grid = np.zeros(shape)
    cx = lo[0] + (np.arange(shape[0]) + 0.5) * dx
    cy = lo[1] + (np.arange(shape[1]) + 0.5) * dx
    for j in range(len(x)):
        reach = support * h[j]
        i0, i1 = np.searchsorted(cx, [x[j] - reach, x[j] + reach])
        k0, k1 = np.searchsorted(cy, [y[j] - reach, y[j] + reach])
        if i0 >= i1 or k0 >= k1:
            continue
        r2 = (cx[i0:i1, None] - x[j]) ** 2 + (cy[None, k0:k1] - y[j]) ** 2
        if dz is not None:
            r2 = r2 + dz[j] ** 2
        q = np.sqrt(r2) / h[j]
        grid[i0:i1, k0:k1] += weights[j] * np.where(q < support, value_of_q(q), 0.0)
    return grid


def periodic_images(snap, columns, h, support):
    """The particles plus their images across each periodic wall of x and y that they reach within
    support h, so that a periodic box's picture has no false edge; columns[0] holds the positions."""
    for axis in range(2):
        if not snap.periodic[axis]:
            continue
        lo, hi = snap.box_lo[axis], snap.box_hi[axis]
        x, reach = columns[0][:, axis], support * h
        copies = []
        for shift, near in ((hi - lo, x - lo < reach), (lo - hi, hi - x < reach)):
            moved = [c[near].copy() for c in columns]
            moved[0][:, axis] += shift
            copies.append(moved + [h[near]])
        columns = [np.concatenate([c] + [m[k] for m in copies]) for k, c in enumerate(columns)]
        h = np.concatenate([h] + [m[-1] for m in copies])
    return columns, h


def interpolate(snap, field, mode, z, pixels):
    """The picture of a 2D or 3D snapshot: (grid[ix, iy], lo, hi, label)."""
    pos = np.asarray(snap.get("Coordinates"), dtype=float).reshape(snap.n, -1)
    lo, hi = extent(snap, pos)
    dx = float(np.max(hi - lo)) / pixels
    shape = tuple(max(1, int(np.ceil(w / dx))) for w in hi - lo)
    h = np.maximum(np.asarray(snap.get("SmoothingLength"), dtype=float), H_MIN_PIXELS * dx)
    name = kernel_name(snap.attrs.get("kernel") or snap.parameters.get("kernel") or "quintic")
    f, support, norms = KERNELS[name]
    columns = [pos, np.asarray(snap.get("Masses"), dtype=float), np.asarray(snap.get("Density"), dtype=float),
               particle_values(snap, field)]
    (pos, mass, rho, value), h = periodic_images(snap, columns, h, support)
    if snap.dim == 2 or mode == "column":
        kern = column_kernel(name, snap.dim)
        side = max(shape)

        def plane(weights):  # sum_j weights_j Y(q) / h_j^2 on the square grid, cropped to the picture
            return column_density(pos[:, 0], pos[:, 1], weights, h, kern, lo, dx, side).sigma[:shape[0], :shape[1]]

        # rho(r) = sum m W; a field A as sum (m / rho) A W, or through z mass-weighted: sum m A Y / sum m Y.
        if field == "density":
            grid = plane(mass)
            label = "density" if snap.dim == 2 else "column density"
        elif snap.dim == 2:
            grid = plane(mass / rho * value)
            label = "|v|"
        else:
            top, bottom = plane(mass * value), plane(mass)
            grid = np.divide(top, bottom, out=np.zeros_like(top), where=bottom > 0)
            label = "mass-weighted |v| through z"
        return grid, lo, lo + dx * np.array(shape), label
    z0 = 0.5 * (snap.box_lo[2] + snap.box_hi[2]) if z is None else z
    dz = pos[:, 2] - z0
    near = np.abs(dz) < support * h
    w3 = (mass / h ** 3 if field == "density" else mass / rho * value / h ** 3)[near]
    grid = deposit(pos[near, 0], pos[near, 1], w3 * norms[3], h[near], f, support, lo, dx, shape, dz=dz[near])
    label = ("density" if field == "density" else "|v|") + f" in the slice z = {z0:.4g}"
    return grid, lo, lo + dx * np.array(shape), label


def render(path, out, field="density", mode="slice", z=None, pixels=PIXELS):
    """Writes the PNG of one snapshot; returns a one-line description."""
    from .figure import plt, save  # matplotlib only when a picture is drawn

    snap = load_snapshot(path)
    lev = levels(snap)
    pos = np.asarray(snap.get("Coordinates"), dtype=float).reshape(snap.n, -1)
    value = particle_values(snap, field)
    title = f"{snap.path.name}: {snap.parameters.get('problem', snap.attrs.get('problem', ''))} t = {snap.time:.4g}"
    if snap.dim == 1 or field == "level":
        fig, ax = plt.subplots(figsize=(6.4, 4.8))
        colour = lev if lev is not None else None
        if snap.dim == 1:
            art = ax.scatter(pos[:, 0], value, s=6, **({} if colour is None else {"c": colour, "cmap": "viridis"}))
            ax.set_xlabel("x")
            ax.set_ylabel({"density": "density", "velocity": "|v|", "level": "refinement level"}[field])
            # Densities spanning more than a hundredfold (LeBlanc's tube: 1e3) on a log axis, or the
            # low state is a line on the floor.
            if field == "density" and value.size and value.min() > 0 and value.max() > LOG_RANGE * value.min():
                ax.set_yscale("log")
        else:
            art = ax.scatter(pos[:, 0], pos[:, 1], c=value if lev is None else lev, s=2, cmap="viridis")
            ax.set_aspect("equal")
            ax.set_xlabel("x")
            ax.set_ylabel("y")
        if colour is not None or (snap.dim > 1):
            fig.colorbar(art, ax=ax, label="refinement level")
        what = f"{snap.dim}D particles, {field}" + (" (log axis)" if snap.dim == 1 and ax.get_yscale() == "log" else "")
    else:
        grid, lo, hi, label = interpolate(snap, field, mode, z, pixels)
        panels = 2 if lev is not None else 1
        fig, axes = plt.subplots(1, panels, figsize=(6.4 * panels, 5.2), squeeze=False)
        ax = axes[0][0]
        im = ax.imshow(grid.T, origin="lower", extent=(lo[0], hi[0], lo[1], hi[1]), cmap="magma", aspect="equal")
        fig.colorbar(im, ax=ax, label=label)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        if lev is not None:
            side = axes[0][1]
            art = side.scatter(pos[:, 0], pos[:, 1], c=lev, s=1, cmap="viridis")
            side.set_xlim(lo[0], hi[0])
            side.set_ylim(lo[1], hi[1])
            side.set_aspect("equal")
            side.set_title("particles by refinement level")
            fig.colorbar(art, ax=side, label="refinement level")
        what = f"{snap.dim}D {label}, {grid.shape[0]}x{grid.shape[1]} pixels, range {grid.min():.4g} to {grid.max():.4g}"
    fig.suptitle(title)
    out = save(fig, out, tight=False)
    return f"wrote {out}: {what} ({snap.n} particles)"


def parse_args(argv):
    parser = argparse.ArgumentParser(prog="aprsph render", description=__doc__)
    parser.add_argument("snapshot", type=Path)
    parser.add_argument("--out", type=Path, required=True, help="PNG to write")
    parser.add_argument("--field", choices=FIELDS, default="density")
    how = parser.add_mutually_exclusive_group()
    how.add_argument("--slice", dest="mode", action="store_const", const="slice", help="3D: a slice through z")
    how.add_argument("--column", dest="mode", action="store_const", const="column", help="3D: the column through z")
    parser.add_argument("--z", type=float, default=None, help="3D slice: its z (default the box's middle)")
    parser.add_argument("--pixels", type=int, default=PIXELS, help="pixels along the longer side")
    parser.set_defaults(mode="slice")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    if args.pixels < 8 or args.pixels > 4096:
        print(f"error: --pixels {args.pixels} is not in [8, 4096]", file=sys.stderr)
        return EXIT_INPUT
    try:
        print(render(args.snapshot, args.out, args.field, args.mode, args.z, args.pixels))
    except (LoadError, ValueError) as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_INPUT
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
