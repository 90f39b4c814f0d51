use super::*;
use crate::model::Segment;
use nalgebra::Rotation3;

/// A chain: a 4-marker parent, a 3-marker child on a ball joint at `J1`, and a 1-marker
/// grandchild on a joint `J2` of the child; frame 0 is the steady pose (every rotation is the
/// identity there, so the centres in the parent frame are `J1`, `J2` themselves).
struct Chain {
    frames: [[Option<[f32; 3]>; 8]; 400],
    j1: Vector3<f64>,
    j2: Vector3<f64>,
}

const PARENT: [[f64; 3]; 4] = [
    [0.0, 0.0, 1000.0],
    [120.0, 0.0, 980.0],
    [0.0, 90.0, 1010.0],
    [60.0, 40.0, 1100.0],
];
const CHILD: [[f64; 3]; 3] = [[20.0, 10.0, 800.0], [80.0, 0.0, 700.0], [40.0, 60.0, 650.0]];
const TIP: [f64; 3] = [50.0, 20.0, 400.0];

fn chain(amplitude: f64) -> Chain {
    let j1 = Vector3::new(40.0, 20.0, 900.0);
    let j2 = Vector3::new(50.0, 30.0, 600.0);
    let mut frames = [[None; 8]; 400];
    for (t, f) in frames.iter_mut().enumerate() {
        let s = t as f64 * 0.05;
        let rp = Rotation3::from_euler_angles(
            0.1 * libm::sin(s),
            0.05 * libm::sin(0.3 * s),
            0.2 * libm::sin(0.7 * s),
        );
        let tp = Vector3::new(3.0 * t as f64, 0.0, 0.0);
        let move_p = |x: Vector3<f64>| rp * x + tp;
        let a = amplitude * libm::sin(s);
        let rel = Rotation3::from_euler_angles(a, 0.6 * a * libm::cos(1.3 * s), 0.0);
        let move_c = |x: Vector3<f64>| move_p(j1 + rel * (x - j1));
        let knee = Rotation3::from_euler_angles(0.0, 0.8 * amplitude * libm::sin(0.9 * s), 0.0);
        let move_g = |x: Vector3<f64>| move_c(j2 + knee * (x - j2));
        let out = |v: Vector3<f64>| Some([v.x as f32, v.y as f32, v.z as f32]);
        for (k, p) in PARENT.iter().enumerate() {
            f[k] = out(move_p(Vector3::from(*p)));
        }
        for (k, p) in CHILD.iter().enumerate() {
            f[4 + k] = out(move_c(Vector3::from(*p)));
        }
        f[7] = out(move_g(Vector3::from(TIP)));
    }
    Chain { frames, j1, j2 }
}

fn model() -> Model<8> {
    let mut m = Model::<8>::blank(8, 400);
    let seg = |seed, parent, size| Segment {
        seed,
        parent,
        extended: heapless::Vec::new(),
        size,
        confidence: None,
        merge_ratio: None,
    };
    for i in 0..8u16 {
        m.order.push(i).unwrap();
        m.segment_of[i as usize] = match i {
            0..=3 => 0,
            4..=6 => 1,
            _ => 2,
        };
        m.present[i as usize] = 400;
    }
    m.segments.push(seg(0, None, 4)).unwrap();
    m.segments.push(seg(4, Some(0), 3)).unwrap();
    m.segments.push(seg(7, Some(1), 1)).unwrap();
    m
}

fn run(c: &Chain, method: Method) -> Skeleton<8> {
    let mut s = Skeleton::new(&model(), &c.frames[0], method).unwrap();
    loop {
        for f in &c.frames {
            s.push_frame(f).unwrap();
        }
        if !s.end_pass() {
            return s;
        }
    }
}

fn close(a: [f32; 3], b: Vector3<f64>, tol: f64) -> bool {
    (rigid::vector(a) - b).norm() < tol
}

#[test]
fn finds_both_centres_of_a_noise_free_chain() {
    let c = chain(0.6);
    for method in [Method::Sphere, Method::Score] {
        let s = run(&c, method);
        assert!(s.joint(0).is_none(), "the root has no joint");
        let j1 = s.joint(1).unwrap().unwrap();
        assert_eq!(j1.method, method);
        assert!(close(j1.centre, c.j1, 0.05), "{method:?} {:?}", j1.centre);
        assert!(j1.residual < 0.05 && j1.frames == 400, "{j1:?}");
        // The child turned up to 0.6 rad one way and the other: ~69° in all.
        assert!((60.0..80.0).contains(&j1.motion), "{j1:?}");
        assert!(!j1.hinge);
        // A single tip marker: the sphere fit on a hinge (one axis), always.
        let j2 = s.joint(2).unwrap().unwrap();
        assert_eq!(j2.method, Method::Sphere);
        assert!(j2.hinge);
        // On the axis through J2 (along y): x and z exact.
        assert!((j2.centre[0] as f64 - c.j2.x).abs() < 0.05, "{j2:?}");
        assert!((j2.centre[2] as f64 - c.j2.z).abs() < 0.05, "{j2:?}");
        assert!((50.0..60.0).contains(&j2.motion), "{j2:?}");
    }
}

