//! Desc → scene: defaults applied, paths resolved relative to the scene file, names turned
//! into ids, meshes loaded, patterns read, woven materials built and validated. Every problem is
//! collected (file, line, column, key); past this point nothing is a string.

use std::collections::HashMap;
use std::f32::consts::PI;
use std::path::{Path, PathBuf};
use std::time::Duration;

use glam::{Affine3A, Mat3, Quat, Vec2, Vec3};
use toml::Spanned;
use woven_core::CombineMode;
use woven_core::TexturePrecision;
use woven_core::{AoModel, Generator};
use woven_core::{Face, WeavePattern};
use woven_core::{FamilyParams, Preset, WovenMaterial, WovenParams};
use woven_core::{ParallaxMode, TwoStepReading, YarnTop};
use woven_render::{
    Aov, Camera, Engine, EnvMap, Environment, Filter, Light, LookAt, Material, Mesh, Metal,
    RenderSettings, Scene, SceneBuilder,
};

use crate::diag::{Diagnostic, Diagnostics, SourceFile, nearest, quote_list, suggest};
use crate::image_io::{ToneCurve, read_rgb};
use crate::image_pattern::{GreyImage, ImagePatternOptions, pattern_from_image};
use crate::scene_file::{FamilyDesc, MaterialDesc, Opt, PatternDesc, SceneDesc, ShapeDesc};
use crate::weaves;
use crate::wif::Wif;

/// Largest accepted image side (pixels).
pub const MAX_RESOLUTION: u32 = 16384;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 1 << 20;
/// Largest accepted bounce count.
pub const MAX_DEPTH: u32 = 1024;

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
    /// `--engine`.
    pub engine: Option<Engine>,
}

/// What the scene asks for besides the render itself.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputOptions {
    /// The EXR path from `[render] output` (resolved), if given.
    pub exr: Option<PathBuf>,
    /// PNG exposure in stops.
    pub exposure: f32,
    /// PNG tone curve.
    pub tone: ToneCurve,
}

