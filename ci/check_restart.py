"""Restart bit-identity through the CLI: a run to t_end and a run restarted from its midpoint
snapshot end with identical particle data (every PartType0 dataset, bit for bit), with global
and with individual timesteps."""
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def check(aprsph, out, individual):
    common = ["--set", "dim=2", "--set", "nx=32", "--set", "t_end=0.04", "--set", "n_snapshots=1",
              "--set", f"individual_timesteps={'true' if individual else 'false'}"]
    run([aprsph, "run", "sod_shock", *common, "--out", str(out / "full")])
    mid = out / "full" / "snap_0001.h5"
    run([aprsph, "run", "sod_shock", "--restart", str(mid), "--out", str(out / "restarted")])
    mode = "individual" if individual else "global"
    with h5py.File(out / "full" / "snap_0002.h5") as a, h5py.File(out / "restarted" / "snap_0000.h5") as b:
        assert a["Header"].attrs["Time"] == b["Header"].attrs["Time"], "end times differ"
        names = sorted(a["PartType0"].keys())
        assert names == sorted(b["PartType0"].keys()), "different datasets"
        for name in names:
            x, y = a["PartType0"][name][()], b["PartType0"][name][()]
            if x.shape != y.shape or x.tobytes() != y.tobytes():
                diff = np.max(np.abs(x.astype(float) - y.astype(float))) if x.shape == y.shape else "shape"
                sys.exit(f"{mode} timesteps: restart differs in PartType0/{name}: max difference {diff}")
        print(f"{mode} timesteps: restart bit-identical over {len(names)} datasets, "
              f"{a['Header'].attrs['NumPart_ThisFile'][0]} particles")


def main():
    aprsph, out = sys.argv[1], Path(sys.argv[2])
    check(aprsph, out / "global", False)
    check(aprsph, out / "individual", True)


if __name__ == "__main__":
    main()