#[test]
fn the_joint_follows_the_parent_frame() {
    let c = chain(0.6);
    let mut s = run(&c, Method::Score);
    s.push_frame(&c.frames[123]).unwrap();
    let j = s.position(1).unwrap();
    let p = s.pose(0).unwrap().apply(&c.j1);
    assert!(close(j, p, 0.05), "{j:?} {p:?}");
}

#[test]
fn says_why_a_joint_is_missing() {
    let c = chain(0.02);
    let s = run(&c, Method::Sphere);
    assert!(matches!(
        s.joint(1),
        Some(Err(Unavailable::NoMotion { .. }))
    ));
    // A parent seen in too few frames.
    let mut few = Skeleton::new(&model(), &c.frames[0], Method::Sphere).unwrap();
    loop {
        for f in &c.frames[..5] {
            few.push_frame(f).unwrap();
        }
        if !few.end_pass() {
            break;
        }
    }
    assert_eq!(
        few.joint(1),
        Some(Err(Unavailable::TooFewFrames { frames: 5 }))
    );
    // The tip's single marker cannot carry a frame for a child of its own.
    assert!(s.pose(2).is_none());
}

#[test]
fn refuses_frames_of_the_wrong_width() {
    let c = chain(0.6);
    let mut s = Skeleton::new(&model(), &c.frames[0], Method::Sphere).unwrap();
    assert!(matches!(
        s.push_frame(&c.frames[0][..7]),
        Err(Error::FrameWidth { .. })
    ));
    assert!(Skeleton::new(&model(), &c.frames[0][..3], Method::Sphere).is_err());
}

#[test]
fn state_is_bounded_for_a_device() {
    // Everything lives in the struct: no allocation, size fixed by the capacity (measured
    // 56 480 B for 64 markers, 46 776 B for 53, with each segment's rigid-fit sums;
    // docs/embedded.md).
    assert!(core::mem::size_of::<Skeleton<64>>() <= 56 * 1024);
    assert!(core::mem::size_of::<Skeleton<53>>() <= 46 * 1024);
}

/// The chain with the child cut to two markers (its third left out of the model): it has no
/// rigid frame of its own, so the tip's joint had none either; its hip-like joint centre
/// completes its frame, and the tip's joint is found as on the whole chain.
#[test]
fn a_two_marker_segment_takes_its_frame_from_its_joint() {
    let c = chain(0.6);
    let mut m = model();
    m.segment_of[6] = crate::cluster::NONE;
    m.order.retain(|&i| i != 6);
    m.segments[1].size = 2;
    let mut s = Skeleton::new(&m, &c.frames[0], Method::Score).unwrap();
    let mut passes = 0;
    loop {
        for f in &c.frames {
            s.push_frame(f).unwrap();
        }
        passes += 1;
        if !s.end_pass() {
            break;
        }
    }
    // One more fitting pass: the tip's joint waits for the child's frame.
    assert_eq!(passes, PASSES + 1);
    let j1 = s.joint(1).unwrap().unwrap();
    assert_eq!(j1.method, Method::Sphere);
    assert!(close(j1.centre, c.j1, 0.05), "{j1:?}");
    let j2 = s.joint(2).unwrap().unwrap();
    assert!(j2.hinge);
    assert!((j2.centre[0] as f64 - c.j2.x).abs() < 0.05, "{j2:?}");
    assert!((j2.centre[2] as f64 - c.j2.z).abs() < 0.05, "{j2:?}");
    assert!((50.0..60.0).contains(&j2.motion), "{j2:?}");
    // The child's pose follows its markers and the joint.
    s.push_frame(&c.frames[200]).unwrap();
    let got = s.pose(1).unwrap().apply(&vector([20.0, 10.0, 800.0]));
    let want = rigid::vector(c.frames[200][4].unwrap());
    assert!((got - want).norm() < 0.05, "{got:?} {want:?}");
}
