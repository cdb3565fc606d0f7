//! One module per subcommand group; each has `Args` (clap) and `run(Args) -> anyhow::Result<ExitCode>`.

pub mod ablate;
pub mod args;
pub mod calibrate;
pub mod compare;
pub mod merge;
pub mod plan;
pub mod progress;
pub mod record;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod sim;
pub mod study;
pub mod sweep;
pub mod walk;

/// The error and its causes on one line, each said once: a cause whose text the message already
/// holds (a library error that prints its source, wrapped again) is not repeated.
pub fn error_text(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

#[cfg(test)]
mod tests {
    #[derive(Debug, thiserror::Error)]
    enum Outer {
        #[error("planning: {0}")]
        Planner(#[from] Inner),
    }

    #[derive(Debug, thiserror::Error)]
    #[error("target `t`: no feasible standing position found")]
    struct Inner;

    #[test]
    fn a_cause_printed_by_its_wrapper_is_not_repeated() {
        let e = anyhow::Error::from(Outer::from(Inner)).context("MIP trial");
        assert_eq!(
            super::error_text(&e),
            "MIP trial: planning: target `t`: no feasible standing position found"
        );
        let plain = anyhow::Error::from(Inner).context("planning failed");
        assert_eq!(
            super::error_text(&plain),
            "planning failed: target `t`: no feasible standing position found"
        );
    }
}
