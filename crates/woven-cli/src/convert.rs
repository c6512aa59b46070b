//! Desc → scene: defaults applied, paths resolved relative to the scene file, names turned
//! into ids, meshes loaded, patterns read, woven materials built and validated. Every problem is
//! collected (file, line, column, key); past this point nothing is a string.
//!
//! This file is the facade ([`load`], [`convert`], [`Overrides`]) and the context every section
//! converter reports into; each scene section has its own file below `convert/`.

mod camera;
mod density;
mod environment;
mod light;
mod material;
mod pattern;
mod render;
mod shape;
mod units;
mod woven;
pub(crate) use woven::rgb;
mod woven_params;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use glam::Vec3;
use toml::Spanned;
use woven_core::WovenParams;
use woven_render::{RenderSettings, Scene, SceneBuilder};

use crate::diag::{Diagnostic, Diagnostics, SourceFile, suggest};
use crate::outputs::InputFile;
use crate::scene_file::material::MaterialKind;
use crate::scene_file::{Opt, SceneDesc};

pub use density::{ShapeFit, YarnSpacing};
pub use environment::sky_map;
pub use pattern::LoadedPattern;
pub use render::{AOV_NAMES, MAX_DEPTH, MAX_PIXELS, MAX_RESOLUTION, MAX_SPP, OutputOptions};
pub use units::UNITS;
pub use woven::{WOVEN_PRESETS, woven_to_render_material};

use camera::camera;
use environment::environment;
use light::light;
use material::material;
use render::{output_options, render_settings};
use shape::{shape_parts, transform};
use units::{metres_per_unit, scale_camera, scale_light, scale_transform};

