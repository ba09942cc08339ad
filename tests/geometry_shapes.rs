//! The lattices of the shapes a body fills: a sphere's particle count and mass against its
//! volume, and its symmetry; a disc's; a polygon against the boxes it is made of.

use std::collections::BTreeSet;

use sph_core::case::Case;
use sph_core::scene;

fn case(dimension: usize, spacing: f64, shapes: &[&str]) -> Case {
    let mut text = format!(
        "[simulation]\ndimension = {dimension}\nspacing = {spacing}\nend_time = 1.0\n\
         [[materials]]\nname = \"steel\"\neos = {{ type = \"linear\", bulk_modulus = 1.0, reference_density = 1.0 }}\n"
    );
    for (k, shape) in shapes.iter().enumerate() {
        text +=
            &format!("[[bodies]]\nname = \"b{k}\"\nmaterial = \"steel\"\ndensity = 7.8\nshape = {shape}\n");
    }
    Case::from_toml_str(&text, &[]).expect("a valid case")
}

/// The sites of a case's particles in units of half a spacing about `centre`, as integers.
fn half_steps<const D: usize>(
    positions: &[sph_core::Vector<D>],
    centre: [f64; D],
    dx: f64,
) -> BTreeSet<[i64; D]> {
    positions
        .iter()
        .map(|x| {
            let mut key = [0i64; D];
            for a in 0..D {
                let s = 2.0 * (x[a] - centre[a]) / dx;
                assert!((s - s.round()).abs() < 1e-9, "a site off the half-spacing grid: {s}");
                key[a] = s.round() as i64;
            }
            key
        })
        .collect()
}

#[test]
fn a_spheres_lattice_holds_its_volume_within_the_half_diagonal_shell_and_is_symmetric() {
    let (r, dx, rho) = (1.0, 0.1, 7.8);
    let c = [0.3, -0.2, 0.5];
    let case = case(
        3,
        dx,
        &[&format!("{{ type = \"sphere\", centre = [{}, {}, {}], radius = {r} }}", c[0], c[1], c[2])],
    );
    let (p, _) = scene::particles::<3>(&case).unwrap();
    let n = p.len() as f64;
    // Each kept cell's centre is inside the sphere, so the cells lie within R + sqrt(3) dx / 2;
    // each cell whose centre is outside lies outside R - sqrt(3) dx / 2: the lattice's volume
    // N dx^3 is between the volumes of those two spheres.
    let volume = |radius: f64| 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    let half_diagonal = 3f64.sqrt() / 2.0 * dx;
    let lattice_volume = n * dx.powi(3);
    assert!(volume(r - half_diagonal) <= lattice_volume && lattice_volume <= volume(r + half_diagonal));
    // Measured: 4,224 particles, 0.84% over the sphere's volume (4,188.8 cells at this spacing);
    // the bound leaves a margin of about 2x.
    assert!((lattice_volume / volume(r) - 1.0).abs() < 0.02, "N dx^3 / V = {}", lattice_volume / volume(r));
    let mass: f64 = p.mass.iter().sum();
    assert!((mass - rho * lattice_volume).abs() < 1e-12 * mass, "each particle carries rho dx^3");
    // Symmetric under the reflection of each axis through the centre and every exchange of axes.
    let sites = half_steps(&p.position, c, dx);
    assert_eq!(sites.len(), p.len());
    for a in 0..3 {
        let reflected: BTreeSet<[i64; 3]> = sites
            .iter()
            .map(|s| {
                let mut t = *s;
                t[a] = -t[a];
                t
            })
            .collect();
        assert_eq!(reflected, sites, "not symmetric about the centre along axis {a}");
    }
    for (a, b) in [(0, 1), (1, 2), (0, 2)] {
        let swapped: BTreeSet<[i64; 3]> = sites
            .iter()
            .map(|s| {
                let mut t = *s;
                t.swap(a, b);
                t
            })
            .collect();
        assert_eq!(swapped, sites, "not symmetric under exchanging axes {a} and {b}");
    }
}