/// A woven material of the scene, built and validated.
#[derive(Clone, Debug)]
pub struct WovenEntry {
    /// Its name in the file.
    pub name: String,
    /// The parameters.
    pub params: WovenParams,
    /// The weavability report of its pattern.
    pub report: String,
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

/// **The integration point**: the one place where a woven material is handed to the renderer.
pub fn woven_to_render_material(material: WovenMaterial, _params: &WovenParams) -> Material {
    Material::Woven(std::sync::Arc::new(material))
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

    fn choice<'c>(
        &mut self,
        v: &Opt<String>,
        key: &str,
        options: &[&'c str],
        default: &'c str,
    ) -> &'c str {
        match v {
            None => default,
            Some(s) => match options.iter().find(|o| **o == s.get_ref().as_str()) {
                Some(o) => o,
                None => {
                    self.err_help(
                        s,
                        key,
                        format!("unknown value `{}`", s.get_ref()),
                        suggest(s.get_ref(), options),
                    );
                    default
                }
            },
        }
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
    let mut b = SceneBuilder::new();
    b.set_camera(camera(&mut cx, desc));
    if let Some(env) = environment(&mut cx, desc) {
        b.set_environment(env);
    }
    for (i, l) in desc.lights.iter().enumerate() {
        if let Some(light) = light(&mut cx, l.get_ref(), &format!("light[{i}]")) {
            b.add_light(light);
        }
    }
    // Materials by name.
    let mut ids = HashMap::new();
    let mut woven = Vec::new();
    let mut woven_names = Vec::new();
    for (name, m) in &desc.materials {
        let key = format!("material.{}", name.get_ref());
        let kind = m
            .get_ref()
            .kind
            .as_ref()
            .map_or("diffuse", |k| k.get_ref().as_str());
        let mat = if kind == "woven" {
            woven_names.push(name.get_ref().clone());
            match woven_material(&mut cx, m, &key) {
                Some((params, report)) => match WovenMaterial::new(params.clone()) {
                    Ok(built) => {
                        let mat = woven_to_render_material(built, &params);
                        woven.push(WovenEntry {
                            name: name.get_ref().clone(),
                            params,
                            report,
                        });
                        Some(mat)
                    }
                    Err(e) => {
                        cx.err(m, &key, format!("invalid woven material: {e}"));
                        None
                    }
                },
                None => None,
            }
        } else {
            plain_material(&mut cx, m.get_ref(), kind, &key)
        };
        if let Some(mat) = mat {
            ids.insert(name.get_ref().clone(), b.add_material(mat));
        }
    }
    let names: Vec<&str> = desc
        .materials
        .iter()
        .map(|(n, _)| n.get_ref().as_str())
        .collect();
    for (i, s) in desc.shapes.iter().enumerate() {
        let key = format!("shape[{i}]");
        let sd = s.get_ref();
        let Some(mname) = &sd.material else {
            cx.err(s, &key, "the shape has no `material`");
            continue;
        };
        let is_woven = woven_names.contains(mname.get_ref());
        let Some(mesh) = shape_mesh(&mut cx, s, &key, is_woven) else {
            continue;
        };
        let Some(xf) = transform(&mut cx, sd, &key) else {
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
                &format!("{key}.material"),
                format!("no material named `{}`", mname.get_ref()),
                if names.is_empty() {
                    "the scene defines no [material.<name>] sections".to_string()
                } else {
                    suggest(mname.get_ref(), &names).replace("valid keys", "materials")
                },
            ),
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

fn render_settings(cx: &mut Cx<'_>, desc: &SceneDesc, ov: &Overrides) -> RenderSettings {
    let r = &desc.render;
    let mut s = RenderSettings {
        width: 640,
        height: 480,
        spp: 64,
        max_depth: 16,
        aovs: vec![Aov::Albedo, Aov::Normal, Aov::Depth],
        ..RenderSettings::default()
    };
    if let Some(res) = &r.resolution {
        let [w, h] = *res.get_ref();
        if w == 0 || h == 0 || w > MAX_RESOLUTION || h > MAX_RESOLUTION {
            cx.err(
                res,
                "render.resolution",
                format!("{w}x{h}: each side must be in 1..={MAX_RESOLUTION}"),
            );
        } else {
            (s.width, s.height) = (w, h);
        }
    }
    if let Some((w, h)) = ov.resolution {
        (s.width, s.height) = (w, h);
    }
    if let Some(v) = &r.spp {
        let n = *v.get_ref();
        if n == 0 || n > MAX_SPP {
            cx.err(v, "render.spp", format!("{n} is outside 1..={MAX_SPP}"));
        } else {
            s.spp = n;
        }
    }
    if let Some(n) = ov.spp {
        s.spp = n;
    }
    if let Some(v) = &r.time {
        let t = *v.get_ref();
        if !(t.is_finite() && t > 0.0 && t <= 1e7) {
            cx.err(
                v,
                "render.time",
                format!("{t} seconds: must be in (0, 1e7]"),
            );
        } else {
            s.time_budget = Some(Duration::from_secs_f64(t));
        }
    }
    if let Some(t) = ov.time {
        s.time_budget = Some(Duration::from_secs_f64(t));
    }
    if let Some(v) = &r.max_depth {
        let n = *v.get_ref();
        if n > MAX_DEPTH {
            cx.err(v, "render.max_depth", format!("{n} is over {MAX_DEPTH}"));
        } else {
            s.max_depth = n;
        }
    }
    if let Some(v) = &r.seed {
        s.seed = *v.get_ref();
    }
    if let Some(seed) = ov.seed {
        s.seed = seed;
    }
    let kind = cx.choice(
        &r.filter,
        "render.filter",
        &["box", "tent", "gaussian"],
        "box",
    );
    let default_radius = match kind {
        "box" => 0.5,
        "tent" => 1.0,
        _ => 0.5,
    };
    let radius = cx.range(
        &r.filter_radius,
        "render.filter_radius",
        0.01,
        64.0,
        default_radius,
    );
    s.filter = match kind {
        "tent" => Filter::Tent { radius },
        "gaussian" => Filter::Gaussian { sigma: radius },
        _ => Filter::Box { radius },
    };
    let threads = match (&r.threads, ov.threads) {
        (_, Some(t)) => t,
        (Some(v), None) => {
            if *v.get_ref() > 1024 {
                cx.err(v, "render.threads", "at most 1024 threads");
                0
            } else {
                *v.get_ref()
            }
        }
        (None, None) => 0,
    };
    s.threads = (threads > 0).then_some(threads as usize);
    type AovList<'a> = Option<(Vec<String>, Option<&'a Spanned<Vec<String>>>)>;
    let aov_names: AovList<'_> = match (&ov.aovs, &r.aov) {
        (Some(list), _) => Some((list.clone(), None)),
        (None, Some(v)) => Some((v.get_ref().clone(), Some(v))),
        (None, None) => None,
    };
    if let Some((list, span)) = aov_names {
        let mut aovs = Vec::new();
        for a in &list {
            match parse_aov(a) {
                Some(x) if !aovs.contains(&x) => aovs.push(x),
                Some(_) => {}
                None => {
                    let msg = format!("unknown AOV `{a}`");
                    let help = suggest(a, &AOV_NAMES);
                    match span {
                        Some(sp) => cx.err_help(sp, "render.aov", msg, help),
                        None => cx
                            .diags
                            .push(Diagnostic::file("--aov", "", msg).with_help(help)),
                    }
                }
            }
        }
        s.aovs = aovs;
    }
    if let Some(v) = &r.engine {
        match parse_engine(v.get_ref()) {
            Some(e) => s.engine = e,
            None => {
                let accepted = format!("accepted values: {}", quote_list(&ENGINE_NAMES));
                let help = match nearest(v.get_ref(), ENGINE_NAMES) {
                    Some(n) => format!("did you mean `{n}`? ({accepted})"),
                    None => accepted,
                };
                cx.err_help(
                    v,
                    "render.engine",
                    format!("unknown engine `{}`", v.get_ref()),
                    help,
                );
            }
        }
    }
    if let Some(e) = ov.engine {
        s.engine = e;
    }
    s
}

/// Engine names accepted by `[render] engine` and `--engine`, in the order of [`parse_engine`].
pub const ENGINE_NAMES: [&str; 2] = ["wide", "scalar"];

/// The engine a `[render] engine` / `--engine` value names (`wide`: eight samples in lockstep,
/// the default; `scalar`: one sample at a time, the reference). Both give the same image.
pub fn parse_engine(s: &str) -> Option<Engine> {
    match s {
        "wide" => Some(Engine::Wide),
        "scalar" => Some(Engine::Scalar),
        _ => None,
    }
}

/// The name of an engine, as [`parse_engine`] reads it.
pub fn engine_name(e: Engine) -> &'static str {
    match e {
        Engine::Wide => ENGINE_NAMES[0],
        Engine::Scalar => ENGINE_NAMES[1],
    }
}

/// AOV names accepted by `[render] aov` and `--aov` (woven-render's [`Aov::key`]s).
pub const AOV_NAMES: [&str; Aov::ALL.len()] = {
    let mut names = [""; Aov::ALL.len()];
    let mut i = 0;
    while i < names.len() {
        names[i] = Aov::ALL[i].key();
        i += 1;
    }
    names
};

fn parse_aov(s: &str) -> Option<Aov> {
    Aov::from_key(s)
}

