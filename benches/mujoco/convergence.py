"""Convergence of Rapier and MuJoCo on the same URDF and drive.

Each engine drives the robot as `monodrive sim` does (carriage held at d,
alpha_d = rate * (t - t_drive), the thesis' law), at a ladder of settings:
MuJoCo's time step with its equality and contact time constants, Rapier's
time step with its substeps. The same numbers come out of every run, measured
the same way over the same window (from 1 s after the drive starts to the end):

- R_fit: the radius of the circle fitted to the shaft centre's path;
- r1, r2: the wheels' mean radii (hub height / cos beta), and R_cone, the cone
  formula ls/2 (r1 + r2)/(r1 - r2) of those radii;
- q1, q2: the leader feet's mean spring lengths;
- R1, R2: the mean ground reactions on each wheel;
- the largest <mimic> residual |q_follower - q_leader| and, for MuJoCo, the
  deepest contact penetration.

Run it through `benches/mujoco/convergence.sh`, which runs the Rapier side.
"""

import argparse
import itertools
import json
import math

import mujoco
import numpy as np

import side_by_side as sbs
from engine import HARD_FRICTION, build, sense, sensors, urdf_extras  # side_by_side put it on the path

WINDOW_AFTER_DRIVE = 1.0  # s


def fit_circle(points):
    """Kasa's algebraic circle fit: the radius of the circle through (x, y)."""
    p = np.asarray(points)
    x, y = p[:, 0], p[:, 1]
    a = np.column_stack([x, y, np.ones_like(x)])
    b = x * x + y * y
    (cx2, cy2, c), *_ = np.linalg.lstsq(a, b, rcond=None)
    cx, cy = cx2 / 2.0, cy2 / 2.0
    return math.sqrt(c + cx * cx + cy * cy)


def summarise(samples, t_drive, ls):
    """The module docstring's numbers of one run's samples."""
    window = [s for s in samples if s["t"] >= t_drive + WINDOW_AFTER_DRIVE]
    mean = lambda k: float(np.mean([s[k] for s in window]))
    r1, r2 = mean("r1"), mean("r2")
    moved = math.hypot(window[-1]["x"] - window[0]["x"], window[-1]["y"] - window[0]["y"]) > 1e-3
    out = {
        "R_fit": fit_circle([(s["x"], s["y"]) for s in window]) if moved else math.nan,
        "r1": r1,
        "r2": r2,
        "R_cone": ls / 2.0 * (r1 + r2) / abs(r1 - r2),
        "q1": mean("q1"),
        "q2": mean("q2"),
        "load1": mean("load1"),
        "load2": mean("load2"),
        "coupling": max(s["coupling_error"] for s in window),
    }
    if "penetration" in window[0]:
        out["penetration"] = max(s["penetration"] for s in window)
    return out


def penetration(data):
    """The deepest contact penetration of a MuJoCo state [m]."""
    return max([-data.contact[k].dist for k in range(data.ncon)] + [0.0])


def run_mujoco(text, extras, drive, rest, dt, eq_tc, contact_tc, duration, options=None):
    """One MuJoCo run at step dt with equality and contact time constants [s],
    and `options` set on its model.opt (the friction cone, impratio, no-slip
    iterations)."""
    drive = dict(drive, dt=dt)
    model, data = build(text, extras, drive, rest, drive["names"])
    for name, value in (options or {}).items():
        setattr(model.opt, name, value)
    model.eq_solref[:, 0] = eq_tc
    model.geom_solref[:, 0] = contact_tc
    ids = sensors(model, extras, drive["names"])
    control = sbs.controller(model, drive, extras)
    every = max(1, round(0.01 / dt))
    track = {}
    samples = []
    for k in range(round(duration / dt) + 1):
        if k % every == 0:
            s = sense(model, data, ids, track)
            s["penetration"] = penetration(data)
            samples.append(s)
        control(data)
        mujoco.mj_step(model, data)
    return samples


