//! Cloth-cloth contact: particle pairs closer than a distance, found with a uniform grid kept
//! as a sorted list of (cell, particle) — no hash map, so the pair order, and with it the
//! solver, is the same on every run.

use glam::DVec3;

/// Particle pairs `(i, j)`, `i < j`, whose current distance is below `reach` and whose rest
/// (material) distance is above `exclude` (neighbours along the cloth are not contacts).
/// Sorted by `i`, then by cell and `j`.
pub fn candidate_pairs(
    x: &[DVec3],
    material: &[DVec3],
    reach: f64,
    exclude: f64,
) -> Vec<(u32, u32)> {
    let cell = |p: DVec3| -> [i64; 3] {
        let c = (p / reach).floor();
        [c.x as i64, c.y as i64, c.z as i64]
    };
    let key = |c: [i64; 3]| -> u64 {
        let b = |v: i64| ((v + (1 << 20)) as u64) & ((1 << 21) - 1);
        (b(c[0]) << 42) | (b(c[1]) << 21) | b(c[2])
    };
    let mut cells: Vec<(u64, u32)> = x
        .iter()
        .enumerate()
        .map(|(i, p)| (key(cell(*p)), i as u32))
        .collect();
    cells.sort_unstable();
    let (reach2, exclude2) = (reach * reach, exclude * exclude);
    let mut pairs = Vec::new();
    for (i, p) in x.iter().enumerate() {
        let c = cell(*p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let k = key([c[0] + dx, c[1] + dy, c[2] + dz]);
                    let start = cells.partition_point(|e| e.0 < k);
                    for &(kk, j) in &cells[start..] {
                        if kk != k {
                            break;
                        }
                        let j = j as usize;
                        if j <= i {
                            continue;
                        }
                        if (x[j] - *p).length_squared() < reach2
                            && (material[j] - material[i]).length_squared() > exclude2
                        {
                            pairs.push((i as u32, j as u32));
                        }
                    }
                }
            }
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_close_pairs_that_are_far_apart_in_the_cloth() {
        let x = [
            DVec3::ZERO,
            DVec3::new(0.01, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 0.015),
            DVec3::new(1.0, 0.0, 0.0),
        ];
        // 0 and 1 are close in the cloth (neighbours); 2 touches both across a fold.
        let m = [
            DVec3::ZERO,
            DVec3::new(0.01, 0.0, 0.0),
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(0.6, 0.0, 0.0),
        ];
        assert_eq!(candidate_pairs(&x, &m, 0.02, 0.04), [(0, 2), (1, 2)]);
        assert_eq!(candidate_pairs(&x, &m, 0.02, 0.0), [(0, 1), (0, 2), (1, 2)]);
    }
}
