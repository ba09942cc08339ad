//! Scans of hourglass control on the plate of `cases/stability_plate.toml` (the numbers of
//! docs/stability.md, section 5, that the report does not run itself):
//!
//! ```sh
//! cargo run --release -p sph-studies --example hourglass_scan -- DX COEFFICIENT...
//! ```
//!
//! runs the free plate for each coefficient of `simulation.hourglass` and prints its period,
//! swing decay and energy change. Environment: `KEY=hourglass_stiffness` scans that key instead;
//! `CORRECTED=0` turns the kernel-gradient correction off; `T_END` (us, default 120); `EXTRA`,
//! more overrides; `LONG=1`, the clamped plate's full period instead; `CLAMPED=1`, its
//! quarter-period estimate; `SHAPE=1`, its mid-line deflection at the tip's first maximum.

use sph_studies::stability::*;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dx: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(0.02);
    let corrected = std::env::var("CORRECTED").map_or(true, |v| v != "0");
    let t_end: f64 = std::env::var("T_END").ok().and_then(|v| v.parse().ok()).unwrap_or(120.0);
    let key = std::env::var("KEY").unwrap_or("hourglass".into());
    let extra: Vec<String> =
        std::env::var("EXTRA").map_or(vec![], |e| e.split_whitespace().map(String::from).collect());
    println!("theory {:.1} us, dx {dx}, corrected {corrected}", free_plate_theory());
    for a in &args[1..] {
        let mut o = vec![correction(corrected), format!("simulation.{key}={a}")];
        o.extend(extra.iter().cloned());
        if std::env::var("SHAPE").is_ok() {
            let mut o = o.clone();
            o.extend([format!("simulation.spacing={dx}"), format!("simulation.end_time={t_end}")]);
            let case = case("stability_plate", &o);
            let out =
                run(&case, plain(&case).expect("builds"), &Plan::every(t_end, (t_end / 2.0) as usize).keep());
            let (tip, y0) = tip_of(&out.initial, 0.1);
            let ys: Vec<f64> = out.states.iter().map(|st| st.position()[2 * tip + 1] - y0).collect();
            let k = (0..ys.len()).max_by(|&a, &b| ys[a].total_cmp(&ys[b])).unwrap_or(0);
            let (s0, st) = (&out.initial, &out.states[k]);
            println!("alpha {a}: tip max {:.4e} at {} us", ys[k], out.samples[k].time);
            // The mid-line: particles nearest y = 0.1, as (x0, deflection / tip deflection).
            let mut line: Vec<(f64, f64)> = (0..s0.position().len() / 2)
                .filter(|&i| (s0.position()[2 * i + 1] - 0.1).abs() < 0.51 * dx + 1e-9)
                .map(|i| {
                    (s0.position()[2 * i], (st.position()[2 * i + 1] - s0.position()[2 * i + 1]) / ys[k])
                })
                .collect();
            line.sort_by(|p, q| p.0.total_cmp(&q.0));
            for (x, y) in line.iter().filter(|(x, _)| *x < 0.3 || (x * 10.0).fract() < dx * 5.0) {
                println!("  x {x:.3} y/tip {y:.5}");
            }
            continue;
        }
        if std::env::var("LONG").is_ok() {
            let c = clamped_plate(dx, &o, t_end);
            let (steps, seconds) = (c.outcome.steps, c.outcome.seconds);
            println!(
                "{key} {a:>5}: clamped period {:?} energy {:.2e} {steps} steps {seconds:.0} s",
                c.period, c.energy_change
            );
            continue;
        }
        if std::env::var("CLAMPED").is_ok() {
            println!("alpha {a:>5}: clamped quarter-period x4 {:.1} us", clamped_quarter_period(dx, &o));
            continue;
        }
        let f = free_plate(dx, &o, t_end);
        println!(
            "alpha {a:>5}: period {:?} amplitude {:.3} energy {:.2e} steps {} {:.0} s {}",
            f.period,
            f.amplitude_ratio,
            f.energy_change,
            f.outcome.steps,
            f.outcome.seconds,
            f.outcome.status()
        );
    }
}
