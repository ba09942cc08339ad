//! Prints the Sod profile at the end time beside the exact solution, one particle a line:
//! `cargo run --release -p sph-core --example sod_profile -- [KEY=VALUE overrides]`.
use sph_core::case::Case;
use sph_core::exact::riemann::RiemannProblem;
use sph_core::scene;

fn main() {
    let text = std::fs::read_to_string("cases/sod.toml").unwrap();
    let overrides: Vec<String> = std::env::args().skip(1).collect();
    let exact = RiemannProblem::sod().solve().unwrap();
    let case = Case::from_toml_str(&text, &overrides).unwrap();
    let mut s = scene::build(&case).unwrap();
    let t = case.simulation.end_time;
    if let Err(e) = s.advance_to(t) {
        println!("{e}");
    }
    let st = s.state();
    for i in 0..st.active {
        let x = st.position()[i];
        let e = exact.sample(x, t);
        println!(
            "{x:.4} rho {:.4} ({:.4}) u {:.4} ({:.4}) p {:.4} ({:.4})",
            st.density()[i],
            e.density,
            st.velocity()[i],
            e.velocity,
            st.pressure()[i],
            e.pressure
        );
    }
}
