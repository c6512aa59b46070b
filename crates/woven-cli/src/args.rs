//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// Render woven fabrics with the texture-free surface model (Khattar, Zhu, Yan, Montazeri).
#[derive(Debug, Parser)]
#[command(name = "woven", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a TOML scene to an EXR (beauty + AOVs) and a PNG preview.
    #[command(
        after_help = "Example:\n  woven render assets/scenes/default.toml -o out.exr --png out.png --spp 64\n\n\
        Outputs: -o must end in .exr and --png in .png; neither may be an input of the scene\n\
        (the scene file, a mesh, a pattern file, WIF, picture or environment map), a directory\n\
        or another special file, and the two must differ. Each is written to a temporary file\n\
        beside it (created before rendering, so an unwritable directory fails at once), synced\n\
        and renamed over the target.\n\n\
        Ctrl-C or SIGTERM: the tiles in flight are finished, the image rendered so far is\n\
        written (woven.stopped_early = true in the EXR) and woven exits with 130 (SIGINT) or\n\
        143 (SIGTERM); a second signal quits at once without touching the outputs. An image\n\
        stopped before its first full pass goes to NAME.partial.exr / NAME.partial.png and\n\
        the command fails, leaving an existing NAME.exr as it was.\n\n\
        Memory: the peak is estimated from the scene before anything is built; over the budget\n\
        (75% of the physical memory or of the cgroup limit, or --max-memory) the render is\n\
        refused. Images are limited to 16384 per side and 2^26 pixels in all.\n\n\
        Split renders: --crop and --samples render a part of the image (its header holds the\n\
        scene hash, the settings and the build; a sample range also its exact sums), and\n\
        `woven merge` combines parts into the single render's image bit for bit."
    )]
    Render(RenderArgs),
    /// Check a scene and report every problem without rendering.
    #[command(
        after_help = "Example:\n  woven validate assets/scenes/default.toml\n\n\
        Prints the memory estimate of the render and refuses a scene over the budget (see\n\
        `woven render --help`)."
    )]
    Validate(ValidateArgs),
    /// Draw a pattern's drawdown (warp/weft colours) as a PNG and print its weavability.
    #[command(after_help = "Examples:\n  woven pattern twill2/2 -o twill.png\n  \
        woven pattern assets/patterns/eight_shaft.wif -o draft.png --cell 8\n  \
        woven pattern assets/patterns/picture.png -o picture-pattern.png")]
    Pattern(PatternArgs),
    /// Write the explicit yarn tubes of a pattern (or of a scene's first woven material) as OBJ.
    #[command(
        after_help = "Examples:\n  woven yarns satin5 -o satin.obj\n  woven yarns assets/scenes/default.toml -o yarns.obj"
    )]
    Yarns(YarnsArgs),
    /// Merge parts rendered with `--crop` and `--samples` into the full image, bit for bit.
    #[command(
        after_help = "Example:\n  woven render s.toml --crop 0,0,320,240 --samples 0..32 -o a.exr --no-png\n  \
        ...\n  woven merge parts/*.exr -o s.exr\n\n\
        The parts must come from the same scene (the scene file and every file it reads, by\n\
        content hash), the same settings and the same woven build; every crop must be rendered\n\
        for sample ranges that cover 0..spp exactly, and the crops must tile the image without\n\
        overlap. A part that stopped early (woven.stopped_early) is refused."
    )]
    Merge(MergeArgs),
    /// Simulate a piece of cloth until it settles and write it as OBJ with UVs and normals.
    #[command(after_help = "Examples:\n  woven cloth curtain -o curtain.obj\n  \
        woven cloth tablecloth -o tablecloth.obj --size 1.8x1.8 --spacing 0.025\n  \
        woven cloth seat --support sofa-frame.obj\n\n\
        Units are metres, z up. UVs are rest material coordinates in metres (1 UV unit = 1 m of\n\
        fabric), so a woven material's `repeat` is its pattern repeats per metre. The same\n\
        command writes the same bytes every time.")]
    Cloth(ClothArgs),
}

