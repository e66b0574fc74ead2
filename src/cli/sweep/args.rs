//! The raw command-line arguments of `modik sweep` and `modik sweep-merge`.

use std::path::PathBuf;

use clap::{ArgGroup, Args};

use crate::cli::collision_args::CollisionArgs;
use crate::cli::model_args::ModelArgs;
use crate::cli::rules_args::RulesArgs;
use crate::cli::solve::ModeArg;

/// Arguments of `modik sweep`.
#[derive(Debug, Args)]
#[command(group(ArgGroup::new("candidates").required(true).args(["catalog", "robots"])))]
// the sweep moves the obstacles with --base: they are given in the task frame
#[command(mut_arg("obstacles", |a| a.help(
    "Static obstacles in the task frame (RON, see modik-collision's `Obstacles`); --base moves \
     them into the robot's frame with the targets"
)))]
#[command(mut_arg("gravity", |a| a.help(
    "Gravity in the task frame (m/s²) for --static-torque; --base rotates it into each KC's \
     base frame"
).requires("static_torque")))]
#[command(mut_arg("allow_missing_inertials", |a| a.requires("static_torque")))]
pub(crate) struct SweepArgs {
    /// The task: a targets file of `modik solve` (JSON: poses as position + quaternion or
    /// matrix, optional per-pose `lock`).
    #[arg(long, value_name = "FILE.json")]
    pub(crate) targets: PathBuf,
    /// The robot base in the task frame: x, y, z (m), roll, pitch, yaw (rad; degrees with
    /// --degrees). Default: identity.
    #[arg(long, value_name = "X,Y,Z,R,P,Y", allow_hyphen_values = true)]
    pub(crate) base: Option<String>,
    /// Read the --base angles in degrees.
    #[arg(long)]
    pub(crate) degrees: bool,

    /// Candidates: every distinct assembly of this module catalog (with --inventory).
    #[arg(long, value_name = "FILE.ron", requires = "inventory")]
    pub(crate) catalog: Option<PathBuf>,
    /// Modules on the shelf (RON map module → count), with --catalog.
    #[arg(long, value_name = "FILE.ron", requires = "catalog")]
    pub(crate) inventory: Option<PathBuf>,
    #[command(flatten)]
    pub(crate) rules: RulesArgs,
    /// Only the first N assemblies of the enumeration.
    #[arg(long, value_name = "N", requires = "catalog")]
    pub(crate) limit: Option<u64>,
    /// Candidates: these URDF files and/or module assemblies (.ron), in this order.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub(crate) robots: Vec<PathBuf>,

    /// Output folder: points.parquet, kcs.parquet, top.csv, manifest.json (and parts/).
    #[arg(long, value_name = "DIR")]
    pub(crate) out: PathBuf,
    /// Continue the interrupted sweep in --out (same inputs and options).
    #[arg(long)]
    pub(crate) resume: bool,
    /// Run seed; the seed of each (KC, point) is derived from it.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub(crate) seed: u64,
    /// IK mode (as `modik solve --mode`; a sweep's KCs need not decompose, so not
    /// `analytic`: fast mode takes the closed form for every KC that does).
    #[arg(long, value_enum, default_value_t = ModeArg::Fast)]
    pub(crate) mode: ModeArg,
    /// Worker threads (default: one per core). Tables do not depend on it.
    #[arg(long, value_name = "N", value_parser = crate::cli::common::parse_threads)]
    pub(crate) threads: Option<usize>,
    /// Ranking order, lexicographic: keys from reached, min-free, total-free, dof, modules,
    /// mass, min-torque-ok [default: reached,min-free,dof,modules,mass; with
    /// --static-torque reached,min-torque-ok,min-free,dof,modules,mass].
    #[arg(long, value_name = "KEYS")]
    pub(crate) rank: Option<String>,
    /// The best K KCs, found exactly by branch and bound (subtrees of the assembly tree
    /// that cannot enter the top K are not evaluated): the tables then hold those K only.
    /// With --all, sharding or --resume, every KC is evaluated and top.csv has K rows.
    /// [default without --top: every KC, top.csv with 20]
    #[arg(long, value_name = "K")]
    pub(crate) top: Option<usize>,
    /// Evaluate every KC and write the rows of all of them (the exhaustive sweep), also
    /// with --top.
    #[arg(long)]
    pub(crate) all: bool,
    /// Write the URDFs of the best K KCs into DIR/urdf/.
    #[arg(long, value_name = "K")]
    pub(crate) export_top: Option<usize>,
    /// Heat map of the --top KCs × task points (collision-free counts), SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub(crate) report: Option<PathBuf>,
    /// Write the 3-D viewer of the --top KCs: the ranking, the heat map, and each KC's robot
    /// at every task point with its solutions (one self-contained HTML page).
    #[arg(long, value_name = "FILE.html")]
    pub(crate) html: Option<PathBuf>,
    /// Overwrite an existing --report or --html file.
    #[arg(long)]
    pub(crate) force: bool,
    /// This process's shard (default: $SLURM_ARRAY_TASK_ID − $SLURM_ARRAY_TASK_MIN, or
    /// $JOB_COMPLETION_INDEX, else 0).
    #[arg(long, value_name = "I")]
    pub(crate) shard_index: Option<u64>,
    /// Number of shards (default: $SLURM_ARRAY_TASK_COUNT, else 1).
    #[arg(long, value_name = "N")]
    pub(crate) shard_count: Option<u64>,
    /// KCs per chunk (part file, resume and shard unit).
    #[arg(long, value_name = "N", default_value_t = 256)]
    pub(crate) chunk_size: u64,
    /// Entries of the IK cache ((chain, point) pairs).
    #[arg(long, value_name = "N", default_value_t = 16_384)]
    pub(crate) cache_entries: usize,
    /// KCs spread evenly over the stream that --top evaluates before its walk, so that the
    /// walk prunes against a good K-th best from the start (default: one in 1000 of the
    /// stream, at most 1048576; 0: none). The answer does not depend on it.
    #[arg(long, value_name = "N")]
    pub(crate) search_sample: Option<u64>,
    /// Filter stage 4: the gravity torque at each collision-free solution (URDF inertials)
    /// within every joint's URDF effort limit, counted in the `torque_ok` columns.
    #[arg(long)]
    pub(crate) static_torque: bool,
    /// The dynamics model of --static-torque (as `modik torque`).
    #[command(flatten)]
    pub(crate) model: ModelArgs,
    /// Write 0 in the `seconds` column: two runs' tables are then byte-identical.
    #[arg(long)]
    pub(crate) deterministic_timings: bool,
    /// The collision options of `modik solve` (one definition); the allowed-collision matrix
    /// is sampled per KC (`--acm-samples`, `--acm-seed`), so `--acm` is refused.
    #[command(flatten)]
    pub(crate) collision: CollisionArgs,
}

/// Arguments of `modik sweep-merge`.
#[derive(Debug, Args)]
pub(crate) struct SweepMergeArgs {
    /// Output folder of the merged tables (missing or empty).
    pub(crate) out: PathBuf,
    /// The --out folders of every shard.
    #[arg(required = true)]
    pub(crate) shards: Vec<PathBuf>,
    /// Heat map of the top KCs × task points, SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub(crate) report: Option<PathBuf>,
    /// Write the 3-D viewer of the top KCs (as `modik view --sweep OUT`): the KCs whose URDFs
    /// a shard exported open at the task points.
    #[arg(long, value_name = "FILE.html")]
    pub(crate) html: Option<PathBuf>,
    /// Overwrite an existing --report or --html file.
    #[arg(long)]
    pub(crate) force: bool,
}
