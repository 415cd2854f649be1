//! A control engineer's use of the generated crate: balance Hominid 1 with a PD law on
//! the chassis pitch, integrating the statically sized model (no allocation per step).
//!
//! Run: `cargo run -p twbr-model --example balance`

use nalgebra::{SVector, Vector2};
use twbr_model::flexible_twbr::{self, Params, NK, NQ};

fn main() -> Result<(), twbr_model::ModelError> {
    let p = Params {
        k: 40.0, // a stiffer waist spring than Table 1
        ..Params::default()
    };
    let mut q = SVector::<f64, NQ>::zeros();
    q[3] = 0.05; // θb1: chassis tilted 0.05 rad forward
    q[4] = 0.05; // θb2
    let mut qr = SVector::<f64, NK>::zeros();
    let dt = 1e-3;
    // PD on θb1 plus a little feedback on the forward speed r0_dot. The model's roll
    // friction (15) is a constant force F per wheel, so the robot settles leaning forward
    // against it while drifting slowly backwards.
    let (kp, kd, kv) = (120.0, 12.0, 4.0);
    for step in 0..=3000 {
        let tau = kp * q[3] + kd * qr[2] + kv * qr[0];
        let u = Vector2::new(tau / 2.0, tau / 2.0);
        if step % 500 == 0 {
            let e = flexible_twbr::energy(&q, &qr, &p);
            println!(
                "t = {:4.1} s  θb1 = {:+.4} rad  θb2 = {:+.4} rad  x = {:+.3} m  T+U = {:.3} J",
                step as f64 * dt,
                q[3],
                q[4],
                q[0],
                e.total()
            );
        }
        // Classical RK4 on [q, q̇r] with the torque held over the step.
        let f = |q: &SVector<f64, NQ>, qr: &SVector<f64, NK>| {
            flexible_twbr::state_derivative(q, qr, &u, &p).map(|d| (d.q_dot, d.qr_ddot))
        };
        let (k1q, k1r) = f(&q, &qr)?;
        let (k2q, k2r) = f(&(q + k1q * (dt / 2.0)), &(qr + k1r * (dt / 2.0)))?;
        let (k3q, k3r) = f(&(q + k2q * (dt / 2.0)), &(qr + k2r * (dt / 2.0)))?;
        let (k4q, k4r) = f(&(q + k3q * dt), &(qr + k3r * dt))?;
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
        qr += (k1r + k2r * 2.0 + k3r * 2.0 + k4r) * (dt / 6.0);
    }
    Ok(())
}
