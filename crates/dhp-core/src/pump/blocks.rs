//! The search's blocks: combinations of one unit count in displacement order, cut into
//! blocks, each with lines in displacement below its members' bounds.
//!
//! The branch and bound passes over a whole block when a lower bound of every member's
//! power exceeds a power some candidate reaches. On a pump of many units, neighbours in
//! displacement differ in how many units run, and so by whole units' leakage and drag: a
//! block of them bounded by its least values is loose. Within one unit count a member's
//! least leakage and loss-torque floor follow its displacement closely (each unit's losses
//! grow with its size), so each block keeps, per pressure node (and per speed node for the
//! torque), a line a + b·D at or below every member's value, and is bounded by the least,
//! over its members' displacements, of the power those lines allow:
//! (p·D + τ(D))·(q + ℓ(D))/D, of the form A + B·D + C/D, whose minimum has a closed form.
//!
//! Each member's own bound reads its least leakage and its loss-torque floors (its least
//! loss torque at each speed node and above), stored here in member order so a block's
//! members share cache lines.
//!
//! On issue 19's twelve geometric units (the scaling benchmark's pump, random demands,
//! counted with an instrumented build) a decision bounds ~55 blocks, visits ~11 of them,
//! bounds ~290 members and solves ~16, against ~26 blocks of 32 mixed members, ~820
//! member bounds and ~240 solves before (when the member bounds' floors were not
//! interpolated in speed); benches/RESULTS.md, stop 25.

use super::combination::CombinationTable;
use crate::grid::Located;

/// Most members per block (16 and 64 measured no better).
pub const BLOCK: usize = 32;

/// Tables of at most this many combinations are one group in displacement order: a unit
/// count per group would only add blocks to bound.
const ONE_GROUP_MAX: usize = BLOCK;

/// A line a + b·D.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Line {
    a: f64,
    b: f64,
}

impl Line {
    #[inline(always)]
    fn at(self, d: f64) -> f64 {
        self.a + self.b * d
    }

    /// The line between two pressure nodes' lines, as interpolation weighs their values.
    #[inline(always)]
    fn lerp(lo: Line, hi: Line, w: f64) -> Line {
        Line {
            a: lo.a * (1.0 - w) + hi.a * w,
            b: lo.b * (1.0 - w) + hi.b * w,
        }
    }

    /// A line at or below every point (D, v): the least-squares slope, lowered to touch
    /// the lowest point, and by a few rounding errors more so that evaluating it (and
    /// interpolating it in pressure) never lands above a member's own value.
    fn below(points: &[(f64, f64)]) -> Line {
        let n = points.len() as f64;
        let mean_d = points.iter().map(|x| x.0).sum::<f64>() / n;
        let mean_v = points.iter().map(|x| x.1).sum::<f64>() / n;
        let (mut sdd, mut sdv) = (0.0, 0.0);
        for &(d, v) in points {
            sdd += (d - mean_d) * (d - mean_d);
            sdv += (d - mean_d) * (v - mean_v);
        }
        let b = if sdd > 0.0 { sdv / sdd } else { 0.0 };
        let (mut a, mut scale) = (f64::INFINITY, 0.0f64);
        for &(d, v) in points {
            a = a.min(v - b * d);
            scale = scale.max(v.abs() + (b * d).abs());
        }
        Line {
            a: a - 16.0 * f64::EPSILON * scale,
            b,
        }
    }

    /// This line where it is >= 0 over [d0, d1]; else the constant max(0, its least
    /// there), which is still at or below values that are never negative.
    #[inline(always)]
    fn non_negative_over(self, d0: f64, d1: f64) -> Line {
        let least = self.at(d0).min(self.at(d1));
        if least >= 0.0 {
            self
        } else {
            Line { a: 0.0, b: 0.0 }
        }
    }
}

/// A loss-torque floor at a speed in the cell (`Axis::cell`) whose nodes' floors are
/// `lower` and `upper`, `weight` along it: at or below the torque at every speed from
/// there up to the axis' end (between the nodes the torque is at least the interpolation
/// of their floors, beyond them at least the upper floor, and floors only grow with the
/// node). Below the axis, the first node's floor: every speed's. Above it no combination
/// serves (the speed range lies within the maps' data), so any value bounds nothing.
#[inline(always)]
pub fn lerp_floor(lower: f64, upper: f64, weight: f64) -> f64 {
    lower * (1.0 - weight) + upper * weight
}

/// One block: members `start..end` of [`SearchBlocks::slots`], one unit count (or one
/// small table), in displacement order.
#[derive(Debug, Clone, Copy)]
pub struct Block {
    pub start: u32,
    pub end: u32,
}

