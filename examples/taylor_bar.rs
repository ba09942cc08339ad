//! The Taylor bar per formulation: length and face radius every 10 us, steps, wall time.
//!
//! `cargo run --release --example taylor_bar -- [KEY=VALUE overrides]`, e.g.
//! `simulation.spacing=0.032`; the environment variable `FORMULATIONS` (comma-separated) picks
//! the formulations (default: all three).
#[path = "../tests/common/taylor_bar.rs"]
mod taylor_bar;

fn main() {
    let overrides: Vec<String> = std::env::args().skip(1).collect();
    let list = std::env::var("FORMULATIONS")
        .unwrap_or_else(|_| "conventional,moving-frame-form1,moving-frame-form2".into());
    for f in list.split(',') {
        let mut o = overrides.clone();
        o.push(format!("simulation.formulation={f}"));
        match taylor_bar::run(&o, 10.0) {
            Ok(r) => {
                if let Ok(path) = std::env::var("TAYLOR_DUMP") {
                    let st = &r.last;
                    let mut out = String::from("x,y,z,vx,vy,vz,rho,p,eps_p,von_mises\n");
                    for i in 0..st.active {
                        let eps = st.plastic_strain().map_or(0.0, |e| e[i]);
                        let vm = st.von_mises().map_or(0.0, |e| e[i]);
                        out += &format!(
                            "{},{},{},{},{},{},{},{},{},{}\n",
                            st.position()[3 * i],
                            st.position()[3 * i + 1],
                            st.position()[3 * i + 2],
                            st.velocity()[3 * i],
                            st.velocity()[3 * i + 1],
                            st.velocity()[3 * i + 2],
                            st.density()[i],
                            st.pressure()[i],
                            eps,
                            vm
                        );
                    }
                    std::fs::write(format!("{path}_{f}.csv"), out).expect("dump");
                }
                println!(
                    "{f}: {} particles, {} steps, {:.1} s, {:.2} M particle-steps/s",
                    r.particles,
                    r.steps,
                    r.wall_seconds,
                    r.particles as f64 * r.steps as f64 / r.wall_seconds / 1e6
                );
                for (t, l, rad) in &r.history {
                    println!("  t = {t:5.1} us  length {l:6.2} mm  face radius {rad:5.2} mm");
                }
                println!(
                    "  final length {:.2} mm (ref 21.45), radius {:.2} mm (ref 7.12), max plastic strain {:.2}, energy {:.4e} -> {:.4e}, mean v_z {:.2e}",
                    r.length(),
                    r.radius(),
                    r.max_plastic_strain,
                    r.energy.0,
                    r.energy.1,
                    r.final_axial_velocity
                );
            }
            Err(e) => println!("{f}: failed: {e}"),
        }
    }
}
