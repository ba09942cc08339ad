//! Where and how a study's numbers were made, for the generated pages: the command line, the
//! date, the machine's cores and CPU model, and the rayon threads.

/// What the page's section says about where and how the numbers were made.
#[derive(Clone, Debug)]
pub struct Provenance {
    /// The command line as typed (with `sph` for the program).
    pub command: String,
    /// The date, `YYYY-MM-DD` (UTC).
    pub date: String,
    /// Logical cores (`nproc`).
    pub cores: usize,
    /// The CPU model, where the system says.
    pub cpu: Option<String>,
    /// Rayon worker threads used.
    pub threads: usize,
}

impl Provenance {
    /// The present command line, date and machine.
    pub fn now() -> Self {
        let args: Vec<String> = std::env::args().skip(1).map(|a| quote(&a)).collect();
        Self {
            command: format!("sph {}", args.join(" ")),
            date: today(),
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            cpu: cpu_model(),
            threads: rayon::current_num_threads(),
        }
    }
}

/// Quotes a shell word that needs it.
fn quote(arg: &str) -> String {
    if !arg.is_empty() && arg.chars().all(|c| c.is_ascii_alphanumeric() || "-_=.,/:+".contains(c)) {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', "'\\''"))
    }
}

/// Today's date in UTC, `YYYY-MM-DD`.
fn today() -> String {
    jiff::Timestamp::now().strftime("%Y-%m-%d").to_string()
}

/// The CPU model from /proc/cpuinfo (Linux), if there is one.
fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("model name"))?;
    Some(line.split_once(':')?.1.trim().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_date_is_a_calendar_date() {
        let d = today();
        assert_eq!(d.len(), 10, "{d}");
        assert!(d[..4].parse::<u32>().unwrap() >= 2024 && &d[4..5] == "-" && &d[7..8] == "-", "{d}");
    }

    #[test]
    fn words_are_quoted_only_where_the_shell_needs_it() {
        assert_eq!(quote("--set=simulation.courant=0.3"), "--set=simulation.courant=0.3");
        assert_eq!(quote("it's here"), "'it'\\''s here'");
    }
}
