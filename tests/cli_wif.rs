//! WIF drafts written by hand (assets/patterns/*.wif); every drawdown cell was worked out by
//! hand from the draft (see the comments) and is checked here. Orientation (docs/model.md
//! §3.1; paper §4.1): row i = warp end i + 1, column j = pick j + 1, 1 = warp up.

mod common;

use common::{first_woven_params, repo, temp_dir};
use woven_cli::weaves::rows;
use woven_cli::wif::{Wif, srgb_to_linear};

fn read(name: &str) -> Wif {
    Wif::read(&repo("assets/patterns").join(name)).unwrap()
}

#[test]
fn eight_shafts_straight_draw_twill_tieup_and_a_two_treadle_pick() {
    let w = read("eight_shaft.wif");
    assert_eq!((w.shafts, w.treadles, w.ends(), w.picks()), (8, 8, 8, 9));
    assert!(!w.from_liftplan);
    // End e is on shaft e; pick p (1..8) presses treadle p, which lifts shafts p and p+1 (8+1 = 1):
    // end e is up on picks e-1 and e. Pick 9 presses treadles 1 and 5: shafts 1, 2, 5, 6.
    let expected = [
        "100000011", // end 1: picks 1 and 8 (treadle 8 lifts 8 and 1), and 9
        "110000001", // end 2: picks 1, 2, 9
        "011000000", // end 3
        "001100000", // end 4
        "000110001", // end 5: picks 4, 5, 9
        "000011001", // end 6: picks 5, 6, 9
        "000001100", // end 7
        "000000110", // end 8
    ];
    assert_eq!(rows(&w.pattern().unwrap()), expected);
    let red = [
        srgb_to_linear(200.0 / 255.0),
        srgb_to_linear(30.0 / 255.0),
        srgb_to_linear(30.0 / 255.0),
    ];
    assert!(
        w.warp_colours
            .iter()
            .all(|c| *c == Some([red[0], red[1], red[2]]))
    );
    assert!(w.weft_colours.iter().all(|c| c.is_some()));
}

#[test]
fn liftplan_only_with_multi_shaft_threading() {
    let w = read("liftplan.wif");
    assert!(w.from_liftplan);
    assert_eq!((w.ends(), w.picks()), (5, 4));
    // Liftplan: pick 1 lifts shafts 1 and 3, pick 2 shaft 2, pick 3 shaft 4, pick 4 nothing.
    let expected = [
        "1000", // end 1 on shaft 1
        "0100", // end 2 on shaft 2
        "1010", // end 3 on shafts 3 and 4: picks 1 (3) and 3 (4)
        "0010", // end 4 on shaft 4
        "0000", // end 5 is not threaded: never up
    ];
    assert_eq!(rows(&w.pattern().unwrap()), expected);
    // Palette range 0..999: 999 is full intensity; [WARP COLORS] overrides end 3.
    assert_eq!(w.warp_colours[0], Some([1.0, 0.0, 0.0]));
    assert_eq!(w.warp_colours[2], Some([0.0, 0.0, 1.0]));
    assert_eq!(w.weft_colours[3], Some([0.0, 0.0, 1.0]));
}

#[test]
fn sinking_shed_inverts_the_drawdown() {
    let w = read("sinking.wif");
    assert!(!w.rising_shed);
    // Rising shed would give end 1 (shaft 1) up on picks 1 and 3 (treadles 1; 1+2), end 2
    // (shaft 2) on picks 2 and 3, end 3 like end 1. Sinking: the tied shafts go down.
    assert_eq!(rows(&w.pattern().unwrap()), ["010", "100", "010"]);
}

/// WIF per-thread colours reach the material as per-yarn tints (family colour = per-channel
/// maximum, tint × family colour = the thread's colour); a family `colour` overrides them.
#[test]
fn wif_thread_colours_become_per_yarn_tints() {
    let wif = repo("assets/patterns/liftplan.wif");
    let dir = temp_dir("wif", "tints");
    let scene = |extra: &str| {
        format!(
            "[render]\nresolution = [8, 8]\nspp = 1\n[camera]\nposition = [0.0, -1.0, 1.0]\n\
             look_at = [0.0, 0.0, 0.0]\nfov = 30\n[material.cloth]\nkind = \"woven\"\n\
             pattern = {{ wif = {:?} }}\n{extra}\n[[shape]]\nkind = \"rectangle\"\n\
             size = [1.0, 1.0]\nmaterial = \"cloth\"\n",
            wif.to_str().unwrap()
        )
    };
    let load = |text: String| {
        let path = dir.join("scene.toml");
        std::fs::write(&path, text).unwrap();
        first_woven_params(&path).unwrap()
    };
    let w = read("liftplan.wif");
    let p = load(scene(""));
    for (tints, fam, colours) in [
        (
            &p.warp_tints,
            p.warp.appearance.body_reflection,
            &w.warp_colours,
        ),
        (
            &p.weft_tints,
            p.weft.appearance.body_reflection,
            &w.weft_colours,
        ),
    ] {
        let cs: Vec<[f32; 3]> = colours.iter().flatten().copied().collect();
        assert_eq!(tints.len(), cs.len());
        for k in 0..3 {
            let m = cs.iter().fold(0.0f32, |m, c| m.max(c[k]));
            assert_eq!(fam[k], if m > 0.0 { m } else { 1.0 });
        }
        for (t, c) in tints.iter().zip(&cs) {
            let got = *t * fam;
            for k in 0..3 {
                assert!((got[k] - c[k]).abs() < 1e-5, "{got} vs {c:?}");
            }
        }
    }
    // End 1 is red and end 3 blue: different tints.
    assert_ne!(p.warp_tints[0], p.warp_tints[2]);
    let p = load(scene("warp = { colour = [0.5, 0.5, 0.5] }"));
    assert!(p.warp_tints.is_empty() && !p.weft_tints.is_empty());
    assert_eq!(p.warp.colour, Some(glam::Vec3::splat(0.5)));
    // The WIF colours are raw albedos: no colour fit.
    assert_eq!(p.weft.colour, None);
    std::fs::remove_dir_all(&dir).ok();
}
