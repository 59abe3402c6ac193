//! The mechanism's link and joint names: the contract between the URDF
//! generator, [`super::Description`], the multibody and the second engine
//! (which gets them in its request). The one place they are written.

/// The floating base, the shaft.
pub const SHAFT: &str = "shaft";
/// The pendulum's frame, on the motor joint.
pub const FRAME: &str = "frame";
/// The carriage, sliding along the frame.
pub const CARRIAGE: &str = "carriage";
/// The continuous joint between the shaft and the frame: the one motor.
pub const MOTOR: &str = "motor";
/// The prismatic joint of the carriage along the frame.
pub const CARRIAGE_SLIDE: &str = "carriage_slide";

/// Name of wheel `w`'s hub (1 or 2), fixed to the shaft.
pub fn hub_link(wheel: u32) -> String {
    format!("hub_{wheel}")
}

/// Name of the fixed joint of wheel `w`'s hub to the shaft.
pub fn hub_mount(wheel: u32) -> String {
    format!("{}_mount", hub_link(wheel))
}

/// Name of the leader foot's joint of wheel `w` (1 or 2).
pub fn leader_joint(wheel: u32) -> String {
    foot_joint(wheel, 0)
}

/// Name of foot `i`'s joint on wheel `w`.
pub fn foot_joint(wheel: u32, i: u32) -> String {
    format!("{}_slide", foot_link(wheel, i))
}

/// Name of foot `i`'s link on wheel `w`.
pub fn foot_link(wheel: u32, i: u32) -> String {
    format!("foot_{wheel}_{i}")
}

/// The names of a robot of `feet` feet per wheel as the second engine's
/// runner reads them from its request (`src/mujoco/engine.py`), so that it
/// writes none of them itself.
pub fn as_json(feet: u32) -> serde_json::Value {
    let per_wheel = |name: fn(u32, u32) -> String| {
        [1, 2].map(|w| (0..feet).map(|i| name(w, i)).collect::<Vec<_>>())
    };
    serde_json::json!({
        "shaft": SHAFT,
        "frame": FRAME,
        "carriage": CARRIAGE,
        "motor": MOTOR,
        "carriage_slide": CARRIAGE_SLIDE,
        "hub_mounts": [hub_mount(1), hub_mount(2)],
        "foot_joints": per_wheel(foot_joint),
        "foot_links": per_wheel(foot_link),
    })
}
