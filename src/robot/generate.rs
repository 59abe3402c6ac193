//! Parameters → URDF text (thesis ch. 2, DESIGN.md "The mechanism").
//!
//! Link tree (names are the contract with [`super::Description`]):
//! ```text
//! shaft (floating base, axis along y)
//! ├── hub_1 (fixed, y = −ls/2: wheel 1, right)  ├── foot_1_0 … foot_1_{N−1}  (radial prismatic)
//! ├── hub_2 (fixed, y = +ls/2: wheel 2, left)   ├── foot_2_0 … foot_2_{N−1}
//! └── frame (continuous joint `motor`, axis −y) └── carriage (prismatic `carriage_slide`, axis +y)
//! ```
//! Foot i of a wheel points at ψ_i = (i + ½)·2π/N about the shaft, so at rest the
//! wheel stands on two feet at ±π/N. The foot joint's coordinate is the distance
//! from the hub centre to the foot's outer tip, so at the leader it *is* the
//! scissor wheel's radius; the spring (stiffness k, rest r0) acts on it through
//! the Gazebo-classic `springStiffness`/`springReference` extension, and every
//! other foot follows the leader through `<mimic>` — one degree of freedom per
//! wheel, as in the real scissor linkage.

use super::names::{
    foot_joint, foot_link, hub_link, hub_mount, leader_joint, CARRIAGE, CARRIAGE_SLIDE, FRAME,
    MOTOR, SHAFT,
};
use crate::params::Params;
use std::fmt::Write;

/// Shaft radius (visual and inertia only) \[m\].
const SHAFT_RADIUS: f64 = 0.01;
/// Hub (fixed ring) radius and thickness \[m\].
const HUB_RADIUS: f64 = 0.03;
const HUB_THICKNESS: f64 = 0.01;
/// Frame and carriage boxes (x, y, z) \[m\].
const FRAME_BOX: [f64; 3] = [0.02, 0.1, 0.02];
const CARRIAGE_BOX: [f64; 3] = [0.06, 0.06, 0.04];
/// Motor torque limit \[N·m\]: about 7× the largest gravity torque M2·g·lp.
const MOTOR_EFFORT: f64 = 10.0;

/// The angle ψ_i = (i + ½)·2π/N of foot `i` about the shaft (+y), from
/// straight down: multiplied before it is divided, as every URDF before
/// [`crate::control::foot_pitch`] had it (the product with the pitch differs in the last bit
/// for N = 3, 7, 11, 24, 31, ...).
fn foot_angle(i: u32, feet: u32) -> f64 {
    (f64::from(i) + 0.5) * std::f64::consts::TAU / f64::from(feet)
}

/// Generates the robot's URDF from its parameters. Deterministic: the same
/// parameters give byte-identical text.
pub fn generate_urdf(p: &Params) -> String {
    let mut u = Urdf::default();
    preamble(&mut u, p);
    shaft(&mut u, p);
    for wheel in 1..=2u32 {
        hub(&mut u, p, wheel);
        for i in 0..p.feet {
            foot(&mut u, p, wheel, i);
        }
    }
    pendulum(&mut u, p);
    gazebo_extensions(&mut u, p);
    u.line("</robot>");
    u.text
}

/// The XML declaration, the parameters as a comment, `<robot>` and the materials.
fn preamble(u: &mut Urdf, p: &Params) {
    u.line("<?xml version=\"1.0\"?>");
    u.line(&format!(
        "<!-- monodrive robot, generated from its parameters by `monodrive urdf`. \
         M1 = {} kg, M2 = {} kg, ls = {} m, k = {} N/m, r0 = {} m, lp = {} m, N = {} feet per wheel. -->",
        num(p.m1),
        num(p.m2),
        num(p.ls),
        num(p.k),
        num(p.r0),
        num(p.lp),
        p.feet
    ));
    u.line("<robot name=\"monodrive\">");
    for (name, rgba) in [
        ("steel", "0.6 0.6 0.65 1"),
        ("hub", "0.2 0.4 0.8 1"),
        ("foot", "0.1 0.1 0.1 1"),
        ("frame", "0.85 0.55 0.1 1"),
        ("carriage", "0.8 0.2 0.2 1"),
    ] {
        u.line(&format!(
            "  <material name=\"{name}\"><color rgba=\"{rgba}\"/></material>"
        ));
    }
}

/// The shaft: a cylinder along y, the floating base.
fn shaft(u: &mut Urdf, p: &Params) {
    let (a, mass) = (SHAFT_RADIUS, p.shaft_mass());
    u.link_open(SHAFT);
    u.inertial(
        [0.0; 3],
        mass,
        [
            mass * (3.0 * a * a + p.ls * p.ls) / 12.0,
            0.5 * mass * a * a,
            mass * (3.0 * a * a + p.ls * p.ls) / 12.0,
        ],
    );
    u.visual_cylinder([0.0; 3], a, p.ls, "steel");
    u.line("  </link>");
}

