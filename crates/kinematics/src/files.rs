//! Reading input files with a size bound: a path naming a device, a FIFO or a huge file
//! (for instance a plan whose `robot.urdf` says `/dev/zero`) gets an error instead of an
//! unbounded read.

use std::io::Read;
use std::path::Path;

/// Largest robot, sidecar or scenario file read (bytes).
pub const MAX_MODEL_FILE_BYTES: u64 = 16 << 20;

/// Reads a regular file of at most `max_bytes` bytes as UTF-8 text.
pub fn read_text_file(path: &Path, max_bytes: u64) -> Result<String, String> {
    String::from_utf8(read_file(path, max_bytes)?)
        .map_err(|_| "stream did not contain valid UTF-8".to_string())
}

/// Reads a regular file of at most `max_bytes` bytes.
pub fn read_file(path: &Path, max_bytes: u64) -> Result<Vec<u8>, String> {
    // Checked before opening: opening a FIFO for reading blocks until a writer appears.
    if !std::fs::metadata(path)
        .map_err(|e| e.to_string())?
        .is_file()
    {
        return Err("not a regular file".into());
    }
    let file = open_without_blocking(path).map_err(|e| e.to_string())?;
    // Checked again on what was opened, in case the path was swapped in between.
    let meta = file.metadata().map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > max_bytes {
        return Err(format!(
            "{} bytes is larger than the {max_bytes} bytes accepted",
            meta.len()
        ));
    }
    let mut bytes = Vec::new();
    // take(): the file may grow after the size check.
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!("larger than the {max_bytes} bytes accepted"));
    }
    Ok(bytes)
}

/// Opens for reading; on Unix with O_NONBLOCK, so that even a FIFO swapped in after the
/// check does not block the open (regular files ignore the flag).
fn open_without_blocking(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    options.open(path)
}

/// [`read_text_file`] of a robot file, with its errors as [`crate::ModelError::Io`].
pub(crate) fn read_model_file(path: &Path) -> Result<String, crate::ModelError> {
    read_text_file(path, MAX_MODEL_FILE_BYTES).map_err(|reason| crate::ModelError::Io {
        file: path.display().to_string(),
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_oversize_files_are_refused() {
        let dir = std::env::temp_dir().join(format!("zmpath-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("a.txt");
        std::fs::write(&f, "0123456789").unwrap();
        assert_eq!(read_text_file(&f, 10).unwrap(), "0123456789");
        assert!(read_text_file(&f, 9).unwrap_err().contains("larger than"));
        assert_eq!(read_text_file(&dir, 10).unwrap_err(), "not a regular file");
        assert_eq!(
            read_text_file(Path::new("/dev/zero"), 10).unwrap_err(),
            "not a regular file"
        );
        assert!(read_text_file(&dir.join("missing"), 10).is_err());
        // A FIFO with no writer: refused at once instead of blocking.
        let fifo = dir.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            assert_eq!(read_text_file(&fifo, 10).unwrap_err(), "not a regular file");
        }
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(read_text_file(&f, 10).is_err(), "not UTF-8");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
