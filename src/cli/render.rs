//! `slosh-ecs render RUN.mcap [--at T]... [--every S] [--field F] [--out DIR] [--movie FILE.gif]`:
//! PNG frames of a run, and a GIF movie of them (`src/render/`).

use crate::render::{Field, RenderOptions, RunFile, select};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The run's MCAP file.
    pub file: PathBuf,
    /// Draw the particle frame nearest this simulated time [s]; repeatable.
    #[arg(long)]
    pub at: Vec<f64>,
    /// Draw a frame every this many simulated seconds, from the first.
    #[arg(long)]
    pub every: Option<f64>,
    /// The field the particles are coloured by.
    #[arg(long, value_enum, default_value = "pressure")]
    pub field: Field,
    /// Folder for the PNG frames (`frame_<time>.png`).
    #[arg(long, default_value = "out/frames")]
    pub out: PathBuf,
    /// Also join the frames into this GIF movie.
    #[arg(long)]
    pub movie: Option<PathBuf>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1000)]
    pub width: u32,
}

/// Draws the frames; returns the exit code (2 for bad input, 1 if drawing failed).
pub fn render(args: &RenderArgs) -> i32 {
    if let Some(movie) = &args.movie
        && movie
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("gif"))
    {
        eprintln!(
            "error: --movie {}: the movie is a GIF file (name it .gif)",
            movie.display()
        );
        return 2;
    }
    let file = match RunFile::read(&args.file, |times| select(times, &args.at, args.every)) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    let options = RenderOptions {
        field: args.field,
        width: args.width,
        out: args.out.clone(),
        movie: args.movie.clone(),
    };
    match crate::render::render(&file, &options) {
        Ok(paths) => {
            for p in paths {
                println!("{}", p.display());
            }
            0
        }
        Err(e) => {
            eprintln!("error: {e}");
            1
        }
    }
}
