use super::*;
use crate::model::Segment;
use nalgebra::Rotation3;
extern crate std;

/// A trunk of 4 markers with two limbs of 3 on ball joints `JA` and `JB`, swinging out of
/// phase, limb B's markers beside limb A's (close in space, so near in range, but with no
/// common centre of rotation); then a 2-marker segment on limb A's end (sphere fit in A's
/// frame).
const TRUNK: [[f64; 3]; 4] = [
    [0.0, 0.0, 1000.0],
    [150.0, 0.0, 990.0],
    [0.0, 120.0, 1010.0],
    [70.0, 60.0, 1150.0],
];
const LIMB_A: [[f64; 3]; 3] = [[20.0, 0.0, 800.0], [70.0, 10.0, 700.0], [30.0, 50.0, 650.0]];
const LIMB_B: [[f64; 3]; 3] = [
    [110.0, 0.0, 800.0],
    [150.0, 20.0, 700.0],
    [120.0, 60.0, 660.0],
];
const TIP: [[f64; 3]; 2] = [[40.0, 20.0, 450.0], [60.0, 40.0, 430.0]];
const JA: [f64; 3] = [30.0, 20.0, 920.0];
const JB: [f64; 3] = [130.0, 20.0, 920.0];
const JT: [f64; 3] = [45.0, 25.0, 560.0];
const M: usize = 12;
const FRAMES: usize = 500;

fn frames() -> std::vec::Vec<[Option<[f32; 3]>; M]> {
    (0..FRAMES)
        .map(|t| {
            let s = t as f64 * 0.04;
            let rt =
                Rotation3::from_euler_angles(0.1 * libm::sin(s), 0.0, 0.3 * libm::sin(0.5 * s));
            let tt = Vector3::new(2.0 * t as f64, 0.0, 0.0);
            let trunk = |x: Vector3<f64>| rt * x + tt;
            let swing = |j: [f64; 3], a: f64, b: f64| {
                let r = Rotation3::from_euler_angles(a, b, 0.0);
                move |x: Vector3<f64>| trunk(Vector3::from(j) + r * (x - Vector3::from(j)))
            };
            let a = swing(JA, 0.7 * libm::sin(s), 0.4 * libm::cos(1.3 * s));
            let b = swing(
                JB,
                -0.6 * libm::sin(1.1 * s + 1.0),
                0.3 * libm::sin(0.7 * s),
            );
            let knee = Rotation3::from_euler_angles(0.0, 0.8 * libm::sin(0.9 * s), 0.2);
            let tip = |x: Vector3<f64>| a(Vector3::from(JT) + knee * (x - Vector3::from(JT)));
            let out = |v: Vector3<f64>| Some([v.x as f32, v.y as f32, v.z as f32]);
            let mut f = [None; M];
            for (k, p) in TRUNK.iter().enumerate() {
                f[k] = out(trunk(Vector3::from(*p)));
            }
            for (k, p) in LIMB_A.iter().enumerate() {
                f[4 + k] = out(a(Vector3::from(*p)));
            }
            for (k, p) in LIMB_B.iter().enumerate() {
                f[7 + k] = out(b(Vector3::from(*p)));
            }
            for (k, p) in TIP.iter().enumerate() {
                f[10 + k] = out(tip(Vector3::from(*p)));
            }
            f
        })
        .collect()
}

fn model() -> Model<M> {
    let mut m = Model::<M>::blank(M, FRAMES as u32);
    let of = [0u16, 0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3];
    m.segment_of[..M].copy_from_slice(&of);
    let _ = m
        .order
        .extend_from_slice(&(0..M as u16).collect::<std::vec::Vec<_>>());
    for (s, size) in [4u16, 3, 3, 2].into_iter().enumerate() {
        let seed = of.iter().position(|&g| g == s as u16).unwrap_or(0) as u16;
        let _ = m.segments.push(Segment {
            seed,
            parent: None,
            extended: heapless::Vec::new(),
            size,
            confidence: None,
            merge_ratio: None,
        });
    }
    m
}

