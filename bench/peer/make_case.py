#!/usr/bin/python3
"""The peer benchmark's case on a packing made by `sinterdem generate bench/peer/packing.toml`.

usage: make_case.py GEN_DIR OUT_DIR [STEPS=2000]
Writes OUT_DIR/particles.csv (GEN_DIR/specimen.csv with a random velocity for every particle) and
OUT_DIR/peer.toml: the case of ../shared/peers/dump_to_case.py (Hertz-Mindlin, mu 0.3, e 0.5,
periodic, dt = 1 ns) in two stages, "warm" (200 steps) and "timed" (STEPS steps), so that its
stage-end checkpoints (checkpoint/stage-0.bin, stage-1.bin) hold the state after 200 and
200 + STEPS steps. The generator leaves the packing at rest; the velocities (each component
uniform in [-2, 2] m/s, seed 4711) keep its contacts sliding and its pair list rebuilding,
as the kinetic energy left in the LAMMPS packing does. Standard library only; deterministic.
"""
import os
import random
import sys
import tomllib


def main():
    gen, out = sys.argv[1], sys.argv[2]
    steps = int(sys.argv[3]) if len(sys.argv) > 3 else 2000
    with open(os.path.join(gen, "case.toml"), "rb") as f:
        domain = tomllib.load(f)["domain"]
    lo, hi = domain["min"], domain["max"]
    os.makedirs(out, exist_ok=True)
    rng = random.Random(4711)
    with open(os.path.join(gen, "specimen.csv")) as f:
        lines = f.read().splitlines()
    if lines[0] != "id,material,x,y,z,radius":
        sys.exit(f"make_case.py: unexpected header in {gen}/specimen.csv: {lines[0]}")
    with open(os.path.join(out, "particles.csv"), "w") as f:
        f.write("id,material,x,y,z,radius,vx,vy,vz\n")
        for line in lines[1:]:
            v = [4.0 * rng.random() - 2.0 for _ in range(3)]
            f.write(f"{line},{v[0]!r},{v[1]!r},{v[2]!r}\n")
    with open(os.path.join(out, "peer.toml"), "w") as f:
        f.write(f"""# Peer benchmark: Hertz-Mindlin, periodic, dt = 1 ns, 200 + {steps} steps.
[simulation]
time_step = 1e-9
mass_scaling = 1.0
threads = 0

[domain]
min = [{lo[0]!r}, {lo[1]!r}, {lo[2]!r}]
max = [{hi[0]!r}, {hi[1]!r}, {hi[2]!r}]
periodic = [true, true, true]

[[material]]
name = "grain"
density = 5910.0
young_modulus = 183e9
poisson_ratio = 0.34
thermal_expansion = 0.0
reference_temperature = 293.0

[[interaction]]
materials = ["grain", "grain"]
friction = 0.3
restitution = 0.5

[particles]
file = "particles.csv"

[[stage]]
name = "warm"
duration = {200 * 1e-9!r}
temperature = 293.0

[[stage]]
name = "timed"
duration = {steps * 1e-9!r}
temperature = 293.0

[output]
history_every = 1e-8
snapshots = "stage_end"
checkpoint_every = inf
""")


if __name__ == "__main__":
    main()
