//! Input of `cycle`: a duty cycle's points and times to read it at.

use crate::{Codec, Reader, Writer};

pub const MAX_POINTS: usize = 64;

#[derive(Debug, Clone, PartialEq)]
pub struct CycleInput {
    pub linear: bool,
    /// Times as given, or (with `cumulative`) as steps added up from the first.
    pub cumulative: bool,
    pub times: Vec<f64>,
    pub flows: Vec<f64>,
    pub probes: Vec<f64>,
}

impl Codec for CycleInput {
    fn read(r: &mut Reader) -> Self {
        let flags = r.u8();
        let times = r.nums(MAX_POINTS);
        let flows = r.nums(MAX_POINTS);
        let probes = r.nums(16);
        CycleInput {
            linear: flags & 1 != 0,
            cumulative: flags & 2 != 0,
            times,
            flows,
            probes,
        }
    }
    fn write(&self, w: &mut Writer) {
        w.u8(self.linear as u8 | (self.cumulative as u8) << 1);
        w.nums(&self.times);
        w.nums(&self.flows);
        w.nums(&self.probes);
    }
}
