"""Rapier (monodrive's multibody) and MuJoCo side by side on the same URDF.

Loads the URDF that `monodrive urdf` generated into MuJoCo as monodrive's
second engine does (`src/mujoco/engine.py`) and drives it exactly as
`monodrive sim` drives the Rapier model: the carriage heads for d at its velocity limit, settles, then the
motor follows alpha_d = rate * (t - t_drive) with the thesis' law
tau = 2w(alpha_d' - alpha') + w^2(alpha_d - alpha) (unit inertia; the ramp has
alpha_d'' = 0). Both laws are the same PD as position actuators.

Prints each engine's steps per second, their ratio, and how far the two
trajectories differ. Run it through `benches/mujoco/run.sh`.
"""

import argparse
import json
import math
import statistics
import sys
import os
import time

import mujoco

# The model and its sensors are the ones `validate --engines rapier,mujoco` runs.
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "src", "mujoco"))
from engine import build, sense, sensors, urdf_extras  # noqa: E402


def carriage(t, d, d_dot):
    """(d, d') of the carriage heading for d from 0 at d_dot (as `CarriagePlan::hold`)."""
    reached = abs(d) / d_dot
    return (math.copysign(d_dot * t, d), math.copysign(d_dot, d)) if t < reached else (d, 0.0)


def controller(model, drive, extras):
    """Sets the two servos' controls for the drive at the data's time."""
    motor, slide = model.actuator("motor").id, model.actuator("carriage_slide").id
    servos = drive["servos"]
    kv_kp = {motor: servos["motor"][1] / servos["motor"][0], slide: servos["carriage_slide"][1] / servos["carriage_slide"][0]}
    t_drive, rate = drive["drive_start"], drive["alpha_rate"]

    def control(data):
        t = data.time
        d, d_rate = carriage(t, drive["d"], extras["d_dot"])
        a, a_rate = (rate * (t - t_drive), rate) if t >= t_drive else (0.0, 0.0)
        data.ctrl[slide] = d + kv_kp[slide] * d_rate
        data.ctrl[motor] = a + kv_kp[motor] * a_rate

    return control


def run(model, data, drive, extras, sample_every):
    ids = sensors(model, extras, drive["names"])
    control = controller(model, drive, extras)
    t_drive = drive["drive_start"]
    steps = round(drive["samples"][-1]["t"] / drive["dt"])
    track = {}
    samples = [sense(model, data, ids, track)]
    clock = time.perf_counter()
    for k in range(1, steps + 1):
        control(data)
        mujoco.mj_step(model, data)
        if k % sample_every == 0:
            samples.append(sense(model, data, ids, track))
    wall = time.perf_counter() - clock
    return samples, steps, wall, t_drive