/// `woven render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// EXR output (default: `[render] output`, else the scene's name with `.exr` in the current
    /// directory).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// PNG preview (default: the EXR path with `.png`).
    #[arg(long, conflicts_with = "no_png")]
    pub png: Option<PathBuf>,
    /// Do not write a PNG preview.
    #[arg(long)]
    pub no_png: bool,
    /// Memory budget, e.g. `4G`, `512M` (default: 75% of the physical memory or of the cgroup
    /// limit); a render estimated over it is refused before it starts.
    #[arg(long, value_parser = crate::budget::parse_size)]
    pub max_memory: Option<u64>,
    /// Also store the render time (`woven.seconds`) in the EXR; without it the same command
    /// writes the same bytes every time.
    #[arg(long)]
    pub timings: bool,
    /// Samples per pixel (overrides `[render] spp`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=(1 << 20)))]
    pub spp: Option<u32>,
    /// Time budget in seconds: no new pass starts after it (overrides `[render] time`).
    #[arg(long, value_parser = parse_seconds)]
    pub time: Option<f64>,
    /// Render threads, 0 = all cores (overrides `[render] threads`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=1024))]
    pub threads: Option<u32>,
    /// Random seed (overrides `[render] seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image size `WxH`, e.g. `320x240` (overrides `[render] resolution`).
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// AOVs, comma separated: albedo, normal, depth (overrides `[render] aov`; empty for none).
    #[arg(long, value_delimiter = ',')]
    pub aov: Option<Vec<String>>,
    /// Render from the named camera `[camera.NAME]` instead of `[camera]`.
    #[arg(long, value_name = "NAME")]
    pub camera: Option<String>,
    /// Render only the pixels `x0..x1` x `y0..y1` of the image (ends exclusive, 0,0 the top
    /// left), keeping the full image's camera: a part for `woven merge`.
    #[arg(long, value_parser = parse_crop, value_name = "X0,Y0,X1,Y1")]
    pub crop: Option<woven_render::Crop>,
    /// Render only the sample indices `A..B` (end exclusive) of every pixel: a part for
    /// `woven merge`, which stores its exact per-pixel sums.
    #[arg(long, value_parser = parse_samples, value_name = "A..B")]
    pub samples: Option<(u32, u32)>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `woven merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The parts (EXRs written by `woven render --crop` / `--samples`).
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged EXR.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// `woven validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// Memory budget for the scene's render (see `woven render --max-memory`).
    #[arg(long, value_parser = crate::budget::parse_size)]
    pub max_memory: Option<u64>,
}

/// `woven pattern`.
#[derive(Debug, clap::Args)]
pub struct PatternArgs {
    /// A weave name (plain, basket2, twill2/2, twill3/1/1, satin8, sateen5, ...) or a file:
    /// `.wif`, a picture (`.png`, Fig. 15 conversion) or a text pattern.
    pub source: String,
    /// Output PNG (the name must end in `.png`).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Pixels per cell.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub cell: u32,
    /// Repeats drawn in each direction.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub repeat: u32,
}

/// `woven yarns`.
#[derive(Debug, clap::Args)]
pub struct YarnsArgs {
    /// A weave name or pattern file, or a scene whose first woven material is used.
    pub source: String,
    /// Output OBJ (the name must end in `.obj`).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Yarn radius as a fraction of the spacing (0.5 = touching), for a pattern source.
    #[arg(long, default_value_t = 0.4)]
    pub radius: f32,
    /// Pattern repeats in each direction.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub repeat: u32,
    /// Memory budget for the mesh (see `woven render --max-memory`).
    #[arg(long, value_parser = crate::budget::parse_size)]
    pub max_memory: Option<u64>,
}

/// `woven cloth`.
#[derive(Debug, clap::Args)]
pub struct ClothArgs {
    /// The shape.
    #[arg(value_enum)]
    pub shape: crate::cloth::Shape,
    /// Output OBJ (the name must end in `.obj`).
    #[arg(short, long, required_unless_present = "support")]
    pub output: Option<PathBuf>,
    /// Also (or only) write the support the cloth settles on, its rounded boxes, capsules and
    /// balls, as an OBJ with UVs in metres (e.g. the seat's sofa frame, to render under the
    /// throw). Not simulated.
    #[arg(long, value_name = "OBJ")]
    pub support: Option<PathBuf>,
    /// Rest size of the fabric `WxH` in metres (what W and H are depends on the shape; see the
    /// OBJ header). Default: curtain 2x2, cushion 0.45x0.45, tablecloth 1.5x1.5, seat 1.3x1.6,
    /// skirt 1.2x0.6, trousers 1.0x0.95, sweater 1.05x0.62.
    #[arg(long, value_parser = parse_size_m)]
    pub size: Option<[f64; 2]>,
    /// Particle spacing in metres (default: curtain 0.025, cushion 0.015, tablecloth 0.02, seat
    /// 0.03, skirt, trousers and sweater 0.02).
    #[arg(long)]
    pub spacing: Option<f64>,
}

