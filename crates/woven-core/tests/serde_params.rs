//! Material files: `WovenParams` through serde (TOML and JSON). Round trips are exact, a partial
//! file takes the defaults, unknown keys and bad pattern rows are errors that name them, and a
//! material built from a round-tripped description evaluates bit for bit like the original.
//!
//! Run with `cargo test --release -p woven-core --features serde --test serde_params`.
#![cfg(feature = "serde")]

use glam::{Vec2, Vec3};
use proptest::prelude::*;
use serde_json::Value;
use woven_core::{
    AoModel, Bsdf, CombineMode, Face, Generator, MAX_SIDE, MeshPoint, ParallaxMode, ParamError,
    Preset, Resolved, TexturePrecision, TwoStepReading, WeavePattern, WovenMaterial, WovenParams,
    YarnTop,
};

/// What an empty file means: `WovenParams::new` of a plain weave, one tile per UV unit.
fn defaults() -> WovenParams {
    WovenParams::new(WeavePattern::plain(), 1.0, 1.0)
}

/// A description in which every leaf value differs from [`defaults`] (checked by
/// `the_non_default_description_changes_every_leaf`), and which `WovenMaterial::new` accepts.
fn non_default() -> WovenParams {
    let mut p = WovenParams::new(
        WeavePattern::from_rows(&[[1u8, 1, 0, 1, 0], [0, 1, 1, 0, 1], [1, 0, 1, 1, 0]])
            .expect("valid rows"),
        6.5,
        3.25,
    );
    let w = &mut p.weave;
    w.radius_warp = 0.41;
    w.radius_weft = 0.46;
    w.h0 = 0.3;
    w.parallax = ParallaxMode::FixedPoint { n: 6 };
    w.yarn_top = YarnTop::Corrected;
    w.grazing_min = 0.1;
    w.shadow_eps = 0.5;
    for (fam, k) in [(&mut p.warp, 0.0f32), (&mut p.weft, 0.01)] {
        let a = &mut fam.appearance;
        a.eta = 1.33 + k;
        a.spec_colour = Vec3::new(0.9, 0.8, 0.7) - k;
        a.spec_roughness = Vec2::new(0.35, 0.45) + k;
        a.trans_colour = Vec3::new(0.3, 0.2, 0.15) + k;
        a.trans_roughness = 0.6 + k;
        a.body_reflection = Vec3::new(0.5, 0.4, 0.3) + k;
        a.body_transmission = Vec3::new(0.6, 0.5, 0.2) + k;
        a.m_r = 0.3 + k;
        a.beta = 0.4 + k;
        a.sigma_spec_r = 5.0 + k;
        a.sigma_body_r = 1.5 + k;
        a.ao_floor_ply = 0.7 + k;
        a.ao_floor_fibre = 0.4 + k;
        fam.colour = Some(Vec3::new(0.1, 0.06, 0.04) + k);
        let f = &mut fam.fibre;
        f.ply_twist_r = 1.25 + k;
        f.fibre_twist_r = 0.3 + k;
        f.resolution = 256;
        f.ao_rays = 32;
        // Above i64::MAX: the `toml` crate reads and writes the full u64 range.
        f.seed = u64::MAX - 7;
    }
    p.warp.fibre.plies = Generator::Ring {
        count: 4,
        radius: Some(0.3),
        jitter: 0.25,
        seed: 77,
    };
    p.warp.fibre.fibres = Generator::Density {
        count: 30,
        fibre_radius: 0.08,
        epsilon: 0.1,
        beta: 2.0,
        seed: 5,
    };
    p.weft.fibre.plies = Generator::Ring {
        count: 5,
        radius: None,
        jitter: 0.5,
        seed: 9,
    };
    p.warp.fibre.ao = AoModel::Code;
    p.warp.fibre.precision = TexturePrecision::F32;
    p.weft.fibre.ao = AoModel::Code;
    p.weft.fibre.precision = TexturePrecision::Quantised {
        delta_bits: 12,
        ao_bits: 6,
    };
    p.weft.fibre.fibres = Generator::DartThrowing {
        count: 50,
        packing: 0.4,
        seed: 13,
    };
    p.combine = CombineMode::Additive;
    p.shadowing = false;
    p.double_layer = false;
    p.fibre_detail = false;
    p.multiple_scattering = true;
    p.warp_tints = vec![Vec3::new(0.5, 0.6, 0.7), Vec3::ONE];
    p.weft_tints = vec![Vec3::new(0.2, 0.3, 0.4)];
    p
}

