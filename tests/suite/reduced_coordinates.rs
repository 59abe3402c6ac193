//! Exact `<mimic>` couplings: the patched Rapier multibody solves with
//! `T·(Tᵀ·M·T)⁻¹·Tᵀ`, where `M = Σ Jᵀ·Mᵢ·J` is the dense joint-space mass matrix
//! rebuilt here over every column from the body Jacobians and the bodies' inertias,
//! on random configurations of the project's robot and of a third-party URDF with
//! mimic joints.

use monodrive::params::Params;
use monodrive::robot::{
    generate_urdf, load_urdf_file, load_urdf_str, Base, LoadOptions, LoadedRobot,
};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6};
use std::path::Path;

/// A repeatable pseudo-random number in [−1, 1).
fn noise(k: usize) -> f64 {
    ((k as f64 * 12.9898).sin() * 43758.5453).fract() * 2.0 - 1.0
}

/// Moves every DoF by a random amount (followers with their leader, so that the
/// couplings hold) and gives it a random velocity in the range of `T`.
fn randomise(robot: &mut LoadedRobot, t: &DMatrix<f64>, seed: usize) {
    let reduced = t.ncols();
    let scale = DVector::from_fn(reduced, |r, _| 0.02 * noise(seed + r));
    robot.displace((t * &scale).as_slice());
    let v = t * DVector::from_fn(reduced, |r, _| noise(seed + 100 + r));
    robot
        .multibody_mut()
        .generalized_velocity_mut()
        .copy_from(&v);
}

/// `T`: column r of each reduced DoF, one row per DoF, from the loader's couplings
/// that the multibody made exact.
fn reduction(robot: &LoadedRobot) -> DMatrix<f64> {
    let mb = robot.multibody();
    let n = mb.ndofs();
    let mut leader_of: Vec<(usize, f64)> = (0..n).map(|k| (k, 1.0)).collect();
    for (i, c) in robot.couplings.iter().enumerate() {
        if mb.is_dof_coupling_exact(i) {
            let follower = robot.joint(&c.follower).unwrap().dof;
            let leader = robot.joint(&c.leader).unwrap().dof;
            leader_of[follower] = (leader, c.multiplier);
        }
    }
    let columns: Vec<usize> = (0..n).filter(|&k| leader_of[k].0 == k).collect();
    let mut t = DMatrix::zeros(n, columns.len());
    for (k, &(leader, c)) in leader_of.iter().enumerate() {
        let r = columns.iter().position(|&l| l == leader).unwrap();
        t[(k, r)] = c;
    }
    t
}

/// Σ Jᵢᵀ·diag(mᵢ, Iᵢ)·Jᵢ + armature, over every column, at the current configuration,
/// with each body's mass and world inertia as Rapier holds them.
fn dense_mass_matrix(robot: &LoadedRobot) -> DMatrix<f64> {
    let mb = robot.multibody();
    let n = mb.ndofs();
    let mut m = DMatrix::from_diagonal(mb.armature());
    for id in 0..mb.num_links() {
        let body = mb.link(id).unwrap().rigid_body_handle();
        let props = robot.world.bodies[body].mass_properties();
        let w = props.effective_angular_inertia();
        let inertia = Matrix3::new(
            w.m11, w.m12, w.m13, w.m12, w.m22, w.m23, w.m13, w.m23, w.m33,
        );
        let mass = props.effective_mass().x;
        let mut spatial = Matrix6::zeros();
        spatial
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * mass));
        spatial.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
        let j = mb.body_jacobian(id);
        let j = DMatrix::from_fn(6, n, |a, b| j[(a, b)]);
        m += j.transpose() * DMatrix::from_fn(6, 6, |a, b| spatial[(a, b)]) * &j;
    }
    m
}

/// Rebuilds the multibody's kinematics and mass matrix at dt = 0 (no damping or
/// spring terms), which also decides which couplings are exact.
fn refresh(robot: &mut LoadedRobot) {
    let world = &mut robot.world;
    let (mb, _) = world
        .multibody_joints
        .get_mut(robot.joints[0].handle)
        .unwrap();
    mb.dof_inverse_inertia(&world.bodies);
}

/// The multibody's solve against the dense reduced one, on three random states.
fn check(mut robot: LoadedRobot, what: &str, exact_expected: usize) {
    refresh(&mut robot);
    let t = reduction(&robot);
    let n = robot.multibody().ndofs();
    assert_eq!(n - t.ncols(), exact_expected, "{what}: exact couplings");
    for case in 0..3 {
        randomise(&mut robot, &t, 1000 * case);
        refresh(&mut robot);
        let m = dense_mass_matrix(&robot);
        let reduced = t.transpose() * &m * &t;
        let b = DVector::from_fn(n, |k, _| noise(7 * case + k));
        let expected = &t * reduced.lu().solve(&(t.transpose() * &b)).unwrap();
        let mut x = b.clone();
        assert!(robot.multibody().inv_augmented_mass().solve_mut(&mut x));
        let error = (&x - &expected).norm() / expected.norm();
        assert!(
            error < 1e-10,
            "{what}, case {case}: relative error {error:e}"
        );
    }
}

#[test]
fn the_scissor_wheels_solve_on_t_transpose_m_t() {
    let urdf = generate_urdf(&Params::default());
    let robot = load_urdf_str(&urdf, "<generated>", &LoadOptions::default()).unwrap();
    // 15 followers per wheel.
    check(robot, "monodrive", 30);
}

#[test]
fn the_panda_fingers_solve_on_t_transpose_m_t() {
    let others = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/others");
    let options = LoadOptions {
        base: Base::Fixed,
        package_path: vec![others.clone()],
        ..LoadOptions::default()
    };
    let file = others.join("panda.urdf");
    let robot = load_urdf_file(&file, &options).unwrap();
    // panda_finger_joint2 mimics panda_finger_joint1: siblings under the hand.
    check(robot, "panda", 1);
}
