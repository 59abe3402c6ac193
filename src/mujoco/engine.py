"""MuJoCo as monodrive's second multibody engine, run on the same URDF and drive as Rapier.

Loads the URDF that monodrive generated into MuJoCo (its URDF import keeps
each `<mimic>` as a joint equality constraint) and adds what that import does
not read: a free joint on the root link, the wheel springs of the Gazebo
extension (`springStiffness`, `springReference`), the feet's friction (`mu1`)
and the ground. The motor and the carriage are PD position actuators with the
gains monodrive's servos use.

Run by monodrive (`validate --engines rapier,mujoco`, `src/mujoco/runner.rs`) as
`python -c <this file>`: it reads one JSON request on stdin (the URDF, the
settings, the rest pose, the two servos' gains and their controls for every
step) and writes one JSON document on stdout: a sample of monodrive's `State`
fields every `every` steps, and the time the state went non-finite, if it did.
The bench scripts under `benches/mujoco/` import its model and sensors.
"""

import json
import math
import sys
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

# Friction as hard as Coulomb's: an elliptic cone, friction 100 times stiffer
# than the normal force (impratio), and MuJoCo's no-slip pass. With them the
# feet stop creeping and MuJoCo's circle at d = 0.3 comes within 0.3 % of
# Rapier's converged one (docs/convergence.md, "the friction").
HARD_FRICTION = {"cone": mujoco.mjtCone.mjCONE_ELLIPTIC, "impratio": 100.0, "noslip_iterations": 10}


def urdf_extras(text, names):
    """Springs, friction, the carriage's speed, efforts, hub offsets from the URDF
    (`names`: the mechanism's link and joint names, as the request gives them)."""
    root = ET.fromstring(text)
    springs, friction = {}, {}
    for g in root.findall("gazebo"):
        ref = g.get("reference")
        if g.find("springStiffness") is not None:
            springs[ref] = (
                float(g.find("springStiffness").text),
                float(g.find("springReference").text),
            )
        if g.find("mu1") is not None:
            friction[ref] = float(g.find("mu1").text)
    slide = root.find(f"joint[@name='{names['carriage_slide']}']/limit")
    motor = root.find(f"joint[@name='{names['motor']}']/limit")
    hubs = [
        float(root.find(f"joint[@name='{mount}']/origin").get("xyz").split()[1])
        for mount in names["hub_mounts"]
    ]
    return {
        "hubs": hubs,
        "springs": springs,
        "friction": friction,
        "d_dot": float(slide.get("velocity")),
        "carriage_effort": float(slide.get("effort")),
        "motor_effort": float(motor.get("effort")) if motor is not None else math.inf,
    }


