//! The command line: the clap types of `aeroctl` (what each subcommand takes); the bodies
//! are in `commands/`, one file per subcommand.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use sweep_cli::sweep;

#[derive(Parser)]
#[command(
    name = "aeroctl",
    version,
    about = "Low-order H2/H∞ controller design for aeroelastic vibration suppression: \
             nonlinear beam FEM, ARX identification, H∞ synthesis, sampled-data validation"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Options every command takes.
#[derive(Args, Clone)]
pub struct Common {
    /// Scenario: a built-in case (harmonic, flutter, panel) or a path to a TOML file.
    #[arg(long, default_value = "harmonic")]
    pub case: String,
    /// Override any scenario key, e.g. --set beam.elements=40 (repeatable; value `none` removes a key).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Print machine-readable JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Folder for output files (written as a set: all of them or none).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run past the default work budget (sizes whose estimated work exceeds it are refused;
    /// estimated memory beyond what the machine has is always refused).
    #[arg(long)]
    pub yes: bool,
}

/// The subcommands. Each variant's arguments are a struct below, with a plain comment: a doc
/// comment on an `Args` struct would replace the variant's text as the subcommand's about.
#[derive(Subcommand)]
pub enum Command {
    /// Natural frequencies (Hz) of the beam, with the analytic values of its boundary condition beside them.
    Modes(ModesArgs),
    /// Linear flutter boundary: critical λ, flutter frequency, eigenvalue trace vs λ.
    Flutter(FlutterArgs),
    /// Sampled-data simulation of the nonlinear FEM, open loop or closed with --controller;
    /// writes simulate.csv (t,y,u,w, and lambda with aero.lambda_schedule) to --out.
    Simulate(SimulateArgs),
    /// Random-input experiment on the FEM + ARX order sweep; writes identification.csv (k,u,y) to --out.
    Identify(IdentifyArgs),
    /// ARX order sweep on user data (CSV with columns u,y or k,u,y).
    Arx(ArxArgs),
    /// Identify the model, then synthesize the H∞ controller; writes controller.json to --out.
    Design(DesignArgs),
    /// H∞ synthesis on any generalized plant given as JSON (A, B, C, D row lists, dt; dt = 0 is
    /// continuous); the last --ncon inputs are u, the last --nmeas outputs are y, u = K y.
    Hinfsyn(HinfsynArgs),
    /// H2-optimal (LQG) synthesis on a generalized plant JSON (as hinfsyn): discrete by the
    /// SB10ED formulas, continuous (dt = 0) by two CAREs; prints the verified H2 and H∞ norms.
    H2syn(H2synArgs),
    /// Fixed-order H∞ synthesis over one or more generalized plant JSON files (repeat
    /// --plant): one controller of --order states minimizing the largest closed-loop H∞ norm.
    Hinfstruct(HinfstructArgs),
    /// Performance limits of the exact ZOH linearized FEM over actuator × sensor locations:
    /// unstable poles, non-minimum-phase zeros, lower bounds on ‖S‖∞ and ‖T‖∞, the best
    /// placements; writes limits.csv, limits.svg and limits.json to --out.
    Limits(LimitsArgs),
    /// Gain schedule over aero.lambda: controllers designed on the reduced linearized FEM where
    /// the running one fails, switched piecewise constant in lambda, each grid point checked on
    /// the full linearized FEM (stable, ||S||inf <= 2 max(1, bound)); writes schedule.json and
    /// schedule_check.csv to --out (`simulate` and `flutter --controller` accept schedule.json).
    Schedule(ScheduleArgs),
    /// Sweep any scenario keys over a grid, in parallel and resumable; one JSON line per case
    /// appended to --out (default results/sweep.jsonl) in case order.
    Sweep(SweepArgs),
    /// The main job: both paper cases end to end, every claim beside the measured value;
    /// writes report.md, results.json and the CSV behind each figure to --out (default results/).
    Reproduce(ReproduceArgs),
    /// Print the fully resolved scenario (every key) as TOML.
    ShowScenario(ShowScenarioArgs),
}

// `aeroctl schedule`
#[derive(Args)]
pub struct ScheduleArgs {
    #[command(flatten)]
    pub common: Common,
    /// Largest λ the schedule covers (the check grid is 0, step, …, lambda-max).
    #[arg(long, default_value_t = 750.0, allow_negative_numbers = true)]
    pub lambda_max: f64,
    /// Step of the frozen-λ check grid, in (0, 5].
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub step: f64,
}

