//! Designs: stratification and net properties, Joe & Kuo's published points, Saltelli layout,
//! grids, replicates, seed derivation.

use std::collections::HashSet;
use uq_stats::design::{
    Block, MAX_SOBOL_DIM, Sharing, Sobol, grid, grid_levels, joe_kuo::JOE_KUO, latin_hypercube, monte_carlo,
    replicate, saltelli, sobol,
};
use uq_stats::seed::{derive_seed, stream};

#[test]
fn latin_hypercube_has_one_point_per_stratum_in_every_dimension() {
    for (n, d) in [(1, 3), (7, 5), (1000, 12)] {
        let p = latin_hypercube(n, d, 42);
        assert_eq!((p.n(), p.dim()), (n, d));
        for j in 0..d {
            let mut hit = vec![0; n];
            for x in p.column(j) {
                assert!(x > 0.0 && x < 1.0);
                hit[(x * n as f64) as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "n={n} dim {j}");
        }
    }
}

#[test]
fn designs_are_deterministic_in_their_seed() {
    assert_eq!(latin_hypercube(50, 4, 9), latin_hypercube(50, 4, 9));
    assert_ne!(latin_hypercube(50, 4, 9), latin_hypercube(50, 4, 10));
    assert_eq!(monte_carlo(50, 4, 9), monte_carlo(50, 4, 9));
    assert_eq!(sobol(64, 4, 9).unwrap(), sobol(64, 4, 9).unwrap());
    assert_ne!(sobol(64, 4, 9).unwrap(), sobol(64, 4, 10).unwrap());
}

#[test]
fn monte_carlo_points_are_uniform() {
    // mean of n uniforms: 1/2 +/- 4 sd with sd = sqrt(1/(12 n))
    let n = 100_000;
    let p = monte_carlo(n, 2, 1);
    for j in 0..2 {
        let mean = p.column(j).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 4.0 * (1.0 / (12.0 * n as f64)).sqrt(), "{mean}");
    }
}

/// The first ten points of the unscrambled 3-D sequence as printed by Joe & Kuo's program with
/// `new-joe-kuo-6.21201` (Gray-code order).
#[test]
fn unscrambled_sobol_matches_joe_kuo_published_points() {
    let published = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.5],
        [0.75, 0.25, 0.25],
        [0.25, 0.75, 0.75],
        [0.375, 0.375, 0.625],
        [0.875, 0.875, 0.125],
        [0.625, 0.125, 0.875],
        [0.125, 0.625, 0.375],
        [0.1875, 0.3125, 0.9375],
        [0.6875, 0.8125, 0.4375],
    ];
    let s = Sobol::unscrambled(3).unwrap();
    let x = s.integers(10);
    for (i, row) in published.iter().enumerate() {
        for j in 0..3 {
            assert_eq!((x[i * 3 + j] >> 32) as f64 / 2f64.powi(32), row[j], "point {i} dim {j}");
        }
    }
}

/// Every row of the table: `m_k` odd and below `2^k`, and `x^s + a_1 x^(s-1) + ... + 1`
/// primitive over GF(2) (the order of `x` modulo it is `2^s - 1`). A typo almost always breaks one.
#[test]
fn joe_kuo_table_rows_are_well_formed() {
    const { assert!(MAX_SOBOL_DIM >= 21) };
    let mut seen = HashSet::new();
    for &(s, a, m) in JOE_KUO {
        assert_eq!(m.len(), s as usize);
        for (k, &mk) in m.iter().enumerate() {
            assert!(mk % 2 == 1 && mk < 1 << (k + 1), "s={s} a={a} m={m:?}");
        }
        let poly = (1u64 << s) | (u64::from(a) << 1) | 1;
        let order = (1u64 << s) - 1;
        let mut v = 1u64;
        let mut k = 0;
        loop {
            v <<= 1;
            if v >> s & 1 == 1 {
                v ^= poly;
            }
            k += 1;
            if v == 1 {
                break;
            }
        }
        assert_eq!(k, order, "polynomial s={s} a={a} is not primitive");
        assert!(seen.insert((s, a)), "polynomial s={s} a={a} twice");
    }
}

/// Each coordinate of each aligned block of `2^m` points has exactly one point in each interval
/// `[k/2^m, (k+1)/2^m)` (the one-dimensional projections are (0, m, 1)-nets); the scramble keeps it.
#[test]
fn sobol_blocks_are_balanced_in_every_dimension_scrambled_or_not() {
    let d = MAX_SOBOL_DIM;
    for s in [Sobol::unscrambled(d).unwrap(), Sobol::scrambled(d, 2024).unwrap()] {
        let p = s.points(4096);
        for m in [1u32, 3, 6, 10] {
            let size = 1usize << m;
            for block in 0..4096 / size {
                for j in 0..d {
                    let mut hit = vec![false; size];
                    for i in block * size..(block + 1) * size {
                        let k = (p.row(i)[j] * size as f64) as usize;
                        assert!(!hit[k], "m={m} block {block} dim {j}");
                        hit[k] = true;
                    }
                }
            }
        }
    }
}

