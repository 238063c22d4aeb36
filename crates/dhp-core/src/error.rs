//! The one error type of the core. Every message names the thing that was wrong.

/// Errors raised by dhp-core. Bad input never panics; it arrives here.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoreError {
    /// A parameter or input array is out of its valid domain.
    #[error("{name}: {reason}")]
    InvalidInput { name: String, reason: String },
    /// A loss map cannot be built from the data given.
    #[error("{0}")]
    Map(String),
    /// No operating point can satisfy the request.
    #[error("{0}")]
    Infeasible(String),
    /// The plant integrator could not proceed.
    #[error("{0}")]
    Simulation(String),
}

pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        CoreError::InvalidInput {
            name: name.into(),
            reason: reason.into(),
        }
    }

    /// The error with the parameter it names indexed (`omega` → `omega[3]`), for batch
    /// calls that go through a one-point function.
    pub fn at_index(self, i: usize) -> Self {
        match self {
            CoreError::InvalidInput { name, reason } => {
                CoreError::invalid(format!("{name}[{i}]"), reason)
            }
            other => other,
        }
    }
}

/// Fails with a message naming `name` unless `value` is finite.
pub fn require_finite(name: &str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            name,
            format!("must be finite, got {value}"),
        ))
    }
}

/// Fails unless `value` is finite and strictly positive.
pub fn require_positive(name: &str, value: f64) -> Result<f64> {
    require_finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            name,
            format!("must be > 0, got {value}"),
        ))
    }
}

/// Fails unless `value` is finite and not negative.
pub fn require_non_negative(name: &str, value: f64) -> Result<f64> {
    require_finite(name, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(CoreError::invalid(
            name,
            format!("must be >= 0, got {value}"),
        ))
    }
}

/// Fails naming the first offending index unless every element is finite and >= 0.
pub fn require_all_non_negative(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
        None => Ok(()),
        Some(i) => Err(CoreError::invalid(
            format!("{name}[{i}]"),
            format!("must be finite and >= 0, got {}", values[i]),
        )),
    }
}

/// Fails unless two input slices have the same length.
pub fn require_same_len(a: (&str, usize), b: (&str, usize)) -> Result<()> {
    if a.1 == b.1 {
        Ok(())
    } else {
        Err(CoreError::invalid(
            b.0,
            format!("length {} differs from {} length {}", b.1, a.0, a.1),
        ))
    }
}
