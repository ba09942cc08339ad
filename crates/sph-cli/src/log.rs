//! `run.log` in a run's output directory: what the run printed, for whoever looks at the output
//! later (as LAMMPS's `log.lammps` and DualSPHysics' `Run.out` are). It opens with the command
//! line, the version, the start time and the case's path, then holds every warning and message,
//! a thermo line every few seconds and the end-of-run summary. Lines said before the directory
//! exists (the header, a warning about `--threads`) wait until it does; a restart appends.

use std::fs;
use std::io::{self, Write};
use std::path::Path;

use crate::run::LOG_FILE;

/// The log of one invocation: pending lines until [`RunLog::open`], then the file.
#[derive(Debug, Default)]
pub struct RunLog {
    file: Option<fs::File>,
    pending: Vec<String>,
    /// Whether this invocation keeps a log at all (the study commands do not).
    on: bool,
}

impl RunLog {
    /// A log that records nothing.
    pub fn none() -> Self {
        Self::default()
    }

    /// A log opening with the command line `args`, the version, the start time and `what` (the
    /// case's path, or the directory restarted).
    pub fn header(args: &[String], what: String) -> Self {
        let command: Vec<String> = args
            .iter()
            .enumerate()
            .map(|(k, a)| if k == 0 { "sph".to_string() } else { quoted(a) })
            .collect();
        let started = jiff::Timestamp::now().strftime("%Y-%m-%d %H:%M:%S UTC").to_string();
        let pending = vec![
            format!("sph {} started {started}", env!("CARGO_PKG_VERSION")),
            format!("command: {}", command.join(" ")),
            what,
        ];
        Self { file: None, pending, on: true }
    }

    /// Adds `line` (written at once if the file is open).
    pub fn line(&mut self, line: &str) {
        if !self.on {
            return;
        }
        match &mut self.file {
            Some(file) => {
                // A log that cannot be written must not stop the run: its lines also went to
                // the console.
                let _ = writeln!(file, "{line}");
            }
            None => self.pending.push(line.to_string()),
        }
    }

    /// Opens `dir/run.log`, new (`fresh`) or appended to (a restart), and writes the pending lines.
    pub fn open(&mut self, dir: &Path, fresh: bool) -> io::Result<()> {
        if !self.on {
            return Ok(());
        }
        let path = dir.join(LOG_FILE);
        let mut file = if fresh {
            fs::File::create(&path)?
        } else {
            let mut f = fs::OpenOptions::new().create(true).append(true).open(&path)?;
            writeln!(f)?;
            f
        };
        for line in self.pending.drain(..) {
            writeln!(file, "{line}")?;
        }
        self.file = Some(file);
        Ok(())
    }
}

/// An argument as a shell would need it: as it is, or in single quotes.
fn quoted(arg: &str) -> String {
    let plain = !arg.is_empty() && arg.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pending_lines_are_written_when_the_directory_exists() {
        let dir = tempfile::tempdir().expect("tempdir");
        let args = ["/x/sph".to_string(), "cases/sod.toml".to_string(), "--set".into(), "a=\"b c\"".into()];
        let mut log = RunLog::header(&args, "case: cases/sod.toml".into());
        log.line("warning: early");
        log.open(dir.path(), true).expect("open");
        log.line("late");
        let text = fs::read_to_string(dir.path().join(LOG_FILE)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("sph ") && lines[0].contains("started"), "{text}");
        assert_eq!(lines[1], "command: sph cases/sod.toml --set 'a=\"b c\"'");
        assert_eq!(&lines[2..], ["case: cases/sod.toml", "warning: early", "late"]);
        let mut none = RunLog::none();
        none.line("nothing");
        none.open(dir.path(), true).expect("open");
        assert_eq!(
            fs::read_to_string(dir.path().join(LOG_FILE)).unwrap(),
            text,
            "RunLog::none writes nothing"
        );
    }
}
