//! Recordings in and files out, and nothing else: the C3D, TRC and CSV readers and writers of
//! [`crate::recording::Recording`], the BVH, the reader chosen by the path's extension, and
//! atomic output files. What is done to a recording once read is [`crate::prepare`]'s.

pub mod bvh;
pub mod c3d;
pub mod c3d_rewrite;
pub mod c3d_write;
pub mod channels;
pub mod csv;
pub mod trc;
pub mod upaxis;

use crate::bail;
use crate::error::{Context, Result};
use crate::progress::Progress;
use crate::recording::Recording;
use std::io::Write;
use std::path::Path;

/// Reads a recording, choosing the reader by the file's extension.
pub fn read_recording(path: &Path) -> Result<Recording> {
    read_recording_with(path, crate::progress::QUIET)
}

/// [`read_recording`], showing the reading's progress on `bar` (cleared when done).
pub fn read_recording_with(path: &Path, bar: &dyn Progress) -> Result<Recording> {
    check_file(path)?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let rec = match ext.as_str() {
        "trc" => trc::read(path, bar),
        "c3d" => c3d::read(path, bar),
        "csv" | "tsv" => csv::read(path, bar),
        _ => bail!(
            "{}: unknown format `.{ext}`; fbm reads .c3d, .trc and .csv/.tsv files",
            path.display()
        ),
    };
    bar.finish();
    rec
}

/// Refuses what no reader can read, before choosing one: a path that does not exist, a
/// folder (`fbm batch` is the command for a folder) or an empty file, each said as such (a
/// reader would otherwise report the extension of a folder, or a header byte of nothing).
pub fn check_file(path: &Path) -> Result<()> {
    let meta = match std::fs::metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            bail!("{}: no such file; check the path", path.display())
        }
        Err(e) => {
            return Err(e).with_context(|| format!("{}: cannot read the file", path.display()))
        }
    };
    if meta.is_dir() {
        bail!(
            "{}: is a folder, not a recording; give a .c3d, .trc or .csv/.tsv file in it (fbm batch FOLDER infers every recording in a folder)",
            path.display()
        );
    }
    if meta.is_file() && meta.len() == 0 {
        bail!(
            Format,
            "{}: empty file (0 bytes): it holds no recording; export or copy it again",
            path.display()
        );
    }
    Ok(())
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename, so a
/// reader never sees a half-written file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// [`write_atomic`] of what `write` puts into the temporary file: on any error (creating it,
/// `write` itself, syncing, renaming) the temporary is removed and `path` is left as it was.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> Result<()> {
    // A device, a FIFO or a terminal (`/dev/null`, `/dev/stdout`, a named pipe) is written
    // in place: a rename would replace it with a regular file (as root, even /dev/null).
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() && !meta.is_dir() {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .with_context(|| format!("{}: cannot open it for writing", path.display()))?;
            return write(&mut f)
                .with_context(|| format!("{}: cannot write the file", path.display()));
        }
    }
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        write(&mut f)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("{}: cannot write the file", path.display()));
    }
    Ok(())
}

/// The writer for `path`'s extension (`.trc`, `.c3d`, `.csv`), or an error naming the choices.
pub fn output_format(path: &Path) -> Result<&'static str> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "trc" => Ok("trc"),
        "c3d" => Ok("c3d"),
        "csv" => Ok("csv"),
        _ => bail!(
            "{}: unknown output format `.{ext}`; use .trc, .c3d or .csv",
            path.display()
        ),
    }
}

/// The bytes of `rec` in the format of `path`'s extension (TRC +Y or as recorded, C3D with
/// the default encoding, CSV).
pub fn render_recording(rec: &Recording, path: &Path) -> Result<Vec<u8>> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    Ok(match output_format(path)? {
        "c3d" => c3d_write::render(rec, c3d_write::Encoding::DEFAULT),
        "csv" => csv::render(rec).into_bytes(),
        _ => trc::render(rec, name).into_bytes(),
    })
}

/// The bytes of `rec` for `path`, written over `source` (the file `rec` was read from) when
/// both are C3D ([`c3d_rewrite`]: the source's analog data, parameters, events and other
/// channels kept); otherwise [`render_recording`]. The note says why a C3D source could not
/// be written over and what is then left out.
pub fn render_recording_over(
    rec: &Recording,
    path: &Path,
    source: &Path,
) -> Result<(Vec<u8>, Option<String>)> {
    over_source(rec, path, source, |input, name| {
        c3d_rewrite::rewrite(input, name, rec)
    })
}