fn output_options(cx: &mut Cx<'_>, desc: &SceneDesc) -> OutputOptions {
    let r = &desc.render;
    let tone = match cx.choice(&r.tonemap, "render.tonemap", &["filmic", "srgb"], "filmic") {
        "srgb" => ToneCurve::Srgb,
        _ => ToneCurve::Filmic,
    };
    OutputOptions {
        exr: r
            .output
            .as_ref()
            .map(|o| resolve(&cx.src.path, o.get_ref())),
        exposure: cx.range(&r.exposure, "render.exposure", -64.0, 64.0, 0.0),
        tone,
    }
}

fn camera(cx: &mut Cx<'_>, desc: &SceneDesc) -> Camera {
    let d = desc
        .camera
        .as_ref()
        .map(|c| c.get_ref().clone())
        .unwrap_or_default();
    let eye = cx.point(&d.position, "camera.position", Vec3::new(0.0, -4.0, 3.0));
    let target = cx.point(&d.look_at, "camera.look_at", Vec3::ZERO);
    let up = cx.direction(&d.up, "camera.up", Vec3::Z);
    let look_at = LookAt { eye, target, up };
    if (target - eye).length_squared() == 0.0 || (target - eye).cross(up).length_squared() < 1e-12 {
        let span = d
            .position
            .as_ref()
            .map(|p| p.span())
            .or(desc.camera.as_ref().map(|c| c.span()))
            .unwrap_or(0..0);
        cx.diags.push(cx.src.at(
            span,
            "camera",
            "the camera looks along its `up` direction (or `position` equals `look_at`)",
        ));
    }
    let fov = cx.range(&d.fov, "camera.fov", 0.01, 179.0, 40.0);
    match d
        .kind
        .as_ref()
        .map_or("perspective", |k| k.get_ref().as_str())
    {
        "thin_lens" => Camera::ThinLens {
            look_at,
            fov_y_degrees: fov,
            aperture_radius: cx.range(&d.aperture_radius, "camera.aperture_radius", 0.0, 1e6, 0.0),
            focus_distance: cx.range(
                &d.focus_distance,
                "camera.focus_distance",
                1e-6,
                1e7,
                (target - eye).length().max(1e-3),
            ),
        },
        "orthographic" => Camera::Orthographic {
            look_at,
            height: cx.range(&d.height, "camera.height", 1e-6, 1e7, 2.0),
        },
        _ => Camera::Perspective {
            look_at,
            fov_y_degrees: fov,
        },
    }
}

/// The procedural sky: a lat-long map (zenith row first, `+y` up in map space) blending
/// `ground` below the horizon, `horizon` at it and `zenith` above, plus a sun disc.
pub fn sky_map(
    width: u32,
    zenith: Vec3,
    horizon: Vec3,
    ground: Vec3,
    sun_dir: Vec3,
    sun: Vec3,
    sun_size_deg: f32,
) -> EnvMap {
    let height = (width / 2).max(1);
    let sun_dir = sun_dir.normalize();
    let cos_sun = sun_size_deg.to_radians().cos();
    let mut texels = Vec::with_capacity((width * height) as usize);
    for y in 0..height {
        let theta = PI * (y as f32 + 0.5) / height as f32;
        for x in 0..width {
            let phi = 2.0 * PI * (x as f32 + 0.5) / width as f32;
            let d = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let base = if d.y >= 0.0 {
                horizon.lerp(zenith, d.y.powf(0.5))
            } else {
                horizon.lerp(ground, (-d.y * 8.0).min(1.0))
            };
            let s = if d.dot(sun_dir) >= cos_sun {
                sun
            } else {
                Vec3::ZERO
            };
            texels.push(base + s);
        }
    }
    EnvMap {
        width,
        height,
        texels,
    }
}

fn environment(cx: &mut Cx<'_>, desc: &SceneDesc) -> Option<Environment> {
    let e = desc.environment.as_ref()?;
    let d = e.get_ref();
    let up = cx.direction(&d.up, "environment.up", Vec3::Z).normalize();
    let rot_deg = cx.range(&d.rotation, "environment.rotation", -3600.0, 3600.0, 0.0);
    // Map space has +y up: put it on the world's up axis, then turn about that axis.
    let rotation = Mat3::from_quat(
        Quat::from_axis_angle(up, rot_deg.to_radians()) * Quat::from_rotation_arc(Vec3::Y, up),
    );
    let scale = cx.range(&d.scale, "environment.scale", 0.0, 1e6, 1.0);
    match d.kind.as_ref().map(|k| k.get_ref().as_str()) {
        Some("constant") => Some(Environment::Constant(cx.vec3(
            &d.radiance,
            "environment.radiance",
            0.0,
            1e6,
            Vec3::ONE,
        ))),
        Some("map") => {
            let Some(p) = &d.path else {
                cx.err(e, "environment", "a `map` environment needs a `path`");
                return None;
            };
            let file = cx.file(p, "environment.path")?;
            match read_rgb(&file) {
                Ok(img) => Some(Environment::Map {
                    map: EnvMap {
                        width: img.width as u32,
                        height: img.height as u32,
                        texels: img
                            .pixels
                            .iter()
                            .map(|p| Vec3::from_array(*p).max(Vec3::ZERO))
                            .collect(),
                    },
                    scale,
                    rotation,
                }),
                Err(err) => {
                    cx.err(p, "environment.path", format!("{err:#}"));
                    None
                }
            }
        }
        Some("sky") => {
            let res = match &d.resolution {
                Some(r) if !(8..=4096).contains(r.get_ref()) => {
                    cx.err(
                        r,
                        "environment.resolution",
                        format!("{} is outside 8..=4096", r.get_ref()),
                    );
                    256
                }
                Some(r) => *r.get_ref(),
                None => 256,
            };
            let map = sky_map(
                res,
                cx.vec3(
                    &d.zenith,
                    "environment.zenith",
                    0.0,
                    1e6,
                    Vec3::new(0.35, 0.55, 1.0),
                ),
                cx.vec3(
                    &d.horizon,
                    "environment.horizon",
                    0.0,
                    1e6,
                    Vec3::new(1.0, 0.95, 0.9),
                ),
                cx.vec3(&d.ground, "environment.ground", 0.0, 1e6, Vec3::splat(0.2)),
                // map space: +y up; sun_direction is given in world space and mapped back.
                rotation.transpose()
                    * cx.direction(
                        &d.sun_direction,
                        "environment.sun_direction",
                        Vec3::new(0.5, -0.3, 0.8),
                    )
                    .normalize(),
                cx.vec3(
                    &d.sun_radiance,
                    "environment.sun_radiance",
                    0.0,
                    1e9,
                    Vec3::splat(2000.0),
                ),
                cx.range(&d.sun_size, "environment.sun_size", 0.1, 45.0, 1.5),
            );
            Some(Environment::Map {
                map,
                scale,
                rotation,
            })
        }
        _ => None, // kind errors were reported while parsing
    }
}

