//! The whole run at rank 0, for the outputs: the owned rows of every rank gathered in
//! global-id order.

use super::{Split, Transport};
use crate::restart::Restart;
use crate::scene::{self, Solver};
use crate::types::Real;

/// The rows of `parts` (each its particles' global ids and rows) put together in global-id
/// order, with the ids.
pub(super) fn in_id_order(parts: &[(&[u64], &Restart)]) -> (Vec<u64>, Restart) {
    let mut order: Vec<(u64, usize, usize)> = (parts.iter().enumerate())
        .flat_map(|(p, (g, _))| g.iter().enumerate().map(move |(r, &g)| (g, p, r)))
        .collect();
    order.sort_unstable();
    let states: Vec<Restart> = parts.iter().map(|(_, s)| (*s).clone()).collect();
    let rows = Restart::assemble(&states, &order.iter().map(|&(_, p, r)| (p, r)).collect::<Vec<_>>());
    (order.iter().map(|&(g, _, _)| g).collect(), rows)
}

impl<T: Transport> Split<T> {
    /// Rank 0's solver of the whole run at this step (gathered from every rank; `None` on the
    /// others). Every rank calls it together.
    pub(super) fn whole(&self) -> Option<std::cell::Ref<'_, Box<dyn Solver>>> {
        let steps = self.local.steps();
        if self.gathered_at.get() != Some(steps) {
            self.gathered_at.set(Some(steps));
            let ids: Vec<usize> = (0..self.gid.len()).filter(|&i| self.owned[i]).collect();
            let rows = self.local.rows(&ids);
            let mut buf: Vec<Real> = vec![ids.len() as Real, rows.active as Real];
            buf.extend(ids.iter().map(|&i| self.gid[i] as Real));
            buf.extend(rows.to_flat());
            if let Some(all) = self.transport.gather(&buf) {
                let parts: Vec<(Vec<u64>, Restart)> = all
                    .iter()
                    .map(|b| {
                        let (n, active) = (b[0] as usize, b[1] as usize);
                        let g = b[2..2 + n].iter().map(|&g| g as u64).collect();
                        (g, Restart::from_flat(&rows, n, active, &b[2 + n..]))
                    })
                    .collect();
                let (_, state) = in_id_order(&parts.iter().map(|(g, r)| (&g[..], r)).collect::<Vec<_>>());
                let solver = scene::resume(&self.case, &state).expect("the gathered state is the run's");
                self.whole.replace(Some((steps, solver)));
            }
        }
        let whole = self.whole.borrow();
        if whole.is_some() {
            Some(std::cell::Ref::map(whole, |w| &w.as_ref().expect("checked").1))
        } else {
            None
        }
    }
}
