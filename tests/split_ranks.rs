//! The split run without MPI: [`sph_core::distributed::Split`] over in-process ranks
//! ([`Threads`], a thread a rank) gives the state of the undivided run bit for bit, through the
//! partition, the migration, the re-splits and the halo refreshes, on the scenes the MPI tests
//! use (`crates/sph-cli/tests/mpi.rs` runs the same split over rsmpi). Rank-count independence
//! is then tested by a plain `cargo test`, on any machine.

use sph_core::case::Case;
use sph_core::distributed::{Split, Stats, Threads};
use sph_core::fields::State;
use sph_core::scene::{self, Solver};

fn case(path: &str, set: &[&str]) -> Case {
    let text = std::fs::read_to_string(format!("{}/{path}", env!("CARGO_MANIFEST_DIR"))).expect(path);
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    Case::from_toml_str(&text, &set).expect("a valid case")
}

/// The undivided run to `end`: its steps, state and number of particles.
fn alone(case: &Case, end: f64) -> (u64, State, usize) {
    let mut s = scene::build(case).expect("build");
    s.advance_to(end).expect("stable");
    (s.steps(), s.state(), s.len())
}

/// The run split over `n` in-process ranks to `end`: rank 0's steps and state of the whole run,
/// and every rank's costs.
fn split(case: &Case, end: f64, n: usize) -> (u64, State, Vec<Stats>) {
    let results: Vec<(u64, State, Stats)> = std::thread::scope(|scope| {
        let ranks: Vec<_> = (Threads::ranks(n).into_iter())
            .map(|transport| {
                scope.spawn(move || {
                    let whole = scene::build(case).expect("build");
                    let mut s = Split::new(case, whole, transport).expect("split");
                    s.advance_to(end).expect("stable");
                    // Every rank takes part in the gathering; rank 0 gets the whole run.
                    (s.steps(), s.state(), s.stats())
                })
            })
            .collect();
        ranks.into_iter().map(|h| h.join().expect("a rank")).collect()
    });
    let stats = results.iter().map(|r| r.2).collect();
    let (steps, state, _) = results.into_iter().next().expect("rank 0");
    (steps, state, stats)
}

/// Runs `path` with `set` alone and on 2 and 3 ranks, asserting the states equal; the ranks'
/// costs of each split run.
fn same_on_ranks(path: &str, set: &[&str], end: f64) -> Vec<Vec<Stats>> {
    let case = case(path, set);
    let (steps, one, len) = alone(&case, end);
    assert!(steps > 10, "{path}: {steps} steps");
    let mut all = Vec::new();
    for n in [2, 3] {
        let (s, state, stats) = split(&case, end, n);
        assert_eq!(s, steps, "{path} on {n} ranks: steps");
        assert!(state == one, "{path} {set:?} on {n} ranks differs from one process");
        let owned: usize = stats.iter().map(|s| s.owned).sum();
        assert_eq!(owned, len, "{path} on {n} ranks: every particle owned once");
        all.push(stats);
    }
    all
}

/// The recommended shock tube (XSPH, summation density, the switch, adaptive h): the gas moves
/// through the ranks' regions, so the split is made again and particles migrate.
#[test]
fn a_shock_tube_on_2_and_3_ranks_equals_one_process() {
    for stats in same_on_ranks("cases/sod_recommended.toml", &[], 0.2) {
        assert!(stats.iter().all(|s| s.splits > 1 && s.ghosts > 0), "re-split, with ghosts: {stats:?}");
        assert!(stats.iter().map(|s| s.migrated).sum::<usize>() > 0, "particles migrated: {stats:?}");
    }
}

/// The block impact (2D, elastic-plastic, contact between bodies) with every pair term on.
#[test]
fn the_block_impact_with_every_pair_term_on_2_and_3_ranks_equals_one_process() {
    let set = [
        "simulation.xsph=0.5",
        "simulation.gradient_correction=bonet-lok",
        "simulation.hourglass=0.5",
        "simulation.hourglass_stiffness=1",
        "artificial_stress.epsilon=0.3",
        "viscosity.model=monaghan",
        "viscosity.switch=morris-monaghan",
    ];
    same_on_ranks("cases/block.toml", &set, 0.5);
}

/// A jittered periodic box whose flow carries every particle across the faces.
#[test]
fn a_periodic_box_on_2_and_3_ranks_equals_one_process() {
    let set = ["bodies.0.jitter=0.1", "bodies.0.seed=5"];
    for stats in same_on_ranks("cases/periodic_flow.toml", &set, 1.0) {
        assert!(stats.iter().all(|s| s.splits > 1 && s.migrated > 0), "the flow re-splits: {stats:?}");
    }
}

/// An axisymmetric (RZ) run is refused above one rank, naming its key: its axis is a mirror,
/// and like the symmetry planes' its images of another rank's particles are not in the halo
/// (split anyway, the RZ implosion of `cases/noh_rz.toml`, which has a symmetry plane as well,
/// took 185 steps on 2 ranks against 184 in one process). It is named before the plane.
#[test]
fn an_axisymmetric_run_is_refused_above_one_rank() {
    let case = case("cases/noh_rz.toml", &["simulation.spacing=0.02"]);
    assert!(sph_core::distributed::refuse(&case, 1).is_ok());
    let error = sph_core::distributed::refuse(&case, 2).expect_err("refused on 2 ranks");
    assert_eq!(error.key.as_deref(), Some("domain.axisymmetric"), "{error}");
}