/// Command-line values that override the scene's `[render]` section.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// `--spp`.
    pub spp: Option<u32>,
    /// `--time` seconds.
    pub time: Option<f64>,
    /// `--threads` (0 = all).
    pub threads: Option<u32>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--resolution WxH`.
    pub resolution: Option<(u32, u32)>,
    /// `--aov` list.
    pub aovs: Option<Vec<String>>,
    /// `--camera NAME`: render from `[camera.NAME]` instead of `[camera]`.
    pub camera: Option<String>,
    /// `--crop x0,y0,x1,y1` (checked against the image size here, non-empty by its parser).
    pub crop: Option<woven_render::Crop>,
    /// `--samples A..B` (checked against spp here, non-empty by its parser).
    pub samples: Option<(u32, u32)>,
}

/// A woven material of the scene, built and validated.
#[derive(Clone, Debug)]
pub struct WovenEntry {
    /// Its name in the file.
    pub name: String,
    /// The parameters.
    pub params: WovenParams,
    /// The material built from them (the one the scene renders with).
    pub material: std::sync::Arc<woven_core::WovenMaterial>,
    /// The weavability report of its pattern.
    pub report: String,
    /// Its yarn spacing in metres, when given physically (`density` or `spacing`).
    pub spacing: Option<YarnSpacing>,
    /// How each shape it covers was fitted to that spacing.
    pub fits: Vec<ShapeFit>,
    /// Warnings about it (a colour brought into the reachable range).
    pub warnings: Vec<String>,
}

/// A loaded, valid scene.
pub struct Loaded {
    /// The scene for the renderer.
    pub scene: Scene,
    /// Render settings (command-line overrides applied).
    pub settings: RenderSettings,
    /// Output options.
    pub output: OutputOptions,
    /// Woven materials (for reports and `woven yarns`).
    pub woven: Vec<WovenEntry>,
}

/// Resolve a path from the scene file relative to the scene file's directory.
pub fn resolve(scene_path: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        scene_path.parent().unwrap_or(Path::new("")).join(p)
    }
}

struct Cx<'a> {
    src: &'a SourceFile,
    diags: Diagnostics,
}

impl Cx<'_> {
    fn err<T>(&mut self, v: &Spanned<T>, key: &str, msg: impl Into<String>) {
        let d = self.src.at(v.span(), key, msg);
        self.diags.push(d);
    }

    fn err_span(&mut self, span: std::ops::Range<usize>, key: &str, msg: impl Into<String>) {
        let d = self.src.at(span, key, msg);
        self.diags.push(d);
    }

    fn err_help<T>(
        &mut self,
        v: &Spanned<T>,
        key: &str,
        msg: impl Into<String>,
        help: impl Into<String>,
    ) {
        let d = self.src.at(v.span(), key, msg).with_help(help);
        self.diags.push(d);
    }

    /// A value in `[lo, hi]` (finite), or the default.
    fn range(&mut self, v: &Opt<f32>, key: &str, lo: f32, hi: f32, default: f32) -> f32 {
        match v {
            None => default,
            Some(s) => {
                let x = *s.get_ref();
                if x.is_finite() && x >= lo && x <= hi {
                    x
                } else {
                    self.err(s, key, format!("{x} is outside [{lo}, {hi}]"));
                    default
                }
            }
        }
    }

    fn vec3(&mut self, v: &Opt<[f32; 3]>, key: &str, lo: f32, hi: f32, default: Vec3) -> Vec3 {
        match v {
            None => default,
            Some(s) => {
                let x = Vec3::from_array(*s.get_ref());
                if x.is_finite() && x.min_element() >= lo && x.max_element() <= hi {
                    x
                } else {
                    self.err(
                        s,
                        key,
                        format!("{:?} has a component outside [{lo}, {hi}]", s.get_ref()),
                    );
                    default
                }
            }
        }
    }

    fn direction(&mut self, v: &Opt<[f32; 3]>, key: &str, default: Vec3) -> Vec3 {
        match v {
            None => default,
            Some(s) => {
                let x = Vec3::from_array(*s.get_ref());
                if x.is_finite() && x.length_squared() > 0.0 {
                    x
                } else {
                    self.err(s, key, "must be a finite, non-zero vector");
                    default
                }
            }
        }
    }

    fn point(&mut self, v: &Opt<[f32; 3]>, key: &str, default: Vec3) -> Vec3 {
        self.vec3(v, key, -1e7, 1e7, default)
    }

    /// The value `v` names among `options`, or `default` when it is left out; an unknown
    /// name is reported with the nearest one.
    fn pick<T: Copy>(
        &mut self,
        v: &Opt<String>,
        key: &str,
        options: &[(&str, T)],
        default: T,
    ) -> T {
        let Some(s) = v else {
            return default;
        };
        if let Some((_, x)) = options.iter().find(|(n, _)| n == s.get_ref()) {
            return *x;
        }
        let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
        self.err_help(
            s,
            key,
            format!("unknown value `{}`", s.get_ref()),
            suggest(s.get_ref(), &names),
        );
        default
    }

    /// The value of `r`, or `None` with its error reported at `at` under `key`.
    fn ok<T, E: fmt::Display, S>(
        &mut self,
        r: Result<T, E>,
        at: &Spanned<S>,
        key: &str,
    ) -> Option<T> {
        r.map_err(|e| self.err(at, key, e.to_string())).ok()
    }

    /// A file path resolved relative to the scene; an error naming the tried path if missing.
    fn file(&mut self, v: &Spanned<String>, key: &str) -> Option<PathBuf> {
        let p = resolve(&self.src.path, v.get_ref());
        if p.is_file() {
            Some(p)
        } else {
            self.err(
                v,
                key,
                format!(
                    "file not found: {} (paths are relative to the scene file)",
                    p.display()
                ),
            );
            None
        }
    }
}

/// Validate and build a scene from its description.
pub fn convert(src: &SourceFile, desc: &SceneDesc, ov: &Overrides) -> Result<Loaded, Diagnostics> {
    let mut cx = Cx {
        src,
        diags: Diagnostics::default(),
    };
    let settings = render_settings(&mut cx, desc, ov);
    let output = output_options(&mut cx, desc);
    let metres = metres_per_unit(&mut cx, desc);
    let mut b = SceneBuilder::new();
    b.set_camera(scale_camera(
        camera(&mut cx, desc, ov.camera.as_deref()),
        metres,
    ));
    if let Some(env) = environment(&mut cx, desc) {
        b.set_environment(env);
    }
    for (i, l) in &desc.lights {
        let l = light(&mut cx, l.get_ref(), &format!("light[{i}]"));
        b.add_light(scale_light(l, metres));
    }
    // Materials by name.
    let mut ids = HashMap::new();
    let mut woven = Vec::new();
    for (name, m) in &desc.materials {
        if let Some(mat) = material(&mut cx, name, m, &mut woven, metres) {
            ids.insert(name.get_ref().clone(), b.add_material(mat));
        }
    }
    let woven_names: Vec<&str> = desc
        .materials
        .iter()
        .filter(|(_, m)| matches!(m.get_ref().kind, MaterialKind::Woven(..)))
        .map(|(n, _)| n.get_ref().as_str())
        .collect();
    let names: Vec<&str> = desc
        .materials
        .iter()
        .map(|(n, _)| n.get_ref().as_str())
        .collect();
    for (i, s) in &desc.shapes {
        let key = format!("shape[{i}]");
        let sd = s.get_ref();
        let Some(parts) = shape_parts(&mut cx, s, &key, &woven_names) else {
            continue;
        };
        let Some(xf) = transform(&mut cx, &sd.common, &key) else {
            continue;
        };
        let xf = scale_transform(xf, metres);
        for part in parts {
            let mname = &part.material;
            let Some(mesh) = fit_density(&mut cx, &mut woven, mname, part.mesh, &xf, &part.key)
            else {
                continue;
            };
            match ids.get(mname.get_ref()) {
                Some(&mid) => {
                    let id = b.add_mesh(mesh);
                    b.add_instance(id, mid, xf);
                }
                None if names.contains(&mname.get_ref().as_str())
                    || desc.failed_materials.contains(mname.get_ref()) => {} // its own error was reported
                None => cx.err_help(
                    mname,
                    &part.key,
                    format!("no material named `{}`", mname.get_ref()),
                    if names.is_empty() {
                        "the scene defines no [material.<name>] sections".to_string()
                    } else {
                        suggest(mname.get_ref(), &names).replace("valid keys", "materials")
                    },
                ),
            }
        }
    }
    if !cx.diags.is_empty() {
        return Err(cx.diags.into_result().unwrap_err());
    }
    match b.build() {
        Ok(scene) => Ok(Loaded {
            scene,
            settings,
            output,
            woven,
        }),
        Err(e) => Err(Diagnostic::file(&src.path, "", format!("invalid scene: {e}")).into()),
    }
}

/// The mesh of a shape's part (its material's key `key`), its UVs fitted to the yarn spacing of
/// its woven material `mname` when the material gives one (`density.rs`); the fit is recorded
/// with the material.
fn fit_density(
    cx: &mut Cx<'_>,
    woven: &mut [WovenEntry],
    mname: &Spanned<String>,
    mesh: woven_render::Mesh,
    xf: &glam::Affine3A,
    key: &str,
) -> Option<woven_render::Mesh> {
    let Some(entry) = woven.iter_mut().find(|w| &w.name == mname.get_ref()) else {
        return Some(mesh);
    };
    let Some(spacing) = entry.spacing else {
        return Some(mesh);
    };
    let p = &entry.params.weave.pattern;
    match density::fit(mesh, xf, spacing, (p.width(), p.height()), key) {
        Ok((mesh, fit)) => {
            entry.fits.push(fit);
            Some(mesh)
        }
        Err(e) => {
            cx.err(mname, key, e);
            None
        }
    }
}

/// A scene file read and parsed, not yet converted: what is known before anything is built
/// (the memory estimate, the input files and the output paths are decided from it).
pub struct Parsed {
    /// The file.
    pub src: SourceFile,
    /// Its sections that parsed.
    pub desc: SceneDesc,
    /// The problems found so far (converting reports the rest).
    pub diags: Diagnostics,
}

/// Read and parse a scene file; `Err` only when it cannot be read.
pub fn parse(path: &Path) -> Result<Parsed, Diagnostics> {
    let (src, desc, diags) = crate::scene_file::read_scene(path)?;
    Ok(Parsed { src, desc, diags })
}

/// Convert a parsed scene, with every problem of both steps.
pub fn build(parsed: Parsed, ov: &Overrides) -> Result<Loaded, Diagnostics> {
    let Parsed {
        src,
        desc,
        mut diags,
    } = parsed;
    if diags
        .0
        .iter()
        .any(|d| d.message.starts_with("TOML syntax error"))
    {
        return Err(diags);
    }
    match convert(&src, &desc, ov) {
        Ok(l) if diags.is_empty() => Ok(l),
        Ok(_) => Err(diags.into_result().unwrap_err()),
        Err(more) => {
            diags.0.extend(more.0);
            Err(diags.into_result().unwrap_err())
        }
    }
}

/// Read, parse and convert a scene file.
pub fn load(path: &Path, ov: &Overrides) -> Result<Loaded, Diagnostics> {
    build(parse(path)?, ov)
}

/// The render settings and output options of a parsed scene (overrides applied), without
/// building anything; the problems of `[render]` and of the overrides otherwise.
pub fn settings(
    parsed: &Parsed,
    ov: &Overrides,
) -> Result<(RenderSettings, OutputOptions), Diagnostics> {
    let mut cx = Cx {
        src: &parsed.src,
        diags: Diagnostics::default(),
    };
    let s = render_settings(&mut cx, &parsed.desc, ov);
    let o = output_options(&mut cx, &parsed.desc);
    cx.diags.into_result().map(|()| (s, o))
}

/// Every file the scene reads (the scene file itself, meshes, pattern files, WIF drafts,
/// pattern pictures, environment maps), resolved as the converter resolves them, each with
/// where it is named.
pub fn input_files(parsed: &Parsed) -> Vec<InputFile> {
    use crate::scene_file::environment::EnvironmentKind;
    use crate::scene_file::shape::ShapeKind;
    let src = &parsed.src;
    let desc = &parsed.desc;
    let mut named: Vec<(String, &Spanned<String>)> = Vec::new();
    for (i, s) in &desc.shapes {
        if let ShapeKind::Obj(o) = &s.get_ref().kind
            && let Some(p) = &o.path
        {
            named.push((format!("shape[{i}].path"), p));
        }
    }
    for (name, m) in &desc.materials {
        if let MaterialKind::Woven(w, _) = &m.get_ref().kind
            && let Some(p) = &w.pattern
        {
            let p = p.get_ref();
            let key = |k: &str| format!("material.{}.pattern.{k}", name.get_ref());
            for (k, v) in [("file", &p.file), ("wif", &p.wif), ("image", &p.image)] {
                if let Some(v) = v {
                    named.push((key(k), v));
                }
            }
        }
    }
    if let Some(e) = &desc.environment
        && let EnvironmentKind::Map(m, _) = &e.get_ref().kind
        && let Some(p) = &m.path
    {
        named.push(("environment.path".into(), p));
    }
    let mut files = vec![InputFile {
        path: src.path.clone(),
        named_at: "the scene file".into(),
    }];
    for (key, v) in named {
        let (line, col) = src.line_col(v.span().start);
        files.push(InputFile {
            path: resolve(&src.path, v.get_ref()),
            named_at: format!("{}:{line}:{col}: {key}", src.path.display()),
        });
    }
    files
}
