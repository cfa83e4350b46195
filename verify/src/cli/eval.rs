//! `fathom eval SPEC --x x,z,theta,u,w,q --n n_p,n_vf,n_va [--backend compiled|interpreter]
//! [--json]`: the state derivative and its Jacobians at one state.

use crate::backend::{load_model_on, Backend};
use crate::model::PlantExt;
use std::path::PathBuf;
use std::process::ExitCode;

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
    /// `compiled` (default for a compiled-in spec) or `interpreter`.
    #[arg(long)]
    pub backend: Option<Backend>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Parse a comma-separated list of `len` finite numbers.
pub fn parse_list(what: &str, s: &str, len: usize) -> Result<Vec<f64>, String> {
    let v: Result<Vec<f64>, String> = s
        .split(',')
        .map(|t| {
            let t = t.trim();
            match t.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(format!("--{what}: `{t}` is not finite")),
                Err(_) => Err(format!("--{what}: `{t}` is not a number")),
            }
        })
        .collect();
    let v = v?;
    if v.len() != len {
        return Err(format!(
            "--{what}: expected {len} comma-separated values, got {}",
            v.len()
        ));
    }
    Ok(v)
}

fn rows(flat: &[f64], cols: usize) -> Vec<Vec<f64>> {
    flat.chunks(cols).map(|r| r.to_vec()).collect()
}

/// Run `fathom eval`.
pub fn run(args: EvalArgs) -> ExitCode {
    match eval(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(super::EXIT_BAD_INPUT)
        }
    }
}

fn eval(args: &EvalArgs) -> Result<(), String> {
    let (model, backend) = load_model_on(&args.spec, args.backend).map_err(|e| e.to_string())?;
    let ns = model.n_states();
    let nt = model.n_thrusters();
    let x = parse_list("x", &args.x, ns)?;
    let n = parse_list("n", &args.n, nt)?;
    let mut xdot = vec![0.0; ns];
    let mut dfdx = vec![0.0; ns * ns];
    let mut dfdn = vec![0.0; ns * nt];
    model.xdot(&x, &n, &mut xdot);
    model.dfdx(&x, &n, &mut dfdx);
    model.dfdn(&x, &n, &mut dfdn);
    let states = model.state_names();
    let inputs = model.thruster_names();
    if args.json {
        let v = serde_json::json!({
            "backend": backend.as_str(),
            "states": states,
            "inputs": inputs,
            "xdot": xdot,
            "dfdx": rows(&dfdx, ns),
            "dfdn": rows(&dfdn, nt),
        });
        println!("{v}");
    } else {
        println!("vehicle {} ({} states, {} thrusters)", model.name(), ns, nt);
        for (i, s) in states.iter().enumerate() {
            println!("  d{s}/dt = {:>14.6e}", xdot[i]);
        }
        println!("df/dx (rows d(state)/dt, columns {}):", states.join(" "));
        for r in rows(&dfdx, ns) {
            println!(
                "  {}",
                r.iter()
                    .map(|v| format!("{v:>11.4e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        println!("df/dn (columns {}):", inputs.join(" "));
        for r in rows(&dfdn, nt) {
            println!(
                "  {}",
                r.iter()
                    .map(|v| format!("{v:>11.4e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
    }
    Ok(())
}
