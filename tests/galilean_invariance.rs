//! Galilean invariance: Sod with u = 1 added everywhere (walls and diaphragm moving) gives the
//! rest-frame profiles shifted by u t, per formulation. Every rate depends on velocity
//! differences only and the stable step on relative speeds, so the runs take the same steps and
//! differ by round-off alone.

mod common;

use common::{run_sod, SodRun};

fn moving(f: &str, rho_right: f64) -> SodRun {
    let sets = [
        "bodies.0.velocity=[1.0]",
        "bodies.1.velocity=[1.0]",
        "bodies.2.velocity=[1.0]",
        "bodies.3.velocity=[1.0]",
    ];
    run_sod(f, 200, rho_right, &sets).expect("moving run")
}

#[test]
fn uniform_translation_shifts_the_solution() {
    let t = 0.2;
    for (f, rho_right) in
        [("conventional", 0.125), ("moving-frame-form1", 0.125), ("moving-frame-form2", 0.6)]
    {
        let rest = run_sod(f, 200, rho_right, &[]).expect("rest run");
        let translated = moving(f, rho_right);
        assert_eq!(rest.steps, translated.steps, "{f}: the step sequence changed");
        let (a, b) = (&rest.state, &translated.state);
        let mut worst = [0.0f64; 4];
        for i in 0..a.active {
            worst[0] = worst[0].max((b.position()[i] - t - a.position()[i]).abs());
            worst[1] = worst[1].max((b.velocity()[i] - 1.0 - a.velocity()[i]).abs());
            worst[2] = worst[2].max((b.density()[i] - a.density()[i]).abs() / a.density()[i]);
            worst[3] = worst[3].max((b.pressure()[i] - a.pressure()[i]).abs() / a.pressure()[i]);
        }
        println!(
            "{f}: max |dx| {:.1e}, |du| {:.1e}, relative drho {:.1e}, dp {:.1e}",
            worst[0], worst[1], worst[2], worst[3]
        );
        for (k, name) in ["position", "velocity", "density", "pressure"].iter().enumerate() {
            assert!(worst[k] < 1e-9, "{f}: {name} differs by {:e} in the moving frame", worst[k]);
        }
    }
}