/// Dimensions 1 and 2 of the Sobol sequence form a (0, m, 2)-net: each elementary box of area
/// `2^-m` (`2^-p` by `2^-(m-p)`) holds exactly one of the first `2^m` points; the scramble keeps it.
#[test]
fn first_two_sobol_dimensions_are_a_zero_net_scrambled_or_not() {
    let m = 10;
    let n = 1usize << m;
    for s in [Sobol::unscrambled(2).unwrap(), Sobol::scrambled(2, 7).unwrap()] {
        let p = s.points(n);
        for split in 0..=m {
            let (bx, by) = (1usize << split, 1usize << (m - split));
            let mut hit = vec![false; n];
            for r in p.rows() {
                let k = (r[0] * bx as f64) as usize * by + (r[1] * by as f64) as usize;
                assert!(!hit[k], "box split {split}");
                hit[k] = true;
            }
        }
    }
}

#[test]
fn sobol_refuses_dimensions_it_has_no_numbers_for() {
    let e = Sobol::scrambled(MAX_SOBOL_DIM + 1, 0).unwrap_err();
    assert!(e.message.contains(&MAX_SOBOL_DIM.to_string()), "{}", e.message);
}

#[test]
fn saltelli_rows_are_labelled_and_ab_matrices_mix_a_and_b() {
    let (n, d) = (16, 3);
    let s = saltelli(n, d, 5).unwrap();
    assert_eq!(s.points.n(), (d + 2) * n);
    assert_eq!(s.labels.len(), (d + 2) * n);
    for j in 0..n {
        let group = &s.labels[j * (d + 2)..(j + 1) * (d + 2)];
        assert!(group.iter().all(|l| l.sample == j));
        assert_eq!(group[0].block, Block::A);
        assert_eq!(group[1].block, Block::B);
        let a = s.points.row(j * (d + 2));
        let b = s.points.row(j * (d + 2) + 1);
        for i in 0..d {
            assert_eq!(group[2 + i].block, Block::AB(i));
            let ab = s.points.row(j * (d + 2) + 2 + i);
            for k in 0..d {
                assert_eq!(ab[k], if k == i { b[k] } else { a[k] });
            }
        }
    }
    // A and B are the two halves of one 2d-dimensional Sobol block: each is balanced
    for block in [Block::A, Block::B] {
        for k in 0..d {
            let mut hit = vec![false; n];
            for (l, r) in s.labels.iter().zip(s.points.rows()) {
                if l.block == block {
                    let c = (r[k] * n as f64) as usize;
                    assert!(!hit[c]);
                    hit[c] = true;
                }
            }
        }
    }
    for b in [Block::A, Block::B, Block::AB(0), Block::AB(11)] {
        assert_eq!(Block::parse(&b.label()), Some(b));
    }
    assert_eq!(Block::parse("AB"), None);
}

#[test]
fn saltelli_refuses_a_non_power_of_two() {
    let e = saltelli(1000, 3, 0).unwrap_err();
    assert_eq!(e.field, "design.n");
    assert!(e.message.contains("512") && e.message.contains("1024"), "{}", e.message);
}

#[test]
fn grid_is_the_full_factorial_last_factor_fastest() {
    let g = grid_levels(&[2, 3]).unwrap();
    assert_eq!(g, vec![vec![0, 0], vec![0, 1], vec![0, 2], vec![1, 0], vec![1, 1], vec![1, 2]]);
    let p = grid(&[2, 3]).unwrap();
    assert_eq!(p.row(5), &[0.75, 5.0 / 6.0]);
    assert!(grid_levels(&[3, 0]).unwrap_err().field.contains("levels[1]"));
}

#[test]
fn replicates_nest_or_share_placements() {
    let nested = replicate(3, 2, Sharing::Nested).unwrap();
    let placements: HashSet<_> = nested.iter().map(|r| r.placement).collect();
    assert_eq!(placements.len(), 6);
    assert_eq!((nested[3].param, nested[3].replicate), (1, 1));
    let shared = replicate(3, 2, Sharing::Shared).unwrap();
    assert!(shared.iter().all(|r| r.placement == r.replicate));
    assert!(replicate(3, 0, Sharing::Nested).is_err());
}

#[test]
fn derived_seeds_depend_only_on_study_seed_stream_and_index() {
    assert_eq!(derive_seed(1, stream::RUN, 5), derive_seed(1, stream::RUN, 5));
    let mut seen = HashSet::new();
    for study in 0..4 {
        for s in [stream::RUN, stream::PLACEMENT, stream::DESIGN, stream::BOOTSTRAP] {
            for i in 0..1000 {
                assert!(seen.insert(derive_seed(study, s, i)), "collision");
            }
        }
    }
}
