//! The committed cloth meshes (`assets/meshes/*.obj`, made by `woven cloth`) meet their
//! acceptance: edge strain against the rest lengths (the UV lengths) at most 3 %, no two
//! non-adjacent triangles intersecting, the support entered by less than the cloth's
//! thickness, a triangle count between a few thousand and 30 000, smooth unit normals on the
//! front side, UVs in physical proportion (`|dP/du| = |dP/dv| = 1`: metres of fabric), files under 1.5 MB. The meshes are read from the
//! files; only the smallest (the cushion) is simulated again, and its bytes must be the
//! committed ones (the simulation is deterministic). The committed supports (the sofa frame and
//! the garments' bodies, `woven cloth <shape> --support`) are made again and compared too, and
//! their vertices lie on the colliders.

mod common;

use common::{repo, temp_dir, woven};
use woven_cli::cloth::{Shape, acceptance, generate, setup, support, support_obj};
use woven_cli::mesh_io::load_obj;

fn file(shape: Shape) -> String {
    format!("assets/meshes/{}.obj", shape.name())
}

#[test]
fn every_committed_cloth_meets_its_acceptance() {
    for shape in Shape::ALL {
        let path = repo(&file(shape));
        let bytes = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .len();
        assert!(bytes < 1_500_000, "{}: {bytes} bytes", shape.name());
        let m = load_obj(&path).unwrap();
        let name = shape.name();
        let tris = m.triangle_count();
        assert!((2000..=30_000).contains(&tris), "{name}: {tris} triangles");
        let uvs = m.uvs.as_ref().expect("UVs");
        let strain = acceptance::max_strain(&m.positions, uvs, &m.indices);
        assert!(strain <= 0.03, "{name}: max edge strain {strain}");
        let hits = acceptance::self_intersections(&m.positions, &m.indices);
        assert!(
            hits.is_empty(),
            "{name}: {} intersecting triangle pairs",
            hits.len()
        );
        let (size, spacing) = shape.defaults();
        let thickness = setup(shape, size, spacing).unwrap().params.thickness;
        let depth = acceptance::max_penetration(&m.positions, &m.indices, &support(shape));
        assert!(depth < thickness, "{name}: {depth} m into the support");
        // Normals: unit, and on the side the triangles face.
        let n = m.normals.as_ref().expect("normals");
        assert!(n.iter().all(|v| (v.length() - 1.0).abs() < 1e-3), "{name}");
        let against = m
            .indices
            .iter()
            .filter(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                let face = (b - a).cross(c - a);
                t.iter().any(|&i| n[i as usize].dot(face) <= 0.0)
            })
            .count();
        assert!(
            against * 1000 < tris,
            "{name}: {against} triangles against their normals"
        );
        // UVs in metres of fabric: per triangle, |dP/du| and |dP/dv| are 1 (area-weighted
        // mean within 1 %, every triangle within 5 %).
        let (mut sum, mut area) = (glam::DVec2::ZERO, 0.0);
        for t in &m.indices {
            let [a, b, c] = t.map(|i| m.positions[i as usize].as_dvec3());
            let [ta, tb, tc] = t.map(|i| uvs[i as usize].as_dvec2());
            let (e1, e2, d1, d2) = (b - a, c - a, tb - ta, tc - ta);
            let det = d1.perp_dot(d2);
            let dpdu = (e1 * d2.y - e2 * d1.y) / det;
            let dpdv = (e2 * d1.x - e1 * d2.x) / det;
            let j = glam::DVec2::new(dpdu.length(), dpdv.length());
            assert!(
                (j - 1.0).abs().max_element() < 0.05,
                "{name}: |dP/du|, |dP/dv| = {j}"
            );
            let w = 0.5 * e1.cross(e2).length();
            sum += j * w;
            area += w;
        }
        let mean = sum / area;
        assert!(
            (mean - 1.0).abs().max_element() < 0.01,
            "{name}: mean {mean}"
        );
    }
}

#[test]
fn the_cushion_regenerates_to_the_same_bytes() {
    let (size, spacing) = Shape::Cushion.defaults();
    let g = generate(Shape::Cushion, size, spacing).unwrap();
    let committed = std::fs::read_to_string(repo(&file(Shape::Cushion))).unwrap();
    assert!(
        g.obj == committed,
        "assets/meshes/cushion.obj differs from `woven cloth cushion -o cushion.obj`"
    );
}

#[test]
fn the_committed_supports_are_the_generated_ones() {
    for (shape, file) in [
        (Shape::Seat, "assets/meshes/sofa-frame.obj"),
        (Shape::Skirt, "assets/meshes/skirt-body.obj"),
        (Shape::Trousers, "assets/meshes/trousers-body.obj"),
        (Shape::Sweater, "assets/meshes/sweater-body.obj"),
    ] {
        let (obj, _) = support_obj(shape);
        let committed = std::fs::read_to_string(repo(file)).unwrap();
        assert!(
            obj == committed,
            "{file} differs from `woven cloth {} --support {file}`",
            shape.name()
        );
        // The support mesh is the colliders' surface: every vertex (written to 0.1 mm) on one.
        let m = load_obj(&repo(file)).unwrap();
        let s = support(shape);
        for p in &m.positions {
            let d = s
                .solids
                .iter()
                .map(|solid| solid.distance(p.as_dvec3()).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-4, "{file}: {p} is {d} m off the support");
        }
    }
}

#[test]
fn the_support_alone_is_written_without_simulating_and_some_output_is_required() {
    let out = temp_dir("cli_cloth", "support").join("frame.obj");
    let (code, _, err) = woven(&["cloth", "seat", "--support", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(written == support_obj(Shape::Seat).0);
    let (code, _, err) = woven(&["cloth", "seat"]);
    assert_ne!(code, 0);
    assert!(err.contains("--output") || err.contains("-o"), "{err}");
}
