//! The numeric face of a vehicle model: the [`Plant`] trait of the `fathom-plant` crate,
//! implemented by every compiled (generated) model and by the interpreter, so that every
//! verification tool runs on either.
//!
//! Conventions (all SI, body frame x forward / y starboard / z down):
//! - `nd` modelled DOFs in Fossen's order (the spec's `dofs`), `ns = 2 nd` states
//!   x = [η; ν] (η inertial positions/Euler angles, ν body velocities), `nt` thrusters in spec
//!   order.
//! - Matrices are row-major slices: `out[i * cols + j]`.
//! - Slices of the wrong length give NaN outputs (never a panic).

use model_spec::Dof;

pub use fathom_plant::Plant;
/// The name verify's tools were first written against: the same trait as [`Plant`].
pub use fathom_plant::Plant as VehicleModel;
pub use fathom_plant::PlantError;

/// Conveniences over [`Plant`]'s borrowed metadata, for any plant (also `dyn Plant`).
pub trait PlantExt {
    /// Modelled DOFs in order (length `nd`).
    fn dofs(&self) -> Vec<Dof>;
    /// Thruster names in spec order (length `nt`).
    fn thruster_names(&self) -> Vec<String>;
    /// State names, e.g. `["x","z","theta","u","w","q"]` (length `ns`).
    fn state_names(&self) -> Vec<String>;
    /// Parameter names (SNAME), in [`Plant::param`] order.
    fn param_names(&self) -> Vec<String>;
}

impl<T: Plant + ?Sized> PlantExt for T {
    fn dofs(&self) -> Vec<Dof> {
        (0..self.n_dof())
            .filter_map(|i| Dof::from_name(self.dof_name(i)))
            .collect()
    }
    fn thruster_names(&self) -> Vec<String> {
        (0..self.n_thrusters())
            .map(|k| self.thruster_name(k).to_string())
            .collect()
    }
    fn state_names(&self) -> Vec<String> {
        (0..self.n_states())
            .map(|i| self.state_name(i).to_string())
            .collect()
    }
    fn param_names(&self) -> Vec<String> {
        (0..self.n_params())
            .map(|i| self.param_name(i).to_string())
            .collect()
    }
}
