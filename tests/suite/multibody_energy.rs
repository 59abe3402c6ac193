//! The multibody's mechanical energy, on the default robot with its
//! shaft held, in the air, every joint's damping and dry friction removed:
//!
//! - the pendulum's free swing conserves T + V in the exact dynamics; Rapier's
//!   semi-implicit Euler substeps keep it to first order in the step, within
//!   2·ω·h of the swing energy (ω its small-swing frequency);
//! - the scissor feet oscillating on their spring (no gravity) lose energy exactly
//!   as backward Euler predicts, because Rapier's joint spring is implicit
//!   (`dt²·k` on the mass-matrix diagonal): `E(t)/E(0) = (1 + ω²h²)^(−t/h)`,
//!   `ω² = k / (N·m_foot)` (each wheel's N feet move as one coordinate), `h` the
//!   substep. At the default step that is a numerical damping of `k·h` on the
//!   leader foot, 0.125 N·s/m beside the URDF's 10.
//! - a servo driving the pendulum puts in the work Rapier writes back to the
//!   motor (Rapier patch 5), and T + V grows by that work, to the integrator's
//!   own energy error: the books close at the default 2 substeps.
//! - the dynamics themselves conserve T + V: Rapier's explicit accelerations
//!   (Rapier patch 6) integrated by RK4 keep it to 1e-6 over 10 s at the
//!   default step, with an error of fourth order or higher in the step.

use monodrive::multibody::Settings;
use monodrive::params::Params;
use monodrive::robot::{generate_urdf, load_urdf_str, Base, Description, LoadOptions, LoadedRobot};
use rapier3d_f64::dynamics::{JointAxis, MotorModel};
use rapier3d_f64::math::Vector;
use rapier3d_f64::na::DVector;

/// How the swing starts.
struct Swing {
    gravity: f64,
    /// Pendulum angle out of the vertical \[rad\].
    pendulum: f64,
    /// Every foot's rate, each wheel's feet together \[m/s\].
    feet_rate: [f64; 2],
}

/// The default robot on a fixed shaft, every foot at its spring's rest length
/// (inside its limits), taking `swing` with substeps of `h`, after one substep
/// (the bodies take the generalized velocities at a step).
fn swinging_robot(swing: &Swing, h: f64) -> LoadedRobot {
    let urdf = generate_urdf(&Params::default());
    let options = LoadOptions {
        base: Base::Fixed,
        ..LoadOptions::default()
    };
    let mut robot = load_urdf_str(&urdf, "<generated>", &options).unwrap();
    robot.world.gravity = Vector::new(0.0, 0.0, -swing.gravity);
    robot.world.integration_parameters.dt = h;
    robot.world.integration_parameters.num_solver_iterations = 1;
    let mb = robot.multibody_mut();
    mb.damping_mut().fill(0.0);
    mb.frictions_mut().fill(0.0);

    let rest = robot.springs[0].reference;
    let feet: Vec<(usize, f64)> = robot
        .joints
        .iter()
        .filter(|j| j.name.starts_with("foot_"))
        .map(|j| {
            let wheel = usize::from(j.name.starts_with("foot_2"));
            (j.dof, swing.feet_rate[wheel])
        })
        .collect();
    let mut disp = vec![0.0; robot.ndofs()];
    for &(dof, _) in &feet {
        disp[dof] = rest;
    }
    disp[robot.joint("motor").unwrap().dof] = swing.pendulum;
    robot.displace(&disp);
    let mut v = robot.multibody_mut().generalized_velocity_mut();
    for (dof, rate) in feet {
        v[dof] = rate;
    }
    robot.world.step();
    robot
}

/// T + V after each of `steps` substeps of `h`, the first at the start.
fn energy_series(swing: &Swing, h: f64, steps: usize) -> Vec<f64> {
    let mut robot = swinging_robot(swing, h);
    let mut series = Vec::with_capacity(steps + 1);
    let energy = |robot: &LoadedRobot| {
        let (kinetic, potential) = robot.energies(Vector::new(0.0, 0.0, -swing.gravity));
        kinetic + potential
    };
    series.push(energy(&robot));
    for _ in 0..steps {
        robot.world.step();
        series.push(energy(&robot));
    }
    series
}

const PENDULUM: Swing = Swing {
    gravity: 9.81,
    pendulum: 0.4,
    feet_rate: [0.0, 0.0],
};

/// ω² = m₂·g·lp / I_pendulum: the pendulum's small-swing frequency about the
/// shaft, from the URDF's own masses and inertias.
fn pendulum_omega() -> f64 {
    let urdf = generate_urdf(&Params::default());
    let robot = load_urdf_str(&urdf, "<generated>", &LoadOptions::default()).unwrap();
    let d = Description::from_loaded(&robot, "<generated>").unwrap();
    (d.m2 * Params::default().g * d.lp / d.pendulum_inertia).sqrt()
}