fn light(cx: &mut Cx<'_>, d: &crate::scene_file::LightDesc, key: &str) -> Option<Light> {
    let k = |s: &str| format!("{key}.{s}");
    match d.kind.as_ref().map(|k| k.get_ref().as_str()) {
        Some("point") => Some(Light::Point {
            position: cx.point(&d.position, &k("position"), Vec3::new(0.0, 0.0, 5.0)),
            intensity: cx.vec3(&d.intensity, &k("intensity"), 0.0, 1e9, Vec3::splat(10.0)),
        }),
        Some("spot") => {
            let position = cx.point(&d.position, &k("position"), Vec3::new(0.0, 0.0, 5.0));
            let direction = match (&d.direction, &d.target) {
                (Some(_), _) | (None, None) => {
                    cx.direction(&d.direction, &k("direction"), -Vec3::Z)
                }
                (None, Some(t)) => {
                    let tp = cx.point(&d.target, &k("target"), Vec3::ZERO);
                    if (tp - position).length_squared() == 0.0 {
                        cx.err(t, &k("target"), "the target equals the position");
                    }
                    tp - position
                }
            };
            let cone = cx.range(&d.cone_angle, &k("cone_angle"), 0.01, 180.0, 30.0);
            Some(Light::Spot {
                position,
                direction,
                intensity: cx.vec3(&d.intensity, &k("intensity"), 0.0, 1e9, Vec3::splat(10.0)),
                cone_angle_degrees: cone,
                falloff_start_degrees: cx.range(
                    &d.falloff_start,
                    &k("falloff_start"),
                    0.0,
                    cone,
                    cone * 0.8,
                ),
            })
        }
        Some("directional") => Some(Light::Directional {
            to_light: cx.direction(&d.direction, &k("direction"), Vec3::Z),
            irradiance: cx.vec3(&d.irradiance, &k("irradiance"), 0.0, 1e9, Vec3::splat(3.0)),
            angular_radius_degrees: cx.range(
                &d.angular_radius,
                &k("angular_radius"),
                0.0,
                89.0,
                0.27,
            ),
        }),
        _ => None,
    }
}

fn plain_material(cx: &mut Cx<'_>, d: &MaterialDesc, kind: &str, key: &str) -> Option<Material> {
    let k = |s: &str| format!("{key}.{s}");
    Some(match kind {
        "diffuse" => Material::Diffuse {
            reflectance: cx.vec3(&d.albedo, &k("albedo"), 0.0, 1.0, Vec3::splat(0.5)),
            texture: None,
        },
        "conductor" => {
            let (mut eta, mut kk) = Metal::Aluminium.eta_k();
            if let Some(m) = &d.metal {
                let metal = match cx.choice(
                    &d.metal,
                    &k("metal"),
                    &["gold", "silver", "copper", "aluminium"],
                    "aluminium",
                ) {
                    "gold" => Metal::Gold,
                    "silver" => Metal::Silver,
                    "copper" => Metal::Copper,
                    _ => Metal::Aluminium,
                };
                let _ = m;
                (eta, kk) = metal.eta_k();
            }
            eta = cx.vec3(&d.eta, &k("eta"), 1e-3, 100.0, eta);
            kk = cx.vec3(&d.k, &k("k"), 0.0, 100.0, kk);
            Material::Conductor {
                eta,
                k: kk,
                roughness: cx.range(&d.roughness, &k("roughness"), 0.0, 1.0, 0.1),
            }
        }
        "dielectric" => Material::Dielectric {
            ior: cx.range(&d.ior, &k("ior"), 1.0, 4.0, 1.5),
            roughness: cx.range(&d.roughness, &k("roughness"), 0.0, 1.0, 0.0),
        },
        "thin_dielectric" => Material::ThinDielectric {
            ior: cx.range(&d.ior, &k("ior"), 1.0, 4.0, 1.5),
        },
        "emission" => Material::Emission {
            radiance: cx.vec3(&d.radiance, &k("radiance"), 0.0, 1e9, Vec3::ONE),
            two_sided: d.two_sided.as_ref().is_some_and(|b| *b.get_ref()),
        },
        "null" => Material::Null,
        _ => return None,
    })
}

/// The pattern of a woven material plus per-yarn colours from a WIF file (if any).
pub struct LoadedPattern {
    /// The pattern.
    pub pattern: WeavePattern,
    /// Warp colours per end (WIF).
    pub warp_colours: Vec<[f32; 3]>,
    /// Weft colours per pick (WIF).
    pub weft_colours: Vec<[f32; 3]>,
}