/// Wheel `wheel`'s hub, a ring fixed to the shaft at y = ∓ls/2.
fn hub(u: &mut Urdf, p: &Params, wheel: u32) {
    let y = if wheel == 1 { -p.ls / 2.0 } else { p.ls / 2.0 };
    let hub = hub_link(wheel);
    let (rh, t) = (HUB_RADIUS, HUB_THICKNESS);
    u.link_open(&hub);
    u.inertial(
        [0.0; 3],
        p.hub_mass,
        [
            p.hub_mass * (3.0 * rh * rh + t * t) / 12.0,
            0.5 * p.hub_mass * rh * rh,
            p.hub_mass * (3.0 * rh * rh + t * t) / 12.0,
        ],
    );
    u.visual_cylinder([0.0; 3], rh, t, "hub");
    u.line("  </link>");
    u.line(&format!(
        "  <joint name=\"{}\" type=\"fixed\">",
        hub_mount(wheel)
    ));
    u.line(&format!("    <parent link=\"{SHAFT}\"/>"));
    u.line(&format!("    <child link=\"{hub}\"/>"));
    u.line(&format!(
        "    <origin xyz=\"0 {} 0\" rpy=\"0 0 0\"/>",
        num(y)
    ));
    u.line("  </joint>");
}

/// Foot `i` of wheel `wheel`: a ball on a radial prismatic joint at ψ_i; the
/// leader (i = 0) carries the damping, the others mimic it.
fn foot(u: &mut Urdf, p: &Params, wheel: u32, i: u32) {
    let link = foot_link(wheel, i);
    let rf = p.foot_radius;
    let sphere = 0.4 * p.foot_mass * rf * rf;
    u.link_open(&link);
    // The link's origin is the foot's outer tip; the ball's centre sits rf towards the hub (+z).
    u.inertial([0.0, 0.0, rf], p.foot_mass, [sphere, sphere, sphere]);
    u.line(&format!(
        "    <visual><origin xyz=\"0 0 {}\" rpy=\"0 0 0\"/><geometry><sphere radius=\"{}\"/></geometry><material name=\"foot\"/></visual>",
        num(rf),
        num(rf)
    ));
    u.line(&format!(
        "    <visual><origin xyz=\"0 0 {}\" rpy=\"0 0 0\"/><geometry><cylinder radius=\"0.002\" length=\"{}\"/></geometry><material name=\"steel\"/></visual>",
        num(p.r0 / 4.0),
        num(p.r0 / 2.0)
    ));
    u.line(&format!(
        "    <collision><origin xyz=\"0 0 {}\" rpy=\"0 0 0\"/><geometry><sphere radius=\"{}\"/></geometry></collision>",
        num(rf),
        num(rf)
    ));
    u.line("  </link>");
    let joint = foot_joint(wheel, i);
    u.line(&format!("  <joint name=\"{joint}\" type=\"prismatic\">"));
    u.line(&format!("    <parent link=\"{}\"/>", hub_link(wheel)));
    u.line(&format!("    <child link=\"{link}\"/>"));
    u.line(&format!(
        "    <origin xyz=\"0 0 0\" rpy=\"0 {} 0\"/>",
        num(foot_angle(i, p.feet))
    ));
    u.line("    <axis xyz=\"0 0 -1\"/>");
    u.line(&format!(
        "    <limit lower=\"{}\" upper=\"{}\" effort=\"1000\" velocity=\"100\"/>",
        num(2.0 * rf),
        num(1.5 * p.r0)
    ));
    if i == 0 {
        u.line(&format!(
            "    <dynamics damping=\"{}\" friction=\"0\"/>",
            num(p.foot_damping)
        ));
    } else {
        u.line(&format!(
            "    <mimic joint=\"{}\" multiplier=\"1\" offset=\"0\"/>",
            leader_joint(wheel)
        ));
    }
    u.line("  </joint>");
}