#[test]
fn a_discs_lattice_holds_its_area_within_the_half_diagonal_ring() {
    let (r, dx) = (0.5, 0.02);
    let case = case(2, dx, &[&format!("{{ type = \"sphere\", centre = [1.0, 2.0], radius = {r} }}")]);
    let (p, _) = scene::particles::<2>(&case).unwrap();
    let area = |radius: f64| std::f64::consts::PI * radius * radius;
    let half_diagonal = 2f64.sqrt() / 2.0 * dx;
    let lattice_area = p.len() as f64 * dx * dx;
    assert!(area(r - half_diagonal) <= lattice_area && lattice_area <= area(r + half_diagonal));
    let sites = half_steps(&p.position, [1.0, 2.0], dx);
    let mirrored: BTreeSet<[i64; 2]> = sites.iter().map(|s| [s[1], -s[0]]).collect();
    assert_eq!(mirrored, sites, "a disc's lattice turns into itself by a quarter turn");
}

#[test]
fn a_square_polygon_is_its_box_bit_for_bit_and_an_l_shape_is_its_two_boxes() {
    let dx = 0.1;
    let square = case(2, dx, &["{ type = \"polygon\", vertices = [[0, 0], [1, 0], [1, 1], [0, 1]] }"]);
    let boxed = case(2, dx, &["{ type = \"box\", min = [0, 0], max = [1, 1] }"]);
    let (a, _) = scene::particles::<2>(&square).unwrap();
    let (b, _) = scene::particles::<2>(&boxed).unwrap();
    assert_eq!(a.position, b.position, "the same sites in the same order");
    // Clockwise this time: the winding test does not mind the sense.
    let l_shape =
        case(2, dx, &["{ type = \"polygon\", vertices = [[0, 0], [0, 2], [1, 2], [1, 1], [2, 1], [2, 0]] }"]);
    let two_boxes = case(
        2,
        dx,
        &["{ type = \"box\", min = [0, 0], max = [2, 1] }", "{ type = \"box\", min = [0, 1], max = [1, 2] }"],
    );
    let (l, _) = scene::particles::<2>(&l_shape).unwrap();
    let (t, _) = scene::particles::<2>(&two_boxes).unwrap();
    let key = |p: &sph_core::Particles<2>| half_steps(&p.position, [0.0, 0.0], dx);
    assert_eq!(l.len(), 300);
    assert_eq!(key(&l), key(&t));
}

#[test]
fn shapes_in_the_wrong_dimension_are_errors_naming_the_key() {
    let text = |dimension: usize, shape: &str| {
        format!(
            "[simulation]\ndimension = {dimension}\nspacing = 0.1\nend_time = 1.0\n\
             [[materials]]\nname = \"m\"\neos = {{ type = \"ideal-gas\", gamma = 1.4 }}\n\
             [[bodies]]\nname = \"b\"\nmaterial = \"m\"\ndensity = 1.0\nshape = {shape}\n"
        )
    };
    for (d, shape, key) in [
        (3, "{ type = \"polygon\", vertices = [[0, 0], [1, 0], [0, 1]] }", "bodies[0].shape.type"),
        (2, "{ type = \"mesh\", file = \"part.stl\" }", "bodies[0].shape.type"),
        (2, "{ type = \"sphere\", centre = [0, 0, 0], radius = 1 }", "bodies[0].shape.centre"),
        (2, "{ type = \"sphere\", centre = [0, 0], radius = -1 }", "bodies[0].shape.radius"),
        (2, "{ type = \"polygon\", vertices = [[0, 0], [1, 1], [2, 2]] }", "bodies[0].shape.vertices"),
    ] {
        let e = Case::from_toml_str(&text(d, shape), &[]).unwrap_err();
        assert_eq!(e.key.as_deref(), Some(key), "{shape}: {e}");
    }
}
