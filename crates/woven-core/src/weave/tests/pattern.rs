//! Weave pattern: parsing, presets (docs/model.md §11), every `PatternError`, transition counts
//! against brute force, storage bound, weavability and float capping (§11.3).

use crate::weave::pattern::Face;

use crate::weave::pattern::MAX_SIDE;

use crate::weave::pattern::PatternError;

use crate::testing::Pcg32;
use crate::weave::pattern::WeavePattern;

/// Small deterministic generator (SplitMix64) for random patterns.
fn random_pattern(w: usize, h: usize, seed: u64) -> WeavePattern {
    let bits: Vec<Vec<u8>> = {
        let mut r = Pcg32::new(seed, 0);
        (0..h)
            .map(|_| (0..w).map(|_| (r.next_u64() & 1) as u8).collect())
            .collect()
    };
    WeavePattern::from_rows(&bits).unwrap()
}

fn brute_row(p: &WeavePattern, i: usize, m: usize) -> u32 {
    (0..m)
        .filter(|&k| p.get(i as i64, k as i64) != p.get(i as i64, k as i64 + 1))
        .count() as u32
}

fn brute_col(p: &WeavePattern, j: usize, m: usize) -> u32 {
    (0..m)
        .filter(|&k| p.get(k as i64, j as i64) != p.get(k as i64 + 1, j as i64))
        .count() as u32
}

#[test]
fn parse_accepts_spaces_comments_and_blank_lines() {
    let text = "# a twill\n\n1 1 0   # trailing comment\n0 1 1\n\n1\t0 1\n";
    let p = WeavePattern::parse(text).unwrap();
    let q = WeavePattern::from_rows(&[[1u8, 1, 0], [0, 1, 1], [1, 0, 1]]).unwrap();
    assert_eq!(p, q);
    assert_eq!(p, WeavePattern::twill(2, 1, 1, Face::Warp).unwrap());
    // Display round-trips through parse.
    assert_eq!(WeavePattern::parse(&p.to_string()).unwrap(), p);
}