/// `non_default` with the detail, shadowing and double layer on and the default (bracketed)
/// parallax, so the evaluation comparison exercises the whole pipeline.
fn non_default_detailed() -> WovenParams {
    let mut p = non_default();
    p.shadowing = true;
    p.double_layer = true;
    p.fibre_detail = true;
    p.weave.parallax = ParallaxMode::DEFAULT;
    p
}

fn via_toml(p: &WovenParams) -> WovenParams {
    let text = toml::to_string(p).expect("serialise to TOML");
    toml::from_str(&text).unwrap_or_else(|e| panic!("read back TOML:\n{text}\n{e}"))
}

fn via_json(p: &WovenParams) -> WovenParams {
    let text = serde_json::to_string(p).expect("serialise to JSON");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("read back JSON:\n{text}\n{e}"))
}

/// Bit patterns of every float leaf (PartialEq alone would let `-0.0` stand for `0.0`).
fn float_bits(p: &WovenParams) -> Vec<u32> {
    let mut out = Vec::new();
    let w = &p.weave;
    out.extend(
        [
            w.tiles_u,
            w.tiles_v,
            w.radius_warp,
            w.radius_weft,
            w.h0,
            w.grazing_min,
            w.shadow_eps,
        ]
        .map(f32::to_bits),
    );
    for fam in [&p.warp, &p.weft] {
        let a = &fam.appearance;
        for v in [
            a.spec_colour,
            a.trans_colour,
            a.body_reflection,
            a.body_transmission,
        ] {
            out.extend(v.to_array().map(f32::to_bits));
        }
        out.extend(a.spec_roughness.to_array().map(f32::to_bits));
        out.extend(
            [
                a.eta,
                a.trans_roughness,
                a.m_r,
                a.beta,
                a.sigma_spec_r,
                a.sigma_body_r,
                a.ao_floor_ply,
                a.ao_floor_fibre,
                fam.fibre.ply_twist_r,
                fam.fibre.fibre_twist_r,
            ]
            .map(f32::to_bits),
        );
    }
    for t in p.warp_tints.iter().chain(&p.weft_tints) {
        out.extend(t.to_array().map(f32::to_bits));
    }
    out
}

fn assert_same(a: &WovenParams, b: &WovenParams, what: &str) {
    assert_eq!(a, b, "{what}");
    assert_eq!(float_bits(a), float_bits(b), "{what}: float bits");
}

#[test]
fn an_empty_file_is_the_defaults_and_the_defaults_round_trip() {
    let empty_toml: WovenParams = toml::from_str("").expect("empty TOML");
    assert_same(&empty_toml, &defaults(), "empty TOML");
    let empty_json: WovenParams = serde_json::from_str("{}").expect("empty JSON object");
    assert_same(&empty_json, &defaults(), "empty JSON");
    assert_same(&via_toml(&defaults()), &defaults(), "defaults via TOML");
    assert_same(&via_json(&defaults()), &defaults(), "defaults via JSON");
}

/// Every leaf of `b`'s serialised tree that also exists in `a` at the same path and holds the
/// same value (a changed enum variant or list length counts as different).
fn equal_leaves(a: &Value, b: &Value, path: &str, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(ma), Value::Object(mb)) => {
            for (k, va) in ma {
                if let Some(vb) = mb.get(k) {
                    equal_leaves(va, vb, &format!("{path}.{k}"), out);
                }
            }
        }
        (Value::Array(xa), Value::Array(xb)) if xa.len() == xb.len() => {
            for (i, (va, vb)) in xa.iter().zip(xb).enumerate() {
                equal_leaves(va, vb, &format!("{path}[{i}]"), out);
            }
        }
        _ if a == b => out.push(path.to_string()),
        _ => {}
    }
}

