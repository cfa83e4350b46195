//! The error of the parameter setters.

use core::fmt;

/// Why a parameter could not be set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantError {
    /// No parameter has that name (or index).
    UnknownParameter,
    /// The value is NaN or infinite.
    NotFinite,
    /// The parameters are baked into this model as constants (generated with
    /// `Builder::spec_baked`); generate it with runtime parameters to change them.
    ParametersBaked,
}

impl fmt::Display for PlantError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlantError::UnknownParameter => "unknown parameter",
            PlantError::NotFinite => "parameter value is not finite",
            PlantError::ParametersBaked => {
                "the parameters of this model are baked in as constants (generate it with runtime parameters to change them)"
            }
        })
    }
}
