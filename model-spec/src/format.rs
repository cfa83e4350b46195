//! # The vehicle spec format
//!
//! A spec is one TOML file. SI units throughout; the body frame has its origin at CO,
//! x forward, y starboard, z down; angles in radians. Every table rejects keys it does not
//! define. Numbers may be written as integers or floats; `nan` and `inf` are rejected. The
//! fully commented example is `specs/testbed_auv.toml` (the paper's testbed AUV, Table II).
//!
//! ## Top level
//! | key | type | meaning |
//! |---|---|---|
//! | `name` | string | Rust identifier `[a-z_][a-z0-9_]*`, not a keyword; the generated module name. |
//! | `dofs` | array of strings | The modelled DOFs, a non-empty subset of `surge sway heave roll pitch yaw` without duplicates; any order in the file, stored in Fossen's order. |
//!
//! ## `[environment]` (optional)
//! | key | default | meaning |
//! |---|---|---|
//! | `water_density` | 1025.0 | ρ, kg/m³, > 0 |
//! | `gravity` | 9.81 | g, m/s², > 0 |
//!
//! ## `[rigid_body]`
//! | key | meaning |
//! |---|---|
//! | `mass` | m, kg, > 0 |
//! | `inertia` | inline table with any of `I_xx I_yy I_zz I_xy I_xz I_yz` (kg·m², about CO; missing = 0). Moments of the modelled rotational DOFs are required and > 0. Products are Fossen's I_xy = ∫ x y dm and enter the tensor with a minus sign: I_o = [[I_xx, −I_xy, −I_xz], [−I_xy, I_yy, −I_yz], [−I_xz, −I_yz, I_zz]]. |
//! | `inertia_matrix` | alternatively the full tensor I_o as 3 rows of 3 (kg·m², about CO), symmetric positive definite. Exactly one of `inertia` / `inertia_matrix`. |
//! | `center_of_gravity` | r_g = [x_g, y_g, z_g], m |
//! | `center_of_buoyancy` | r_b = [x_b, y_b, z_b], m |
//! | `weight` | W, N, > 0 (a warning if it differs from m g by more than 1 %) |
//! | `buoyancy` | B, N, > 0 |
//!
//! ## `[added_mass]` (optional; missing = no added mass)
//! Either SNAME derivatives `<F>_<v>dot` = ∂F/∂v̇ with F ∈ {X, Y, Z, K, M, N} and
//! v ∈ {u, v, w, p, q, r} (e.g. `X_udot`, `Z_qdot`, `M_wdot`; missing = 0), or
//! `matrix` = the 6×6 added-mass matrix M_A in Fossen's sign (M_A = −derivatives, rows/cols
//! in Fossen's order), not both.
//!
//! ## `[damping]` (optional; missing = 0)
//! Linear `<F>_<v>` = ∂F/∂v (e.g. `X_u`, `Z_q`) and quadratic `<F>_<v><v>` = F_{|v|v}, the
//! coefficient of |v| v (e.g. `X_uu`, `M_qq`; the quoted spelling `"X_|u|u"` is accepted
//! too). SNAME sign: the hydrodynamic force is F = Σ derivative × velocity term, so negative
//! values damp.
//!
//! ## `[options]` (optional)
//! | key | values |
//! |---|---|
//! | `coriolis` | `"full"` (default; Fossen's C_A(ν) from the whole M_A) or `"paper_eq5"` (C_A from the diagonal of M_A only, the paper's Eq. 5) |
//! | `allow_negative_damping` | a diagonal damping derivative of a modelled DOF that injects energy (X_u > 0, X_uu > 0, … in SNAME signs) is an error unless this gives the reason as a non-empty string, e.g. `"identified in a towing test at 2 m/s"`; it then stays a warning |
//!
//! ## `[[thruster]]` (one or more, in this order in τ = B T)
//! | key | meaning |
//! |---|---|
//! | `name` | unique Rust identifier |
//! | `position` | r, m, body frame |
//! | `direction` | unit vector e (norm 1 ± 1e-6): the force on the vehicle for positive thrust. The thruster's column of B is [e; r × e]. |
//! | `diameter` | D, m, > 0: required by the `four_quadrant` and `open_water` models; not used by `quadratic` and `table` |
//! | `model` | the thrust model, an inline table `{ type = "…", … }` (below), **or** |
//! | `propeller_file` | path of a propeller file, relative to the spec's directory (the four-quadrant model), **or** |
//! | `propeller` | an inline table `{ name = "...", AT = [...], BT = [...], AQ = [...], BQ = [...] }` (the four-quadrant model; exactly one of `model` / `propeller_file` / `propeller`) |
//! | `max_speed` | optional limit on the propeller speed magnitude, rev/s, > 0 (a `table` model defaults to the larger end of its speeds) |
//! | `motor_time_constant` | optional first-order motor lag ṅ = (n_cmd − n)/T_m: the time constant T_m, s, finite and > 0. With it the propeller speed becomes a state of the model, named `n_<thruster>` (after the DOF states, in thruster order), the model's speed input for this thruster is the command n_cmd (rev/s), and thrust and torque follow the state speed. Without it n = n_cmd instantly (docs/guide/thrust-models.md) |
//!
//! ## Thrust models (`model = { type = …, … }`)
//! n is the propeller speed in rev/s, signed (n > 0 pushes along `direction`); V_a the axial
//! inflow in m/s along `direction`; ρ the water density. Each model's keys are exactly those
//! listed; a key of another model is an error naming the model.
//!
//! | `type` | keys | thrust T (N) and torque Q (N·m) |
//! |---|---|---|
#![doc = crate::thrust::format_rows!()]
//!
//! Energy (`fathom simulate`): E = ∫ Σ 2π n Q dt for models with a torque, ∫ Σ P dt for a
//! `power` table; the report says which.
//!
//! ## Propeller files
//! A TOML document with exactly `name` (string) and `AT`, `BT`, `AQ`, `BQ`: non-empty
//! arrays of equal length, the Fourier coefficients of the four-quadrant characteristics in
//! the advance angle β = atan2(V_a, 0.7 π n D):
//! `C_T*(β) = Σ_k AT[k] cos kβ + BT[k] sin kβ`, and C_Q*(β) likewise (see
//! [`crate::Propeller`]).
//!
//! ## Input files and limits
//! A spec or propeller file must be a regular file (not a directory, FIFO or device) of at
//! most 16 MiB ([`crate::MAX_INPUT_BYTES`]) of UTF-8 text; [`crate::read_input_file`]
//! enforces this for every input file. Beyond these sizes a spec is refused
//! ([`crate::ErrorKind::LimitExceeded`], located at the key):
//!
//! | what | limit |
//! |---|---|
//! | `name`, `thruster.name` | 64 characters ([`crate::limits::MAX_NAME_LEN`]) |
//! | a propeller's `name` | 256 characters ([`crate::limits::MAX_LABEL_LEN`]) |
//! | `[[thruster]]` tables | 32 ([`crate::limits::MAX_THRUSTERS`]) |
//! | `AT`, `BT`, `AQ`, `BQ` | 64 coefficients each ([`crate::limits::MAX_FOURIER_COEFFICIENTS`]) |
//! | open-water `kt`, `kq` | 16 coefficients each ([`crate::limits::MAX_POLYNOMIAL_COEFFICIENTS`]) |
//! | table rows | 256 points each ([`crate::limits::MAX_TABLE_POINTS`]) |
//!
//! Code generation time and memory grow about linearly in the thruster count (measured on a
//! loaded 2-core machine: 10 thrusters 6.5 s / 86 MB, 30 thrusters 22 s / 230 MB for
//! `fathom generate`; `fathom eval` 0.6 s and 3.1 s, below 20 MB); 64 coefficients per
//! array take 1.7 s / 27 MB in `generate`.
//!
//! ## JSON Schema
//! `docs/schema/spec.schema.json` (written by `fathom schema spec`, derived from the parser's
//! own types) describes every key with its unit; the shipped specs start with
//! `#:schema ../docs/schema/spec.schema.json` so that TOML editors (taplo, Even Better TOML)
//! validate and complete them; propeller files likewise reference
//! `docs/schema/propeller.schema.json` (`fathom schema propeller`). The schemas check
//! structure, types, name patterns, limits and signs of required positive values; the
//! physical rules below are checked by Fathom only.
//!
//! ## Validation (one [`crate::ErrorKind`] each)
//! Syntax, unknown keys, missing fields, wrong types, non-finite numbers, non-positive
//! m / W / B / D / ρ / g / max_speed / motor_time_constant / modelled moments of inertia, inertia matrix not
//! symmetric or not positive definite, directions that are not unit vectors, empty or
//! unequal-length coefficient arrays or table rows, a thrust table whose `speed` or `thrust` is not strictly increasing, negative torque coefficients or power, a `valid_j` that is not an interval containing 0, a thrust-model key that belongs to another model, M = M_RB + M_A of the modelled DOFs not symmetric
//! (relative tolerance 1e-9) or not positive definite, a modelled DOF on which no thruster
//! acts, a missing propeller file, duplicate or non-identifier names, empty `dofs` or no
//! thrusters, mutually exclusive alternatives given together (or neither), sizes beyond the
//! limits above, and derived quantities that overflow f64 although every input is finite
//! (m g, W r_g, B r_b, M_RB + M_A, r × e, ρ D⁵, K_T0, K_Q0, the coefficient sums).
//!
//! ## Warnings ([`crate::warnings()`]; the spec is valid, but this is probably a mistake)
//! W ≠ m g by more than 1 %; m g and B differ by more than a factor 2 (a unit mistake: a mass
//! in grams); CG not below CB; a diagonal added-mass derivative > 0 (SNAME says negative); no
//! added mass / no damping at all; a configuration matrix of deficient rank; a thruster more
//! than 10 radii of gyration from the origin (positions in millimetres); thrusters that
//! produce force or moment in unmodelled DOFs; a propeller whose bollard-pull thrust
//! coefficients C_T*(0) (n > 0) and C_T*(π) (n < 0) are not positive and negative (it cannot
//! reverse; a one-term series is constant) or are zero. `fathom check --deny-warnings` fails
//! (exit 2) on any of them.
//!
//! ## Notes ([`crate::notes()`]; facts to know when reading results, never a failure)
//! Net buoyancy; a non-zero static roll/pitch moment at level attitude; mass-matrix coupling
//! to unmodelled DOFs; coefficients of unmodelled DOFs; a diagonal damping derivative > 0
//! that `allow_negative_damping` allows; an off-diagonal added-mass pair X_ij ≠ X_ji within a
//! relative 1e-3 ([`crate::ADDED_MASS_SYMMETRIZE_TOLERANCE`]: rounding of a published table,
//! e.g. 10.774 against 10.775), symmetrized to its mean with both values stated (beyond the
//! tolerance M is not symmetric: an error).