// `aeroctl limits`
#[derive(Args)]
pub struct LimitsArgs {
    #[command(flatten)]
    pub common: Common,
    /// Actuator locations x_c (m), comma-separated, each in (0, L].
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.6,0.7,0.8,0.9,1.0")]
    pub actuators: Vec<f64>,
    /// Sensor locations x* (m), comma-separated, each in (0, L].
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0"
    )]
    pub sensors: Vec<f64>,
    /// Dowell's lambda values, comma-separated: the bounds at each (aero.lambda set to it),
    /// limits.csv with a lambda column, and the placements best at their worst lambda.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub lambdas: Option<Vec<f64>>,
}

// `aeroctl modes`
#[derive(Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub common: Common,
    /// Number of modes.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub count: usize,
}

// `aeroctl flutter`
#[derive(Args)]
pub struct FlutterArgs {
    #[command(flatten)]
    pub common: Common,
    /// Largest λ of the trace.
    #[arg(long, default_value_t = 400.0, allow_negative_numbers = true)]
    pub lambda_max: f64,
    /// Number of λ points in the trace.
    #[arg(long, default_value_t = 81, allow_negative_numbers = true)]
    pub points: usize,
    /// Closed-loop flutter analysis with this controller (JSON of `aeroctl design`): the
    /// sampled-data loop over λ (the grid then reaches at least twice the scenario's λ),
    /// closed-loop critical λ and robust flutter speed (disk margins 6 dB / 45°). With a
    /// schedule (`aeroctl schedule`): its frozen-λ check on the grid of --lambda-max and
    /// --points (step at most 5).
    #[arg(long, value_name = "FILE")]
    pub controller: Option<PathBuf>,
}

// `aeroctl simulate`
#[derive(Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub common: Common,
    /// Controller JSON (A, B, C, D, dt) as written by `aeroctl design`, or a gain schedule
    /// of `aeroctl schedule` (the controller of λ(t) runs).
    #[arg(long)]
    pub controller: Option<PathBuf>,
}

// `aeroctl identify`
#[derive(Args)]
pub struct IdentifyArgs {
    #[command(flatten)]
    pub common: Common,
}

// `aeroctl arx`
#[derive(Args)]
pub struct ArxArgs {
    /// CSV file with a header and columns u,y (or k,u,y).
    #[arg(long)]
    pub data: PathBuf,
    /// Orders to sweep: N, A..B or A..=B (inclusive).
    #[arg(long, default_value = "1..15")]
    pub orders: String,
    /// Sample time of the data, s.
    #[arg(long, default_value_t = 5e-3, allow_negative_numbers = true)]
    pub dt: f64,
    /// Fraction of the record held out (at the end) for free-run validation; 0 = none.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub validation_fraction: f64,
    /// Order selection rule: paper, min-one-step, min-validation, aic.
    #[arg(long, default_value = "paper")]
    pub select: String,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Run past the default work budget.
    #[arg(long)]
    pub yes: bool,
}

// `aeroctl design`
#[derive(Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub common: Common,
    /// Design from a saved identification (`identification.json` of `aeroctl identify
    /// --out`) instead of running the experiment; the scenario's `[synthesis]` applies.
    #[arg(long, value_name = "FILE")]
    pub identification: Option<PathBuf>,
    /// Keep a controller designed on the reduced linearized FEM although it destabilizes the
    /// full linearized FEM at the scenario's condition, or one designed over
    /// `synthesis.robust_over` although it destabilizes the full linearized FEM at a point of
    /// that envelope's check grid (both refused by default).
    #[arg(long)]
    pub allow_unstable_full_model: bool,
    /// Start the fixed-order search from this controller too (a `controller.json` of an earlier
    /// design with synthesis.controller_order states, e.g. over a smaller envelope; round 1's
    /// search when refined). identification.method = linearized and synthesis.method =
    /// fixed-order only.
    #[arg(long, value_name = "FILE")]
    pub start: Option<PathBuf>,
}

// The partition of a generalized plant (hinfsyn, h2syn, hinfstruct): the last `nmeas` outputs
// are the measurements y, the last `ncon` inputs the controls u.
#[derive(Args)]
pub struct Partition {
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub nmeas: usize,
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub ncon: usize,
}

