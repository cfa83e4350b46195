//! A stable fingerprint of a validated model, so a tool can tell whether a spec it loads is
//! the one a compiled-in module was generated from (file paths excluded, values included).

use model_spec::Model;

/// FNV-1a (64-bit) of the model's `Debug` form with file paths removed, as 16 hex digits.
pub fn fingerprint(model: &Model) -> String {
    let mut m = model.clone();
    m.source = None;
    for t in &mut m.thrusters {
        if let model_spec::ThrustModel::FourQuadrant(f) = &mut t.model {
            f.propeller.source = None;
        }
    }
    let text = format!("{m:?}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}