def build(text, extras, drive, rest, names):
    """The MuJoCo model of the URDF, completed as the module docstring says.

    `drive`: dt and g, the two servos' gains `servos` (name -> [K, D], as
    monodrive's `multibody::servo_gains` writes them) and, optionally, `friction`:
    "soft" (MuJoCo's defaults, a pyramidal cone: the feet creep) or "hard"
    (`HARD_FRICTION`); `rest`: the two-feet rest pose (shaft height r1, foot
    extension q1) the robot starts in."""
    spec = mujoco.MjSpec.from_string(text)
    spec.option.timestep = drive["dt"]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # Gravity in the ground's frame: tilted about y on a slope (monodrive's Settings::gravity).
    spec.option.gravity = drive.get("gravity", [0.0, 0.0, -drive["g"]])
    stiff = [2.0 * drive["dt"], 1.0]  # the stiffest MuJoCo recommends: time constant 2 dt
    shaft = spec.body(names["shaft"])
    shaft.add_freejoint()
    shaft.pos = [0.0, 0.0, rest["r1"] + 1e-5]
    for name, (k, ref) in extras["springs"].items():
        joint = spec.joint(name)
        joint.stiffness = [k, 0.0, 0.0]  # MuJoCo 4: polynomial stiffness, linear term first
        joint.springref = ref
    for eq in spec.equalities:
        eq.solref = stiff
    for geom in spec.geoms:
        body = geom.parent.name
        geom.friction = [extras["friction"].get(body, 1.0), 0.005, 0.0001]
        geom.contype, geom.conaffinity = 1, 0  # the robot touches only the ground
        geom.solref = stiff
    spec.worldbody.add_geom(
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[100.0, 100.0, 0.1],
        contype=0,
        conaffinity=1,
        friction=[1.0, 0.005, 0.0001],
        solref=stiff,
    )
    # A PD position actuator: force = kp (ctrl - q) - kv q'; with
    # ctrl = target + (kv/kp) target' it is kp (target - q) + kv (target' - q').
    efforts = {
        names["motor"]: extras["motor_effort"],
        names["carriage_slide"]: extras["carriage_effort"],
    }
    for name, (kp, kv) in drive["servos"].items():
        effort = efforts[name]
        act = spec.add_actuator(
            name=name,
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
        )
        act.gainprm[0] = kp
        act.biasprm[1], act.biasprm[2] = -kp, -kv
        if math.isfinite(effort):
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-effort, effort]
    model = spec.compile()
    if drive.get("friction", "soft") == "hard":
        for name, value in HARD_FRICTION.items():
            setattr(model.opt, name, value)
    data = mujoco.MjData(model)
    for joint in (j for wheel in names["foot_joints"] for j in wheel):
        data.qpos[model.jnt_qposadr[model.joint(joint).id]] = rest["q1"]
    roll(model, data, names, drive.get("start_rate", 0.0), rest["r1"] + 1e-5)
    mujoco.mj_forward(model, data)
    return model, data


def roll(model, data, names, rate, height):
    """Sets the robot rolling ahead (+x) at wheel rate `rate` about the ground
    point under its shaft, `height` above it, every joint at rest relative to
    the shaft (monodrive's `Settings::start_rate`): the free joint's velocity
    (world frame) and angular velocity (the shaft's frame, not yet turned)."""
    if rate == 0.0:
        return
    free = model.jnt_dofadr[model.body(names["shaft"]).jntadr[0]]
    data.qvel[free : free + 3] = [rate * height, 0.0, 0.0]
    data.qvel[free + 3 : free + 6] = [0.0, rate, 0.0]


def foot_joints(model, names):
    """Per wheel (1, 2), the qpos addresses of its feet's slides, the leader first."""
    return {
        w: [model.jnt_qposadr[model.joint(j).id] for j in joints]
        for w, joints in enumerate(names["foot_joints"], 1)
    }


def wheel_of_geoms(model, names):
    """Each geom's wheel (1, 2), or 0 when it is not on a wheel's foot."""
    wheel_of = {link: w for w, links in enumerate(names["foot_links"], 1) for link in links}
    return [wheel_of.get(model.body(model.geom_bodyid[g]).name, 0) for g in range(model.ngeom)]


def sensors(model, extras, names):
    """What `sense` reads: bodies, hub offsets, qpos addresses, feet and geoms."""
    return {
        "shaft": model.body(names["shaft"]).id,
        "pendulum": [model.body(names["frame"]).id, model.body(names["carriage"]).id],
        "hubs": extras["hubs"],
        "carriage": model.jnt_qposadr[model.joint(names["carriage_slide"]).id],
        "motor": model.jnt_qposadr[model.joint(names["motor"]).id],
        "motor_actuator": model.actuator(names["motor"]).id,
        "feet": foot_joints(model, names),
        "wheel_of": wheel_of_geoms(model, names),
    }


def angle_about_shaft(axis, v):
    """The angle of v about the shaft axis, from up towards forward (`frames.rs`)."""
    z = np.array([0.0, 0.0, 1.0])
    up = z - z.dot(axis) * axis
    up /= np.linalg.norm(up)
    forward = np.cross(axis, up)
    return math.atan2(v.dot(forward), v.dot(up))


def unwrap(track, key, raw, first):
    """Adds raw (in (-pi, pi]) to the unwrapped angle `key` of `track`; it
    starts at `first` (as monodrive's: theta at its raw value, phi at 0)."""
    last = track.get(key + "_raw")
    if last is not None:
        track[key] += (raw - last + math.pi) % (2.0 * math.pi) - math.pi
    else:
        track[key] = first
    track[key + "_raw"] = raw
    return track[key]


