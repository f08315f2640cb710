//! Where a vehicle's files come from: a directory on disk or the copy compiled into the binary.

use std::path::{Path, PathBuf};

use crate::error::InputError;

/// The files of the paper's vehicle, compiled in so the default runs from any directory.
const PAPER_FILES: &[(&str, &str)] = &[
    (
        "vehicle.toml",
        include_str!("../../../../data/paper/vehicle.toml"),
    ),
    (
        "thrust_stage1.csv",
        include_str!("../../../../data/paper/thrust_stage1.csv"),
    ),
    (
        "throttle_stage2.csv",
        include_str!("../../../../data/paper/throttle_stage2.csv"),
    ),
    (
        "pitch_program.csv",
        include_str!("../../../../data/paper/pitch_program.csv"),
    ),
    (
        "aero_full.csv",
        include_str!("../../../../data/paper/aero_full.csv"),
    ),
    (
        "aero_upper.csv",
        include_str!("../../../../data/paper/aero_upper.csv"),
    ),
    (
        "aero_tumbling.csv",
        include_str!("../../../../data/paper/aero_tumbling.csv"),
    ),
    (
        "paper_table2.csv",
        include_str!("../../../../data/paper/paper_table2.csv"),
    ),
    (
        "control_gains.csv",
        include_str!("../../../../data/paper/control_gains.csv"),
    ),
    (
        "cutoff_gains.csv",
        include_str!("../../../../data/paper/cutoff_gains.csv"),
    ),
    (
        "lateral_nominal.csv",
        include_str!("../../../../data/paper/lateral_nominal.csv"),
    ),
    (
        "booster_separation_motor.csv",
        include_str!("../../../../data/paper/booster_separation_motor.csv"),
    ),
    (
        "retro_motor.csv",
        include_str!("../../../../data/paper/retro_motor.csv"),
    ),
    (
        "payload_retro_motor.csv",
        include_str!("../../../../data/paper/payload_retro_motor.csv"),
    ),
];

/// A set of files a vehicle is read from; table paths are relative to the vehicle file.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum Source {
    /// A vehicle file on disk; its tables are beside it.
    Dir {
        /// The vehicle file as the user named it.
        vehicle_file: PathBuf,
    },
    /// The embedded paper vehicle.
    Embedded,
    /// A vehicle file's text held in memory (named `<string>` in messages); its tables are
    /// read from `base_dir`.
    Text {
        /// The TOML text.
        text: std::sync::Arc<str>,
        /// The directory the tables it names are relative to.
        base_dir: PathBuf,
    },
}

/// How a vehicle file given as text is named in messages (as Python names code given as text).
pub const TEXT_NAME: &str = "<string>";

impl Source {
    /// The vehicle file on disk.
    pub fn file(path: impl AsRef<Path>) -> Self {
        Source::Dir {
            vehicle_file: path.as_ref().to_path_buf(),
        }
    }

    /// A vehicle file's text; the tables it names are relative to `base_dir`.
    pub fn text(text: &str, base_dir: impl AsRef<Path>) -> Self {
        Source::Text {
            text: text.into(),
            base_dir: base_dir.as_ref().to_path_buf(),
        }
    }

    /// How the vehicle file is named in messages.
    pub fn vehicle_name(&self) -> String {
        match self {
            Source::Dir { vehicle_file } => vehicle_file.display().to_string(),
            Source::Embedded => "<embedded>/paper/vehicle.toml".to_string(),
            Source::Text { .. } => TEXT_NAME.to_string(),
        }
    }

    /// How a table named `rel` in the vehicle file is named in messages.
    pub fn display(&self, rel: &str) -> String {
        match self {
            Source::Dir { vehicle_file } => {
                let dir = vehicle_file.parent().unwrap_or(Path::new(""));
                dir.join(rel).display().to_string()
            }
            Source::Embedded if Path::new(rel).is_absolute() => rel.to_string(),
            Source::Embedded => format!("<embedded>/paper/{rel}"),
            Source::Text { base_dir, .. } => base_dir.join(rel).display().to_string(),
        }
    }

    /// Reads the vehicle file.
    pub fn read_vehicle(&self) -> Result<String, InputError> {
        match self {
            Source::Dir { vehicle_file } => read_text_file(vehicle_file, &self.vehicle_name()),
            Source::Embedded => embedded("vehicle.toml")
                .ok_or_else(|| InputError::new(self.vehicle_name(), "missing")),
            Source::Text { text, .. } => Ok(text.to_string()),
        }
    }

    /// Reads a file named in the vehicle file (relative to it).
    pub fn read(&self, rel: &str) -> Result<String, InputError> {
        let name = self.display(rel);
        match self {
            Source::Dir { vehicle_file } => {
                let dir = vehicle_file.parent().unwrap_or(Path::new(""));
                read_text_file(&dir.join(rel), &name)
            }
            // A table an override names by an absolute path (a targeted programme) is a
            // file on disk, even for the compiled-in vehicle.
            Source::Embedded if Path::new(rel).is_absolute() => read_text_file(Path::new(rel), rel),
            Source::Embedded => embedded(rel).ok_or_else(|| {
                InputError::new(name, "no such file among the embedded vehicle's files")
            }),
            Source::Text { base_dir, .. } => read_text_file(&base_dir.join(rel), &name),
        }
    }

    /// The list of files of the embedded vehicle (name, contents).
    pub fn embedded_files() -> &'static [(&'static str, &'static str)] {
        PAPER_FILES
    }
}

fn embedded(rel: &str) -> Option<String> {
    let rel = rel.trim_start_matches("./");
    PAPER_FILES
        .iter()
        .find(|(n, _)| *n == rel)
        .map(|(_, c)| c.to_string())
}

/// The largest vehicle file or table read, bytes. A table is a few thousand rows; this bound
/// keeps a mistyped path (a disk image, a log) from filling memory.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Reads a text file the user named (`name` in messages): only a regular file, at most
/// [`MAX_FILE_BYTES`].
pub fn read_text_file(path: &Path, name: &str) -> Result<String, InputError> {
    let io = |e: std::io::Error| {
        let what = match e.kind() {
            std::io::ErrorKind::NotFound => "file not found".to_string(),
            _ => format!("cannot read: {e}"),
        };
        InputError::new(name, what)
    };
    // A device or a pipe (`/dev/zero`, a FIFO) would never end: only regular files are read.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        let kind = if meta.is_dir() {
            "a directory"
        } else {
            "not a regular file"
        };
        return Err(InputError::new(
            name,
            format!("{kind}: a vehicle file or table must be a regular file"),
        ));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(InputError::new(
            name,
            format!(
                "{} bytes: larger than the {} MiB a vehicle file or table may be",
                meta.len(),
                MAX_FILE_BYTES / (1024 * 1024)
            ),
        ));
    }
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)
        .map_err(io)?
        // The file may grow between the check and the read: never past the bound.
        .take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(InputError::new(
            name,
            format!(
                "larger than the {} MiB a vehicle file or table may be",
                MAX_FILE_BYTES / (1024 * 1024)
            ),
        ));
    }
    Ok(text)
}