/// One group: members `start..end` of [`SearchBlocks::slots`] (one unit count), cut into
/// blocks `blocks.0..blocks.1`.
#[derive(Debug, Clone, Copy)]
pub struct Group {
    pub start: u32,
    pub end: u32,
    pub blocks: (u32, u32),
}

/// The blocks of a combination table and their bounding lines.
#[derive(Debug, Clone)]
pub struct SearchBlocks {
    pub groups: Vec<Group>,
    pub blocks: Vec<Block>,
    /// Combination slots, group by group, each group in displacement order.
    pub slots: Vec<u32>,
    /// Their displacements (m³/rad), the ends of each block's span, and their inverses
    /// (the bounds multiply).
    pub displacement: Vec<f64>,
    pub inverse_displacement: Vec<f64>,
    /// Per slot s and group g (index s·G + g, G groups): how many of the group's
    /// members have slots below s (s up to the number of combinations).
    rank: Vec<u16>,
    np: usize,
    /// Per pressure node j and member m (index j·M + m, M members): the member's least
    /// leakage over speeds.
    member_leakage: Vec<f64>,
    /// Per speed node i, pressure node j and member m (index (i·np + j)·M + m): the
    /// member's loss-torque floor, its least loss torque at speed nodes i and above.
    /// Interpolated in pressure and speed ([`lerp_floor`]) it bounds the torque at every
    /// speed from there up.
    member_floor: Vec<f64>,
    /// Per pressure node and block (index j·B + b, B blocks): below every member's least
    /// leakage over speeds. Blocks innermost, as for the members: a search bounds the
    /// band's blocks at one pressure, so neighbours share cache lines.
    leakage: Vec<Line>,
    /// Per pressure node and block: the greatest leakage of any member at any speed.
    leakage_max: Vec<f64>,
    /// Per speed node i, pressure node j and block (index (i·np + j)·B + b): below every
    /// member's loss-torque floor (its least at speed nodes i and above).
    torque_floor: Vec<Line>,
}

/// What bounds a block (or part of one) serving one demand.
#[derive(Debug, Clone, Copy)]
pub struct BlockBound {
    /// A lower bound of every member's shaft power.
    pub shaft_power: f64,
    /// A speed at or below every member's, and a torque at or below every member's.
    pub omega: f64,
    pub torque: f64,
}

impl SearchBlocks {
    pub fn build(table: &CombinationTable) -> Self {
        let combos = &table.combinations;
        let (ns, np) = (table.speed.len(), table.pressure.len());
        // Slots are in displacement order, so each group keeps it.
        let counts: Vec<u32> = if combos.len() <= ONE_GROUP_MAX {
            vec![0]
        } else {
            let mut counts: Vec<u32> = combos.iter().map(|c| c.units()).collect();
            counts.sort_unstable();
            counts.dedup();
            counts
        };
        let mut out = SearchBlocks {
            groups: Vec::with_capacity(counts.len()),
            blocks: Vec::new(),
            slots: Vec::with_capacity(combos.len()),
            displacement: Vec::with_capacity(combos.len()),
            inverse_displacement: Vec::with_capacity(combos.len()),
            rank: Vec::new(),
            np,
            member_leakage: vec![0.0; np * combos.len()],
            member_floor: vec![0.0; ns * np * combos.len()],
            leakage: Vec::new(),
            leakage_max: Vec::new(),
            torque_floor: Vec::new(),
        };
        for k in counts {
            let start = out.slots.len() as u32;
            for c in combos.iter().filter(|c| k == 0 || c.units() == k) {
                out.slots.push(c.slot as u32);
                out.displacement.push(c.displacement);
                out.inverse_displacement.push(c.inverse_displacement);
            }
            let end = out.slots.len() as u32;
            let first_block = out.blocks.len() as u32;
            for s in (start..end).step_by(BLOCK) {
                out.blocks.push(Block {
                    start: s,
                    end: (s + BLOCK as u32).min(end),
                });
            }
            out.groups.push(Group {
                start,
                end,
                blocks: (first_block, out.blocks.len() as u32),
            });
        }
        let members = combos.len();
        let groups = out.groups.len();
        let mut group_of = vec![0usize; members];
        for (g, group) in out.groups.iter().enumerate() {
            for m in group.start..group.end {
                group_of[out.slots[m as usize] as usize] = g;
            }
        }
        out.rank = vec![0; (members + 1) * groups];
        for slot in 0..members {
            let (row, next) = out.rank.split_at_mut((slot + 1) * groups);
            let row = &row[slot * groups..];
            next[..groups].copy_from_slice(row);
            next[group_of[slot]] += 1;
        }
        for (m, &slot) in out.slots.iter().enumerate() {
            let c = &combos[slot as usize];
            let torque = table.torque_loss(c);
            for j in 0..np {
                out.member_leakage[j * members + m] = table.bounds(c).0[j];
                let mut floor = f64::INFINITY;
                for i in (0..ns).rev() {
                    floor = floor.min(torque[i * np + j]);
                    out.member_floor[(i * np + j) * members + m] = floor;
                }
            }
        }
        let nb = out.blocks.len();
        out.leakage = vec![Line::default(); np * nb];
        out.leakage_max = vec![0.0; np * nb];
        out.torque_floor = vec![Line::default(); ns * np * nb];
        let mut points = Vec::with_capacity(BLOCK);
        for (b, block) in out.blocks.iter().enumerate() {
            let range = block.start as usize..block.end as usize;
            let d = &out.displacement[range.clone()];
            let mut fit = |values: &[f64]| {
                points.clear();
                points.extend(d.iter().copied().zip(values[range.clone()].iter().copied()));
                Line::below(&points)
            };
            for j in 0..np {
                out.leakage[j * nb + b] = fit(&out.member_leakage[j * members..]);
                let most = out.slots[range.clone()]
                    .iter()
                    .map(|&slot| table.bounds(&combos[slot as usize]).1[j]);
                out.leakage_max[j * nb + b] = most.fold(0.0, f64::max);
            }
            for k in 0..ns * np {
                out.torque_floor[k * nb + b] = fit(&out.member_floor[k * members..]);
            }
        }
        out
    }

