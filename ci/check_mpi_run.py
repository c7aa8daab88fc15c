"""`aprsph-mpi run` under mpiexec against `aprsph run`: the same problem on 1 process (aprsph), on
2 and 4 processes (aprsph-mpi) writes the same run: every snapshot's particles (matched by id),
every row of conservation.csv (and of accretion.csv) and every metric of result.json agree to
round-off; and a run restarts from a snapshot on another process count (one written by one
process continued on 4, one written by 2 continued on one) and ends where the uninterrupted run
ends.

Bounds. Bits do not agree: a process's tree holds its ghosts, so neighbour sums run in another
order. Two things then set the difference of a field. One is round-off, which the MPI agreement
tests (verification/mpi) bound by 1e-10 (largest measured over 450 steps: 1.1e-12). The other is
the h-rho iteration, which stops within h_tolerance of its root, and which round-off can stop an
iteration apart (galilean_invariance measures the same between frames): h then differs by up to
about 2 h_tolerance and rho by dim times that (the 2D sound wave at its default 1e-10: rho
4.0e-10, measured). The cases run at h_tolerance 1e-14, so that round-off alone is left (largest
field difference measured 5.7e-12; 4e-11 at 1e-12, where the stopping still shows).

- Fields: 1e-10 of their scale. The scale is the largest magnitude (at least 1 for the
  viscosity's alpha, a coefficient of order one), u^0.5 (the sound speed's) for velocities, and
  for the rates the SPH scale of the terms they sum: u/h for the acceleration, u^1.5/h for du/dt,
  u^0.5/h for div v. A sound wave's velocities are 1e-4 of the sound speed, and its acceleration
  is the small remainder of pressure terms a hundred thousand times larger. A decomposition that
  lost or staled a neighbour gives 4e-4 to 2e-2.
- Conserved totals: 1e-10 of their scale (momentum against sqrt(2 M E), energies against the
  largest energy).
- Metrics: 1e-6 relative, or 1e-11 absolute for those at round-off (a drift of 1e-16 against
  3e-17). The wave's metrics divide by its 1e-4 amplitude or are a fit's small remainder: its
  phase error was 1.7e-6 apart at h_tolerance 1e-10; at 1e-14 its metrics are 3.3e-8 apart at
  most. Counts (steps, particles, updates) exactly.

With --defect, aprsph-mpi runs with ghosts left stale through the density pass
(APRSPH_TEST_STALE_GHOSTS=1), and every case must fail the comparison.

Usage: check_mpi_run.py APRSPH APRSPH_MPI MPIEXEC OUT_DIR [--defect]
"""
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np

FIELD_TOL, METRIC_REL, METRIC_ABS = 1e-10, 1e-6, 1e-11
EXACT_METRICS = {"steps", "n_particles", "particle_updates", "mass_drift", "mass_drift_max"}
TIMING_METRICS = {"wall_seconds", "cpu_seconds", "updates_per_second"}

# (name, problem, settings): each a few seconds on one process, at h_tolerance 1e-14 (see above).
COMMON = ["h_tolerance=1e-14"]
CASES = [
    ("sod_1d", "sod_shock", ["dim=1", "n_snapshots=2"]),
    ("sod_3d", "sod_shock", ["dim=3", "t_end=0.03", "n_snapshots=1"]),
    ("sound_wave_2d", "sound_wave", ["dim=2", "n_snapshots=1"]),
    # A disc about a star (its probe runs on rank 0 on the gathered particles), without the
    # accretion and individual timesteps a run over several processes does not support yet.
    ("keplerian_ring_2d", "keplerian_ring", ["dim=2", "t_end=0.5", "n_snapshots=1", "star.r_acc=0", "star.r_acc_inner=0",
                                             "individual_timesteps=false"]),
    # A viscous ring spreading about a live star whose accretion radius cuts into it: the physical
    # viscosity's velocity gradients of the ghosts, and accretion events on every process.
    ("spreading_ring_2d", "spreading_ring", ["dim=2", "ring.n=2000", "t_end=0.3", "n_snapshots=1", "star.fixed=false",
                                             "star.r_acc=0.95", "star.r_acc_inner=0.9"]),
]


class Mismatch(Exception):
    pass


def run(cmd, env=None):
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    if r.returncode != 0:
        raise Mismatch(f"{' '.join(map(str, cmd))} exited {r.returncode}: {r.stderr.strip().splitlines()[:3]}")


def mpi_env():
    env = dict(os.environ)
    env.update({"OMP_NUM_THREADS": "1", "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
                "OMPI_MCA_rmaps_base_oversubscribe": "1", "OMPI_MCA_btl_vader_single_copy_mechanism": "none"})
    return env


def by_id(group):
    ids = group["ParticleIDs"][()]
    return ids, np.argsort(ids, kind="stable")


