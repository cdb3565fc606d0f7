//! One module per subcommand group; each has `Args` (clap) and `run(Args) -> anyhow::Result<ExitCode>`.

pub mod ablate;
pub mod calibrate;
pub mod compare;
pub mod plan;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod walk;