/// The largest |T + V − E₀| over 2 s of the pendulum's swing from 0.4 rad, over
/// the energy of the swing, m₂·g·lp·(1 − cos 0.4) as a scale.
fn pendulum_energy_error(h: f64) -> f64 {
    let series = energy_series(&PENDULUM, h, (2.0 / h).round() as usize);
    let worst = series
        .iter()
        .map(|e| (e - series[0]).abs())
        .fold(0.0, f64::max);
    let p = Params::default();
    worst / (p.m2 * p.g * p.lp * (1.0 - PENDULUM.pendulum.cos()))
}

#[test]
fn the_pendulum_swing_conserves_energy_to_first_order_in_the_step() {
    let h = Settings::default().dt / Settings::default().solver_iterations as f64;
    let errors = [h, h / 2.0, h / 4.0].map(pendulum_energy_error);
    println!("energy error over the swing energy at h, h/2, h/4: {errors:?}");
    // Semi-implicit Euler on an oscillator of frequency ω keeps a modified energy
    // exactly; the true one oscillates about it by O(ω·h) of itself.
    let omega = pendulum_omega();
    assert!(
        errors[0] < 2.0 * omega * h,
        "{:.3e} at the default step, beyond 2·ω·h = {:.3e}",
        errors[0],
        2.0 * omega * h
    );
    for pair in errors.windows(2) {
        let order = (pair[0] / pair[1]).log2();
        assert!((0.9..1.1).contains(&order), "order {order:.3}: {errors:?}");
    }
}

#[test]
fn the_implicit_foot_spring_loses_energy_as_backward_euler_predicts() {
    let p = Params::default();
    let omega2 = p.k / (f64::from(p.feet) * p.foot_mass);
    let swing = Swing {
        gravity: 0.0,
        pendulum: 0.0,
        feet_rate: [0.2, -0.1],
    };
    for h in [0.5e-3, 0.25e-3_f64] {
        let steps = (1.0 / h).round() as usize;
        let series = energy_series(&swing, h, steps);
        let measured = series[steps] / series[0];
        let predicted = (1.0 + omega2 * h * h).powf(-(steps as f64));
        println!("h = {h:e}: E(1 s)/E(0) = {measured:.5}, backward Euler {predicted:.5}");
        assert!(
            (measured / predicted - 1.0).abs() < 0.02,
            "h = {h:e}: {measured:.5} against {predicted:.5}"
        );
    }
}

/// One classic RK4 step of `h` on Rapier's free, explicit dynamics
/// (`Multibody::free_accelerations`, Rapier patch 6: its own mass matrix,
/// Coriolis, gravity and spring terms), each stage displaced from the step's
/// start, to which the joints are restored, not displaced back.
fn rk4_step(robot: &mut LoadedRobot, h: f64) {
    let (mb, bodies) = robot.multibody_and_bodies_mut();
    let start: Vec<_> = mb.links().map(|link| link.joint).collect();
    let v0 = mb.generalized_velocity().into_owned();
    let mut stage = |disp: &DVector<f64>, v: &DVector<f64>| {
        for (link, joint) in mb.links_mut().zip(&start) {
            link.joint = *joint;
        }
        mb.apply_displacements(disp.as_slice());
        mb.generalized_velocity_mut().copy_from(v);
        mb.free_accelerations(bodies).into_owned()
    };
    let a1 = stage(&DVector::zeros(v0.len()), &v0);
    let v2 = &v0 + &a1 * (h / 2.0);
    let a2 = stage(&(&v0 * (h / 2.0)), &v2);
    let v3 = &v0 + &a2 * (h / 2.0);
    let a3 = stage(&(&v2 * (h / 2.0)), &v3);
    let v4 = &v0 + &a3 * h;
    let a4 = stage(&(&v3 * h), &v4);
    let disp = (&v0 + &v2 * 2.0 + &v3 * 2.0 + &v4) * (h / 6.0);
    let v = &v0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
    stage(&disp, &v);
}

/// The pendulum swinging from 0.4 rad while both wheels' feet oscillate on their
/// springs, contact-free, frictionless and undamped.
const SWING_AND_FEET: Swing = Swing {
    gravity: 9.81,
    pendulum: 0.4,
    feet_rate: [0.2, -0.1],
};

