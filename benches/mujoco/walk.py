"""The slow walk in both engines: where their heading rates part.

Runs MuJoCo, with the second engine's hard friction, on the drive of one
`monodrive sim --samples` run and prints, for both engines over the window from
1 s after the drive starts: the heading change, the wheels' roll angle phi, the
heading per radian of roll (the steering: the cone's (r1 - r2)/ls), the mean
radii and loads, the share of samples on two feet per wheel, and the mean
pendulum angle gamma. Run it through `benches/mujoco/convergence.sh`.
"""

import argparse
import json

import numpy as np

from convergence import WINDOW_AFTER_DRIVE, run_mujoco
from engine import HARD_FRICTION, urdf_extras  # side_by_side, via convergence, put it on the path

DT = 2.5e-4  # s, with the contact and equality time constants at 2 dt (the second engine's)


def row(engine, samples, t0):
    """The module docstring's numbers of one run as a markdown table row."""
    w = [s for s in samples if s["t"] >= t0]
    mean = lambda k: float(np.mean([s[k] for s in w]))
    two = lambda k: float(np.mean([s[k] >= 2 for s in w]))
    turn, roll = w[-1]["theta"] - w[0]["theta"], w[-1]["phi"] - w[0]["phi"]
    return (
        f"| {engine} | {turn:.4f} | {roll:.3f} | {turn / roll:.4f} | {1e3 * mean('r1'):.2f} | {1e3 * mean('r2'):.2f} "
        f"| {mean('load1'):.2f} | {mean('load2'):.2f} | {two('contacts1'):.2f} | {two('contacts2'):.2f} | {mean('gamma'):.3f} |"
    )


def mujoco_run(text, drive, rest):
    """MuJoCo's samples, every 10 ms, on the drive of a Rapier run (`convergence.run_mujoco`)."""
    duration = drive["samples"][-1]["t"]
    return run_mujoco(text, urdf_extras(text, drive["names"]), drive, rest, DT, 2 * DT, 2 * DT, duration, HARD_FRICTION)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--urdf", required=True)
    p.add_argument("--rest", required=True)
    p.add_argument("--rapier", required=True, help="`monodrive sim --samples` output")
    p.add_argument("--markdown", required=True)
    args = p.parse_args()
    text = open(args.urdf).read()
    rest = json.load(open(args.rest))["items"][0]
    drive = json.load(open(args.rapier))
    t0 = drive["drive_start"] + WINDOW_AFTER_DRIVE
    lines = [
        f"d = {drive['d']} m, alpha_d = {drive['alpha_rate']} t:",
        "",
        "| engine | Δθ [rad] | Δφ [rad] | Δθ/Δφ | r1 [mm] | r2 [mm] | R1 [N] | R2 [N] | two feet, wheel 1 | two feet, wheel 2 | mean γ [rad] |",
        "|" + "---|" * 11,
        row("Rapier", drive["samples"], t0),
        row("MuJoCo (hard friction)", mujoco_run(text, drive, rest), t0),
    ]
    with open(args.markdown, "w") as out:
        out.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
