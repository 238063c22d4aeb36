//! One right-hand side for every solver: dhp-core's `DigitalCircuit::rhs`, counted, with the
//! inputs held in a `RefCell` so they can change between integration segments, and the
//! finite-difference Jacobian dhp's integrator uses (one column per state, step
//! `max(1e-7·|y_j|, 1e-3·atol_j)`), offered to diffsol as its Jacobian-vector product.

use dhp_core::plant::digital_circuit::DigitalCircuit;
use dhp_core::plant::integrator::System;
use std::cell::{Cell, RefCell};

use crate::setup::Inputs;

pub struct Shared {
    pub circuit: RefCell<DigitalCircuit>,
    n: usize,
    atol: Vec<f64>,
    /// Bumped at every input change: a cached Jacobian is only reused for the same inputs.
    generation: Cell<u64>,
    pub rhs_calls: Cell<usize>,
    pub jacobians: Cell<usize>,
    cache: RefCell<JacCache>,
}

struct JacCache {
    generation: u64,
    x: Vec<f64>,
    f0: Vec<f64>,
    fp: Vec<f64>,
    xp: Vec<f64>,
    /// Column-major n × n.
    jac: Vec<f64>,
    valid: bool,
}

impl Shared {
    pub fn new(circuit: DigitalCircuit) -> Self {
        let n = circuit.dim();
        let atol = (0..n).map(|i| circuit.atol(i)).collect();
        Shared {
            atol,
            circuit: RefCell::new(circuit),
            n,
            generation: Cell::new(0),
            rhs_calls: Cell::new(0),
            jacobians: Cell::new(0),
            cache: RefCell::new(JacCache {
                generation: 0,
                x: vec![0.0; n],
                f0: vec![0.0; n],
                fp: vec![0.0; n],
                xp: vec![0.0; n],
                jac: vec![0.0; n * n],
                valid: false,
            }),
        }
    }

    pub fn dim(&self) -> usize {
        self.n
    }

    pub fn reset_counters(&self) {
        self.rhs_calls.set(0);
        self.jacobians.set(0);
        self.cache.borrow_mut().valid = false;
    }

    pub fn set_inputs(&self, inputs: &Inputs) {
        inputs.apply(&mut self.circuit.borrow_mut());
        self.bump();
    }

    /// The inputs changed (the caller mutated the circuit).
    pub fn bump(&self) {
        self.generation.set(self.generation.get() + 1);
    }

    #[inline]
    pub fn rhs(&self, x: &[f64], dy: &mut [f64]) {
        self.rhs_calls.set(self.rhs_calls.get() + 1);
        self.circuit.borrow().rhs(x, dy);
    }

    #[inline]
    pub fn atol(&self, i: usize) -> f64 {
        self.atol[i]
    }

    pub fn atols(&self) -> &[f64] {
        &self.atol
    }

    pub fn project(&self, y: &mut [f64]) {
        self.circuit.borrow().project(y);
    }

    /// `y = J(x)·v`, J by forward differences at x (recomputed when x or the inputs differ
    /// from the cached one; n + 1 right-hand sides). diffsol assembles its dense Jacobian
    /// column by column with unit vectors v, which are served straight from the cache.
    pub fn jac_mul(&self, x: &[f64], v: &[f64], y: &mut [f64]) {
        let n = self.n;
        let mut c = self.cache.borrow_mut();
        let c = &mut *c;
        if !c.valid || c.generation != self.generation.get() || c.x.as_slice() != x {
            c.x.copy_from_slice(x);
            self.rhs(x, &mut c.f0);
            c.xp.copy_from_slice(x);
            for j in 0..n {
                let delta = (1e-7 * x[j].abs()).max(1e-3 * self.atol(j));
                c.xp[j] = x[j] + delta;
                self.rhs(&c.xp, &mut c.fp);
                for i in 0..n {
                    c.jac[j * n + i] = (c.fp[i] - c.f0[i]) / delta;
                }
                c.xp[j] = x[j];
            }
            c.generation = self.generation.get();
            c.valid = true;
            self.jacobians.set(self.jacobians.get() + 1);
        }
        let mut unit = None;
        let mut only_unit = true;
        for (j, &vj) in v.iter().enumerate() {
            if vj != 0.0 {
                if vj == 1.0 && unit.is_none() {
                    unit = Some(j);
                } else {
                    only_unit = false;
                    break;
                }
            }
        }
        match (only_unit, unit) {
            (true, Some(j)) => y.copy_from_slice(&c.jac[j * n..(j + 1) * n]),
            (true, None) => y.fill(0.0),
            _ => {
                y.fill(0.0);
                for j in 0..n {
                    if v[j] != 0.0 {
                        for i in 0..n {
                            y[i] += c.jac[j * n + i] * v[j];
                        }
                    }
                }
            }
        }
    }
}

/// dhp's `System` over the shared, counted right-hand side; `atol_scale` tightens the
/// absolute tolerances for reference runs.
pub struct OursSys<'a> {
    pub shared: &'a Shared,
    pub atol_scale: f64,
}

impl System for OursSys<'_> {
    fn dim(&self) -> usize {
        self.shared.n
    }
    #[inline]
    fn rhs(&self, y: &[f64], dy: &mut [f64]) {
        self.shared.rhs(y, dy)
    }
    fn atol(&self, i: usize) -> f64 {
        self.shared.atol(i) * self.atol_scale
    }
    fn project(&self, y: &mut [f64]) {
        self.shared.project(y)
    }
}
