//! The process's memory as the kernel sees it.

/// Resident set size in bytes: `/proc/self/statm` field 2 (pages) times the page size.
/// None where /proc is not available.
pub fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    (page > 0).then(|| pages * page as u64)
}

#[cfg(test)]
mod tests {
    #[test]
    fn rss_is_positive_and_grows_with_touched_memory() {
        let before = super::rss_bytes().expect("/proc/self/statm");
        assert!(before > 0);
        // Touch 64 MiB: RSS must see at least most of it.
        let v = vec![1u8; 64 << 20];
        let after = super::rss_bytes().unwrap();
        assert!(v.iter().step_by(4096).all(|&b| b == 1));
        assert!(after >= before + (48 << 20), "{before} -> {after}");
    }
}