#[test]
fn every_error_case() {
    let empty: [[u8; 0]; 0] = [];
    assert_eq!(WeavePattern::from_rows(&empty), Err(PatternError::Empty));
    assert_eq!(
        WeavePattern::from_rows(&[[0u8; 0]]),
        Err(PatternError::Empty)
    );
    assert_eq!(
        WeavePattern::parse("# nothing\n\n"),
        Err(PatternError::Empty)
    );
    assert!(matches!(
        WeavePattern::from_fn(0, 3, |_, _| true),
        Err(PatternError::Empty)
    ));
    assert_eq!(
        WeavePattern::from_rows(&[vec![1u8, 0], vec![1u8]]),
        Err(PatternError::Ragged {
            row: 1,
            expected: 2,
            found: 1
        })
    );
    let e = WeavePattern::parse("10\n\n# c\n101\n").unwrap_err();
    assert_eq!(
        e,
        PatternError::Ragged {
            row: 4,
            expected: 2,
            found: 3
        }
    );
    assert!(e.to_string().contains("row 4"), "{e}");
    let e = WeavePattern::parse("10\n1x\n").unwrap_err();
    assert_eq!(
        e,
        PatternError::BadCharacter {
            row: 2,
            col: 2,
            found: 'x'
        }
    );
    let msg = e.to_string();
    assert!(msg.contains("line 2") && msg.contains("column 2"), "{msg}");
    assert_eq!(
        WeavePattern::from_rows(&[[0u8, 1], [2, 0]]),
        Err(PatternError::BadValue {
            row: 1,
            col: 0,
            found: 2
        })
    );
    // Too large: refused before allocating (a 2^40-cell request would abort otherwise).
    assert_eq!(
        WeavePattern::from_fn(MAX_SIDE + 1, 1 << 20, |_, _| true),
        Err(PatternError::TooLarge {
            width: MAX_SIDE + 1,
            height: 1 << 20,
            max: MAX_SIDE
        })
    );
    let long_line: String = "1".repeat(MAX_SIDE + 1);
    assert!(matches!(
        WeavePattern::parse(&long_line),
        Err(PatternError::TooLarge { .. })
    ));
    assert!(matches!(
        WeavePattern::basket(0),
        Err(PatternError::IllegalPreset {
            preset: "basket",
            ..
        })
    ));
    assert!(matches!(
        WeavePattern::twill(0, 2, 1, Face::Warp),
        Err(PatternError::IllegalPreset {
            preset: "twill",
            ..
        })
    ));
    assert!(matches!(
        WeavePattern::twill(2, 2, 4, Face::Warp),
        Err(PatternError::IllegalPreset {
            preset: "twill",
            ..
        })
    ));
    // Satin legality (docs/model.md §11.2): 6 has no legal move; gcd and 1 < M < n - 1.
    for m in 0..8 {
        assert!(WeavePattern::satin(6, m, Face::Warp).is_err(), "6/{m}");
    }
    for (n, m, ok) in [
        (5, 2, true),
        (5, 3, true),
        (5, 1, false),
        (5, 4, false),
        (7, 2, true),
        (7, 3, true),
        (8, 3, true),
        (8, 2, false),
        (8, 4, false),
        (9, 3, false),
        (9, 4, true),
        (10, 3, true),
        (12, 5, true),
        (4, 2, false),
    ] {
        let r = WeavePattern::satin(n, m, Face::Warp);
        assert_eq!(r.is_ok(), ok, "satin {n}/{m}: {r:?}");
        if let Err(e) = r {
            assert!(matches!(e, PatternError::IllegalPreset { .. }), "{e}");
        }
    }
    let mut p = WeavePattern::plain();
    assert_eq!(p.cap_floats(1), Err(PatternError::BadFloatCap { max: 1 }));
    assert_eq!(
        p.set(2, 0, true),
        Err(PatternError::OutOfRange { row: 2, col: 0 })
    );
    for e in [
        PatternError::Empty,
        PatternError::BadFloatCap { max: 1 },
        PatternError::OutOfRange { row: 2, col: 7 },
        PatternError::IllegalPreset {
            preset: "satin",
            reason: "x",
        },
    ] {
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn get_wraps_any_index_and_set_updates() {
    let mut p = WeavePattern::twill(3, 1, 1, Face::Warp).unwrap();
    for i in -9i64..9 {
        for j in -9i64..9 {
            assert_eq!(p.get(i, j), p.get(i.rem_euclid(4), j.rem_euclid(4)));
        }
    }
    assert_eq!(p.get(i64::MIN, i64::MAX), p.get(0, 3));
    p.set(1, 2, false).unwrap();
    assert!(!p.get(1, 2));
    for i in 0..4 {
        assert_eq!(p.row_transitions(i), brute_row(&p, i, 4));
        assert_eq!(p.col_transitions(i), brute_col(&p, i, 4));
    }
}

#[test]
fn transpose_and_complement() {
    let p = random_pattern(37, 70, 3);
    let t = p.transpose();
    assert_eq!((t.width(), t.height()), (70, 37));
    for i in 0..70 {
        for j in 0..37 {
            assert_eq!(t.get(j, i), p.get(i, j));
        }
    }
    assert_eq!(t.transpose(), p);
    let c = p.complement();
    assert_eq!(c.complement(), p);
    for i in 0..70usize {
        assert_eq!(c.row_transitions(i), brute_row(&c, i, 37));
        for j in 0..37i64 {
            assert_ne!(c.get(i as i64, j), p.get(i as i64, j));
        }
    }
    // A twill's diagonal mirrors under transposition; plain, basket, satin stay valid.
    let tw = WeavePattern::twill(2, 1, 1, Face::Warp).unwrap();
    assert_ne!(tw.transpose(), tw);
    assert_eq!(WeavePattern::plain().transpose(), WeavePattern::plain());
}

#[test]
fn satin_has_one_interlacing_per_row_and_column() {
    for (n, m) in [(5u32, 2u32), (7, 3), (8, 3), (11, 4), (13, 5)] {
        let p = WeavePattern::satin(n, m, Face::Warp).unwrap();
        for i in 0..n as usize {
            let zeros_row = (0..n as i64).filter(|&j| !p.get(i as i64, j)).count();
            let zeros_col = (0..n as i64).filter(|&k| !p.get(k, i as i64)).count();
            assert_eq!((zeros_row, zeros_col), (1, 1), "satin {n}/{m}");
        }
        let w = p.weavability();
        assert!(w.is_weavable());
        assert_eq!(w.longest_float_row, n as usize - 1);
        assert_eq!(w.longest_float_col, n as usize - 1);
    }
}

#[test]
fn transition_counts_match_brute_force() {
    // Sizes around word and block boundaries, and one large pattern.
    for (w, h, seed) in [
        (1, 1, 1),
        (2, 3, 2),
        (63, 65, 3),
        (64, 128, 4),
        (65, 129, 5),
        (300, 257, 6),
    ] {
        let p = random_pattern(w, h, seed);
        for i in 0..h {
            for m in 0..=w {
                assert_eq!(
                    p.row_transitions_before(i, m),
                    brute_row(&p, i, m),
                    "{w}x{h}"
                );
            }
        }
        for j in 0..w {
            for m in 0..=h {
                assert_eq!(
                    p.col_transitions_before(j, m),
                    brute_col(&p, j, m),
                    "{w}x{h}"
                );
            }
        }
    }
    let p = random_pattern(3000, 2100, 7);
    let mut r = Pcg32::new(99, 0);
    for _ in 0..300 {
        let (i, m) = (r.below(2100), r.below(3001));
        assert_eq!(p.row_transitions_before(i, m), brute_row(&p, i, m));
        let (j, m) = (r.below(3000), r.below(2101));
        assert_eq!(p.col_transitions_before(j, m), brute_col(&p, j, m));
    }
}

#[test]
fn set_keeps_counts_consistent() {
    let mut p = random_pattern(130, 140, 11);
    let mut r = Pcg32::new(5, 0);
    for _ in 0..200 {
        let (i, j) = (r.below(140), r.below(130));
        let v = r.next_u64() & 1 == 1;
        p.set(i, j, v).unwrap();
        assert_eq!(p.get(i as i64, j as i64), v);
    }
    let q = WeavePattern::from_fn(130, 140, |i, j| p.get(i as i64, j as i64)).unwrap();
    assert_eq!(p, q, "incremental counts differ from a rebuild");
}

#[test]
fn storage_overhead_at_most_a_quarter() {
    for (w, h) in [(1024, 1024), (4096, 4096), (1000, 3000)] {
        let p = WeavePattern::from_fn(w, h, |i, j| (i * 7 + j * 3) % 5 < 2).unwrap();
        let bits = p.bit_bytes();
        let total = p.memory_bytes();
        assert_eq!(bits, h * w.div_ceil(64) * 8);
        assert!(
            (total - bits) as f64 <= 0.25 * bits as f64,
            "{w}x{h}: counts {} B over {bits} B of bits",
            total - bits
        );
    }
}

#[test]
fn weavability_reports_rows_columns_and_cyclic_floats() {
    let all = WeavePattern::from_fn(4, 3, |_, _| true).unwrap();
    let w = all.weavability();
    assert!(!w.is_weavable());
    assert_eq!(w.rows_without_interlacing, vec![0, 1, 2]);
    assert_eq!(w.cols_without_interlacing, vec![0, 1, 2, 3]);
    assert_eq!((w.longest_float_row, w.longest_float_col), (4, 3));
    // Row 1 0 0 1 0 1 1: cyclic runs "11" + "1" across the seam = 3.
    let p = WeavePattern::parse("1001011\n0110100\n").unwrap();
    let w = p.weavability();
    assert!(w.is_weavable());
    assert_eq!(w.longest_float_row, 3);
    assert_eq!(w.longest_float_col, 1);
    let plain = WeavePattern::plain().weavability();
    assert!(plain.is_weavable());
    assert_eq!((plain.longest_float_row, plain.longest_float_col), (1, 1));
    // One constant column only.
    let q = WeavePattern::parse("10\n00\n").unwrap();
    let w = q.weavability();
    assert_eq!(w.cols_without_interlacing, vec![1]);
    assert_eq!(w.rows_without_interlacing, vec![1]);
}

fn brute_longest(p: &WeavePattern) -> (usize, usize) {
    let (w, h) = (p.width() as i64, p.height() as i64);
    let run = |n: i64, at: &dyn Fn(i64) -> bool| -> usize {
        let mut best = 0;
        for s in 0..n {
            let mut l = 1;
            while l < n && at(s + l) == at(s) {
                l += 1;
            }
            best = best.max(l as usize);
        }
        best
    };
    let r = (0..h).map(|i| run(w, &|k| p.get(i, k))).max().unwrap();
    let c = (0..w).map(|j| run(h, &|k| p.get(k, j))).max().unwrap();
    (r, c)
}

#[test]
fn cap_floats_bounds_every_run() {
    for seed in 0..6u64 {
        // Sparse random ones: long floats of zeros in rows and columns.
        let mut r = Pcg32::new(seed, 0);
        let mut p = WeavePattern::from_fn(40, 33, |_, _| false).unwrap();
        for _ in 0..30 {
            let (i, j) = (r.below(33), r.below(40));
            p.set(i, j, true).unwrap();
        }
        let before = brute_longest(&p);
        assert!(before.0 > 8 || before.1 > 8);
        // The greedy repair may give up at cap 2; then it must say so truthfully.
        let mut q = p.clone();
        match q.cap_floats(2) {
            Ok(_) => {
                let (lr, lc) = brute_longest(&q);
                assert!(lr <= 2 && lc <= 2);
            }
            Err(PatternError::FloatCapNotReached {
                max: 2,
                longest_row,
                longest_col,
            }) => {
                assert_eq!((longest_row, longest_col), brute_longest(&q));
                assert!(longest_row > 2 || longest_col > 2);
            }
            Err(e) => panic!("{e}"),
        }
        for max in [3usize, 4, 8] {
            let mut q = p.clone();
            let flips = q.cap_floats(max).unwrap();
            assert!(flips > 0);
            let (lr, lc) = brute_longest(&q);
            assert!(lr <= max && lc <= max, "cap {max}: {lr}, {lc}");
            let w = q.weavability();
            assert!(w.is_weavable());
            assert_eq!((w.longest_float_row, w.longest_float_col), (lr, lc));
        }
    }
    // A pattern already within the cap is left alone.
    let mut t = WeavePattern::twill(2, 2, 1, Face::Warp).unwrap();
    assert_eq!(t.cap_floats(2).unwrap(), 0);
    assert_eq!(t, WeavePattern::twill(2, 2, 1, Face::Warp).unwrap());
}

/// The run readers (`warp_over_run`, `weft_over_run`, used by the parallax walk's window) give
/// bit for bit the single reads at every crossing, across word boundaries, tile seams and for
/// negative or huge indices.
#[test]
fn over_runs_match_single_reads() {
    let mut r = Pcg32::new(31, 0);
    for (w, h) in [
        (1usize, 1usize),
        (2, 2),
        (3, 5),
        (64, 3),
        (65, 130),
        (7, 129),
    ] {
        let p = random_pattern(w, h, 1000 + (w * h) as u64);
        for _ in 0..400 {
            let yarn = r.below(4 * (w + h)) as i64 - 2 * (w + h) as i64;
            let k0 = match r.below(3) {
                0 => r.below(3 * w.max(h)) as i64 - w.max(h) as i64,
                1 => i64::MAX / 4 - r.below(1000) as i64,
                _ => -(i64::MAX / 4) + r.below(1000) as i64,
            };
            let warp: [bool; 4] = p.warp_over_run(yarn, k0);
            let weft: [bool; 7] = p.weft_over_run(yarn, k0);
            for (j, &b) in warp.iter().enumerate() {
                assert_eq!(
                    b,
                    p.warp_over(yarn, k0 + j as i64),
                    "{w}x{h} warp {yarn} {k0}+{j}"
                );
            }
            for (j, &b) in weft.iter().enumerate() {
                assert_eq!(
                    b,
                    p.weft_over(yarn, k0 + j as i64),
                    "{w}x{h} weft {yarn} {k0}+{j}"
                );
            }
        }
    }
}
