//! Dynamic fragmentation of a rod stretched at a constant strain rate: a 2 cm basalt rod in 1D
//! (uniaxial strain), its velocity `v = eps_dot (x - x_c)` at the start, its ends free, with
//! Grady-Kipp fracture at Benz and Asphaug's Weibull constants for basalt (k = 4e29 /cm^3, m = 9).
//! Tension builds up in the rod until flaws activate; the cracks that open first unload their
//! neighbourhood (a release spreads from each at the wave speed), so the faster the rod is
//! stretched, the more cracks open before the releases meet: more, smaller fragments.
//!
//! Grady's estimate (Grady 1982) balances the kinetic energy of a fragment's expansion about its
//! centre of mass, `rho eps_dot^2 s^2 / 24` per unit volume, against its fracture surfaces,
//! `G_c / s` with `G_c = K_IC^2 / (rho c^2)`: the smallest fragment the expansion can pay for is
//! `s = (sqrt(24) K_IC / (rho c eps_dot))^(2/3)`, so `N ~ L / s` is an upper bound on the count
//! from the kinetic energy alone (the stored elastic energy, which Glenn and Chudnovsky add, raises
//! it at low rates), scaling as `eps_dot^(2/3)`. The Grady-Kipp model has no `K_IC`: its cracks
//! grow at `c_g` from Weibull flaws, and its own scaling is `N ~ eps_dot^(m / (m + 3))` (Grady and
//! Kipp 1980; 0.75 at m = 9). The comparison below takes basalt's `K_IC` = 1.5 MPa m^(1/2) for
//! Grady's estimate; the counts and the estimates are in docs/validation.md, and they miss: at
//! 400 particles the rod's damage is a diffuse zone of failed particles, the count set by the
//! resolution rather than the rate. What is asserted is that the rod fragments and that the
//! fragmentation keeps the energy (the regression of a crack's contact distance: from one
//! spacing, pairs decoupled while closer than that were kicked apart, and the rod gained 6.6
//! times its initial energy).
//!
//! Units: cm, g, us (stress in Mbar).

use sph_core::case::Case;
use sph_core::scene;

/// Basalt: rho 2.7 g/cm^3, K 0.5 Mbar, G 0.3 Mbar, so c_l = sqrt((K + 4G/3) / rho) = 0.577 cm/us.
const RHO: f64 = 2.7;
const C_L: f64 = 0.5774;
/// Basalt's fracture toughness, 1.5 MPa m^(1/2) = 1.5e-4 Mbar cm^(1/2).
const K_IC: f64 = 1.5e-4;
const LENGTH: f64 = 2.0;

fn rod(rate: f64) -> Case {
    let text = format!(
        r#"
[simulation]
name = "fragmenting_rod"
dimension = 1
formulation = "conventional"
spacing = 0.005
courant = 0.6
end_time = 3.0

[viscosity]
model = "von-neumann-richtmyer"

[artificial_stress]
epsilon = 0.3

[[materials]]
name = "basalt"
eos = {{ type = "linear", bulk_modulus = 0.5, reference_density = 2.7 }}
strength = {{ type = "elastic", shear_modulus = 0.3 }}
damage = {{ type = "grady-kipp", weibull_k = 4e29, weibull_m = 9.0, seed = 3 }}

[[bodies]]
name = "rod"
material = "basalt"
shape = {{ type = "box", min = [0.0], max = [{LENGTH}] }}
density = 2.7
velocity_gradient = [[{rate}]]
"#
    );
    Case::from_toml_str(&text, &[]).expect("valid")
}

/// What a run measured.
struct Fragments {
    /// Runs of unbroken particles (damage below 1) along the rod: the fragments, the failed
    /// particles being the cracks and the debris between them.
    count: usize,
    /// Failed particles.
    failed: usize,
    /// The largest change of the total energy over the run, relative to the initial energy.
    energy_change: f64,
}

fn fragments(rate: f64) -> Fragments {
    let case = rod(rate);
    let mut s = scene::build(&case).expect("builds");
    let total = |d: sph_core::diagnostics::Diagnostics| d.kinetic_energy + d.internal_energy;
    let initial = total(s.diagnostics());
    let mut energy_change: f64 = 0.0;
    let mut t = 0.0;
    while t < case.simulation.end_time - 1e-9 {
        t += 0.1;
        s.advance_to(t).expect("stable");
        energy_change = energy_change.max((total(s.diagnostics()) / initial - 1.0).abs());
    }
    let st = s.state();
    let mut order: Vec<usize> = (0..st.active).collect();
    order.sort_by(|&a, &b| st.position()[a].total_cmp(&st.position()[b]));
    let damage = st.damage().expect("damage");
    let failed = order.iter().filter(|&&i| damage[i] >= 1.0).count();
    let mut count = 0;
    let mut inside = false;
    for &i in &order {
        let intact = damage[i] < 1.0;
        if intact && !inside {
            count += 1;
        }
        inside = intact;
    }
    Fragments { count, failed, energy_change }
}

/// Grady's fragment size `(sqrt(24) K_IC / (rho c eps_dot))^(2/3)`.
fn grady_size(rate: f64) -> f64 {
    (24f64.sqrt() * K_IC / (RHO * C_L * rate)).powf(2.0 / 3.0)
}

#[test]
fn a_stretched_rod_fragments_and_keeps_its_energy() {
    for rate in [2e-3, 5e-3, 1e-2] {
        let f = fragments(rate);
        let grady = LENGTH / grady_size(rate);
        println!(
            "strain rate {rate:.0e} /us: {} fragments ({} of 400 particles failed), Grady's L / s = {grady:.1}; \
             energy within {:.2}%",
            f.count,
            f.failed,
            100.0 * f.energy_change
        );
        assert!(f.count >= 2, "the rod did not break at {rate} /us");
        // Kept to 2% (the largest change measured: 1.9% at 2e-3 /us): within 3%.
        assert!(f.energy_change < 0.03, "the energy changed by {} at {rate} /us", f.energy_change);
    }
}