/// The pendulum: the frame on the motor joint (about −y), the carriage
/// sliding along it within ±carriage_travel.
fn pendulum(u: &mut Urdf, p: &Params) {
    u.link_open(FRAME);
    u.inertial(
        [0.0, 0.0, -p.frame_offset],
        p.frame_mass,
        box_inertia(p.frame_mass, FRAME_BOX),
    );
    u.visual_box([0.0, 0.0, -p.lp], FRAME_BOX, "frame");
    u.visual_box([0.0, 0.0, -p.lp / 2.0], [0.01, 0.01, p.lp], "frame");
    u.line("  </link>");
    u.line(&format!("  <joint name=\"{MOTOR}\" type=\"continuous\">"));
    u.line(&format!("    <parent link=\"{SHAFT}\"/>"));
    u.line(&format!("    <child link=\"{FRAME}\"/>"));
    u.line("    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>");
    u.line(
        "    <!-- about -y, so that a positive motor angle swings the pendulum forward (+x) -->",
    );
    u.line("    <axis xyz=\"0 -1 0\"/>");
    u.line(&format!(
        "    <limit effort=\"{}\" velocity=\"100\"/>",
        num(MOTOR_EFFORT)
    ));
    u.line("  </joint>");

    u.link_open(CARRIAGE);
    u.inertial([0.0, 0.0, -p.lp], p.m2, box_inertia(p.m2, CARRIAGE_BOX));
    u.visual_box([0.0, 0.0, -p.lp], CARRIAGE_BOX, "carriage");
    u.line("  </link>");
    u.line(&format!(
        "  <joint name=\"{CARRIAGE_SLIDE}\" type=\"prismatic\">"
    ));
    u.line(&format!("    <parent link=\"{FRAME}\"/>"));
    u.line(&format!("    <child link=\"{CARRIAGE}\"/>"));
    u.line("    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>");
    u.line("    <axis xyz=\"0 1 0\"/>");
    u.line(&format!(
        "    <limit lower=\"{}\" upper=\"{}\" effort=\"1000\" velocity=\"{}\"/>",
        num(-p.carriage_travel),
        num(p.carriage_travel),
        num(p.d_dot)
    ));
    u.line("  </joint>");
}

/// The Gazebo-classic extensions: the leader feet's springs (k, r0) and
/// every foot's friction.
fn gazebo_extensions(u: &mut Urdf, p: &Params) {
    for wheel in 1..=2u32 {
        u.line(&format!("  <gazebo reference=\"{}\">", leader_joint(wheel)));
        u.line(&format!(
            "    <springStiffness>{}</springStiffness>",
            num(p.k)
        ));
        u.line(&format!(
            "    <springReference>{}</springReference>",
            num(p.r0)
        ));
        u.line("  </gazebo>");
    }
    for wheel in 1..=2u32 {
        for i in 0..p.feet {
            u.line(&format!(
                "  <gazebo reference=\"{}\"><mu1>{}</mu1><mu2>{}</mu2></gazebo>",
                foot_link(wheel, i),
                num(p.friction),
                num(p.friction)
            ));
        }
    }
}

/// Principal inertia of a solid box of mass `m` and size (x, y, z).
fn box_inertia(m: f64, [x, y, z]: [f64; 3]) -> [f64; 3] {
    [
        m * (y * y + z * z) / 12.0,
        m * (x * x + z * z) / 12.0,
        m * (x * x + y * y) / 12.0,
    ]
}

/// Shortest round-trip decimal form of a number.
fn num(x: f64) -> String {
    format!("{x}")
}

#[derive(Default)]
struct Urdf {
    text: String,
}

impl Urdf {
    fn line(&mut self, s: &str) {
        let _ = writeln!(self.text, "{s}");
    }
    fn link_open(&mut self, name: &str) {
        self.line(&format!("  <link name=\"{name}\">"));
    }
    fn inertial(&mut self, com: [f64; 3], mass: f64, [ixx, iyy, izz]: [f64; 3]) {
        self.line(&format!(
            "    <inertial><origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/><mass value=\"{}\"/><inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/></inertial>",
            num(com[0]), num(com[1]), num(com[2]), num(mass), num(ixx), num(iyy), num(izz)
        ));
    }
    /// A cylinder along the shaft axis (URDF cylinders are along z; roll by π/2).
    fn visual_cylinder(&mut self, xyz: [f64; 3], radius: f64, length: f64, material: &str) {
        self.line(&format!(
            "    <visual><origin xyz=\"{} {} {}\" rpy=\"{} 0 0\"/><geometry><cylinder radius=\"{}\" length=\"{}\"/></geometry><material name=\"{material}\"/></visual>",
            num(xyz[0]), num(xyz[1]), num(xyz[2]), num(std::f64::consts::FRAC_PI_2), num(radius), num(length)
        ));
    }
    fn visual_box(&mut self, xyz: [f64; 3], size: [f64; 3], material: &str) {
        self.line(&format!(
            "    <visual><origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/><geometry><box size=\"{} {} {}\"/></geometry><material name=\"{material}\"/></visual>",
            num(xyz[0]), num(xyz[1]), num(xyz[2]), num(size[0]), num(size[1]), num(size[2])
        ));
    }
}
