//! Eigenvalues of W1's regularised Jacobian (full model, Coulomb, delta_f 1e8, mu_o 0.6,
//! Omega 2) at the rows of a `trajectory.csv` (every EVERY-th row): what sets the BDF's
//! step on W1 (README, W1). `cargo run --release -p jeffcott --example w1_eigs --
//! DIR/trajectory.csv [EVERY]` after `jeffcott simulate --omega 2 --mu-o 0.6 --delta-f 1e8
//! --method bdf --t-end 20 --transient 0 --no-plots --out DIR`.
use jeffcott::model::{FullModel, Regularised};
use jeffcott::ode::OdeSystem;
use jeffcott::stability::eigenvalues;
use jeffcott::{Params, SignModel};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let path = &a[1];
    let every: usize = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(200);
    let mut p = Params::default().with_mu_o(0.6);
    p.omega = 2.0;
    p.friction.sign = SignModel::Regularised { delta_f: 1e8 };
    let m = FullModel::new(p).unwrap();
    let sys = Regularised::new(&m);
    let text = std::fs::read_to_string(path).unwrap();
    for (i, line) in text.lines().skip(1).enumerate() {
        if i % every != 0 {
            continue;
        }
        let v: Vec<f64> = line.split(',').map(|s| s.parse().unwrap()).collect();
        let t = v[0];
        let y = &v[1..7];
        let mut f = vec![0.0; 6];
        sys.rhs(t, y, &mut f);
        let mut j = vec![0.0; 36];
        sys.jacobian(t, y, &f, &mut j);
        let e = eigenvalues(&j, 6);
        let s: Vec<String> =
            e.re.iter()
                .zip(&e.im)
                .map(|(r, i)| format!("{r:.2e}{i:+.2e}i"))
                .collect();
        println!(
            "t {t:.3} vrel {:.3e} fn {:.1} | {}",
            v[9],
            v[10],
            s.join(" ")
        );
    }
}
