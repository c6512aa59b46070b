//! `woven pattern` (drawdown picture + weavability report) and `woven yarns` (explicit tubes as
//! OBJ), checked against the pattern they were given.

mod common;

use common::{temp_dir, woven};
use woven_cli::image_io::read_grey_png;
use woven_cli::mesh_io::load_obj;

#[test]
fn pattern_draws_each_cell_in_the_colour_of_the_yarn_on_top() {
    let d = temp_dir("pattern", "drawdown");
    let png = d.join("t.png");
    let (code, out, err) = woven(&[
        "pattern",
        "twill3/1",
        "-o",
        png.to_str().unwrap(),
        "--cell",
        "4",
        "--repeat",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("weavable: every warp")
            && out.contains("longest float along a warp (row): 3 cells"),
        "{out}"
    );
    let (w, h, px) = read_grey_png(&png).unwrap();
    assert_eq!((w, h), (4 * 4 * 2, 4 * 4 * 2));
    // Twill 3/1 rows: 1110 0111 1011 1101; drawn with V up, warp 0 is the bottom row of cells.
    // The warp colour is light, the weft colour dark: compare the centre pixel of every cell.
    let rows = ["1110", "0111", "1011", "1101"];
    for (i, row) in rows.iter().enumerate() {
        for (j, c) in row.chars().enumerate() {
            let y = h - 1 - (i * 4 + 2);
            let x = j * 4 + 2;
            let light = px[y * w + x] > 128;
            assert_eq!(light, c == '1', "cell ({i}, {j})");
        }
    }
    let (code, out, _) = woven(&["pattern", "1111", "-o", png.to_str().unwrap()]);
    assert_eq!(code, 2, "{out}");
}

#[test]
fn yarns_writes_tubes_that_stay_within_the_layer() {
    let d = temp_dir("yarns", "tubes");
    let obj = d.join("y.obj");
    let (code, out, err) = woven(&[
        "yarns",
        "plain",
        "-o",
        obj.to_str().unwrap(),
        "--radius",
        "0.4",
        "--repeat",
        "3",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("triangles"), "{out}");
    let m = load_obj(&obj).unwrap();
    assert!(m.uvs.is_some() && m.normals.is_some());
    // Unit cells, 3 x 3 tiles of a 2 x 2 pattern: 6 x 6 cells; the centrelines rise A = R = 0.4,
    // so every vertex lies within A + R = 0.8 of the mid-plane.
    let (lo, hi) = m.positions.iter().fold(
        (glam::Vec3::splat(f32::MAX), glam::Vec3::splat(f32::MIN)),
        |(a, b), p| (a.min(*p), b.max(*p)),
    );
    assert!(lo.z >= -0.8 - 1e-3 && hi.z <= 0.8 + 1e-3, "{lo} {hi}");
    assert!(hi.z > 0.7, "the crests reach near A + R: {hi}");
    assert!(
        (hi.x - lo.x - 6.0).abs() < 1.0 && (hi.y - lo.y - 6.0).abs() < 1.0,
        "{lo} {hi}"
    );
    let (code, _, err) = woven(&[
        "yarns",
        "plain",
        "-o",
        obj.to_str().unwrap(),
        "--radius",
        "0.9",
    ]);
    assert!(code == 2 && err.contains("--radius"), "{err}");
}
