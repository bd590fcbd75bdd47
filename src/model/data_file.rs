//! The data files a parameter names (`rail.profile`, `track.route`): read once, bounded, and only
//! when regular. Their data then travel with the FMU state, so a restore reads no file.

use std::io::Read;

/// The whole of a regular file of at most `cap` bytes, or why not (a phrase that follows the
/// file's name: "is not a regular file ..."). Opened without blocking (a FIFO would block its
/// open until a writer came), checked to be a regular file on the open descriptor (so it cannot
/// be swapped between a check and the open), and read through a reader that stops after the cap
/// even if the file grows meanwhile.
pub fn read_regular_file(path: &str, cap: u64) -> Result<Vec<u8>, String> {
    use std::os::unix::fs::OpenOptionsExt;
    let cannot = |e: std::io::Error| format!("cannot be read ({e})");
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(cannot)?;
    let meta = file.metadata().map_err(cannot)?;
    if !meta.is_file() {
        return Err("is not a regular file (a FIFO, device or directory is never read)".into());
    }
    let too_big = || format!("is larger than the cap of {} MiB", cap >> 20);
    if meta.len() > cap {
        return Err(too_big());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(cap + 1).read_to_end(&mut bytes).map_err(cannot)?;
    if bytes.len() as u64 > cap {
        return Err(too_big());
    }
    Ok(bytes)
}

/// The text of a file's bytes (UTF-8, a byte-order mark dropped), or why not, naming the line.
pub fn text(bytes: &[u8]) -> Result<&str, String> {
    let bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        format!("is not UTF-8 text (line {line})")
    })
}