    /// The members `m0..m1` of group `g` whose slots lie in `start..end` (a band of
    /// slots, which are in displacement order): two reads of the ranks.
    #[inline(always)]
    pub fn band_in(&self, g: usize, (start, end): (usize, usize)) -> (usize, usize) {
        let groups = self.groups.len();
        let first = self.groups[g].start as usize;
        (
            first + self.rank[start * groups + g] as usize,
            first + self.rank[end * groups + g] as usize,
        )
    }

    /// Member `m`'s least leakage over speeds at pressure node `j`.
    #[inline(always)]
    pub fn member_leakage(&self, m: usize, j: usize) -> f64 {
        self.member_leakage[j * self.slots.len() + m]
    }

    /// Member `m`'s loss-torque floor at speed node `i` and pressure node `j`.
    #[inline(always)]
    pub fn member_floor(&self, m: usize, i: usize, j: usize) -> f64 {
        self.member_floor[(i * self.np + j) * self.slots.len() + m]
    }

    /// The greatest leakage of block `b`'s members at any speed, at a pressure between
    /// nodes `lo` and `hi`.
    #[inline(always)]
    pub fn leakage_max(&self, b: usize, ly: Located) -> f64 {
        let nb = self.blocks.len();
        let l = &self.leakage_max;
        l[ly.lower * nb + b].max(l[ly.upper * nb + b])
    }

