//! The checks of the bodies against the space's boundaries (walls, periodic faces, symmetry
//! planes), and the periodic axes and symmetry planes a case asks for.

use crate::case::{Case, CaseError};
use crate::kernel::Kernel;
use crate::particles::Particles;
use crate::settings::Settings;
use crate::types::Real;
use crate::wall::Wall;

/// Every particle starts on the material side of every wall.
pub(super) fn check_walls<const D: usize>(
    case: &Case,
    particles: &Particles<D>,
    walls: &[Wall<D>],
) -> Result<(), CaseError> {
    for (k, wall) in walls.iter().enumerate() {
        if let Some(i) = (0..particles.len()).find(|&i| wall.distance_of(&particles.position[i]) <= 0.0) {
            let body = &case.bodies[particles.body[i] as usize].name;
            return Err(CaseError::at(
                format!("walls[{k}].point"),
                format!(
                    "body `{body}` has particles behind this wall (at {:?}): move the wall or flip its `normal`",
                    particles.position[i].as_slice()
                ),
            ));
        }
    }
    Ok(())
}

/// The periodic axes of `case` (`[domain.periodic]`), if any.
pub fn periodic<const D: usize>(case: &Case) -> Option<crate::boundary::Periodic<D>> {
    let axes = case.domain.periodic.axes();
    crate::boundary::Periodic::new(std::array::from_fn(|a| axes[a].map(|[min, max]| (min, max))))
}

/// Along each periodic axis every particle is inside the box, `[min, max)`, and where bodies
/// reach both faces the lattice continues across them: the particles nearest the two faces are
/// one spacing apart through the face (a period that is not a whole number of spacings leaves a
/// gap or a crush there, a pressure jump the run would start with). The spacing is each
/// particle's `(m / rho)^(1/D)`; a jittered body is allowed its jitter on either side.
pub(super) fn check_periodic<const D: usize>(case: &Case, particles: &Particles<D>) -> Result<(), CaseError> {
    let Some(b) = particles.periodic else { return Ok(()) };
    let axis = ["x", "y", "z"];
    let name = |i: usize| &case.bodies[particles.body[i] as usize];
    let spacing = |i: usize| (particles.mass[i] / particles.thermo[i].density).abs().powf(1.0 / D as Real);
    let jitter = |i: usize| name(i).jitter.unwrap_or(0.0);
    for (a, name_of_axis) in axis.iter().enumerate().take(D) {
        let Some((lo, hi)) = b.faces(a) else { continue };
        let key = format!("domain.periodic.{name_of_axis}");
        let x = |i: usize| particles.position[i][a];
        if let Some(i) = (0..particles.len()).find(|&i| !(x(i) >= lo && x(i) < hi)) {
            return Err(CaseError::at(
                key,
                format!(
                    "body `{}` has a particle outside the periodic box [{lo}, {hi}) along {} (at {}): \
                     keep every body inside the box",
                    name(i).name,
                    name_of_axis,
                    x(i)
                ),
            ));
        }
        let nearest = |gap: &dyn Fn(usize) -> Real| {
            (0..particles.len()).min_by(|&i, &j| gap(i).total_cmp(&gap(j))).expect("particles")
        };
        let (first, last) = (nearest(&|i| x(i) - lo), nearest(&|i| hi - x(i)));
        let (d_lo, d_hi) = (x(first) - lo, hi - x(last));
        let (s_lo, s_hi) = (spacing(first), spacing(last));
        if d_lo >= s_lo || d_hi >= s_hi {
            continue; // a face with no material at it: vacuum across
        }
        let want = 0.5 * (s_lo + s_hi);
        let tolerance = (1e-6 + jitter(first) + jitter(last)) * want;
        if ((d_lo + d_hi) - want).abs() > tolerance {
            return Err(CaseError::at(
                key,
                format!(
                    "the period {} does not tile the bodies: across the faces the particles of `{}` \
                     and `{}` are {:e} apart, not one spacing ({want:e}); make max - min a whole \
                     number of spacings, with the bodies filling the box",
                    hi - lo,
                    name(last).name,
                    name(first).name,
                    d_lo + d_hi
                ),
            ));
        }
    }
    Ok(())
}

