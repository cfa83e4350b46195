//! PD gains per controlled DOF (Eq. 16, 30): the error dynamics η̃̈ + k_d η̃̇ + k_p η̃ = 0
//! (Eq. 17), finite, of either sign (stability is checked by Fathom's stability analysis).

/// PD gains of one controlled DOF (Eq. 16, 30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    /// k_p, 1/s².
    pub k_p: f64,
    /// k_d, 1/s.
    pub k_d: f64,
}