/// The largest |T + V − E₀| over `duration` of [`SWING_AND_FEET`] by RK4 at `h`,
/// over the largest kinetic energy on the way (the energy the motion exchanges).
fn rk4_energy_error(h: f64, duration: f64) -> f64 {
    let mut robot = swinging_robot(&SWING_AND_FEET, h);
    let g = Vector::new(0.0, 0.0, -SWING_AND_FEET.gravity);
    rk4_step(&mut robot, 0.0); // T and V at the URDF's own dynamics' state.
    let (mut scale, v0) = robot.energies(g);
    let e0 = scale + v0;
    let mut worst = 0.0_f64;
    for _ in 0..(duration / h).round() as usize {
        rk4_step(&mut robot, h);
        let (kinetic, potential) = robot.energies(g);
        scale = scale.max(kinetic);
        worst = worst.max((kinetic + potential - e0).abs());
    }
    worst / scale
}

#[test]
fn the_exact_dynamics_conserve_energy_to_1e_6_over_10_s() {
    // Rapier's step is first order (above); its dynamics are not the limit: at
    // the default step they keep T + V by RK4 alone.
    let h = Settings::default().dt;
    let error = rk4_energy_error(h, 10.0);
    println!("RK4 at {h} s over 10 s: |Δ(T + V)| / T_max = {error:.3e}");
    assert!(error < 1e-6, "{error:.3e}");
    // The error is RK4's own: it falls as h⁴ or faster (h⁵ where, as for an
    // oscillator, RK4's drift outgrows its phase error). A mass matrix, Coriolis
    // or spring term inconsistent with T + V would leave a drift that does not.
    let (coarse, fine) = (rk4_energy_error(2e-3, 2.0), rk4_energy_error(1e-3, 2.0));
    let order = (coarse / fine).log2();
    println!("over 2 s: {coarse:.3e} at 2 ms, {fine:.3e} at 1 ms, order {order:.2}");
    assert!((3.5..5.5).contains(&order), "order {order:.2}");
}

/// The held robot's pendulum driven by the thesis' servo (K = w², D = 2w,
/// w = 10 rad/s) up the ramp α_d = 2·t for 2 s at step `dt` with `substeps`:
/// returns (the motor's work as Rapier wrote it back, Δ(T + V), the largest
/// T + V − E₀ on the way).
fn driven_books(dt: f64, substeps: usize) -> (f64, f64, f64) {
    let swing = Swing {
        gravity: 9.81,
        pendulum: 0.0,
        feet_rate: [0.0, 0.0],
    };
    let mut robot = swinging_robot(&swing, dt);
    robot.world.integration_parameters.num_solver_iterations = substeps;
    let handle = robot.joint("motor").unwrap().handle;
    let energy = |robot: &LoadedRobot| {
        let (kinetic, potential) = robot.energies(Vector::new(0.0, 0.0, -swing.gravity));
        kinetic + potential
    };
    let e0 = energy(&robot);
    let (mut work, mut highest) = (0.0, 0.0_f64);
    let (w, rate) = (10.0, 2.0);
    for step in 0..(2.0 / dt).round() as usize {
        let t = step as f64 * dt;
        let (mb, link) = robot.world.multibody_joints.get_mut(handle).unwrap();
        let data = &mut mb.link_mut(link).unwrap().joint.data;
        data.set_motor_model(JointAxis::AngX, MotorModel::ForceBased);
        data.set_motor(JointAxis::AngX, rate * t, rate, w * w, 2.0 * w);
        robot.world.step();
        let (mb, link) = robot.world.multibody_joints.get(handle).unwrap();
        work += mb.link(link).unwrap().joint.data.motors[JointAxis::AngX as usize].work;
        highest = highest.max((energy(&robot) - e0).abs());
    }
    (work, energy(&robot) - e0, highest)
}

#[test]
fn the_servo_work_rapier_writes_back_closes_the_energy_books() {
    let settings = Settings::default();
    let (work, change, highest) = driven_books(settings.dt, settings.solver_iterations);
    let residual = work - change;
    println!("motor work {work:.6} J, Δ(T + V) {change:.6} J, residual {residual:.3e} J");
    // The pendulum is lifted and swung: the servo does real work.
    assert!(work > 0.1, "the servo did {work} J");
    // Rapier's semi-implicit Euler keeps T + V to first order in the substep h;
    // the free swing stays within 2·ω·h of its energy (above), and so do the
    // books of the driven one, here against the largest energy reached.
    let h = settings.dt / settings.solver_iterations as f64;
    let omega = pendulum_omega();
    assert!(
        residual.abs() < 2.0 * omega * h * highest,
        "the books are off by {residual:.3e} J, beyond 2·ω·h·E = {:.3e} J",
        2.0 * omega * h * highest
    );
    // And the residual is the integrator's: it halves with the substep.
    let (work2, change2, _) = driven_books(settings.dt, 2 * settings.solver_iterations);
    let ratio = residual / (work2 - change2);
    assert!(
        (1.6..2.4).contains(&ratio),
        "residual ratio {ratio:.3} at h, h/2"
    );
}