# Velocities against the sound speed, rates against the terms they sum: exponents (p, q) of u^p / h^q.
RATE_SCALES = {"Velocities": (0.5, 0.0), "Acceleration": (1.0, 1.0), "InternalEnergyRate": (1.5, 1.0), "VelocityDivergence": (0.5, 1.0)}


def field_scale(group, name, x, order):
    scale = float(np.max(np.abs(x))) if x.size else 0.0
    if name == "ViscosityAlpha":  # a coefficient of order one (alpha_max), however small the switch keeps it
        scale = max(scale, 1.0)
    if name in RATE_SCALES and "InternalEnergy" in group and "SmoothingLength" in group:
        p, q = RATE_SCALES[name]
        u, h = group["InternalEnergy"][()][order], group["SmoothingLength"][()][order]
        scale = max(scale, float(np.max(np.abs(u) ** p / h ** q)))
    return scale


def compare_group(a, b, where, sort, tol):
    names = sorted(a.keys())
    if names != sorted(b.keys()):
        raise Mismatch(f"{where}: datasets {names} against {sorted(b.keys())}")
    if sort:
        ia, oa = by_id(a)
        ib, ob = by_id(b)
        if not np.array_equal(ia[oa], ib[ob]):
            raise Mismatch(f"{where}: the particle ids differ ({len(ia)} against {len(ib)} particles)")
    worst = 0.0
    oa = oa if sort else slice(None)
    for name in names:
        x, y = a[name][()], b[name][()]
        if sort and x.ndim >= 1 and len(x) == len(oa):
            x, y = x[oa], y[ob]
        if x.shape != y.shape:
            raise Mismatch(f"{where}/{name}: shapes {x.shape} against {y.shape}")
        if not np.issubdtype(x.dtype, np.floating):
            if not np.array_equal(x, y):
                raise Mismatch(f"{where}/{name}: integer values differ")
            continue
        scale = field_scale(a, name, x, oa)
        diff = float(np.max(np.abs(x - y))) if x.size else 0.0
        rel = diff / scale if scale > 0 else diff
        if not rel <= tol:
            raise Mismatch(f"{where}/{name}: largest difference {rel:.3g} of its scale (bound {tol:.3g})")
        worst = max(worst, rel)
    return worst


def compare_snapshots(a_dir, b_dir, pairs, tol):
    worst = 0.0
    for name_a, name_b in pairs:
        with h5py.File(a_dir / name_a) as a, h5py.File(b_dir / name_b) as b:
            ta, tb = a["Header"].attrs["Time"], b["Header"].attrs["Time"]
            if abs(ta - tb) > 1e-12 * max(abs(ta), 1e-300):
                raise Mismatch(f"{name_a}: time {ta!r} against {tb!r}")
            worst = max(worst, compare_group(a["PartType0"], b["PartType0"], f"{b_dir.name}/{name_b}/PartType0", True,
                                             tol))
            if "PartType5" in a or "PartType5" in b:
                worst = max(worst, compare_group(a["PartType5"], b["PartType5"], f"{b_dir.name}/{name_b}/PartType5",
                                                 False, tol))
    return worst