/// Build the pattern of `pattern = { ... }`; errors are recorded in `cx`.
fn pattern(cx: &mut Cx<'_>, ps: &Spanned<PatternDesc>, key: &str) -> Option<LoadedPattern> {
    let p = ps.get_ref();
    let k = |s: &str| format!("{key}.{s}");
    let sources: Vec<&str> = [
        ("name", p.name.is_some()),
        ("preset", p.preset.is_some()),
        ("rows", p.rows.is_some()),
        ("file", p.file.is_some()),
        ("wif", p.wif.is_some()),
        ("image", p.image.is_some()),
    ]
    .iter()
    .filter(|(_, on)| *on)
    .map(|(n, _)| *n)
    .collect();
    if sources.len() != 1 {
        cx.err_help(
            ps,
            key,
            if sources.is_empty() {
                "the pattern gives no source".to_string()
            } else {
                format!(
                    "the pattern gives {} sources ({}); give exactly one",
                    sources.len(),
                    sources.join(", ")
                )
            },
            "one of `name`, `preset`, `rows`, `file`, `wif`, `image`",
        );
        return None;
    }
    let mut warp_colours = Vec::new();
    let mut weft_colours = Vec::new();
    let face = match cx.choice(&p.face, &k("face"), &["warp", "weft"], "warp") {
        "weft" => Face::Weft,
        _ => Face::Warp,
    };
    let mut pat = match sources[0] {
        "name" => {
            let n = p.name.as_ref()?;
            match weaves::named(n.get_ref()) {
                Ok(w) => w,
                Err(e) => {
                    cx.err(n, &k("name"), e.to_string());
                    return None;
                }
            }
        }
        "preset" => {
            let pr = p.preset.as_ref()?;
            let get = |v: &Opt<u32>, d: u32| v.as_ref().map_or(d, |x| *x.get_ref());
            let r = match pr.get_ref().as_str() {
                "plain" => Ok(WeavePattern::plain()),
                "basket" => WeavePattern::basket(get(&p.n, 2) as usize),
                "twill" => {
                    WeavePattern::twill(get(&p.up, 2), get(&p.down, 2), get(&p.shift, 1), face)
                }
                "satin" => {
                    let n = get(&p.n, 5);
                    WeavePattern::satin(
                        n,
                        get(&p.shift, weaves::default_satin_move(n).unwrap_or(2)),
                        face,
                    )
                }
                other => {
                    cx.err_help(
                        pr,
                        &k("preset"),
                        format!("unknown preset `{other}`"),
                        suggest(other, &["plain", "basket", "twill", "satin"]),
                    );
                    return None;
                }
            };
            match r {
                Ok(w) => w,
                Err(e) => {
                    cx.err(pr, &k("preset"), e.to_string());
                    return None;
                }
            }
        }
        "rows" => {
            let rows = p.rows.as_ref()?;
            match WeavePattern::parse(&rows.get_ref().join("\n")) {
                Ok(w) => w,
                Err(e) => {
                    cx.err(rows, &k("rows"), e.to_string());
                    return None;
                }
            }
        }
        "file" => {
            let f = p.file.as_ref()?;
            let path = cx.file(f, &k("file"))?;
            let text = match std::fs::read_to_string(&path) {
                Ok(t) => t,
                Err(e) => {
                    cx.err(
                        f,
                        &k("file"),
                        format!("cannot read {}: {e}", path.display()),
                    );
                    return None;
                }
            };
            match WeavePattern::parse(&text) {
                Ok(w) => w,
                Err(e) => {
                    cx.err(f, &k("file"), format!("{}: {e}", path.display()));
                    return None;
                }
            }
        }
        "wif" => {
            let f = p.wif.as_ref()?;
            let path = cx.file(f, &k("wif"))?;
            let w = match Wif::read(&path) {
                Ok(w) => w,
                Err(e) => {
                    cx.err(f, &k("wif"), e.to_string());
                    return None;
                }
            };
            if p.wif_colours.as_ref().is_none_or(|b| *b.get_ref()) {
                warp_colours = w.warp_colours.iter().flatten().copied().collect();
                weft_colours = w.weft_colours.iter().flatten().copied().collect();
            }
            match w.pattern() {
                Ok(pat) => pat,
                Err(e) => {
                    cx.err(f, &k("wif"), e.to_string());
                    return None;
                }
            }
        }
        _ => {
            let f = p.image.as_ref()?;
            let path = cx.file(f, &k("image"))?;
            let mut opts = ImagePatternOptions::new();
            if let Some(fill) = &p.fill {
                let mut v = Vec::new();
                for n in fill.get_ref() {
                    match weaves::named(n) {
                        Ok(w) => v.push(w),
                        Err(e) => cx.err(fill, &k("fill"), e.to_string()),
                    }
                }
                opts.fill = v;
            }
            if let Some(m) = &p.max_float {
                opts.max_float = *m.get_ref() as usize;
            }
            if let Some(s) = &p.size {
                let [r, c] = *s.get_ref();
                let max = woven_core::MAX_SIDE as u32;
                if r == 0 || c == 0 || r > max || c > max {
                    cx.err(
                        s,
                        &k("size"),
                        format!("{r}x{c}: each side must be in 1..={max}"),
                    );
                    return None;
                }
                opts.size = Some((r as usize, c as usize));
            }
            if let Some(u) = &p.upright {
                opts.upright = *u.get_ref();
            }
            let img = match GreyImage::read(&path) {
                Ok(i) => i,
                Err(e) => {
                    cx.err(f, &k("image"), e.to_string());
                    return None;
                }
            };
            match pattern_from_image(&img, &opts) {
                Ok((pat, _)) => pat,
                Err(e) => {
                    cx.err(f, &k("image"), e.to_string());
                    return None;
                }
            }
        }
    };
    if p.transpose.as_ref().is_some_and(|b| *b.get_ref()) {
        pat = pat.transpose();
        std::mem::swap(&mut warp_colours, &mut weft_colours);
    }
    if p.invert.as_ref().is_some_and(|b| *b.get_ref()) {
        pat = pat.complement();
    }
    Some(LoadedPattern {
        pattern: pat,
        warp_colours,
        weft_colours,
    })
}

