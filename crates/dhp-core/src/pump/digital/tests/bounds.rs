//! The branch and bound's bounds against the powers they bound: a bound above a serving
//! combination's power could pass over the winner.

use super::*;
use crate::grid::{Axis, Grid2};

/// A unit whose losses do not follow its size: leakage that grows with speed, and a loss
/// torque that dips and rises with speed (not monotone, so the floors differ from the
/// torque) on a non-uniform speed axis.
fn wavy_unit(k: usize) -> FixedUnit {
    let d = 1e-6 * (1.0 + 0.45 * k as f64);
    let odd = [1.0, 6.0, 0.3, 2.5, 0.6, 8.0, 1.4, 0.2, 3.0][k % 9];
    let speed = Axis::new(
        "speed",
        vec![40.0, 55.0, 62.0, 90.0, 120.0, 131.0, 170.0, 190.0, 215.0],
    )
    .unwrap();
    let pressure = Axis::uniform("pressure", 0.0, 25e6, 8).unwrap();
    let (mut leak, mut torque) = (vec![], vec![]);
    for &w in speed.nodes() {
        for &p in pressure.nodes() {
            leak.push(1e-12 * p * odd * (1.0 + w / 150.0));
            let wave = 0.25 * odd * (1.0 + (w / 9.0).sin());
            torque.push(0.1 * odd + 0.002 * w + wave + 0.12 * p * d);
        }
    }
    FixedUnit::new(
        d,
        Grid2::new("leakage", speed.clone(), pressure.clone(), leak).unwrap(),
        Grid2::new("torque_loss", speed, pressure, torque).unwrap(),
    )
    .unwrap()
}

/// Every member bound and every block bound of the band, checked against the power of
/// each member that serves the demand; returns how many were checked.
fn check_bounds(pump: &DigitalPump, demands: &[(f64, f64)]) -> usize {
    let mut checked = 0;
    for &(q, p) in demands {
        if q == 0.0 {
            continue;
        }
        let ly = pump.table.pressure.locate(p);
        let band = pump.band(q, ly);
        let blocks = &pump.blocks;
        for (k, g) in blocks.groups.iter().enumerate() {
            let (m0, m1) = blocks.band_in(k, band);
            for b in g.blocks.0 as usize..g.blocks.1 as usize {
                let block = blocks.blocks[b];
                let (s, e) = ((block.start as usize).max(m0), (block.end as usize).min(m1));
                if s >= e {
                    continue;
                }
                let block_bound = pump.block_bound(b, (s, e), q, p, ly);
                for m in s..e {
                    let c = &pump.table.combinations[blocks.slots[m] as usize];
                    let Some((_, _, power, _)) = pump.solve(c, q, p, ly) else {
                        continue;
                    };
                    let member = pump.member_bound(m, q, p, ly);
                    let at = format!("q {q:e}, p {p:e}, mask {:b}", c.mask);
                    assert!(member <= power * (1.0 + 1e-12), "{at}: {member} > {power}");
                    assert!(
                        block_bound <= member * (1.0 + 1e-12),
                        "{at}: block {block_bound}"
                    );
                    checked += 1;
                }
            }
        }
    }
    checked
}

#[test]
fn every_bound_lies_at_or_below_the_power_it_bounds() {
    // Nine uneven, wavy units (511 combinations, nine unit-count groups), with and
    // without a drive, and issue 19's geometric twelve; demands over the whole range.
    let drive = crate::fixtures::induction_drive;
    let wavy = || (0..9).map(wavy_unit).collect::<Vec<_>>();
    for (pump, points) in [
        (
            DigitalPump::new(wavy(), DigitalPumpConfig::default()).unwrap(),
            400,
        ),
        (
            DigitalPump::new(wavy(), DigitalPumpConfig::default())
                .unwrap()
                .with_drive(Some(drive())),
            300,
        ),
        (geometric(12), 40),
    ] {
        let q_max = pump.flow_range(0.0).unwrap().1;
        let checked = check_bounds(&pump, &demands(points, q_max));
        assert!(checked > 10 * points, "{checked} bounds checked");
    }
}

#[test]
fn the_bounds_are_close_where_losses_follow_size() {
    // Where the torque grows with speed and leakage does not depend on it (issue 19's
    // gear units), a member's bound is its power up to rounding, and the search solves
    // few members: measured 2–3 per decision at N = 12 with a guess.
    let pump = geometric(12);
    let q_max = pump.flow_range(0.0).unwrap().1;
    for (q, p) in demands(40, q_max) {
        let ly = pump.table.pressure.locate(p);
        let band = pump.band(q, ly);
        let blocks = &pump.blocks;
        for k in 0..blocks.groups.len() {
            let (m0, m1) = blocks.band_in(k, band);
            for m in m0..m1 {
                let c = &pump.table.combinations[blocks.slots[m] as usize];
                if let Some((omega, _, power, _)) = pump.solve(c, q, p, ly) {
                    // Only where the speed is solved exactly on the grid's segment.
                    let member = pump.member_bound(m, q, p, ly);
                    if omega > pump.table.speed.min() {
                        assert!(member >= power * (1.0 - 1e-9), "{member} vs {power}");
                    }
                }
            }
        }
    }
}