/// [`render_recording_over`] for a labelled recording (`fbm label`): written over `source`
/// by [`c3d_rewrite::relabel`], each sample from its `sources` column of the recording read
/// from it.
pub fn render_relabelled_over(
    rec: &Recording,
    sources: &[Option<u32>],
    path: &Path,
    source: &Path,
) -> Result<(Vec<u8>, Option<String>)> {
    over_source(rec, path, source, |input, name| {
        c3d_rewrite::relabel(input, name, rec, sources)
    })
}

/// `rec`'s bytes for `path`: `over(source bytes, source name)` when both are C3D and it
/// succeeds, else [`render_recording`] with a note that says why and what is left out.
fn over_source(
    rec: &Recording,
    path: &Path,
    source: &Path,
    over: impl FnOnce(&[u8], &str) -> Result<Vec<u8>>,
) -> Result<(Vec<u8>, Option<String>)> {
    let is_c3d = |p: &Path| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if !(is_c3d(path) && is_c3d(source)) {
        return Ok((render_recording(rec, path)?, None));
    }
    let input = std::fs::read(source)
        .with_context(|| format!("{}: cannot read the file", source.display()))?;
    match over(&input, &source.display().to_string()) {
        Ok(bytes) => Ok((bytes, None)),
        Err(why) => {
            let note = format!(
                "note: {}: written as a new C3D of the markers only, without the analog data, events and other parameters of the input ({why:#})",
                path.display()
            );
            Ok((render_recording(rec, path)?, Some(note)))
        }
    }
}

/// A recording to label (`fbm label`, `fbm.read(unlabelled=True)`): a C3D file with its
/// unlabelled channels kept ([`c3d::read_with_unlabelled`]), another file as read.
pub fn read_candidates(path: &Path, bar: &dyn Progress) -> Result<Recording> {
    check_file(path)?;
    let is_c3d = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    if is_c3d {
        c3d::read_with_unlabelled(path, bar)
    } else {
        read_recording_with(path, bar)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temporaries(dir: &Path) -> usize {
        std::fs::read_dir(dir)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .ends_with(".tmp")
            })
            .count()
    }

    #[test]
    fn a_writer_error_leaves_the_old_file_and_no_temporary() {
        let dir = std::env::temp_dir().join(format!("fbm-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("model.json");
        std::fs::write(&path, b"old").unwrap();
        let err = write_atomic_with(&path, |f| {
            f.write_all(b"half of the new")?;
            Err(std::io::Error::other("disk full (injected)"))
        })
        .unwrap_err();
        assert!(
            format!("{err:#}").contains("model.json: cannot write the file"),
            "{err:#}"
        );
        assert!(format!("{err:#}").contains("injected"), "{err:#}");
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        assert_eq!(temporaries(&dir), 0);
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_named_pipe_is_written_in_place_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let path = std::env::temp_dir().join(format!("fbm-fifo-{}", std::process::id()));
        let made = std::process::Command::new("mkfifo").arg(&path).status();
        if !made.is_ok_and(|s| s.success()) {
            println!("NOTICE: mkfifo unavailable; named pipe test skipped");
            return;
        }
        let reader = {
            let path = path.clone();
            std::thread::spawn(move || std::fs::read(path).unwrap())
        };
        write_atomic(&path, b"through the pipe").unwrap();
        assert_eq!(reader.join().unwrap(), b"through the pipe");
        let kind = std::fs::metadata(&path).unwrap().file_type();
        assert!(kind.is_fifo(), "still a pipe, not a regular file");
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_read_only_folder_is_an_error_naming_the_file() {
        // /proc takes no new files, even from root (CI runs as root, where a chmod-ed
        // folder would still be writable).
        let path = Path::new("/proc/fbm-model.json");
        if !Path::new("/proc/self").exists() {
            println!("NOTICE: no /proc; read-only folder test skipped");
            return;
        }
        let err = write_atomic(path, b"{}").unwrap_err();
        assert!(
            format!("{err:#}").contains("/proc/fbm-model.json: cannot write"),
            "{err:#}"
        );
        assert!(!path.exists());
    }
}