/// Family colour and per-thread tints from WIF per-thread colours: the family colour is the
/// per-channel maximum over the threads (1 where that is 0), each thread's tint its colour
/// divided by it, so thread `i` renders in its own colour.
fn wif_tints(c: &[[f32; 3]]) -> Option<(Vec3, Vec<Vec3>)> {
    if c.is_empty() {
        return None;
    }
    let max = c
        .iter()
        .fold(Vec3::ZERO, |m, x| m.max(Vec3::from_array(*x)));
    let fam = Vec3::select(max.cmpgt(Vec3::ZERO), max, Vec3::ONE);
    let tints = c
        .iter()
        .map(|x| (Vec3::from_array(*x) / fam).clamp(Vec3::ZERO, Vec3::ONE))
        .collect();
    Some((fam, tints))
}

fn family(
    cx: &mut Cx<'_>,
    fd: Option<&Spanned<FamilyDesc>>,
    base: FamilyParams,
    key: &str,
    wif_colour: Option<Vec3>,
) -> FamilyParams {
    let mut f = base;
    if let Some(c) = wif_colour {
        f.appearance.body_reflection = c;
        f.appearance.body_transmission = c;
    }
    let Some(fd) = fd else {
        return f;
    };
    let d = fd.get_ref();
    let k = |s: &str| format!("{key}.{s}");
    let a = &mut f.appearance;
    if d.colour.is_some() {
        let c = cx.vec3(&d.colour, &k("colour"), 0.0, 1.0, a.body_reflection);
        a.body_reflection = c;
        a.body_transmission = c;
    }
    a.eta = cx.range(&d.eta, &k("eta"), 1.0, 3.0, a.eta);
    a.spec_colour = cx.vec3(&d.spec_colour, &k("spec_colour"), 0.0, 1.0, a.spec_colour);
    if let Some(r) = &d.spec_roughness {
        let v = Vec2::from_array(*r.get_ref());
        if v.min_element() >= woven_core::MIN_ROUGHNESS && v.max_element() <= 1.0 {
            a.spec_roughness = v;
        } else {
            cx.err(
                r,
                &k("spec_roughness"),
                format!(
                    "{:?}: each must be in [{}, 1]",
                    r.get_ref(),
                    woven_core::MIN_ROUGHNESS
                ),
            );
        }
    }
    a.trans_colour = cx.vec3(
        &d.trans_colour,
        &k("trans_colour"),
        0.0,
        1.0,
        a.trans_colour,
    );
    a.trans_roughness = cx.range(
        &d.trans_roughness,
        &k("trans_roughness"),
        woven_core::MIN_ROUGHNESS,
        1.0,
        a.trans_roughness,
    );
    a.body_reflection = cx.vec3(
        &d.body_reflection,
        &k("body_reflection"),
        0.0,
        1.0,
        a.body_reflection,
    );
    a.body_transmission = cx.vec3(
        &d.body_transmission,
        &k("body_transmission"),
        0.0,
        1.0,
        a.body_transmission,
    );
    a.m_r = cx.range(&d.m_r, &k("m_r"), 0.0, 1.0, a.m_r);
    a.beta = cx.range(&d.beta, &k("beta"), 0.0, 1.0, a.beta);
    a.sigma_spec_r = cx.range(
        &d.sigma_spec_r,
        &k("sigma_spec_r"),
        0.0,
        1e4,
        a.sigma_spec_r,
    );
    a.sigma_body_r = cx.range(
        &d.sigma_body_r,
        &k("sigma_body_r"),
        0.0,
        1e4,
        a.sigma_body_r,
    );
    a.ao_floor_ply = cx.range(
        &d.ao_floor_ply,
        &k("ao_floor_ply"),
        0.0,
        1.0,
        a.ao_floor_ply,
    );
    a.ao_floor_fibre = cx.range(
        &d.ao_floor_fibre,
        &k("ao_floor_fibre"),
        0.0,
        1.0,
        a.ao_floor_fibre,
    );
    let fp = &mut f.fibre;
    if let Some(n) = &d.plies {
        if !(1..=16).contains(n.get_ref()) {
            cx.err(n, &k("plies"), format!("{} is outside 1..=16", n.get_ref()));
        } else {
            fp.plies = Generator::Ring {
                count: *n.get_ref(),
                radius: None,
                jitter: 0.0,
                seed: 1,
            };
        }
    }
    if let Some(n) = &d.fibres {
        if !(1..=255).contains(n.get_ref()) {
            cx.err(
                n,
                &k("fibres"),
                format!("{} is outside 1..=255", n.get_ref()),
            );
        } else {
            fp.fibres = Generator::Ring {
                count: *n.get_ref(),
                radius: None,
                jitter: 0.0,
                seed: 2,
            };
        }
    }
    fp.ply_twist_r = cx.range(
        &d.ply_twist_r,
        &k("ply_twist_r"),
        -20.0,
        20.0,
        fp.ply_twist_r,
    );
    fp.fibre_twist_r = cx.range(
        &d.fibre_twist_r,
        &k("fibre_twist_r"),
        -20.0,
        20.0,
        fp.fibre_twist_r,
    );
    if d.ao_model.is_some() {
        fp.ao = match cx.choice(
            &d.ao_model,
            &k("ao_model"),
            &["geometric", "code"],
            "geometric",
        ) {
            "code" => AoModel::Code,
            _ => AoModel::Geometric,
        };
    }
    if d.texture_precision.is_some() {
        let options = ["quantised", "f32"];
        fp.precision = match cx.choice(
            &d.texture_precision,
            &k("texture_precision"),
            &options,
            "quantised",
        ) {
            "f32" => TexturePrecision::F32,
            _ => TexturePrecision::default(),
        };
    }
    f
}

