//! The mirrored copies of a symmetric run's particles, for the eye: a run of a half, a quarter or
//! an eighth of a body (`[domain] symmetry`) shows the whole body in ParaView when each snapshot
//! has a companion file, `mirror_NNNN.h5`, with the particles' images across every combination
//! of the planes (1, 3 or 7 copies), which the XDMF index shows beside the particles
//! ([`crate::xdmf::XdmfEntry::mirror`]). The snapshots themselves are unchanged: the mirrored
//! file is never read back, by a restart or by anything else.
//!
//! Across a plane normal to axis `a` at `x_a = c`: a position's `x_a` becomes `2 c - x_a`, a
//! vector's (`[N, D]`) `a` component changes sign, and a tensor's (`[N, D, D]` or `[N, 3, 3]`)
//! `T_ab` changes sign where exactly one of its two indices is `a` (a reflection `R`, `R T R`).
//! Everything else (scalars, ids, bodies) is copied.

use crate::snapshot::{Field, FieldData, OwnedData, OwnedField, POSITION_FIELD};

/// The planes a mirrored copy reflects across: `(axis, at)`, at most one a distinct axis.
pub type Planes = [(usize, f64)];

/// The images of `fields` (a snapshot's, `dimension`-dimensional) across every non-empty
/// combination of `planes`, one after the other, as one set of fields (the first dimension of
/// each shape the count of images times the particles). `None` without planes.
pub fn mirrored(fields: &[Field<'_>], dimension: usize, planes: &Planes) -> Option<Vec<OwnedField>> {
    if planes.is_empty() {
        return None;
    }
    let combinations: Vec<Vec<(usize, f64)>> = (1u32..(1 << planes.len()))
        .map(|mask| (0..planes.len()).filter(|&k| mask & (1 << k) != 0).map(|k| planes[k]).collect())
        .collect();
    let out = fields
        .iter()
        .map(|field| {
            let n = field.shape[0];
            let mut shape = field.shape.clone();
            shape[0] = n * combinations.len();
            let data = match field.data {
                FieldData::Integer(values) => OwnedData::Integer(values.repeat(combinations.len())),
                FieldData::Real(values) => {
                    let mut all = Vec::with_capacity(values.len() * combinations.len());
                    for planes in &combinations {
                        all.extend(reflect(field.name, &field.shape, values, dimension, planes));
                    }
                    OwnedData::Real(all)
                }
            };
            OwnedField { name: field.name.to_string(), shape, data }
        })
        .collect();
    Some(out)
}

/// The values of one real field reflected across `planes`.
fn reflect(
    name: &str,
    shape: &[usize],
    values: &[f64],
    dimension: usize,
    planes: &[(usize, f64)],
) -> Vec<f64> {
    let mut out = values.to_vec();
    let n = shape[0].max(1);
    let width = values.len() / n;
    let sign = |a: usize| if planes.iter().any(|&(p, _)| p == a) { -1.0 } else { 1.0 };
    match shape {
        [_, d] if *d == dimension => {
            for row in out.chunks_exact_mut(width) {
                for (a, v) in row.iter_mut().enumerate() {
                    *v *= sign(a);
                }
                if name == POSITION_FIELD {
                    for &(a, at) in planes {
                        row[a] += 2.0 * at;
                    }
                }
            }
        }
        [_, r, c] if r == c => {
            for row in out.chunks_exact_mut(width) {
                for a in 0..*r {
                    for b in 0..*c {
                        row[a * c + b] *= sign(a) * sign(b);
                    }
                }
            }
        }
        _ => {}
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2D particle at (1, 2) moving at (3, 4) with a shear stress, mirrored across x = 0 and
    /// y = 0.5: three images, each the reflection of the position, the vector and the tensor.
    #[test]
    fn a_particle_is_reflected_across_each_combination_of_planes() {
        let (x, v, s, id) = ([1.0, 2.0], [3.0, 4.0], [5.0, 6.0, 6.0, 7.0], [9]);
        let fields = [
            Field { name: "position", shape: vec![1, 2], data: FieldData::Real(&x) },
            Field { name: "velocity", shape: vec![1, 2], data: FieldData::Real(&v) },
            Field { name: "stress", shape: vec![1, 2, 2], data: FieldData::Real(&s) },
            Field { name: "id", shape: vec![1], data: FieldData::Integer(&id) },
        ];
        let m = mirrored(&fields, 2, &[(0, 0.0), (1, 0.5)]).expect("planes");
        let real = |k: usize| match &m[k].data {
            OwnedData::Real(v) => v.clone(),
            OwnedData::Integer(_) => panic!("reals"),
        };
        assert_eq!(m[0].shape, [3, 2]);
        // Across x = 0; across y = 0.5; across both.
        assert_eq!(real(0), [-1.0, 2.0, 1.0, -1.0, -1.0, -1.0]);
        assert_eq!(real(1), [-3.0, 4.0, 3.0, -4.0, -3.0, -4.0]);
        assert_eq!(real(2), [5.0, -6.0, -6.0, 7.0, 5.0, -6.0, -6.0, 7.0, 5.0, 6.0, 6.0, 7.0]);
        assert_eq!(m[3].data, OwnedData::Integer(vec![9, 9, 9]));
        assert!(mirrored(&fields, 2, &[]).is_none());
    }
}