#[test]
fn the_non_default_description_changes_every_leaf() {
    let d = serde_json::to_value(defaults()).expect("defaults to JSON");
    let n = serde_json::to_value(non_default()).expect("non-default to JSON");
    let mut same = Vec::new();
    equal_leaves(&d, &n, "", &mut same);
    assert!(same.is_empty(), "leaves left at their default: {same:?}");
    // The comparison itself sees a leaf that was left alone.
    let mut p = non_default();
    p.weft.appearance.m_r = defaults().weft.appearance.m_r;
    let mut same = Vec::new();
    equal_leaves(&d, &serde_json::to_value(&p).unwrap(), "", &mut same);
    assert_eq!(same, [".weft.appearance.m_r"]);
    WovenMaterial::new(non_default()).expect("the non-default description is valid");
}

#[test]
fn a_fully_non_default_description_round_trips_exactly() {
    let p = non_default();
    assert_same(&via_toml(&p), &p, "non-default via TOML");
    assert_same(&via_json(&p), &p, "non-default via JSON");
    // Every parallax mode and yarn-top model, and every preset.
    let modes = [
        ParallaxMode::Off,
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::A,
        },
        ParallaxMode::PaperTwoStep {
            reading: TwoStepReading::B,
        },
        ParallaxMode::FixedPoint { n: 3 },
        ParallaxMode::Bracketed {
            iters: 7,
            midpoint: false,
        },
    ];
    let tops = [
        YarnTop::Centreline,
        YarnTop::Corrected,
        YarnTop::Envelope1,
        YarnTop::Exact,
    ];
    for (i, mode) in modes.into_iter().enumerate() {
        let mut q = non_default();
        q.weave.parallax = mode;
        q.weave.yarn_top = tops[i % tops.len()];
        assert_same(&via_toml(&q), &q, &format!("{mode:?} via TOML"));
        assert_same(&via_json(&q), &q, &format!("{mode:?} via JSON"));
    }
    for preset in [
        Preset::CottonPlain,
        Preset::SilkSatin,
        Preset::PolyesterTwill,
        Preset::DenimTwill,
    ] {
        let q = WovenParams::preset(preset, 12.0, 9.0);
        assert_same(&via_toml(&q), &q, &format!("{preset:?} via TOML"));
        assert_same(&via_json(&q), &q, &format!("{preset:?} via JSON"));
    }
}

#[test]
fn a_partial_file_takes_the_defaults_for_what_it_does_not_give() {
    let text = r#"
combine = "additive"
warp_tints = [[0.5, 0.25, 1.0]]

[weave]
tiles_u = 8.0
pattern = { rows = ["1100", "0110", "0011", "1001"] }
parallax = { fixed_point = { n = 5 } }

[warp.appearance]
beta = 0.3
spec_roughness = [0.25, 0.5]

[weft.fibre]
ply_twist_r = 1.0
fibres = { dart_throwing = { count = 60, packing = 0.3, seed = 4 } }
"#;
    let got: WovenParams = toml::from_str(text).expect("partial file");
    let mut want = defaults();
    want.combine = CombineMode::Additive;
    want.warp_tints = vec![Vec3::new(0.5, 0.25, 1.0)];
    want.weave.tiles_u = 8.0;
    want.weave.pattern = WeavePattern::twill(2, 2, 1, Face::Warp).expect("2/2 twill");
    want.weave.parallax = ParallaxMode::FixedPoint { n: 5 };
    want.warp.appearance.beta = 0.3;
    want.warp.appearance.spec_roughness = Vec2::new(0.25, 0.5);
    want.weft.fibre.ply_twist_r = 1.0;
    want.weft.fibre.fibres = Generator::DartThrowing {
        count: 60,
        packing: 0.3,
        seed: 4,
    };
    assert_same(&got, &want, "partial TOML");

    // The same through JSON; a `ring` without `radius` is the inscribed ring (`None`).
    let json = r#"{"weave": {"tiles_v": 2.5, "h0": -0.5},
                   "weft": {"fibre": {"plies": {"ring": {"count": 4, "jitter": 0.0, "seed": 8}}}},
                   "shadowing": false}"#;
    let got: WovenParams = serde_json::from_str(json).expect("partial JSON");
    let mut want = defaults();
    want.weave.tiles_v = 2.5;
    want.weave.h0 = -0.5;
    want.weft.fibre.plies = Generator::Ring {
        count: 4,
        radius: None,
        jitter: 0.0,
        seed: 8,
    };
    want.shadowing = false;
    assert_same(&got, &want, "partial JSON");
}

