//! The ghosts refreshed from their owners before each step.

use std::time::Instant;

use super::{Split, Transport};
use crate::restart::Restart;
use crate::types::Real;

impl<T: Transport> Split<T> {
    /// Refreshes the ghosts from their owners (every rank together).
    pub(super) fn refresh(&mut self) {
        if std::mem::take(&mut self.fresh) {
            return;
        }
        let start = Instant::now();
        let outgoing: Vec<Vec<Real>> =
            self.sends.iter().map(|(_, ids)| self.local.rows(ids).to_flat()).collect();
        let like = self.local.rows(&[]);
        let width = like.row_width();
        let sends: Vec<(usize, Vec<Real>)> =
            self.sends.iter().zip(outgoing).map(|((q, _), buf)| (*q, buf)).collect();
        let mut incoming: Vec<(usize, Vec<Real>)> =
            self.recvs.iter().map(|(q, ids)| (*q, vec![0.0; ids.len() * width])).collect();
        self.transport.exchange(&sends, &mut incoming);
        for ((_, ids), (_, buf)) in self.recvs.iter().zip(&incoming) {
            let active = ids.iter().filter(|&&id| (self.gid[id] as usize) < self.active_total).count();
            let rows = Restart::from_flat(&like, ids.len(), active, buf);
            self.local.overwrite(ids, &rows).expect("the ranks' rows agree");
        }
        self.stats.refresh_seconds += start.elapsed().as_secs_f64();
    }
}