/// The symmetry planes of `case` (`[domain] symmetry`), each on the side of the bodies'
/// particles, and the particles kept: a plane at the bodies' face has them all on one side; a
/// plane through their middle (no particle on it, and the particles below it the mirror images
/// of those above) keeps those above it, the others being their images. A plane with particles
/// on both sides otherwise cuts a body off-centre, an error; of two planes normal to one axis
/// the bodies must lie between.
pub(super) fn symmetry<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
) -> Result<Option<crate::boundary::Mirrors<D>>, CaseError> {
    let (mut lower, mut upper) = ([None; D], [None; D]);
    for (k, plane) in case.domain.symmetry.iter().enumerate() {
        let (a, at) = (plane.axis.index(), plane.at);
        let key = format!("domain.symmetry[{k}].at");
        let x = |p: &Particles<D>, i: usize| p.position[i][a];
        let above: Vec<usize> = (0..particles.len()).filter(|&i| x(particles, i) > at).collect();
        let below = (0..particles.len()).filter(|&i| x(particles, i) < at).count();
        if above.len() + below < particles.len() || (!above.is_empty() && below > 0) {
            if !is_mirror_symmetric(particles, a, at) {
                let i = (0..particles.len()).find(|&i| x(particles, i) <= at).unwrap_or(0);
                let body = &case.bodies[particles.body[i] as usize].name;
                return Err(CaseError::at(
                    key,
                    format!(
                        "the plane cuts body `{body}` off-centre ({} particles above it, {below} below, \
                         {} on it): put it at the bodies' face, or through their middle where the \
                         particles on one side are the mirror images of those on the other",
                        above.len(),
                        particles.len() - above.len() - below
                    ),
                ));
            }
            *particles = particles.select(&above);
        }
        let side = if !particles.is_empty() && x(particles, 0) > at { &mut lower } else { &mut upper };
        if side[a].is_some() {
            return Err(CaseError::at(key, "two planes with the bodies on the same side of both: keep one"));
        }
        side[a] = Some(at);
    }
    Ok(crate::boundary::Mirrors::new(lower, upper))
}

/// Whether the particles are mirror images of each other across the plane `x_a = at`, none on
/// it: each particle's image is a particle of the same body, to 1e-9 of the smallest spacing.
fn is_mirror_symmetric<const D: usize>(particles: &Particles<D>, a: usize, at: Real) -> bool {
    let spacing = (0..particles.len())
        .map(|i| (particles.mass[i] / particles.thermo[i].density).abs().powf(1.0 / D as Real))
        .fold(Real::INFINITY, Real::min);
    if !(spacing > 0.0 && spacing.is_finite()) {
        return false;
    }
    let cell = |x: &crate::types::Vector<D>, body: i32| -> (Vec<i64>, i32) {
        (x.iter().map(|c| (c / (1e-6 * spacing)).round() as i64).collect(), body)
    };
    let sites: std::collections::HashSet<(Vec<i64>, i32)> =
        (0..particles.len()).map(|i| cell(&particles.position[i], particles.body[i])).collect();
    (0..particles.len()).all(|i| {
        let mut y = particles.position[i];
        y[a] = 2.0 * at - y[a];
        (y[a] - particles.position[i][a]).abs() > 1e-6 * spacing
            && sites.contains(&cell(&y, particles.body[i]))
    })
}

/// Each periodic length exceeds twice the neighbour search radius (the largest kernel support
/// plus the skin), so that a pair meets through one image only.
pub(super) fn check_periodic_radius<const D: usize, K: Kernel>(
    particles: &Particles<D>,
    settings: &Settings,
) -> Result<(), CaseError> {
    let support = K::SUPPORT * particles.smoothing_length.iter().cloned().fold(0.0, Real::max);
    let radius = support * (1.0 + settings.skin_fraction);
    // Two planes normal to one axis: each pair meets the image across the nearer one only.
    if let Some(m) = particles.symmetry {
        for a in 0..D {
            if let Some((lo, hi)) = m.slab(a) {
                if 2.0 * radius >= hi - lo {
                    return Err(CaseError::at(
                        "domain.symmetry",
                        format!(
                            "two planes normal to axis {a} are {} apart, not more than twice the \
                             neighbour search radius {radius:e}: move them apart or refine the spacing",
                            hi - lo
                        ),
                    ));
                }
            }
        }
    }
    let Some(b) = particles.periodic else { return Ok(()) };
    for (a, key) in ["x", "y", "z"].iter().enumerate().take(D) {
        let Some((lo, hi)) = b.faces(a) else { continue };
        if 2.0 * radius >= hi - lo {
            return Err(CaseError::at(
                format!("domain.periodic.{key}"),
                format!(
                    "the period {} is not longer than twice the neighbour search radius {radius:e} \
                     (the kernel support {support:e} plus the skin, simulation.neighbour_skin): \
                     lengthen the box or use a finer spacing",
                    hi - lo
                ),
            ));
        }
    }
    Ok(())
}