// The outputs of a design on plant files (hinfsyn, h2syn, hinfstruct).
#[derive(Args)]
pub struct DesignOutput {
    /// Print the design as JSON (the controller A, B, C, D, dt and its closed-loop norms)
    /// instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Folder for controller.json.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

// `aeroctl hinfsyn`
#[derive(Args)]
pub struct HinfsynArgs {
    #[arg(long)]
    pub plant: PathBuf,
    #[command(flatten)]
    pub partition: Partition,
    /// riccati or lmi.
    #[arg(long, default_value = "riccati")]
    pub method: String,
    /// Singular plants (D12 or D21 rank deficient): auto (exact shift, else an
    /// epsilon series verified on the plant as given, else the LMI), none, shift, or
    /// epsilon=VALUE.
    #[arg(long, default_value = "auto")]
    pub regularization: String,
    /// Relative tolerance of the γ bisection.
    #[arg(long, default_value_t = 1e-6, allow_negative_numbers = true)]
    pub rel_tol: f64,
    /// hinf (minimize the H∞ norm) or h2-hinf (minimize the H2 norm subject to the H∞ norm
    /// <= --gamma, or <= (1 + --relaxation) gamma_opt; discrete plants).
    #[arg(long, default_value = "hinf")]
    pub objective: String,
    #[command(flatten)]
    pub bound: BoundArgs,
    #[command(flatten)]
    pub output: DesignOutput,
    /// Run past the default work budget.
    #[arg(long)]
    pub yes: bool,
}

/// The H∞ bound of `--objective h2-hinf` (`aeroctl hinfsyn`, `aeroctl hinfstruct`).
#[derive(Args)]
pub struct BoundArgs {
    /// h2-hinf: the H∞ bound.
    #[arg(long, allow_negative_numbers = true)]
    pub gamma: Option<f64>,
    /// h2-hinf: δ of the bound (1 + δ) γ (when --gamma is not given; default 0.1), γ = γ_opt
    /// (hinfsyn) or the fixed-order H∞ design's γ at the same order (hinfstruct).
    #[arg(long, allow_negative_numbers = true)]
    pub relaxation: Option<f64>,
}

// `aeroctl h2syn`
#[derive(Args)]
pub struct H2synArgs {
    #[arg(long)]
    pub plant: PathBuf,
    #[command(flatten)]
    pub partition: Partition,
    #[command(flatten)]
    pub output: DesignOutput,
}

// `aeroctl hinfstruct`
#[derive(Args)]
pub struct HinfstructArgs {
    /// A generalized plant JSON (repeat for a multi-model design).
    #[arg(long, required = true)]
    pub plant: Vec<PathBuf>,
    /// Controller states (0: static output feedback).
    #[arg(long, allow_negative_numbers = true)]
    pub order: usize,
    #[command(flatten)]
    pub partition: Partition,
    /// Random starts beside the reduced full-order ones.
    #[arg(long, default_value_t = 5, allow_negative_numbers = true)]
    pub random_starts: usize,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Iterations per start (default: the library's, `hinf::HinfstructOptions`).
    #[arg(long, default_value_t = hinf::HinfstructOptions::default().max_iterations, allow_negative_numbers = true)]
    pub max_iterations: usize,
    /// hinf (minimize max_i ||T_i||_inf), h2 (minimize max_i ||T_i||_2) or h2-hinf (minimize
    /// max_i ||T_i||_2 subject to max_i ||T_i||_inf <= --gamma, or <= (1 + --relaxation) times
    /// the fixed-order H∞ design's gamma at the same order).
    #[arg(long, default_value = "hinf")]
    pub objective: String,
    #[command(flatten)]
    pub bound: BoundArgs,
    #[command(flatten)]
    pub output: DesignOutput,
    /// Run past the default work budget.
    #[arg(long)]
    pub yes: bool,
}

// `aeroctl sweep`
#[derive(Args)]
pub struct SweepArgs {
    /// Base scenario: harmonic, flutter, panel or FILE.toml.
    #[arg(long, default_value = "harmonic")]
    pub case: String,
    /// Overrides applied to every case (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// An axis: key=v1,v2,... or key=a..b (integers); repeat for a product grid.
    #[arg(long = "grid", value_name = "KEY=VALUES", required = true)]
    pub grid: Vec<String>,
    /// What each case computes.
    #[arg(long, value_enum, default_value = "pipeline")]
    pub stage: sweep::Stage,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Grids larger than this need --yes.
    #[arg(long, default_value_t = 1000)]
    pub max_cases: usize,
    /// Run at most N of the cases not yet in --out, then stop (the same command resumes).
    #[arg(long, value_name = "N")]
    pub limit: Option<usize>,
    #[arg(long)]
    pub yes: bool,
    #[arg(long, default_value = "results/sweep.jsonl")]
    pub out: PathBuf,
}

// `aeroctl reproduce`
#[derive(Args)]
pub struct ReproduceArgs {
    /// harmonic, flutter, all (the paper's two cases) or envelope (flutter control over λ ∈ [0, 750]:
    /// placement limits, the near-limit design, the gain schedule and the λ ramp; issue 26).
    #[arg(long, default_value = "all")]
    pub case: String,
    /// Override any scenario key in both cases (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Print results.json on stdout too.
    #[arg(long)]
    pub json: bool,
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Run past the default work budget.
    #[arg(long)]
    pub yes: bool,
}

// `aeroctl show-scenario`
#[derive(Args)]
pub struct ShowScenarioArgs {
    #[command(flatten)]
    pub common: Common,
}
