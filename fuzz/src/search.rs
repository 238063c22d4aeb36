//! Input of `search`: a digital pump's units and settings, and demands to serve.

use crate::{Codec, Reader, Writer};

/// Grid sizes a unit of its own may have (2 to this many nodes per axis).
pub const MAX_GRID_NODES: u8 = 8;
pub const MAX_DEMANDS: usize = 12;

/// An even (or, with `skew`, uneven) speed × pressure grid.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    /// Speeds from `|speed_from|` to `|speed_from| + |speed_span|`, rad/s.
    pub speed_from: f64,
    pub speed_span: f64,
    /// Pressures from 0 to `|pressure_max|`, Pa.
    pub pressure_max: f64,
    pub speeds: u8,
    pub pressures: u8,
    /// Nonzero: move interior nodes off the even spacing (non-uniform axes).
    pub skew: u8,
}

/// One unit of the pump. Coefficients are taken by absolute value (negative losses
/// are the map target's business), so most inputs build a pump.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitSpec {
    /// Lossless, `|d|` m³/rad.
    Ideal { d: f64 },
    /// `dhp_core::fixtures::gear_unit` of `1 + cc % 100` cm³/rev (its own 17×26 grid).
    Gear { cc: u8 },
    /// On the shared grid: leakage `k·Δp·(1 + kw·ω)`, loss torque `t0 + c·ω + f·Δp·d`.
    Wilson {
        d: f64,
        k: f64,
        kw: f64,
        t0: f64,
        c: f64,
        f: f64,
    },
    /// Raw node values on the shared grid (`|v|`, cycled to fill).
    Table {
        d: f64,
        leak: Vec<f64>,
        torque: Vec<f64>,
    },
    /// Raw node values on a grid of its own.
    OwnGrid {
        d: f64,
        grid: GridSpec,
        leak: Vec<f64>,
        torque: Vec<f64>,
    },
}

#[derive(Debug, Clone, PartialEq)]
pub struct SearchInput {
    pub grid: GridSpec,
    pub units: Vec<UnitSpec>,
    pub speed_min: f64,
    pub speed_max: f64,
    pub standby_speed: f64,
    pub vent_pressure: f64,
    pub speeds: Option<Vec<f64>>,
    /// (q, p) demands.
    pub demands: Vec<(f64, f64)>,
    /// (mask, ω, p) points for `DigitalPump::evaluate`.
    pub evaluations: Vec<(u16, f64, f64)>,
    /// Build the pump's shortlist (`DigitalPump::prepare_shortlist`) before searching.
    /// Read last, so inputs written before it existed decode as they did.
    pub shortlist: bool,
}

impl Codec for GridSpec {
    fn read(r: &mut Reader) -> Self {
        GridSpec {
            speed_from: r.num(),
            speed_span: r.num(),
            pressure_max: r.num(),
            speeds: r.u8(),
            pressures: r.u8(),
            skew: r.u8(),
        }
    }
    fn write(&self, w: &mut Writer) {
        w.num(self.speed_from);
        w.num(self.speed_span);
        w.num(self.pressure_max);
        w.u8(self.speeds);
        w.u8(self.pressures);
        w.u8(self.skew);
    }
}

impl Codec for UnitSpec {
    fn read(r: &mut Reader) -> Self {
        match r.u8() % 5 {
            0 => UnitSpec::Ideal { d: r.num() },
            1 => UnitSpec::Gear { cc: r.u8() },
            2 => UnitSpec::Wilson {
                d: r.num(),
                k: r.num(),
                kw: r.num(),
                t0: r.num(),
                c: r.num(),
                f: r.num(),
            },
            3 => UnitSpec::Table {
                d: r.num(),
                leak: r.nums(16),
                torque: r.nums(16),
            },
            _ => UnitSpec::OwnGrid {
                d: r.num(),
                grid: GridSpec::read(r),
                leak: r.nums(16),
                torque: r.nums(16),
            },
        }
    }
    fn write(&self, w: &mut Writer) {
        match self {
            UnitSpec::Ideal { d } => {
                w.u8(0);
                w.num(*d);
            }
            UnitSpec::Gear { cc } => {
                w.u8(1);
                w.u8(*cc);
            }
            UnitSpec::Wilson { d, k, kw, t0, c, f } => {
                w.u8(2);
                for v in [d, k, kw, t0, c, f] {
                    w.num(*v);
                }
            }
            UnitSpec::Table { d, leak, torque } => {
                w.u8(3);
                w.num(*d);
                w.nums(leak);
                w.nums(torque);
            }
            UnitSpec::OwnGrid {
                d,
                grid,
                leak,
                torque,
            } => {
                w.u8(4);
                w.num(*d);
                grid.write(w);
                w.nums(leak);
                w.nums(torque);
            }
        }
    }
}

impl Codec for SearchInput {
    fn read(r: &mut Reader) -> Self {
        let grid = GridSpec::read(r);
        // 0 and 13 units are out of range on purpose (the pump must refuse them).
        let n = r.len(13);
        let units = (0..n).map(|_| UnitSpec::read(r)).collect();
        let speed_min = r.num();
        let speed_max = r.num();
        let standby_speed = r.num();
        let vent_pressure = r.num();
        let speeds = r.flag().then(|| r.nums(6));
        let n = r.len(MAX_DEMANDS);
        let demands = (0..n).map(|_| (r.num(), r.num())).collect();
        let n = r.len(4);
        let evaluations = (0..n).map(|_| (r.u16(), r.num(), r.num())).collect();
        let shortlist = r.flag();
        SearchInput {
            grid,
            units,
            speed_min,
            speed_max,
            standby_speed,
            vent_pressure,
            speeds,
            demands,
            evaluations,
            shortlist,
        }
    }
    fn write(&self, w: &mut Writer) {
        self.grid.write(w);
        w.len(self.units.len());
        for u in &self.units {
            u.write(w);
        }
        for v in [
            self.speed_min,
            self.speed_max,
            self.standby_speed,
            self.vent_pressure,
        ] {
            w.num(v);
        }
        w.flag(self.speeds.is_some());
        if let Some(s) = &self.speeds {
            w.nums(s);
        }
        w.len(self.demands.len());
        for &(q, p) in &self.demands {
            w.num(q);
            w.num(p);
        }
        w.len(self.evaluations.len());
        for &(m, o, p) in &self.evaluations {
            w.u16(m);
            w.num(o);
            w.num(p);
        }
        w.flag(self.shortlist);
    }
}
