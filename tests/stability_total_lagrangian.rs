//! Total-Lagrangian SPH (`simulation.formulation = "total-lagrangian"`, issue #17) against the
//! Eulerian-kernel formulations on the stability study's solids.

use sph_studies::stability::*;

const TL: &str = "total-lagrangian";

fn show(r: &TensionRow) {
    println!(
        "{}, {}: {}, onset {:?}, closest pair in tension {:.3} (any pair {:.3}) of the local spacing, energy {:+.2e}",
        r.formulation,
        r.label,
        r.outcome.status(),
        r.onset,
        r.min_tension,
        r.min_local,
        r.energy_change
    );
}

#[test]
fn explore() {
    for v in [0.05, 0.1] {
        let r = rebound_tension(TL, v, 5.0, false);
        show(&r);
    }
    for w in [Motion::Rotation(0.05)] {
        for f in ["conventional", TL] {
            let r = rigid_square(f, w, 20.0, 20);
            println!("{f} rotation: {} angular momentum {:+.3e} energy {:+.3e} velocity error {:.3e}", r.outcome.status(), r.angular_momentum_change, r.energy_change, r.velocity_error);
        }
    }
    for dx in [0.02, 0.01] {
        let c = clamped_plate(dx, &[format!("simulation.formulation={TL}")], 500.0);
        println!("clamped dx {dx}: period {:?} (ref 229.1) energy {:.3e} {}", c.period, c.energy_change, c.outcome.status());
        let f = free_plate(dx, &[format!("simulation.formulation={TL}")], 120.0);
        println!("free dx {dx}: period {:?} (ref 37.3) energy {:.3e} amp {:.3} {}", f.period, f.energy_change, f.amplitude_ratio, f.outcome.status());
    }
}