/// Woven material keys → `WovenParams` (A's type) plus the pattern's weavability report.
fn woven_material(
    cx: &mut Cx<'_>,
    m: &Spanned<MaterialDesc>,
    key: &str,
) -> Option<(WovenParams, String)> {
    let d = m.get_ref();
    let k = |s: &str| format!("{key}.{s}");
    let (tu, tv) = match &d.repeat {
        None => (1.0, 1.0),
        Some(r) => {
            let [u, v] = *r.get_ref();
            if u.is_finite() && v.is_finite() && u > 0.0 && v > 0.0 && u <= 1e6 && v <= 1e6 {
                (u, v)
            } else {
                cx.err(
                    r,
                    &k("repeat"),
                    format!("{:?}: both must be in (0, 1e6]", r.get_ref()),
                );
                (1.0, 1.0)
            }
        }
    };
    let mut params = match &d.preset {
        None => WovenParams::new(WeavePattern::plain(), tu, tv),
        Some(p) => {
            let preset = match p.get_ref().as_str() {
                "cotton_plain" => Some(Preset::CottonPlain),
                "silk_satin" => Some(Preset::SilkSatin),
                "polyester_twill" => Some(Preset::PolyesterTwill),
                "denim_twill" => Some(Preset::DenimTwill),
                other => {
                    cx.err_help(
                        p,
                        &k("preset"),
                        format!("unknown woven preset `{other}`"),
                        suggest(other, &WOVEN_PRESETS),
                    );
                    None
                }
            };
            WovenParams::preset(preset.unwrap_or(Preset::CottonPlain), tu, tv)
        }
    };
    let mut wif_warp = None;
    let mut wif_weft = None;
    match &d.pattern {
        Some(ps) => {
            let lp = pattern(cx, ps, &k("pattern"))?;
            wif_warp = wif_tints(&lp.warp_colours);
            wif_weft = wif_tints(&lp.weft_colours);
            params.weave.pattern = lp.pattern;
        }
        None if d.preset.is_none() => {
            cx.err_help(
                m,
                key,
                "a woven material needs a `pattern` or a `preset`",
                "e.g. pattern = { name = \"twill2/2\" }",
            );
            return None;
        }
        None => {}
    }
    let w = &mut params.weave;
    w.radius_warp = cx.range(&d.radius_warp, &k("radius_warp"), 0.01, 1.0, w.radius_warp);
    w.radius_weft = cx.range(&d.radius_weft, &k("radius_weft"), 0.01, 1.0, w.radius_weft);
    w.h0 = cx.range(&d.h0, &k("h0"), -1.0, 1.0, w.h0);
    w.shadow_eps = cx.range(&d.shadow_eps, &k("shadow_eps"), 0.0, 1.0, w.shadow_eps);
    // `None`: the mode's own default (5 for `bracketed_newton`, 4 otherwise).
    let iters = match &d.parallax_iters {
        Some(n) if !(1..=64).contains(n.get_ref()) => {
            cx.err(
                n,
                &k("parallax_iters"),
                format!("{} is outside 1..=64", n.get_ref()),
            );
            None
        }
        Some(n) => Some(*n.get_ref()),
        None => None,
    };
    w.parallax = match cx.choice(
        &d.parallax,
        &k("parallax"),
        &[
            "bracketed_newton",
            "bracketed",
            "fixed_point",
            "paper_two_step",
            "paper_two_step_a",
            "off",
        ],
        "bracketed_newton",
    ) {
        "off" => ParallaxMode::Off,
        "fixed_point" => ParallaxMode::FixedPoint {
            n: iters.unwrap_or(4),
        },
        "paper_two_step" => ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
        "paper_two_step_a" => ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        },
        "bracketed" => ParallaxMode::Bracketed {
            iters: iters.unwrap_or(4),
            midpoint: true,
        },
        _ => ParallaxMode::BracketedNewton {
            iters: iters.unwrap_or(5),
            midpoint: true,
        },
    };
    w.yarn_top = match cx.choice(
        &d.yarn_top,
        &k("yarn_top"),
        &["envelope1", "centreline", "corrected", "exact"],
        "envelope1",
    ) {
        "centreline" => YarnTop::Centreline,
        "corrected" => YarnTop::Corrected,
        "exact" => YarnTop::Exact,
        _ => YarnTop::Envelope1,
    };
    if let Some(b) = &d.shadowing {
        params.shadowing = *b.get_ref();
    }
    if let Some(b) = &d.double_layer {
        params.double_layer = *b.get_ref();
    }
    if let Some(b) = &d.fibre_detail {
        params.fibre_detail = *b.get_ref();
    }
    params.combine = match cx.choice(
        &d.combine,
        &k("combine"),
        &["normalized", "additive"],
        "normalized",
    ) {
        "additive" => CombineMode::Additive,
        _ => CombineMode::Normalized,
    };
    // WIF colours apply unless the family's `colour` is given (which then wins).
    let own =
        |f: &Option<Spanned<FamilyDesc>>| f.as_ref().is_some_and(|f| f.get_ref().colour.is_some());
    let (wif_warp, wif_weft) = (
        wif_warp.filter(|_| !own(&d.warp)),
        wif_weft.filter(|_| !own(&d.weft)),
    );
    let (warp_c, warp_t) = wif_warp.map_or((None, Vec::new()), |(c, t)| (Some(c), t));
    let (weft_c, weft_t) = wif_weft.map_or((None, Vec::new()), |(c, t)| (Some(c), t));
    params.warp = family(cx, d.warp.as_ref(), params.warp, &k("warp"), warp_c);
    params.weft = family(cx, d.weft.as_ref(), params.weft, &k("weft"), weft_c);
    params.warp_tints = warp_t;
    params.weft_tints = weft_t;
    let report = weaves::report(&params.weave.pattern, &params.weave.pattern.weavability());
    Some((params, report))
}

