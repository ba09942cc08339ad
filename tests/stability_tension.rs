//! Stability in expansion and tension (issue #7): the onset of the tensile instability, measured
//! as the smallest distance between two particles in tension (both at negative pressure) over
//! their local spacing `(m / rho)^(1/D)`. On an even lattice under uniform strain it stays near 1;
//! pairing drives it towards 0. The onset is the first sample below [`PAIRING`] = 0.5.
//!
//! - The elastic bar of `cases/stability_bar.toml` stretched at 0.005 /us (a strain of about
//!   0.8%) keeps its lattice; at 0.02 /us (3%) it pairs within two breathing periods, every
//!   formulation alike (at uniform density their continuity and stress sums coincide: only the
//!   moving-frame term, small at these speeds, differs).
//! - The block impact rebounds with its lattice intact at the paper's 0.01 cm/us; at 0.05 cm/us
//!   the tensile half of the rebound pairs particles by 2 us.
//! - The clamped plate swinging at a tip speed of 0.002 cm/us keeps its lattice over three
//!   periods and its energy; at 0.01 cm/us (a bending strain of several per cent) it pairs.
//! - Monaghan's artificial stress (`[artificial_stress]`) stops the pairing of the bar, but it
//!   adds energy, and in strong tension (and in the plate even at a gentle swing) it goes
//!   unstable.

use sph_studies::stability::*;

fn show(r: &TensionRow) {
    println!("{}", r.summary());
}

#[test]
fn a_stretched_bar_pairs_above_a_strain_of_a_few_per_cent() {
    for f in FORMULATIONS {
        let slow = stretched_bar(f, 0.005, 20.0, 40, false);
        let fast = stretched_bar(f, 0.02, 20.0, 40, false);
        show(&slow);
        show(&fast);
        assert!(slow.outcome.ok() && fast.outcome.ok(), "{f}");
        assert!(slow.onset.is_none() && slow.min_tension > 0.7, "{f}: {}", slow.min_tension);
        let onset = fast.onset.expect("the bar stretched at 0.02 /us pairs");
        assert!(onset > 5.0 && onset < 12.0, "{f}: onset at {onset}");
        assert!(fast.min_tension < 0.05, "{f}: {}", fast.min_tension);
        // Energy is conserved to 5% of the initial kinetic energy all the same.
        assert!(slow.energy_change.abs() < 0.05 && fast.energy_change.abs() < 0.05, "{f}");
    }
}

#[test]
fn the_block_rebound_pairs_at_five_times_the_papers_speed() {
    for f in FORMULATIONS {
        let paper = rebound_tension(f, 0.01, 5.0, false);
        let fast = rebound_tension(f, 0.05, 5.0, false);
        show(&paper);
        show(&fast);
        assert!(paper.onset.is_none() && paper.min_tension > 0.7, "{f}: {}", paper.min_tension);
        let onset = fast.onset.expect("the rebound at 0.05 cm/us pairs");
        assert!(onset > 1.0 && onset < 2.5, "{f}: onset at {onset}");
    }
}

#[test]
fn the_clamped_plate_pairs_when_it_bends_hard() {
    for f in ["moving-frame-form1", "moving-frame-form2"] {
        let (_, gentle, _) = plate(f, 250.0, 25, false);
        show(&gentle);
        assert!(gentle.outcome.ok() && gentle.onset.is_none() && gentle.min_tension > 0.75, "{f}");
    }
    // Conventional over three periods: the lattice holds, energy is conserved, but the plate
    // swings too slowly: period 318 us against 228 us from thin-plate theory (docs/stability.md).
    // It was 488 us while the clamp's boundary particles carried no stress; the rest is the
    // free-surface deficiency (the gradient correction gives 286 us) and zero-energy modes.
    let (long, gentle, tip) = plate("conventional", 700.0, 70, false);
    show(&gentle);
    assert!(gentle.outcome.ok() && gentle.onset.is_none() && gentle.min_tension > 0.75);
    let times: Vec<f64> = long.outcome.samples.iter().map(|s| s.time).collect();
    let period = measured_period(&times, &tip).expect("the plate swings");
    println!(
        "conventional, clamped plate: energy drift {:+.2e} of KE0 per (theoretical) period, largest deviation \
         {:.2e}, measured period {period:.1} us (thin-plate theory {:.1})",
        long.drift_per_period, long.max_deviation, long.period
    );
    assert!(long.drift_per_period.abs() < 1e-3 && long.max_deviation < 0.01, "{long:?}");
    assert!(period > 1.25 * long.period && period < 1.55 * long.period, "period {period}");
    let (_, hard, _) = plate_swing("conventional", 0.005, 250.0, 25, false);
    show(&hard);
    assert!(hard.onset.is_some() && hard.min_tension < 0.1, "{}", hard.min_tension);
}

#[test]
fn artificial_stress_stops_the_pairing_but_feeds_energy_in() {
    // Monaghan's artificial stress (epsilon 0.3, n = 4) keeps the bar stretched at 0.02 /us
    // unpaired, with its energy: what it is for. But its force has no term in the energy
    // equation, so the work it does is new energy: in the block rebound the total energy rises
    // by 6% of KE0 at 0.02 cm/us (1.5% without it) and by 30-40% at 0.05 cm/us (3% without);
    // and where the tension is large it becomes violent: the bar at 0.05 /us ends with 15 to 50
    // times its kinetic energy (form 2 stops), and the clamped plate blows up within 70 us even
    // at the gentle tip speed of 0.002 cm/us, where it holds without it (the energy guard stops
    // it at 25% growth, about 20 us in; before the guard it ran on to a NaN near 70 us).
    // The measured failures, pinned (docs/stability.md).
    assert!(artificial_stress_available(), "the [artificial_stress] section is gone");
    for f in FORMULATIONS {
        let with = stretched_bar(f, 0.02, 20.0, 40, true);
        show(&with);
        assert!(with.outcome.ok(), "{f}: {}", with.outcome.status());
        assert!(
            with.onset.is_none() && with.min_tension > 0.9,
            "{f}: it did not stop the pairing ({})",
            with.min_tension
        );
        assert!(with.energy_change.abs() < 0.01, "{f}: energy {}", with.energy_change);
        let (without, with) = (rebound_tension(f, 0.02, 5.0, false), rebound_tension(f, 0.02, 5.0, true));
        show(&without);
        show(&with);
        assert!(with.min_tension > without.min_tension, "{f}");
        assert!(
            without.energy_change < 0.02 && with.energy_change > 0.04,
            "{f}: {} / {}",
            without.energy_change,
            with.energy_change
        );
        let hard = stretched_bar(f, 0.05, 20.0, 40, true);
        show(&hard);
        let gained = hard.outcome.end().total() - hard.outcome.first().total();
        assert!(
            !hard.outcome.ok() || gained > 5.0 * hard.outcome.first().kinetic,
            "{f}: {}",
            hard.energy_change
        );
    }
    // The plate: even the gentle swing, whose lattice holds without it, blows up within 70 us.
    for w in [0.001, 0.005] {
        let (_, plate, _) = plate_swing("conventional", w, 250.0, 25, true);
        show(&plate);
        let e = plate.outcome.failure.as_ref().expect("the plate with artificial stress blows up");
        assert!(
            e.step > 100 && e.time < 100.0 && e.reason.contains("total energy grew"),
            "it now stops at step {}, t = {}: {}",
            e.step,
            e.time,
            e.reason
        );
    }
}
