use glam::{Vec2, Vec3};
use woven_core::weave::mapping::{MeshPoint, WeaveGeometry, WeaveParams};
use woven_core::weave::pattern::WeavePattern;
use woven_core::{PatternResult, YarnFamily};
#[test]
fn dbg() {
    let mut prm = WeaveParams::new(WeavePattern::plain(), 1.0, 1.0);
    prm.radius_warp = 0.5; prm.radius_weft = 0.5;
    let g = WeaveGeometry::new(prm).unwrap();
    for &(u, v) in &[(0.25f32, 0.25f32), (0.27, 0.25), (0.23, 0.27)] {
        let p = MeshPoint::flat(Vec2::new(u, v), 2.0, 2.0);
        let PatternResult::Yarn(hit) = g.resolve(&p, Vec3::Z) else { panic!() };
        for az in [0.0f32, 180.0] {
            let (e, a) = (15f32.to_radians(), az.to_radians());
            let wi = Vec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
            let lit = g.visible(&p, Vec3::Z, &hit, wi);
            let r = hit.depth;
            let dx = wi.x * r / wi.z; let dy = wi.y * r / wi.z;
            let p2 = MeshPoint { uv: p.uv + Vec2::new(dx / 2.0, dy / 2.0), ..p };
            let h2 = g.resolve(&p2, wi);
            let sw = g.solve_family(&p2, wi, YarnFamily::Warp);
            let sf = g.solve_family(&p2, wi, YarnFamily::Weft);
            eprintln!("uv {u},{v} az {az}: r={r} h={} s={} lit={lit}\n  p2 {:?} -> {:?}\n  warp {:?}\n  weft {:?}", hit.centre_height, hit.s, p2.uv, match h2 { PatternResult::Yarn(h) => (h.family, h.depth, h.uv), _ => (YarnFamily::Warp, 99.0, Vec2::ZERO) }, sw, sf);
        }
    }
}