/// `WxH` in metres, both positive.
fn parse_size_m(s: &str) -> Result<[f64; 2], String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT in metres, e.g. 2x2.2"))?;
    let side = |v: &str| -> Result<f64, String> {
        let x: f64 = v
            .trim()
            .parse()
            .map_err(|_| format!("`{v}` is not a number"))?;
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(format!("{x}: must be positive"))
        }
    };
    Ok([side(w)?, side(h)?])
}

fn parse_seconds(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .parse()
        .map_err(|_| format!("`{s}` is not a number of seconds"))?;
    if t.is_finite() && t > 0.0 && t <= 1e7 {
        Ok(t)
    } else {
        Err(format!("{t} seconds: must be in (0, 1e7]"))
    }
}

/// `WxH` with both sides in `1..=16384`.
pub fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 640x480"))?;
    let side = |v: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("`{v}` is not a whole number"))?;
        if (1..=crate::convert::MAX_RESOLUTION).contains(&n) {
            Ok(n)
        } else {
            Err(format!(
                "{n}: each side must be in 1..={}",
                crate::convert::MAX_RESOLUTION
            ))
        }
    };
    Ok((side(w)?, side(h)?))
}

/// `x0,y0,x1,y1` with `x0 < x1`, `y0 < y1`.
pub fn parse_crop(s: &str) -> Result<woven_render::Crop, String> {
    let v: Vec<u32> = s
        .split(',')
        .map(|t| t.trim().parse::<u32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("`{s}`: expected four whole numbers x0,y0,x1,y1"))?;
    let [x0, y0, x1, y1] = v[..] else {
        return Err(format!("`{s}`: expected four numbers x0,y0,x1,y1"));
    };
    if x0 >= x1 || y0 >= y1 {
        return Err(format!(
            "`{s}`: the crop is empty (need x0 < x1 and y0 < y1)"
        ));
    }
    Ok(woven_render::Crop { x0, y0, x1, y1 })
}

/// `A..B` with `A < B`.
pub fn parse_samples(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("`{s}`: expected a range of sample indices A..B, e.g. 0..64"))?;
    let n = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{v}` is not a whole number"))
    };
    let (a, b) = (n(a)?, n(b)?);
    if a >= b {
        return Err(format!("`{s}`: the range is empty (need A < B)"));
    }
    Ok((a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resolution_and_limits() {
        assert_eq!(parse_resolution("320x240"), Ok((320, 240)));
        assert!(parse_resolution("320").is_err());
        assert!(parse_resolution("0x10").is_err());
        assert!(parse_resolution("20000x10").is_err());
        assert_eq!(
            parse_crop("0, 8,16,24"),
            Ok(woven_render::Crop {
                x0: 0,
                y0: 8,
                x1: 16,
                y1: 24
            })
        );
        assert!(parse_crop("4,0,4,8").is_err());
        assert!(parse_crop("0,0,8").is_err());
        assert_eq!(parse_samples("8..24"), Ok((8, 24)));
        assert!(parse_samples("8..8").is_err());
        assert!(parse_samples("8-24").is_err());
        assert!(Cli::try_parse_from(["woven", "render", "s.toml", "--spp", "2000000"]).is_err());
        assert!(
            Cli::try_parse_from(["woven", "render", "s.toml", "--png", "p.png", "--no-png"])
                .is_err()
        );
        let c = Cli::try_parse_from([
            "woven",
            "render",
            "s.toml",
            "--aov",
            "albedo,depth",
            "--time",
            "2.5",
        ])
        .unwrap();
        match c.command {
            Command::Render(r) => {
                assert_eq!(r.aov.unwrap(), ["albedo", "depth"]);
                assert_eq!(r.time, Some(2.5));
            }
            _ => panic!("not render"),
        }
    }
}
