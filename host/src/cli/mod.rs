//! The `hisplat` command line: the commands (here), their arguments
//! (`args`), a render job (`job`), scene files (`json`) and one module per
//! command. `src/main.rs` only calls [`main`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::{files, phantom};
use args::{CompressArgs, RenderArgs, WaveletArgs};

/// `println!` that stops quietly when standard output is closed (`hisplat
/// info f | head`) instead of panicking.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod args;
mod compare;
#[cfg(feature = "mpi")]
mod distributed;
mod info;
mod job;
mod json;
mod render;
mod scene;
mod tradeoff;
mod view;
mod wavelet;

pub use json::scene_from_json;

#[derive(Parser)]
#[command(
    name = "hisplat",
    version,
    about = "High-resolution splatting volume renderer"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
    /// Memory budget for everything sized by a file's header or a plan
    /// (e.g. 8G, 512M; default: half the physical memory).
    #[arg(long, global = true, value_parser = crate::budget::parse)]
    pub(crate) max_memory: Option<u64>,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Render a volume to a PNG (the built-in ripples phantom by default).
    Render(Box<RenderArgs>),
    /// Speed against accuracy: render the scene with every method and knob,
    /// time each (median of --repeat, at least 3), measure the error against
    /// the f64 reference, and write tradeoff.csv, tradeoff.svg and
    /// tradeoff.png (Pareto front marked), contact.png and reference.png
    /// into the --output folder (default ./tradeoff).
    Tradeoff(Box<RenderArgs>),
    /// Wavelet-transform a volume into Mallat-layout coefficients (.npy,
    /// float64, shape (nz, ny, nx)), or back with --inverse.
    Wavelet(WaveletArgs),
    /// Compress a volume's wavelet coefficients into a .hwv file.
    Compress(CompressArgs),
    /// Compare two PNG images: mean/max absolute error and RMSE (0–255).
    Compare {
        /// First image.
        a: PathBuf,
        /// Second image.
        b: PathBuf,
        /// Write a contrast-enhanced difference image here (largest
        /// difference = white).
        #[arg(long)]
        diff: Option<PathBuf>,
    },
    /// Write a built-in phantom to a volume file (.npy, .nrrd, .mhd, .nii).
    Phantom {
        /// ripples[:N], sphere[:N], shepp-logan[:N] or shells[:N].
        name: String,
        /// Output file; the extension picks the format.
        #[arg(long, short)]
        output: PathBuf,
    },
    /// Describe a volume file: dimensions, type, spacing, range, histogram,
    /// and the buffers a render would need.
    Info {
        /// The volume file.
        file: PathBuf,
        /// Image size the buffer sizes are computed for.
        #[arg(long, default_value = "512x512")]
        size: String,
    },
    /// Put PNG images side by side (a contact sheet), in the order given;
    /// each cell is the size of the first image.
    Montage {
        /// The images.
        #[arg(required = true)]
        images: Vec<PathBuf>,
        /// Images per row.
        #[arg(long, default_value_t = 4)]
        cols: usize,
        /// Output PNG.
        #[arg(long, short)]
        output: PathBuf,
    },
}

/// Runs the command line on the process's arguments.
pub fn main() -> ExitCode {
    run(std::env::args().collect())
}

/// Runs the command line on `args` (the program's name first): what
/// `hisplat` does, callable in-process. Help and version requests exit the
/// process as clap does; everything else returns.
pub fn run(args: Vec<String>) -> ExitCode {
    let args = match json::expand_json(args) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("hisplat: {e}");
            return ExitCode::FAILURE;
        }
    };
    let parsed = <Cli as clap::CommandFactory>::command()
        .try_get_matches_from(args)
        .and_then(|m| <Cli as clap::FromArgMatches>::from_arg_matches(&m).map(|c| (m, c)));
    let (matches, cli) = match parsed {
        Ok(p) => p,
        Err(e) if e.use_stderr() => {
            let _ = e.print();
            return ExitCode::from(2);
        }
        Err(e) => e.exit(),
    };
    if let Some(bytes) = cli.max_memory {
        crate::budget::set(bytes);
    }
    // The scene file `--write-json` asks for, written with the render's
    // other outputs (not before the input is read).
    let scene_file = match (&cli.command, matches.subcommand()) {
        (Command::Render(a), Some(("render", m))) => a.write_json.as_ref().map(|_| {
            serde_json::to_string_pretty(&json::options_json(m)).unwrap_or_default() + "\n"
        }),
        _ => None,
    };
    let result = match &cli.command {
        Command::Render(a) => render::run_render(a, scene_file),
        Command::Tradeoff(a) => tradeoff::run_tradeoff(a),
        Command::Wavelet(a) => wavelet::run_wavelet(a),
        Command::Compress(a) => wavelet::run_compress(a),
        Command::Compare { a, b, diff } => compare::run_compare(a, b, diff.as_deref()),
        Command::Info { file, size } => info::run_info(file, size),
        Command::Montage {
            images,
            cols,
            output,
        } => compare::run_montage(images, *cols, output),
        Command::Phantom { name, output } => phantom::by_name(name).and_then(|p| {
            files::save(output, p.dims, [1.0; 3], &p.data)?;
            eprintln!(
                "{}: {} {}x{}x{}",
                output.display(),
                name,
                p.dims[0],
                p.dims[1],
                p.dims[2]
            );
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(crate::Error::Quiet) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("hisplat: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `render --help` shows its options in groups, input first, and names
    /// every built-in phantom and the inline transfer-function form.
    #[test]
    fn render_help_is_grouped() {
        let mut cmd = <Cli as clap::CommandFactory>::command();
        let help = cmd
            .find_subcommand_mut("render")
            .unwrap()
            .render_long_help()
            .to_string();
        let at = |h: &str| help.find(h).unwrap_or_else(|| panic!("no {h} in {help}"));
        assert!(at("Input:") < at("Method and quality:"));
        assert!(at("Method and quality:") < at("Wavelet splatting"));
        assert!(at("View:") < at("Output:") && at("Output:") < at("Performance:"));
        assert!(help.contains("shepp-logan") && help.contains("d,r,g,b,a;"));
    }
}
