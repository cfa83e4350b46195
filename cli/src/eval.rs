//! `fathom eval SPEC --x x,z,theta,u,w,q --n n_p,n_vf,n_va [--backend compiled|jit|interpreter]
//! [--json]`: the state derivative and its Jacobians at one state.

use super::{args, backend_name, bad, ensure_finite, CliError, Report};
use std::fmt::Write as _;
use std::path::PathBuf;
use verify::Backend;
use verify::PlantExt;

/// Arguments of `fathom eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// Vehicle spec (TOML).
    pub spec: PathBuf,
    /// State x = [η; ν], comma-separated, in the order of the state names.
    #[arg(long, allow_hyphen_values = true)]
    pub x: String,
    /// Propeller speeds n (rev/s), comma-separated, in spec order of the thrusters.
    #[arg(long, allow_hyphen_values = true)]
    pub n: String,
    /// `compiled` (default for a compiled-in spec), `jit` (default otherwise) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn rows(flat: &[f64], cols: usize) -> Vec<Vec<f64>> {
    flat.chunks(cols).map(|r| r.to_vec()).collect()
}

/// Run `fathom eval`. A non-finite ẋ or Jacobian entry (from absurd but finite input, e.g. a
/// speed of 1e155 m/s whose square overflows) is an error naming the entry (exit 2).
pub fn run(args: EvalArgs) -> Result<Report, CliError> {
    let spec = model_spec::load(&args.spec).map_err(bad)?;
    let model = verify::model_on(&spec, args.backend).map_err(bad)?;
    let ns = model.n_states();
    let nt = model.n_thrusters();
    let states = model.state_names();
    let inputs = model.thruster_names();
    let x = args::numbers("--x", &args.x, &states)?;
    let n = args::numbers("--n", &args.n, &inputs)?;
    let mut xdot = vec![0.0; ns];
    let mut dfdx = vec![0.0; ns * ns];
    let mut dfdn = vec![0.0; ns * nt];
    model.xdot(&x, &n, &mut xdot);
    model.dfdx(&x, &n, &mut dfdx);
    model.dfdn(&x, &n, &mut dfdn);
    let dnames: Vec<String> = states.iter().map(|s| format!("d{s}/dt")).collect();
    let pairs = |cols: &[String]| -> Vec<String> {
        dnames
            .iter()
            .flat_map(|r| cols.iter().map(move |c| format!("∂({r})/∂{c}")))
            .collect()
    };
    ensure_finite("ẋ", &dnames, &xdot)?;
    ensure_finite("∂f/∂x", &pairs(&states), &dfdx)?;
    ensure_finite("∂f/∂n", &pairs(&inputs), &dfdn)?;
    let backend = backend_name(&spec, args.backend);
    let report = Report::either(
        args.json,
        || {
            let mut out = String::new();
            let _ = writeln!(
                out,
                "vehicle {} ({} states, {} thrusters)",
                model.name(),
                ns,
                nt
            );
            for (i, s) in states.iter().enumerate() {
                let _ = writeln!(out, "  d{s}/dt = {:>14.6e}", xdot[i]);
            }
            let _ = writeln!(
                out,
                "df/dx (rows d(state)/dt, columns {}):",
                states.join(" ")
            );
            let line = |r: &[f64]| {
                r.iter()
                    .map(|v| format!("{v:>11.4e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            for r in rows(&dfdx, ns) {
                let _ = writeln!(out, "  {}", line(&r));
            }
            let _ = writeln!(out, "df/dn (columns {}):", inputs.join(" "));
            for r in rows(&dfdn, nt) {
                let _ = writeln!(out, "  {}", line(&r));
            }
            out
        },
        || {
            serde_json::json!({
                "backend": backend,
                "states": states,
                "inputs": inputs,
                "xdot": xdot,
                "dfdx": rows(&dfdx, ns),
                "dfdn": rows(&dfdn, nt),
            })
        },
    );
    Ok(report.info(format!("backend: {backend}")))
}