/// Woven presets accepted by `preset`.
pub const WOVEN_PRESETS: [&str; 4] = [
    "cotton_plain",
    "silk_satin",
    "polyester_twill",
    "denim_twill",
];

fn shape_mesh(cx: &mut Cx<'_>, s: &Spanned<ShapeDesc>, key: &str, woven: bool) -> Option<Mesh> {
    let d = s.get_ref();
    let k = |x: &str| format!("{key}.{x}");
    let segs = |cx: &mut Cx<'_>, default: [u32; 2]| -> [u32; 2] {
        match &d.segments {
            None => default,
            Some(v) => match v.get_ref().as_slice() {
                [n] if (1..=4096).contains(n) => [*n, *n],
                [a, b] if (1..=4096).contains(a) && (1..=4096).contains(b) => [*a, *b],
                _ => {
                    cx.err(v, &k("segments"), "one or two counts in 1..=4096");
                    default
                }
            },
        }
    };
    let kind = d.kind.as_ref().map(|x| x.get_ref().as_str())?;
    let size_n = |cx: &mut Cx<'_>, n: usize, default: &[f32]| -> Vec<f32> {
        match &d.size {
            None => default.to_vec(),
            Some(v)
                if v.get_ref().len() == n
                    && v.get_ref().iter().all(|x| x.is_finite() && *x > 0.0) =>
            {
                v.get_ref().clone()
            }
            Some(v) => {
                cx.err(v, &k("size"), format!("{n} positive numbers expected"));
                default.to_vec()
            }
        }
    };
    let result = match kind {
        "obj" => {
            let Some(p) = &d.path else {
                cx.err(s, key, "an `obj` shape needs a `path`");
                return None;
            };
            let file = cx.file(p, &k("path"))?;
            crate::mesh_io::load_obj(&file).map_err(|e| format!("{e:#}"))
        }
        "rectangle" => {
            let sz = size_n(cx, 2, &[2.0, 2.0]);
            let [a, b] = segs(cx, [1, 1]);
            Mesh::rectangle(sz[0], sz[1], a, b).map_err(|e| e.to_string())
        }
        "cuboid" => {
            let sz = size_n(cx, 3, &[1.0, 1.0, 1.0]);
            Mesh::cuboid(Vec3::new(sz[0], sz[1], sz[2])).map_err(|e| e.to_string())
        }
        "sphere" => {
            let r = cx.range(&d.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, b] = segs(cx, [64, 32]);
            Mesh::sphere(r, a.max(3), b.max(2)).map_err(|e| e.to_string())
        }
        "cylinder" => {
            let r = cx.range(&d.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let h = cx.range(&d.height, &k("height"), 1e-6, 1e7, 1.0);
            let [a, _] = segs(cx, [64, 64]);
            Mesh::cylinder(r, h, a.max(3)).map_err(|e| e.to_string())
        }
        "disk" => {
            let r = cx.range(&d.radius, &k("radius"), 1e-6, 1e7, 1.0);
            let [a, _] = segs(cx, [64, 64]);
            Mesh::disk(r, a.max(3)).map_err(|e| e.to_string())
        }
        _ => return None,
    };
    let mut mesh = match result {
        Ok(m) => m,
        Err(e) => {
            cx.err(s, key, e);
            return None;
        }
    };
    if let Some(pu) = &d.planar_uv {
        match crate::mesh_io::planar_uvs(&mesh, pu.get_ref()) {
            Some(uv) => match Mesh::new(
                mesh.positions.clone(),
                mesh.normals.clone(),
                Some(uv),
                mesh.indices.clone(),
            ) {
                Ok(m) => mesh = m,
                Err(e) => {
                    cx.err(pu, &k("planar_uv"), e.to_string());
                    return None;
                }
            },
            None => {
                cx.err_help(
                    pu,
                    &k("planar_uv"),
                    format!("unknown projection `{}`", pu.get_ref()),
                    "one of `xy`, `xz`, `yz`",
                );
                return None;
            }
        }
    }
    if woven && mesh.uvs.is_none() {
        let span = d.path.as_ref().map_or(s.span(), |p| p.span());
        cx.diags.push(
            cx.src
                .at(span, k("path"), "a woven material needs texture coordinates, and this mesh has none")
                .with_help("add UVs to the OBJ file, or set `planar_uv = \"xy\"` (or \"xz\", \"yz\") on the shape"),
        );
        return None;
    }
    Some(mesh)
}

fn transform(cx: &mut Cx<'_>, d: &ShapeDesc, key: &str) -> Option<Affine3A> {
    let k = |x: &str| format!("{key}.{x}");
    let t = cx.point(&d.translate, &k("translate"), Vec3::ZERO);
    let r = cx.vec3(&d.rotate, &k("rotate"), -3600.0, 3600.0, Vec3::ZERO);
    let s = match &d.scale {
        None => Vec3::ONE,
        Some(v) => {
            let x = Vec3::from_array(v.get_ref().vec3());
            if x.is_finite() && x.abs().min_element() > 1e-9 {
                x
            } else {
                cx.err(v, &k("scale"), "must be finite and non-zero");
                return None;
            }
        }
    };
    let q = Quat::from_rotation_z(r.z.to_radians())
        * Quat::from_rotation_y(r.y.to_radians())
        * Quat::from_rotation_x(r.x.to_radians());
    Some(Affine3A::from_scale_rotation_translation(s, q, t))
}

/// Read, parse and convert a scene file.
pub fn load(path: &Path, ov: &Overrides) -> Result<Loaded, Diagnostics> {
    let (src, desc, mut diags) = crate::scene_file::read_scene(path)?;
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
