//! Many plant runs at once: designs × cycles × drives on all cores. Each run is the
//! plant of [`super::simulate_digital`] or [`super::simulate_variable`], alone on its
//! thread with nothing shared but read-only inputs, so the results are those of the
//! runs one by one, bit for bit, in the order given; a run that fails gives its error in
//! its place and the others still finish.

use rayon::prelude::*;

use super::circuit::CircuitParams;
use super::options::SimulationOptions;
use super::recorder::SimulationOutput;
use super::{simulate_digital, simulate_variable};
use crate::cycle::load::Load;
use crate::cycle::Cycle;
use crate::error::Result;
use crate::pump::{DigitalPump, VariableDisplacementPump};

/// The pump of one run.
#[derive(Debug, Clone, Copy)]
pub enum PlantPump<'a> {
    Digital(&'a DigitalPump),
    Variable(&'a VariableDisplacementPump),
}

/// One plant run: a pump over a cycle against a load, in a circuit (the paper's when
/// None), with its options.
#[derive(Debug, Clone)]
pub struct PlantRun<'a> {
    pub pump: PlantPump<'a>,
    pub cycle: &'a Cycle,
    pub load: Load,
    pub params: Option<CircuitParams>,
    pub opts: &'a SimulationOptions,
}

impl PlantRun<'_> {
    /// The run alone.
    pub fn simulate(&self) -> Result<SimulationOutput> {
        let params = self.params.clone();
        match self.pump {
            PlantPump::Digital(p) => simulate_digital(p, self.cycle, &self.load, params, self.opts),
            PlantPump::Variable(p) => {
                simulate_variable(p, self.cycle, &self.load, params, self.opts)
            }
        }
    }
}

/// Every run, in parallel on the current rayon pool, each result in its run's place.
pub fn simulate_many(runs: &[PlantRun<'_>]) -> Vec<Result<SimulationOutput>> {
    // One run per task: a run is long (milliseconds to seconds) and runs differ in
    // length, so rayon's work stealing balances them.
    runs.par_iter()
        .with_max_len(1)
        .map(PlantRun::simulate)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cycle::synthetic::{random_cycle, RandomCycleSpec};
    use crate::fixtures::gear_unit;
    use crate::pump::DigitalPumpConfig;

    #[test]
    fn runs_together_are_the_runs_alone_bit_for_bit_and_errors_stay_in_place() {
        let pumps: Vec<DigitalPump> = [vec![4.0, 8.0], vec![4.0, 5.5, 8.0], vec![8.0, 8.0]]
            .into_iter()
            .map(|cc| {
                DigitalPump::new(
                    cc.iter().map(|&c| gear_unit(c)).collect(),
                    DigitalPumpConfig::default(),
                )
                .unwrap()
            })
            .collect();
        let spec = RandomCycleSpec {
            duration: 2.0,
            ..RandomCycleSpec::default()
        };
        let cycles: Vec<Cycle> = (1..=2).map(|s| random_cycle(&spec, s).unwrap()).collect();
        let opts = SimulationOptions::default();
        let mut runs = vec![];
        for pump in &pumps {
            for cycle in &cycles {
                let load = Load::for_cycle(None, cycle, None, None).unwrap();
                runs.push(PlantRun {
                    pump: PlantPump::Digital(pump),
                    cycle,
                    load,
                    params: None,
                    opts: &opts,
                });
            }
        }
        // A run that cannot be: a relief load below the cycle's pressures.
        let mut bad = runs[0].clone();
        bad.load = Load::relief(1e5).unwrap();
        runs.insert(2, bad);
        let together = simulate_many(&runs);
        assert_eq!(together.len(), runs.len());
        assert!(together[2].is_err());
        for (run, out) in runs.iter().zip(&together) {
            match (run.simulate(), out) {
                (Ok(alone), Ok(out)) => {
                    assert_eq!(alone.summary, out.summary);
                    assert_eq!(alone.trace.pressure, out.trace.pressure);
                    assert_eq!(alone.steps, out.steps);
                }
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (a, b) => panic!("alone {:?}, together {:?}", a.is_ok(), b.is_ok()),
            }
        }
    }
}