def mj_step_rate(model, data, steps, control=None, chunk=10):
    """mj_step throughput: with `control` None the controls held (no Python between
    steps); else on the drive itself, the controls set every `chunk` steps, so that
    Python's share is a tenth of the control loop's and the robot walks (held controls
    leave it standing, which hard friction's no-slip pass finds cheap)."""
    clock = time.perf_counter()
    if control is None:
        mujoco.mj_step(model, data, nstep=steps)
    else:
        for _ in range(steps // chunk):
            control(data)
            mujoco.mj_step(model, data, nstep=chunk)
    return steps / (time.perf_counter() - clock)


def compare(a, b, t_drive):
    """Differences of two sample lists at their common times."""
    pairs = [(p, q) for p, q in zip(a, b) if abs(p["t"] - q["t"]) < 1e-6]
    dist = [math.hypot(p["x"] - q["x"], p["y"] - q["y"]) for p, q in pairs]
    rms = lambda v: math.sqrt(sum(x * x for x in v) / max(len(v), 1))
    drive = [p for p in pairs if p[0]["t"] >= t_drive]
    change = lambda s, i: drive[-1][i][s] - drive[0][i][s]
    return {
        "samples": len(pairs),
        "position_rms_m": rms(dist),
        "position_final_m": dist[-1],
        "heading_rms_rad": rms([p["theta"] - q["theta"] for p, q in pairs]),
        "heading_change_rad": [change("theta", 0), change("theta", 1)],
        "advance_m": [
            math.hypot(drive[-1][i]["x"] - drive[0][i]["x"], drive[-1][i]["y"] - drive[0][i]["y"])
            for i in (0, 1)
        ],
        "r1_rms_m": rms([p["r1"] - q["r1"] for p, q in pairs]),
        "r2_rms_m": rms([p["r2"] - q["r2"] for p, q in pairs]),
        "r1_final_m": [pairs[-1][0]["r1"], pairs[-1][1]["r1"]],
        "r2_final_m": [pairs[-1][0]["r2"], pairs[-1][1]["r2"]],
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--urdf", required=True)
    p.add_argument("--rest", required=True, help="`monodrive kinetostatic --variant two-feet --json` output")
    p.add_argument("--rapier-samples", required=True, help="`monodrive sim --samples` output: the drive and its samples")
    p.add_argument("--rapier-seconds", type=float, nargs="+", required=True, help="wall times of the Rapier runs")
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--json", required=True, help="where to write the numbers")
    args = p.parse_args()

    text = open(args.urdf).read()
    rest = json.load(open(args.rest))["items"][0]
    drive = json.load(open(args.rapier_samples))
    extras = urdf_extras(text, drive["names"])
    if drive["law"]["kind"] != "thesis":
        sys.exit(f"{args.rapier_samples}: law {drive['law']['kind']}; this script drives the thesis law only")
    rapier = drive["samples"]
    walls, samples = [], None
    for _ in range(args.repeat):
        model, data = build(text, extras, drive, rest, drive["names"])
        every = round((rapier[1]["t"] - rapier[0]["t"]) / drive["dt"])
        samples, steps, wall, t_drive = run(model, data, drive, extras, every)
        walls.append(wall)

    def rates(settings, driven):
        """mj_step_rate of a fresh model per repeat, driven or with the controls held."""
        out = []
        for _ in range(args.repeat):
            model, data = build(text, extras, settings, rest, drive["names"])
            control = controller(model, settings, extras) if driven else None
            out.append(mj_step_rate(model, data, steps, control))
        return out

    raw = rates(drive, driven=False)
    driven = rates(drive, driven=True)
    # The second engine's settings (`validate --engines rapier,mujoco`): friction as hard as Coulomb's.
    hard = rates({**drive, "friction": "hard"}, driven=True)
    rapier_rate = [steps / s for s in args.rapier_seconds]
    mujoco_rate = [steps / w for w in walls]

    def spread(v):
        return f"{statistics.median(v):,.0f} [{min(v):,.0f}, {max(v):,.0f}]"

    print(f"MuJoCo {mujoco.__version__}: nq {model.nq}, nv {model.nv}, {model.neq} mimic equalities, dt {drive['dt']} s, {steps} steps")
    print(f"Rapier (monodrive sim)        steps/s {spread(rapier_rate)}")
    print(f"MuJoCo (Python control/step)  steps/s {spread(mujoco_rate)}")
    print(f"MuJoCo (mj_step alone)        steps/s {spread(raw)}")
    print(f"MuJoCo (mj_step, driven)      steps/s {spread(driven)}")
    print(f"MuJoCo (mj_step, hard friction, driven) steps/s {spread(hard)}")
    print(f"ratio Rapier / MuJoCo           {statistics.median(rapier_rate) / statistics.median(mujoco_rate):.4f}"
          f"  (against mj_step alone: {statistics.median(rapier_rate) / statistics.median(raw):.4f},"
          f" driven: {statistics.median(rapier_rate) / statistics.median(driven):.4f},"
          f" driven with hard friction: {statistics.median(rapier_rate) / statistics.median(hard):.4f})")
    diff = compare(rapier, samples, t_drive)
    diff["diverged"] = not all(math.isfinite(s["x"]) for s in samples)
    print("trajectories (Rapier, MuJoCo):")
    for k, v in diff.items():
        print(f"  {k:20} {v}")
    with open(args.json, "w") as out:
        json.dump(
            {
                "rapier_steps_per_second": rapier_rate,
                "mujoco_steps_per_second": mujoco_rate,
                "mujoco_mj_step_per_second": raw,
                "mujoco_mj_step_driven_per_second": driven,
                "mujoco_mj_step_hard_friction_driven_per_second": hard,
                "difference": diff,
            },
            out,
            indent=1,
        )


if __name__ == "__main__":
    main()
