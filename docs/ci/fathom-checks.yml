# Fathom checks for your own vehicles: copy this file to .github/workflows/fathom-checks.yml
# in your repository and edit the three variables below. The guide explains every step
# (docs/guide/ci.md in the Fathom repository).
#
# Exit codes are the same for every fathom subcommand: 0 ok, 1 a verification verdict
# failed, 2 bad input. A step that exits non-zero fails the job, so every verdict is a gate.
name: fathom-checks

on:
  push:
  pull_request:

env:
  # Your vehicle spec and the scenario whose controllers you verify.
  SPEC: specs/my_vehicle.toml
  SCENARIO: scenarios/my_mission.toml
  # The stability margin (1/s) the sweep and the Monte Carlo require of every controlled mode
  # of the real loop (motor lags and perturbed plants included): Re λ < −MARGIN. 0 requires
  # stability alone; raise it to what your vehicle needs, below your design's slowest
  # controlled pole less the shifts the nominal report and the Monte Carlo show.
  MARGIN: "0"
  # The Fathom revision to build (a tag or commit of the Fathom repository).
  FATHOM_REV: main
  CARGO_TERM_COLOR: always

jobs:
  fathom:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4

      # Build fathom once (only Rust is needed: no system libraries). The target directory
      # is cached between runs, keyed by the Fathom revision.
      - name: Check out Fathom
        uses: actions/checkout@v4
        with:
          repository: your-org/fathom     # where you keep Fathom
          ref: ${{ env.FATHOM_REV }}
          path: .fathom
      - uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/registry
            .fathom/target
          key: fathom-${{ runner.os }}-${{ hashFiles('.fathom/Cargo.lock') }}
      - name: Build fathom
        run: cargo build --release --manifest-path .fathom/Cargo.toml -p fathom-cli
      - name: Put fathom on PATH
        run: echo "$GITHUB_WORKSPACE/.fathom/target/release" >> "$GITHUB_PATH"

      - run: mkdir -p fathom-out

      # 1. The spec is valid and physically plausible: exit 2 on an error, and with
      #    --deny-warnings also on a probable mistake (a unit, a sign); notes only print.
      - name: fathom check
        run: fathom check "$SPEC" --deny-warnings --json > fathom-out/check.json

      # 2. Nominal closed-loop check: trim, exact linearization; the real loop (motor lags,
      #    disturbance) stable, also sampled (--discrete); the design reproduced on the design
      #    loop (ideal actuators, no disturbance); the real loop's shifts are reported.
      - name: fathom stability (nominal)
        run: fathom stability "$SPEC" "$SCENARIO" --discrete --json > fathom-out/stability.json

      # 3. The same over a grid of operating points, with the stability margin (1/s).
      - name: fathom stability (sweep)
        run: fathom stability "$SPEC" "$SCENARIO" --sweep --margin "$MARGIN" --json > fathom-out/sweep.json

      # 4. Robustness to plant-parameter uncertainty: 200 perturbed plants (±10 %), the
      #    controller on the nominal model, each stable and meeting the margin (the design is
      #    not judged on a perturbed plant); a pole map for the report.
      - name: fathom stability (Monte Carlo)
        run: >
          fathom stability "$SPEC" "$SCENARIO" --monte-carlo 200 --uncertainty 10 --seed 1
          --margin "$MARGIN" --plot fathom-out/poles.svg --json > fathom-out/monte_carlo.json

      # 4b. Saturation margins at the trim: the extra constant disturbance (N, N·m, both
      #     signs) each controlled DOF takes before a thruster reaches its limit. Edit the
      #     requirement to your vehicle's controlled DOFs.
      - name: fathom stability (saturation margin)
        run: >
          fathom stability "$SPEC" "$SCENARIO" --require-margin heave=20,pitch=5
          --json > fathom-out/margin.json

      # 5. The thrusters can deliver what the mission needs (attainable generalized forces
      #    within the speed limits). Edit the requirement to your vehicle's DOFs.
      - name: fathom allocate (attainable set)
        run: >
          fathom allocate "$SPEC" --attainable --require heave=40,pitch=10
          --json > fathom-out/attainable.json

      # 6. The mission simulated end to end: metrics as JSON, figures as SVG.
      - name: fathom simulate
        run: fathom simulate "$SPEC" "$SCENARIO" --out fathom-out/sim --json > fathom-out/simulate.json

      # Keep every report and figure, also when a gate failed.
      - name: Upload reports
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: fathom-reports
          path: fathom-out/