    /// Bounds of members `m0..m1` of block `b` serving `q` at `p` (located at `ly`),
    /// `cell_of_speed` placing a speed on the table's axis (`Axis::cell`).
    ///
    /// A member of displacement D serves at a speed of at least (q + ℓ(D))/D and a
    /// torque of at least p·D + τ(D) (τ the floors' lines interpolated at a speed at or
    /// below every member's least speed, as the member bound interpolates its floors),
    /// so its shaft power is at least (p·D + τ(D))·(q + ℓ(D))/D = B·D + A + C/D. Its
    /// least over [D_min, D_max] is at an end, or, when B and C are > 0 (convex, with a
    /// minimum where B·D² = C) and that lies inside, A + 2√(BC). No division: the bound
    /// runs for every block of the band.
    #[inline(always)]
    pub fn bound(
        &self,
        b: usize,
        (m0, m1): (usize, usize),
        q: f64,
        p: f64,
        ly: Located,
        cell_of_speed: impl Fn(f64) -> (usize, usize, f64),
    ) -> BlockBound {
        let (d0, d1) = (self.displacement[m0], self.displacement[m1 - 1]);
        let (inv0, inv1) = (
            self.inverse_displacement[m0],
            self.inverse_displacement[m1 - 1],
        );
        let (lo, hi, w) = (ly.lower, ly.upper, ly.weight);
        let nb = self.blocks.len();
        let leak = &self.leakage;
        let leak = Line::lerp(leak[lo * nb + b], leak[hi * nb + b], w).non_negative_over(d0, d1);
        let omega = (q + leak.at(d0).min(leak.at(d1))) * inv1;
        let (i, upper, wx) = cell_of_speed(omega);
        let at = |i: usize| {
            let floor = &self.torque_floor[i * self.np * nb..];
            Line::lerp(floor[lo * nb + b], floor[hi * nb + b], w)
        };
        let (lower, upper) = (at(i), at(upper));
        let torque = Line {
            a: lerp_floor(lower.a, upper.a, wx),
            b: lerp_floor(lower.b, upper.b, wx),
        }
        .non_negative_over(d0, d1);
        // (a1·D + a0)·(c1·D + c0)/D = B·D + A + C/D.
        let (a1, a0) = (p + torque.b, torque.a);
        let (c1, c0) = (leak.b, q + leak.a);
        let (bb, aa, cc) = (a1 * c1, a1 * c0 + a0 * c1, a0 * c0);
        let mut least = (bb * d0 + aa + cc * inv0).min(bb * d1 + aa + cc * inv1);
        if bb > 0.0 && cc > 0.0 && bb * d0 * d0 < cc && cc < bb * d1 * d1 {
            least = least.min(aa + 2.0 * (bb * cc).sqrt());
        }
        BlockBound {
            shaft_power: least,
            omega,
            torque: p * d0 + torque.at(d0).min(torque.at(d1)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::gear_unit;

    fn table(n: i32) -> CombinationTable {
        let units: Vec<_> = (0..n).map(|k| gear_unit(2.0 * 1.4f64.powi(k))).collect();
        CombinationTable::build(&units, 0.0).unwrap()
    }

    #[test]
    fn every_slot_is_in_one_block_of_one_unit_count_in_displacement_order() {
        for n in [3, 5, 8] {
            let t = table(n);
            let blocks = SearchBlocks::build(&t);
            let mut seen = blocks.slots.clone();
            seen.sort_unstable();
            assert_eq!(seen, (0..t.combinations.len() as u32).collect::<Vec<_>>());
            for g in &blocks.groups {
                let members = &blocks.slots[g.start as usize..g.end as usize];
                let units = |s: u32| t.combinations[s as usize].units();
                if t.combinations.len() > ONE_GROUP_MAX {
                    assert!(members.iter().all(|&s| units(s) == units(members[0])));
                }
                let d = &blocks.displacement[g.start as usize..g.end as usize];
                assert!(d.windows(2).all(|w| w[0] <= w[1]));
                for b in g.blocks.0..g.blocks.1 {
                    let block = blocks.blocks[b as usize];
                    assert!(block.start >= g.start && block.end <= g.end);
                    assert!(block.end - block.start <= BLOCK as u32);
                }
            }
        }
    }

    #[test]
    fn the_lines_lie_below_every_member() {
        // Units whose losses do not follow their size: the lines must still hold.
        use crate::grid::{Axis, Grid2};
        use crate::unit::FixedUnit;
        let s = Axis::uniform("speed", 0.0, 250.0, 6).unwrap();
        let p = Axis::uniform("pressure", 0.0, 30e6, 4).unwrap();
        let units: Vec<_> = (0..7)
            .map(|k| {
                let d = 1e-6 * (1.0 + 0.3 * k as f64);
                let odd = [1.0, 7.0, 0.2, 3.0, 0.5, 9.0, 1.5][k];
                let (mut leak, mut torque) = (vec![], vec![]);
                for &w in s.nodes() {
                    for &dp in p.nodes() {
                        leak.push(1e-12 * dp * odd * (1.0 + w / 300.0));
                        torque.push(odd * (0.2 + 0.001 * w) + 0.05 * dp * d);
                    }
                }
                FixedUnit::new(
                    d,
                    Grid2::new("l", s.clone(), p.clone(), leak).unwrap(),
                    Grid2::new("t", s.clone(), p.clone(), torque).unwrap(),
                )
                .unwrap()
            })
            .collect();
        let t = CombinationTable::build(&units, 0.0).unwrap();
        let blocks = SearchBlocks::build(&t);
        for (b, block) in blocks.blocks.iter().enumerate() {
            for m in block.start..block.end {
                let c = &t.combinations[blocks.slots[m as usize] as usize];
                let d = c.displacement;
                for j in 0..blocks.np {
                    let least = blocks.member_leakage(m as usize, j);
                    assert_eq!(least, t.bounds(c).0[j]);
                    let nb = blocks.blocks.len();
                    assert!(blocks.leakage[j * nb + b].at(d) <= least);
                    assert!(blocks.leakage_max[j * nb + b] >= t.bounds(c).1[j]);
                    for i in 0..t.speed.len() {
                        let line = blocks.torque_floor[(i * blocks.np + j) * nb + b];
                        assert!(line.at(d) <= blocks.member_floor(m as usize, i, j));
                    }
                }
            }
        }
    }
}