/// Every pair's cost on the rig.
fn costs() -> std::vec::Vec<((u16, u16), f32)> {
    let f = frames();
    let m = model();
    let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
    let mut fits = [PairFit::default(); 6];
    let mut l = Linkage::<M>::new(&m, &f[0], &pairs, &mut fits);
    for _ in 0..PASSES {
        for frame in &f {
            l.push_frame(frame);
        }
        l.end_pass();
    }
    (0..pairs.len())
        .map(|k| (pairs[k], l.cost(k).unwrap()))
        .map(|(p, c)| {
            (
                p,
                if c.doubtful {
                    c.fit + IMPLAUSIBLE
                } else {
                    c.fit
                },
            )
        })
        .collect()
}

#[test]
fn joints_cost_nothing_and_limbs_without_a_common_centre_cost_centimetres() {
    let c = costs();
    let of = |p: (u16, u16)| c.iter().find(|x| x.0 == p).unwrap().1;
    // Trunk–limb by SCoRE and limb–tip by the sphere fit in the limb's frame: exact joints.
    assert!(of((0, 1)) < 1e-2, "{c:?}");
    assert!(of((0, 2)) < 1e-2, "{c:?}");
    assert!(of((1, 3)) < 1e-2, "{c:?}");
    // Two limbs swinging about two centres 100 mm apart share none: the best compromise is
    // off by centimetres.
    assert!(of((1, 2)) > 5.0 && of((2, 3)) > 5.0, "{c:?}");
    let mut edges = c.clone();
    let mut parent = [NONE; 4];
    tree::<M>(4, &mut edges, &mut parent, |_| 0);
    assert_eq!(parent, [NONE, 0, 0, 1]);
}

#[test]
fn the_tree_is_the_cheapest_and_hangs_where_asked() {
    // A chain 0 – 1 – 2 – 3 by cost, a dearer shortcut 0 – 3, and segment 4 that no edge
    // reaches (it hangs from the root).
    let mut edges = [((0, 1), 1.0), ((1, 2), 2.0), ((2, 3), 1.5), ((0, 3), 5.0)];
    let mut parent = [0u16; 5];
    tree::<8>(5, &mut edges, &mut parent, |_| 0);
    assert_eq!(parent, [NONE, 0, 1, 2, 0]);
    tree::<8>(5, &mut edges, &mut parent, |p| {
        assert_eq!(p[3], 2);
        2
    });
    assert_eq!(parent, [1, 2, NONE, 2, 0]);
    // Out-of-range pairs are skipped, not a panic.
    let mut bad = [((0, 9), 0.0), ((1, 0), 1.0)];
    let mut parent = [0u16; 2];
    tree::<8>(2, &mut bad, &mut parent, |_| 0);
    assert_eq!(parent, [NONE, 0]);
}

#[test]
fn weights_join_the_fit_and_the_ranges_and_set_doubtful_pairs_last() {
    let good = Cost {
        fit: 4.0,
        doubtful: false,
    };
    assert!((good.weight(9.0) - 6.0).abs() < 1e-6);
    // A perfect fit still orders its pairs by their ranges.
    let perfect = Cost {
        fit: 0.0,
        doubtful: false,
    };
    assert!(perfect.weight(1.0) < perfect.weight(4.0));
    let doubtful = Cost {
        fit: 0.5,
        doubtful: true,
    };
    assert!(
        doubtful.weight(0.01)
            > Cost {
                fit: 500.0,
                doubtful: false
            }
            .weight(1000.0)
    );
    // No range known (infinite): last, but finite.
    let w = good.weight(f32::INFINITY);
    assert!(w >= IMPLAUSIBLE && w.is_finite());
}

#[test]
fn pairs_outside_the_model_are_left_out_not_a_panic() {
    let f = frames();
    let m = model();
    let pairs = [(0, 9), (1, 1), (0, 1), (400, 2)];
    let mut fits = [PairFit::default(); 4];
    let mut l = Linkage::<M>::new(&m, &f[0], &pairs, &mut fits);
    for _ in 0..PASSES {
        for frame in &f[..50] {
            l.push_frame(frame);
        }
        l.end_pass();
    }
    assert!(l.cost(0).is_some_and(|c| c.fit < 1e-2), "{:?}", l.cost(0));
    assert!(l.cost(1).is_none());
}