def read_rows(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def compare_conservation(a_dir, b_dir, tol):
    a, b = read_rows(a_dir / "conservation.csv"), read_rows(b_dir / "conservation.csv")
    if len(a["time"]) != len(b["time"]):
        raise Mismatch(f"{b_dir.name}: {len(b['time'])} conservation rows against {len(a['time'])}")
    if not np.array_equal(a["n"], b["n"]):
        raise Mismatch(f"{b_dir.name}: particle counts differ in conservation.csv")
    energy = float(np.max(np.abs(a["ekin"]) + np.abs(a["etherm"]) + np.abs(a["epot"])))
    momentum = float(np.sqrt(2.0 * np.max(a["mass"]) * energy))
    scales = {"time": float(np.max(np.abs(a["time"]))), "mass": float(np.max(a["mass"]))}
    for k in ("px", "py", "pz", "lx", "ly", "lz"):
        scales[k] = momentum
    for k in ("ekin", "etherm", "etot", "epot", "esink"):
        scales[k] = energy
    worst = 0.0
    for k, s in scales.items():
        rel = float(np.max(np.abs(a[k] - b[k]))) / s
        if not rel <= tol:
            raise Mismatch(f"{b_dir.name}/conservation.csv: column {k} differs by {rel:.3g} of its scale")
        worst = max(worst, rel)
    return worst


def compare_other_series(a_dir, b_dir, tol):
    """Every other series file (accretion.csv): the same rows, each column within tol of its largest value."""
    worst = 0.0
    for path in sorted(a_dir.glob("*.csv")):
        if path.name == "conservation.csv":
            continue
        if not (b_dir / path.name).exists():
            raise Mismatch(f"{b_dir.name}: no {path.name}")
        a, b = read_rows(path), read_rows(b_dir / path.name)
        for k in a:
            if len(a[k]) != len(b[k]):
                raise Mismatch(f"{b_dir.name}/{path.name}: {len(b[k])} rows against {len(a[k])}")
            scale = float(np.max(np.abs(a[k]))) if len(a[k]) else 0.0
            rel = float(np.max(np.abs(a[k] - b[k]))) / scale if scale > 0 else 0.0
            if not rel <= tol:
                raise Mismatch(f"{b_dir.name}/{path.name}: column {k} differs by {rel:.3g} of its largest value")
            worst = max(worst, rel)
    return worst


def compare_metrics(a_dir, b_dir):
    ra, rb = (json.loads((d / "result.json").read_text()) for d in (a_dir, b_dir))
    if ra["status"] != "ok" or rb["status"] != "ok":
        raise Mismatch(f"{b_dir.name}: status {ra['status']} / {rb['status']}: {rb.get('error')}")
    ma = {k: v for k, v in ra["metrics"].items() if k not in TIMING_METRICS}
    mb = {k: v for k, v in rb["metrics"].items() if k not in TIMING_METRICS}
    if sorted(ma) != sorted(mb):
        raise Mismatch(f"{b_dir.name}: metrics {sorted(set(ma) ^ set(mb))} on one side only")
    worst = 0.0
    for k in ma:
        x, y = ma[k], mb[k]
        ok = x == y if k in EXACT_METRICS else abs(x - y) <= METRIC_REL * max(abs(x), abs(y)) + METRIC_ABS
        if not ok:
            raise Mismatch(f"{b_dir.name}: metric {k} = {y!r} against {x!r}")
        if abs(x - y) > METRIC_ABS:
            worst = max(worst, abs(x - y) / max(abs(x), abs(y)))
    return len(ma), worst


def snapshots(d):
    return sorted(p.name for p in d.glob("snap_*.h5"))


def check_case(aprsph, aprsph_mpi, mpiexec, out, name, problem, sets, defect=False):
    env = mpi_env()
    if defect:
        env["APRSPH_TEST_STALE_GHOSTS"] = "1"
    args = [a for s in COMMON + sets for a in ("--set", s)]
    one = out / name / "np1"
    run([aprsph, "--threads", "1", "run", problem, *args, "--out", one], env)
    tol = FIELD_TOL
    lines = []
    for np_ in (2, 4):
        d = out / name / f"np{np_}"
        run([mpiexec, "-n", str(np_), "--oversubscribe", aprsph_mpi, "--threads", "1", "run", problem, *args,
             "--out", d], env)
        if snapshots(d) != snapshots(one):
            raise Mismatch(f"{name} np{np_}: snapshots {snapshots(d)} against {snapshots(one)}")
        f = compare_snapshots(one, d, [(s, s) for s in snapshots(one)], tol)
        c = max(compare_conservation(one, d, tol), compare_other_series(one, d, tol))
        m, w = compare_metrics(one, d)
        lines.append(f"{np_} processes: fields {f:.2g}, totals {c:.2g} (bound {tol:.2g}), {m} metrics within "
                     f"{w:.2g} (bound {METRIC_REL:g})")
    # Restarts across process counts: 1 -> 4 and 2 -> 1, from the first snapshot after the start.
    last = snapshots(one)[-1]
    for writer, reader in ((1, 4), (2, 1)):
        mid = out / name / f"np{writer}" / snapshots(one)[1]
        d = out / name / f"restart_{writer}_to_{reader}"
        cmd = [aprsph, "--threads", "1"] if reader == 1 else [mpiexec, "-n", str(reader), "--oversubscribe",
                                                              aprsph_mpi, "--threads", "1"]
        run([*cmd, "run", problem, "--restart", mid, "--out", d], env)
        ended = snapshots(d)[-1]
        f = compare_snapshots(one, d, [(last, ended)], tol)
        lines.append(f"restart written by {writer}, continued on {reader}: final fields {f:.2g}")
    print(f"{name}: " + "; ".join(lines))


def main():
    aprsph, aprsph_mpi, mpiexec, out = sys.argv[1], sys.argv[2], sys.argv[3], Path(sys.argv[4])
    defect = "--defect" in sys.argv[5:]
    failed = False
    for case in CASES:
        try:
            check_case(aprsph, aprsph_mpi, mpiexec, out, *case, defect=defect)
            if defect:
                print(f"{case[0]}: FAIL: the stale ghosts went unseen")
                failed = True
        except Mismatch as e:
            print(f"{case[0]}: {'caught the stale ghosts' if defect else 'FAIL'}: {e}")
            failed = failed or not defect
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