def table(rows):
    """The study as a markdown table."""
    head = "| engine | settings | R_fit [m] | R_cone [m] | r1 [mm] | r2 [mm] | q1 [mm] | q2 [mm] | R1 [N] | R2 [N] | mimic residual [mm] | penetration [mm] |"
    lines = [head, "|" + "---|" * 12]
    for engine, settings, s in rows:
        pen = f"{1000 * s['penetration']:.2f}" if "penetration" in s else "–"
        lines.append(
            f"| {engine} | {settings} | {s['R_fit']:.4f} | {s['R_cone']:.4f} | {1000 * s['r1']:.2f} | {1000 * s['r2']:.2f} "
            f"| {1000 * s['q1']:.2f} | {1000 * s['q2']:.2f} | {s['load1']:.3f} | {s['load2']:.3f} "
            f"| {1000 * s['coupling']:.3f} | {pen} |"
        )
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--urdf", required=True)
    p.add_argument("--rest", required=True)
    p.add_argument("--rapier", nargs="+", required=True, help="LABEL=FILE of `monodrive sim --samples` runs")
    p.add_argument("--json", required=True)
    p.add_argument("--markdown", required=True)
    p.add_argument("--one", action="store_true", help="MuJoCo at dt 0.25 ms, τ 0.5 ms only")
    p.add_argument("--noslip", type=int, default=0, help="MuJoCo's noslip_iterations (with --one)")
    p.add_argument("--friction", action="store_true", help="with --one: from MuJoCo's soft friction to the second engine's hard friction")
    args = p.parse_args()
    text = open(args.urdf).read()
    # The mechanism's names, as every `sim --samples` file carries them.
    names = json.load(open(args.rapier[0].split("=", 1)[1]))["names"]
    extras = urdf_extras(text, names)
    rest = json.load(open(args.rest))["items"][0]
    ls = abs(extras["hubs"][1] - extras["hubs"][0])
    rows = []
    drive = None
    for item in args.rapier:
        label, path = item.split("=", 1)
        run = json.load(open(path))
        drive = drive or run
        rows.append(("Rapier", label, summarise(run["samples"], run["drive_start"], ls)))
        print(rows[-1][1], {k: round(v, 5) for k, v in rows[-1][2].items()}, flush=True)
    duration = drive["samples"][-1]["t"]
    ladder = [(dt, 2 * dt, 2 * dt) for dt in (1e-3, 5e-4, 2.5e-4, 1.25e-4)]
    ladder += [(2.5e-4, 2e-3, 5e-4), (2.5e-4, 5e-4, 2e-3)]
    frictions = [("", {})]
    if args.one:
        ladder = [(2.5e-4, 5e-4, 5e-4)]
        if args.noslip:
            frictions = [(f", {args.noslip} no-slip iterations", {"noslip_iterations": args.noslip})]
    if args.one and args.friction:
        elliptic = mujoco.mjtCone.mjCONE_ELLIPTIC
        frictions = [(", pyramidal cone (MuJoCo's default)", {})]
        frictions += [(f", elliptic cone, impratio {r:g}", {"cone": elliptic, "impratio": r}) for r in (1, 10, 100)]
        frictions.append((", the second engine's hard friction: elliptic, impratio 100, 10 no-slip", HARD_FRICTION))
    for (dt, eq_tc, contact_tc), (named, options) in itertools.product(ladder, frictions):
        samples = run_mujoco(text, extras, drive, rest, dt, eq_tc, contact_tc, duration, options)
        settings = f"dt {1e3 * dt:g} ms, equality τ {1e3 * eq_tc:g} ms, contact τ {1e3 * contact_tc:g} ms{named}"
        rows.append(("MuJoCo", settings, summarise(samples, drive["drive_start"], ls)))
        print(settings, {k: round(v, 5) for k, v in rows[-1][2].items()}, flush=True)
    json.dump([{"engine": e, "settings": s, **v} for e, s, v in rows], open(args.json, "w"), indent=1)
    with open(args.markdown, "w") as out:
        out.write(table(rows) + "\n")


if __name__ == "__main__":
    main()
