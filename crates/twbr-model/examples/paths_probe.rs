// Throwaway timing probe (not committed).
#[path = "../benches/common/appendix.rs"]
mod appendix;
use nalgebra::SVector;
use std::hint::black_box;
use std::time::Instant;
use twbr_model::flexible_twbr::{self as fx, NK, NQ, NU};

struct Uniform(u64);
impl Uniform {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        2.0 * ((z >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
    fn v<const N: usize>(&mut self) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.next())
    }
}

fn best<F: FnMut()>(name: &str, n: usize, mut f: F) {
    let mut b = f64::INFINITY;
    for _ in 0..15 {
        let t = Instant::now();
        f();
        b = b.min(t.elapsed().as_secs_f64());
    }
    println!("{name:40} {:8.1} ns", b / n as f64 * 1e9);
}

fn main() {
    let mut r = Uniform(1);
    let states: Vec<(SVector<f64, NQ>, SVector<f64, NK>, SVector<f64, NU>)> =
        (0..1024).map(|_| (r.v(), r.v(), r.v())).collect();
    let p = black_box(fx::Params::default());
    let c = fx::Coefficients::new(&p);
    let dm = twbr_model::model("flexible_twbr").unwrap();
    let pv: Vec<f64> = p.to_vector().as_slice().to_vec();
    let n = states.len();
    for _ in 0..2 {
        best("handwritten m+f+SE", n, || {
            for (q, qr, _) in black_box(&states) {
                black_box(appendix::m_f_se(q, qr, black_box(&p)));
            }
        });
        best("handwritten state derivative", n, || {
            for (q, qr, u) in black_box(&states) {
                black_box(appendix::state_derivative(q, qr, u, black_box(&p)));
            }
        });
        best("separate m+f+SE", n, || {
            for (q, qr, _) in black_box(&states) {
                let p = black_box(&p);
                black_box((
                    fx::mass_matrix(q, p),
                    fx::forces(q, qr, p),
                    fx::input_matrix(q, p),
                ));
            }
        });
        best("dynamics precomputed", n, || {
            for (q, qr, _) in black_box(&states) {
                black_box(fx::dynamics(q, qr, black_box(&c)));
            }
        });
        best("dynamics from params", n, || {
            for (q, qr, _) in black_box(&states) {
                black_box(fx::dynamics(q, qr, &fx::Coefficients::new(black_box(&p))));
            }
        });
        best("state_derivative(&Params)", n, || {
            for (q, qr, u) in black_box(&states) {
                black_box(fx::state_derivative(q, qr, u, black_box(&p)).ok());
            }
        });
        best("state_derivative_with", n, || {
            for (q, qr, u) in black_box(&states) {
                black_box(fx::state_derivative_with(q, qr, u, black_box(&c)).ok());
            }
        });
        best("linearize(&Params)", n, || {
            for (q, qr, u) in black_box(&states) {
                black_box(fx::linearize(q, qr, u, black_box(&p)).ok());
            }
        });
        best("DynModel::state_derivative", n, || {
            for (q, qr, u) in black_box(&states) {
                black_box(
                    dm.state_derivative(q.as_slice(), qr.as_slice(), u.as_slice(), black_box(&pv))
                        .ok(),
                );
            }
        });
        best("DynModel::linearize", n, || {
            for (q, qr, u) in black_box(&states) {
                black_box(
                    dm.linearize(q.as_slice(), qr.as_slice(), u.as_slice(), black_box(&pv))
                        .ok(),
                );
            }
        });
        println!();
    }
}
