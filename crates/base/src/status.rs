//! How a run ended: the status every model reports and every result row records.

/// How a run ended. Everything but `Ok` keeps its message in the result row.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    Ok,
    /// A stage hit its time limit before the rest rule held.
    NotSettled,
    /// Nothing remained to measure.
    NoHeap,
    /// A stability guard tripped (non-finite state, overlap, energy rising).
    Unstable,
    /// The run exceeded the runner's `--run-timeout` or was cancelled.
    Timeout,
    /// Any other error (bad derived input, model failure).
    Failed,
}

impl Status {
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::NotSettled => "not_settled",
            Status::NoHeap => "no_heap",
            Status::Unstable => "unstable",
            Status::Timeout => "timeout",
            Status::Failed => "failed",
        }
    }

    pub fn parse(s: &str) -> Option<Status> {
        Some(match s {
            "ok" => Status::Ok,
            "not_settled" => Status::NotSettled,
            "no_heap" => Status::NoHeap,
            "unstable" => Status::Unstable,
            "timeout" => Status::Timeout,
            "failed" => Status::Failed,
            _ => return None,
        })
    }
}