/// Deserialise `text` as TOML and return the error message (panics if it parses).
fn toml_error(text: &str) -> String {
    match toml::from_str::<WovenParams>(text) {
        Ok(p) => panic!("accepted:\n{text}\nas {p:?}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_keys_are_errors_that_name_the_key() {
    let cases = [
        ("shadowwing = false", "shadowwing"),
        ("[weave]\ntiles_uu = 3.0", "tiles_uu"),
        ("[warp.appearance]\nbetta = 0.3", "betta"),
        ("[weft.fibre]\nply_twist = 1.0", "ply_twist"),
        ("[warp]\ncolor = [1.0, 0.0, 0.0]", "color"),
        (
            "[weave]\npattern = { rows = [\"10\", \"01\"], cols = 2 }",
            "cols",
        ),
        (
            "[weave]\nparallax = { Bracketed = { iters = 4, midpoint = true, tol = 1.0 } }",
            "tol",
        ),
        (
            "[weave]\nparallax = { Bisection = { iters = 4 } }",
            "Bisection",
        ),
        (
            "[warp.fibre]\nplies = { ring = { count = 3, jitter = 0.0, seed = 1, radiuss = 0.4 } }",
            "radiuss",
        ),
        ("combine = \"Multiplicative\"", "Multiplicative"),
    ];
    for (text, key) in cases {
        let e = toml_error(text);
        assert!(
            e.contains(key),
            "error for {text:?} does not name {key:?}: {e}"
        );
    }
    // The same through JSON, nested.
    let e = serde_json::from_str::<WovenParams>(r#"{"weave": {"yarn_tops": "Exact"}}"#)
        .expect_err("unknown key in JSON");
    assert!(e.to_string().contains("yarn_tops"), "{e}");
}

/// The error for a pattern given as `rows` (TOML), with an otherwise valid file.
fn pattern_error(rows: &str) -> String {
    toml_error(&format!("[weave]\npattern = {{ rows = {rows} }}"))
}

#[test]
fn a_bad_pattern_is_an_error_naming_row_and_column() {
    let e = pattern_error(r#"["1010", "01x1"]"#);
    assert!(e.contains("row 1, column 2") && e.contains("'x'"), "{e}");
    let e = pattern_error(r#"["1 0", "01"]"#);
    assert!(e.contains("row 0, column 1"), "{e}");
    let e = pattern_error(r#"["10", "01", "011"]"#);
    assert!(e.contains("row 2 has 3 cells, expected 2"), "{e}");
    let e = pattern_error(r#"["101", "01"]"#);
    assert!(e.contains("row 1 has 2 cells, expected 3"), "{e}");
    assert!(pattern_error("[]").contains("empty"));
    assert!(pattern_error(r#"[""]"#).contains("empty"));
    let e = pattern_error("[10, 11]");
    assert!(e.contains("string"), "{e}");
    assert!(toml_error("[weave]\npattern = { }").contains("rows"));
    // JSON: the same checks, and a duplicate key.
    let e = serde_json::from_str::<WeavePattern>(r#"{"rows": ["10", "0"]}"#).unwrap_err();
    assert!(
        e.to_string().contains("row 1 has 1 cells, expected 2"),
        "{e}"
    );
    let e = serde_json::from_str::<WeavePattern>(r#"{"rows": ["1"], "rows": ["0"]}"#).unwrap_err();
    assert!(e.to_string().contains("duplicate field `rows`"), "{e}");
    // The sequential form of a struct (its fields in order) is read too.
    let p: WeavePattern = serde_json::from_str(r#"[["10", "01"]]"#).expect("sequential form");
    assert_eq!(p, WeavePattern::plain());
}

#[test]
fn the_size_limit_is_enforced() {
    let wide = "0".repeat(MAX_SIDE + 1);
    let e = serde_json::from_str::<WeavePattern>(&format!(r#"{{"rows": ["{wide}"]}}"#))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("too large") && e.contains(&(MAX_SIDE + 1).to_string()),
        "{e}"
    );
    let tall = vec!["1"; MAX_SIDE + 1];
    let e = serde_json::from_value::<WeavePattern>(serde_json::json!({ "rows": tall }))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("too large") && e.contains(&(MAX_SIDE + 1).to_string()),
        "{e}"
    );
    // The limit itself is accepted (one row of MAX_SIDE cells).
    let p: WeavePattern =
        serde_json::from_str(&format!(r#"{{"rows": ["{}"]}}"#, "01".repeat(MAX_SIDE / 2)))
            .expect("MAX_SIDE columns");
    assert_eq!((p.width(), p.height()), (MAX_SIDE, 1));
    assert!(p.get(0, 1) && !p.get(0, MAX_SIDE as i64 - 2));
}

#[test]
fn ranges_are_checked_by_the_material_not_by_serde() {
    let p: WovenParams = toml::from_str("[warp.appearance]\nbeta = 1.5").expect("types are fine");
    match WovenMaterial::new(p) {
        Err(ParamError::OutOfRange { field, value, .. }) => {
            assert_eq!((field, value), ("beta", 1.5))
        }
        other => panic!("{other:?}"),
    }
    let p: WovenParams = toml::from_str("[weave]\ntiles_u = -1.0").expect("types are fine");
    assert!(matches!(
        WovenMaterial::new(p),
        Err(ParamError::Weave {
            field: "tiles_u",
            ..
        })
    ));
}

/// Evaluate both materials at the same points and directions: every result bit for bit equal.
/// Returns the number of yarn hits compared.
fn compare_evaluation(a: &WovenMaterial, b: &WovenMaterial) -> usize {
    let wos = [
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.5, 0.1, 0.86).normalize(),
        Vec3::new(-0.3, 0.6, 0.5).normalize(),
    ];
    let wis = [
        Vec3::new(-0.4, 0.2, 0.9).normalize(),
        Vec3::new(0.7, -0.1, 0.3).normalize(),
        Vec3::new(0.2, 0.3, -0.93).normalize(),
    ];
    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
    let mut hits = 0;
    for iu in 0..6 {
        for iv in 0..6 {
            let uv = Vec2::new(0.013 + iu as f32 * 0.161, 0.029 + iv as f32 * 0.157);
            let mp = MeshPoint::flat(uv, 1.0, 1.0);
            for wo in wos {
                match (a.resolve(&mp, wo), b.resolve(&mp, wo)) {
                    (Resolved::Gap, Resolved::Gap) => {}
                    (Resolved::Yarn(ya), Resolved::Yarn(yb)) => {
                        hits += 1;
                        // Everything the point holds (the hit, the lobes, the view terms), exactly.
                        assert_eq!(format!("{ya:?}"), format!("{yb:?}"));
                        for wi in wis {
                            assert_eq!(bits(ya.eval(wo, wi)), bits(yb.eval(wo, wi)));
                            assert_eq!(ya.pdf(wo, wi).to_bits(), yb.pdf(wo, wi).to_bits());
                            assert_eq!(
                                a.shadow(&ya, &mp, wo, wi).to_bits(),
                                b.shadow(&yb, &mp, wo, wi).to_bits()
                            );
                        }
                        let sa = ya.sample(wo, 0.37, Vec2::new(0.61, 0.23));
                        let sb = yb.sample(wo, 0.37, Vec2::new(0.61, 0.23));
                        assert_eq!(sa.map(|s| bits(s.weight)), sb.map(|s| bits(s.weight)));
                        assert_eq!(sa.map(|s| bits(s.wi)), sb.map(|s| bits(s.wi)));
                    }
                    _ => panic!("one material hit a yarn, the other a gap, at {uv}"),
                }
            }
        }
    }
    hits
}

#[test]
fn a_round_tripped_material_evaluates_bit_for_bit_the_same() {
    let mut cotton = WovenParams::preset(Preset::DenimTwill, 5.0, 4.0);
    cotton.warp.fibre.ao_rays = 64;
    cotton.weft.fibre.ao_rays = 64;
    for (name, p) in [
        ("non-default", non_default()),
        ("non-default, detail on", non_default_detailed()),
        ("denim", cotton),
    ] {
        let original = WovenMaterial::new(p.clone()).expect("valid");
        for (how, q) in [("TOML", via_toml(&p)), ("JSON", via_json(&p))] {
            let copy = WovenMaterial::new(q).expect("valid after the round trip");
            assert!(copy == original, "{name} via {how}: materials differ");
            let hits = compare_evaluation(&original, &copy);
            assert!(
                hits >= 20,
                "{name} via {how}: only {hits} yarn hits compared"
            );
        }
    }
}

/// Rows as strings of `0`/`1`.
fn row_strings(rows: &[Vec<bool>]) -> Vec<String> {
    rows.iter()
        .map(|r| r.iter().map(|&b| if b { '1' } else { '0' }).collect())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(192))]

    /// Any valid pattern (widths across the 64-bit word boundary) round-trips through TOML and
    /// JSON, and the written rows are its cells.
    #[test]
    fn any_pattern_round_trips(
        rows in (1usize..=130, 1usize..=6)
            .prop_flat_map(|(w, h)| prop::collection::vec(prop::collection::vec(any::<bool>(), w), h))
    ) {
        let cells: Vec<Vec<u8>> = rows.iter().map(|r| r.iter().map(|&b| b as u8).collect()).collect();
        let p = WeavePattern::from_rows(&cells).expect("valid");
        let json = serde_json::to_value(&p).expect("to JSON");
        prop_assert_eq!(&json, &serde_json::json!({ "rows": row_strings(&rows) }));
        let back: WeavePattern = serde_json::from_value(json).expect("from JSON");
        prop_assert_eq!(&back, &p);
        let mut params = defaults();
        params.weave.pattern = p;
        prop_assert_eq!(via_toml(&params), params);
    }

    /// Any small list of row strings: accepted exactly when it is a valid pattern (then equal
    /// to `from_rows`), otherwise an error naming the first bad row.
    #[test]
    fn any_row_list_is_accepted_iff_valid(
        rows in prop::collection::vec(
            prop::collection::vec(prop_oneof![6 => Just('0'), 6 => Just('1'), 1 => Just('2')], 0..=3),
            0..=4,
        )
    ) {
        let text: Vec<String> = rows.iter().map(|r| r.iter().collect()).collect();
        let got = serde_json::from_value::<WeavePattern>(serde_json::json!({ "rows": text }));
        let width = rows.first().map_or(0, Vec::len);
        let bad_row = rows
            .iter()
            .position(|r| r.len() != width || r.contains(&'2'));
        match (got, width, bad_row) {
            (Ok(p), w, None) if w > 0 => {
                let cells: Vec<Vec<u8>> =
                    rows.iter().map(|r| r.iter().map(|&c| (c == '1') as u8).collect()).collect();
                prop_assert_eq!(p, WeavePattern::from_rows(&cells).expect("valid"));
            }
            (Err(e), 0, _) => prop_assert!(e.to_string().contains("empty"), "{}", e),
            (Err(e), _, Some(i)) => {
                let named = format!("row {i}");
                prop_assert!(e.to_string().contains(&named), "{} should name {}", e, named);
            }
            (got, w, bad) => prop_assert!(false, "{:?}: {:?} (width {}, bad row {:?})", text, got, w, bad),
        }
    }
}
