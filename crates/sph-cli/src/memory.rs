//! How much memory a run may take, known before it allocates its particles: the least of the
//! machine's available memory (`MemAvailable` of /proc/meminfo), the room left under its cgroup's
//! `memory.max`, under the address-space limit (`ulimit -v`) and under `--memory-limit`; and the
//! sizes a person types (`4G`, `500M`).

use std::path::Path;

/// A limit on the memory of this process and where it comes from, for the message.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    /// Bytes.
    pub bytes: f64,
    /// Where it comes from: `--memory-limit`, `the machine's available memory`, ...
    pub source: &'static str,
}

/// The least of the limits this process knows of (`option` is `--memory-limit`), or `None`
/// where it knows of none (no /proc).
pub fn limit(option: Option<f64>) -> Option<Limit> {
    let mut limits = Vec::new();
    if let Some(bytes) = option {
        limits.push(Limit { bytes, source: "--memory-limit" });
    }
    if let Some(kib) = proc_field("/proc/meminfo", "MemAvailable:") {
        limits.push(Limit {
            bytes: kib * 1024.0,
            source: "the machine's available memory, MemAvailable in /proc/meminfo",
        });
    }
    if let Some(bytes) = cgroup_room() {
        limits.push(Limit { bytes, source: "what is left under this cgroup's memory.max" });
    }
    if let Some(bytes) = address_space_room() {
        limits.push(Limit {
            bytes,
            source: "what is left under this process's address-space limit, ulimit -v",
        });
    }
    limits.into_iter().min_by(|a, b| a.bytes.total_cmp(&b.bytes))
}

/// A size in bytes from `4G`, `500M`, `1.5GiB`, `2048` (powers of 1024, as `ulimit` and
/// `free` count; `B`, `iB` and lower case accepted).
pub fn parse_size(text: &str) -> Result<f64, String> {
    let t = text.trim();
    let split =
        t.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == 'E')).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let unit = unit.trim().to_ascii_uppercase();
    let unit = unit.trim_end_matches("IB").trim_end_matches('B');
    let scale = match unit {
        "" => 1.0,
        "K" => 1024.0,
        "M" => 1024.0_f64.powi(2),
        "G" => 1024.0_f64.powi(3),
        "T" => 1024.0_f64.powi(4),
        _ => return Err(format!("`{text}` is not a size: give a number and a unit, such as 4G or 500M")),
    };
    match number.parse::<f64>() {
        Ok(n) if n > 0.0 && n.is_finite() => Ok(n * scale),
        _ => Err(format!("`{text}` is not a size: give a positive number and a unit, such as 4G or 500M")),
    }
}

/// This process's peak resident set so far (`VmHWM` of /proc/self/status), bytes.
pub fn peak() -> Option<f64> {
    proc_field("/proc/self/status", "VmHWM:").map(|kib| kib * 1024.0)
}

/// A field of a /proc file in KiB (`MemAvailable:` of /proc/meminfo, `VmSize:` of
/// /proc/self/status).
fn proc_field(path: &str, name: &str) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    let line = text.lines().find(|l| l.starts_with(name))?;
    line[name.len()..].split_whitespace().next()?.parse().ok()
}

/// `memory.max` less `memory.current` of this process's cgroup (v2), where it has a limit.
fn cgroup_room() -> Option<f64> {
    let cgroup = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let path = cgroup.lines().find_map(|l| l.strip_prefix("0::"))?.trim();
    let dir = Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok()?.trim().parse::<f64>().ok();
    let max = read("memory.max")?; // "max" (no limit) does not parse
    Some((max - read("memory.current").unwrap_or(0.0)).max(0.0))
}

/// The address-space limit (the soft `Max address space` of /proc/self/limits) less what the
/// process maps already (`VmSize`), where there is a limit.
fn address_space_room() -> Option<f64> {
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
    let soft: f64 = line["Max address space".len()..].split_whitespace().next()?.parse().ok()?;
    let mapped = proc_field("/proc/self/status", "VmSize:").unwrap_or(0.0) * 1024.0;
    Some((soft - mapped).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(parse_size("4G"), Ok(4.0 * 1024.0 * 1024.0 * 1024.0));
        assert_eq!(parse_size("500M"), Ok(500.0 * 1024.0 * 1024.0));
        assert_eq!(parse_size("1.5GiB"), Ok(1.5 * 1024.0 * 1024.0 * 1024.0));
        assert_eq!(parse_size("64kb"), Ok(64.0 * 1024.0));
        assert_eq!(parse_size("2048"), Ok(2048.0));
        assert!(parse_size("4X").is_err() && parse_size("-1G").is_err() && parse_size("G").is_err());
    }

    #[test]
    fn the_machine_has_a_limit() {
        let l = limit(None).expect("Linux has /proc/meminfo");
        assert!(l.bytes > 0.0, "{l:?}");
        assert_eq!(limit(Some(1.0)).map(|l| l.source), Some("--memory-limit"));
    }
}