def loads(model, data, wheel_of):
    """Ground reactions on each wheel and their contact counts."""
    out, counts = [0.0, 0.0], [0, 0]
    force = np.zeros(6)
    for k in range(data.ncon):
        contact = data.contact[k]
        wheel = max(wheel_of[contact.geom1], wheel_of[contact.geom2])
        if wheel:
            mujoco.mj_contactForce(model, data, k, force)
            out[wheel - 1] += force[0]
            counts[wheel - 1] += force[0] > 0.0
    return out, counts


def sense(model, data, ids, track):
    """The sample monodrive's `State` gives, in its frames (`frames.rs`)."""
    rot = data.xmat[ids["shaft"]].reshape(3, 3)
    axis = rot[:, 1]
    heading = math.atan2(-axis[0], axis[1])
    theta = unwrap(track, "theta", heading, heading)
    phi = unwrap(track, "phi", angle_about_shaft(axis, rot[:, 2]), 0.0)
    beta = math.asin(max(-1.0, min(1.0, -axis[2])))
    centre = data.xpos[ids["shaft"]]
    r = [(centre + rot @ np.array([0.0, y, 0.0]))[2] / math.cos(beta) for y in ids["hubs"]]
    masses = [model.body_mass[b] for b in ids["pendulum"]]
    com = sum(m * data.xipos[b] for m, b in zip(masses, ids["pendulum"])) / sum(masses)
    # gamma from down about -y, the opposite sense of angle_about_shaft's (`frames::pendulum_angle`).
    gamma = math.pi - angle_about_shaft(axis, com - centre)
    q = {w: [data.qpos[a] for a in adr] for w, adr in ids["feet"].items()}
    force, contacts = loads(model, data, ids["wheel_of"])
    sample = {
        "t": data.time,
        "x": centre[0],
        "y": centre[1],
        "theta": theta,
        "beta": beta,
        "height": centre[2],
        "phi": phi,
        "alpha": data.qpos[ids["motor"]],
        "gamma": gamma - 2.0 * math.pi if gamma > math.pi else gamma,
        "d": data.qpos[ids["carriage"]],
        "r1": r[0],
        "r2": r[1],
        "q1": q[1][0],
        "q2": q[2][0],
        "load1": force[0],
        "load2": force[1],
        "motor_torque": data.actuator_force[ids["motor_actuator"]],
        "coupling_error": max(abs(x - v[0]) for v in q.values() for x in v[1:]),
    }
    sample = {k: float(v) for k, v in sample.items()}
    sample["contacts1"], sample["contacts2"] = int(contacts[0]), int(contacts[1])
    return sample


def serve(request):
    """Runs the request's steps; returns the samples and when the state went
    non-finite, or MuJoCo found it unstable (a bad acceleration: MuJoCo then
    resets the state to the model's and carries on, so every sample after it
    would be of another run)."""
    text = request["urdf"]
    names = request["names"]
    extras = urdf_extras(text, names)
    model, data = build(text, extras, request, request["rest"], names)
    ids = sensors(model, extras, names)
    motor = model.actuator(names["motor"]).id
    slide = model.actuator(names["carriage_slide"]).id
    every = request["every"]
    track = {}
    samples, diverged_at = [sense(model, data, ids, track)], None
    for k, (m, s) in enumerate(zip(request["motor_ctrl"], request["slide_ctrl"]), 1):
        data.ctrl[motor], data.ctrl[slide] = m, s
        mujoco.mj_step(model, data)
        if data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            diverged_at = k * model.opt.timestep
            break
        if k % every == 0:
            sample = sense(model, data, ids, track)
            if not all(math.isfinite(v) for v in sample.values()):
                diverged_at = sample["t"]
                break
            samples.append(sample)
    return {"samples": samples, "diverged_at": diverged_at}


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--version":
        print(mujoco.__version__)
        return
    json.dump(serve(json.load(sys.stdin)), sys.stdout, allow_nan=False)


if __name__ == "__main__":
    main()
