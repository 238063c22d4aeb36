//! Input of `map_from_table`: a raw scattered loss table and how to grid it.

use crate::{Codec, Reader, Writer};

/// Most grid nodes per axis: 2-D maps like `dhp.maps.read` makes (≤ 33 speeds, 26
/// pressures), 3-D ones small enough to fit in a few milliseconds.
pub const MAX_NODES_2D: usize = 34;
pub const MAX_NODES_3D: usize = 8;
/// Most table rows and probe points.
pub const MAX_ROWS: usize = 200;
pub const MAX_PROBES: usize = 8;

/// How an axis is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisSpec {
    /// Like `dhp.maps`: `n` even nodes over the data (speed, fraction: min to max;
    /// pressure: 0 to max).
    FromData { n: u8 },
    /// `n` even nodes from `start` to `stop` (`Axis::uniform`).
    Uniform { start: f64, stop: f64, n: u8 },
    /// Nodes as given (`Axis::new`).
    Nodes(Vec<f64>),
}

/// One coordinate of a row: one of the axis' data levels (digitised curves share a
/// speed or a pressure), or a free number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coord {
    Level(u8),
    Free(f64),
}

/// One table row: speed, pressure, displacement fraction (3-D only), leakage and loss
/// torque.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub coords: [Coord; 3],
    pub leakage: f64,
    pub torque_loss: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct MapInput {
    /// A variable unit (speed × pressure × fraction) instead of a fixed one.
    pub variable: bool,
    /// Treat the fitted nodes as `dhp.maps` does (round-off to |v|, negatives to 0)
    /// before building the unit; otherwise hand them over raw.
    pub clip: bool,
    /// Pin leakage to zero at zero pressure with extra rows at every speed (and
    /// fraction) node, as `dhp.maps` does.
    pub zero_leak_at_no_pressure: bool,
    pub smoothing: f64,
    pub displacement: f64,
    pub axes: [AxisSpec; 3],
    pub levels: [Vec<f64>; 3],
    pub rows: Vec<Row>,
    /// (speed, pressure, fraction) points to evaluate the unit at.
    pub probes: Vec<[f64; 3]>,
}

impl Codec for AxisSpec {
    fn read(r: &mut Reader) -> Self {
        match r.u8() % 3 {
            0 => AxisSpec::FromData { n: r.u8() },
            1 => AxisSpec::Uniform {
                start: r.num(),
                stop: r.num(),
                n: r.u8(),
            },
            _ => AxisSpec::Nodes(r.nums(MAX_NODES_2D)),
        }
    }
    fn write(&self, w: &mut Writer) {
        match self {
            AxisSpec::FromData { n } => {
                w.u8(0);
                w.u8(*n);
            }
            AxisSpec::Uniform { start, stop, n } => {
                w.u8(1);
                w.num(*start);
                w.num(*stop);
                w.u8(*n);
            }
            AxisSpec::Nodes(v) => {
                w.u8(2);
                w.nums(v);
            }
        }
    }
}

impl Codec for Coord {
    fn read(r: &mut Reader) -> Self {
        match r.u8() {
            t if t < 224 => Coord::Level(t),
            _ => Coord::Free(r.num()),
        }
    }
    fn write(&self, w: &mut Writer) {
        match self {
            Coord::Level(i) => w.u8((*i).min(223)),
            Coord::Free(v) => {
                w.u8(255);
                w.num(*v);
            }
        }
    }
}

impl Codec for MapInput {
    fn read(r: &mut Reader) -> Self {
        let flags = r.u8();
        let smoothing = r.num();
        let displacement = r.num();
        let axes = [AxisSpec::read(r), AxisSpec::read(r), AxisSpec::read(r)];
        let levels = [r.nums(8), r.nums(8), r.nums(8)];
        let n = r.len(MAX_ROWS);
        let mut rows = Vec::with_capacity(n);
        for _ in 0..n {
            if r.is_empty() {
                break;
            }
            rows.push(Row {
                coords: [Coord::read(r), Coord::read(r), Coord::read(r)],
                leakage: r.num(),
                torque_loss: r.num(),
            });
        }
        let n = r.len(MAX_PROBES);
        let probes = (0..n).map(|_| [r.num(), r.num(), r.num()]).collect();
        MapInput {
            variable: flags & 1 != 0,
            clip: flags & 2 != 0,
            zero_leak_at_no_pressure: flags & 4 != 0,
            smoothing,
            displacement,
            axes,
            levels,
            rows,
            probes,
        }
    }

    fn write(&self, w: &mut Writer) {
        w.u8(self.variable as u8
            | (self.clip as u8) << 1
            | (self.zero_leak_at_no_pressure as u8) << 2);
        w.num(self.smoothing);
        w.num(self.displacement);
        for a in &self.axes {
            a.write(w);
        }
        for l in &self.levels {
            w.nums(l);
        }
        w.len(self.rows.len());
        for row in &self.rows {
            for c in &row.coords {
                c.write(w);
            }
            w.num(row.leakage);
            w.num(row.torque_loss);
        }
        w.len(self.probes.len());
        for p in &self.probes {
            for &x in p {
                w.num(x);
            }
        }
    }
}
