//! Example: a crate that embeds a Fathom-generated model from its own `build.rs` and calls it.
//!
//! `build.rs` runs `codegen::build::Builder` on `spec/heave_rov.toml`; the generated module is
//! included by the `#![no_std]` library `src/lib.rs`. This program holds the thruster at a constant speed and integrates the
//! heave dynamics with RK4, printing depth and heave speed, then the steady speed.

use embed_model::heave_rov::{self, Model};

/// One RK4 step of ẋ = f(x, n) with n held.
fn rk4(m: &Model, x: [f64; 2], n: [f64; 1], dt: f64) -> [f64; 2] {
    let add = |a: [f64; 2], b: [f64; 2], h: f64| [a[0] + h * b[0], a[1] + h * b[1]];
    let k1 = m.xdot(&x, &n);
    let k2 = m.xdot(&add(x, k1, dt / 2.0), &n);
    let k3 = m.xdot(&add(x, k2, dt / 2.0), &n);
    let k4 = m.xdot(&add(x, k3, dt), &n);
    [
        x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}

fn main() {
    let model = Model::nominal();
    println!(
        "vehicle heave_rov: states {:?}, thrusters {:?}",
        heave_rov::STATE_NAMES,
        heave_rov::THRUSTER_NAMES
    );
    println!(
        "M = {:?} kg, bollard thrust at 20 rev/s = {:.3} N",
        model.mass_matrix(),
        model.thrust(0, 20.0, 0.0)
    );
    let n = [20.0];
    let mut x = [0.0, 0.0];
    let dt = 0.01;
    for step in 0..=1000 {
        if step % 200 == 0 {
            println!(
                "t = {:>5.2} s  z = {:>8.4} m  w = {:>7.4} m/s",
                step as f64 * dt,
                x[0],
                x[1]
            );
        }
        x = rk4(&model, x, n, dt);
    }
    let jac = model.dfdx(&x, &n);
    println!(
        "∂ẇ/∂w at the final state = {:.4} 1/s (negative: the heave speed is stable)",
        jac[1][1]
    );
}
