//! Unit families: a unit of any displacement from a series of measured units (a
//! catalog family). At a member's displacement, the member's own maps; between two
//! members, their loss maps blended linearly in displacement; outside the family, the
//! nearest member's losses scaled ∝ D (gear pumps of one series differ mostly in gear
//! width, and their leakage paths and rubbing areas grow with it).

use crate::error::{require_positive, CoreError, Result};
use crate::grid::Grid2;
use crate::unit::FixedUnit;

/// A family of fixed units sorted by displacement, no two of the same size.
#[derive(Debug, Clone)]
pub struct Family {
    members: Vec<FixedUnit>,
}

impl Family {
    /// Sorts the members by displacement; refuses an empty family or two members of one size.
    pub fn new(mut members: Vec<FixedUnit>) -> Result<Self> {
        if members.is_empty() {
            return Err(CoreError::invalid("family", "needs at least one unit"));
        }
        members.sort_by(|a, b| a.displacement().total_cmp(&b.displacement()));
        if let Some(w) = members
            .windows(2)
            .find(|w| w[0].displacement() == w[1].displacement())
        {
            return Err(CoreError::invalid(
                "family",
                format!("two units of displacement {}", w[0].displacement()),
            ));
        }
        Ok(Family { members })
    }

    pub fn members(&self) -> &[FixedUnit] {
        &self.members
    }

    /// The unit of `displacement` (see the module docs).
    pub fn unit(&self, displacement: f64) -> Result<FixedUnit> {
        require_positive("displacement", displacement)?;
        let (first, last) = (&self.members[0], &self.members[self.members.len() - 1]);
        if displacement <= first.displacement() {
            return scaled_unit(first, displacement);
        }
        if displacement >= last.displacement() {
            return scaled_unit(last, displacement);
        }
        let k = self
            .members
            .partition_point(|u| u.displacement() <= displacement)
            - 1;
        let (a, b) = (&self.members[k], &self.members[k + 1]);
        let w = (displacement - a.displacement()) / (b.displacement() - a.displacement());
        blended_unit(a, b, w, 1.0, displacement)
    }
}

/// The base unit's maps scaled to `displacement` (losses ∝ displacement).
pub fn scaled_unit(base: &FixedUnit, displacement: f64) -> Result<FixedUnit> {
    blended_unit(
        base,
        base,
        0.0,
        displacement / base.displacement(),
        displacement,
    )
}

/// `(1 − w)·a + w·b` of two units' loss maps (same axes), times `scale`, at `displacement`.
fn blended_unit(
    a: &FixedUnit,
    b: &FixedUnit,
    w: f64,
    scale: f64,
    displacement: f64,
) -> Result<FixedUnit> {
    require_positive("displacement", displacement)?;
    let mix = |ga: &Grid2, gb: &Grid2| -> Result<Grid2> {
        if ga.is_constant() && gb.is_constant() {
            // Maps without data (ideal units) stay without data.
            let (a, b) = (ga.values()[0], gb.values()[0]);
            return Ok(Grid2::constant(scale * ((1.0 - w) * a + w * b)));
        }
        if ga.x() != gb.x() || ga.y() != gb.y() {
            return Err(CoreError::invalid(
                "family",
                "the family's units must share their speed and pressure axes to be blended",
            ));
        }
        let values = ga
            .values()
            .iter()
            .zip(gb.values())
            .map(|(x, y)| scale * ((1.0 - w) * x + w * y))
            .collect();
        let covered = ga
            .covered()
            .iter()
            .zip(gb.covered())
            .map(|(x, y)| *x && *y)
            .collect();
        Grid2::new("family", ga.x().clone(), ga.y().clone(), values)?.with_coverage(covered)
    };
    FixedUnit::new(
        displacement,
        mix(a.leakage(), b.leakage())?,
        mix(a.torque_loss(), b.torque_loss())?,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Axis;

    fn unit(d: f64, leak: f64) -> FixedUnit {
        let s = Axis::uniform("s", 0.0, 200.0, 3).unwrap();
        let p = Axis::uniform("p", 0.0, 2e7, 3).unwrap();
        let g = |v: f64| Grid2::new("g", s.clone(), p.clone(), vec![v; 9]).unwrap();
        FixedUnit::new(d, g(leak), g(1.0)).unwrap()
    }

    #[test]
    fn members_are_exact_and_between_them_maps_blend() {
        // Given out of order: the family sorts its members.
        let family = Family::new(vec![unit(3e-6, 20.0), unit(1e-6, 10.0)]).unwrap();
        let family_unit = |f: &Family, d: f64| f.unit(d);
        assert_eq!(
            family_unit(&family, 1e-6).unwrap().leakage_flow(50.0, 1e6),
            10.0
        );
        assert_eq!(
            family_unit(&family, 3e-6).unwrap().leakage_flow(50.0, 1e6),
            20.0
        );
        assert!((family_unit(&family, 2e-6).unwrap().leakage_flow(50.0, 1e6) - 15.0).abs() < 1e-12);
        assert!((family_unit(&family, 6e-6).unwrap().leakage_flow(50.0, 1e6) - 40.0).abs() < 1e-12);
        assert!((family_unit(&family, 0.5e-6).unwrap().loss_torque(50.0, 1e6) - 0.5).abs() < 1e-12);
    }
}
