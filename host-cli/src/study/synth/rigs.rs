//! Articulated rig definitions (mm, Z up, facing +X, left = +Y) for the generator.

/// A marker on a segment: label, offset in the segment frame, whether it sits at a joint.
#[derive(Clone, Debug)]
pub struct MarkerDef {
    /// Label.
    pub label: String,
    /// Offset from the segment's proximal joint centre, segment frame (mm).
    pub offset: [f64; 3],
    /// Within a few cm of a joint centre: ambiguous membership, listed under `ignore`.
    pub at_joint: bool,
}

/// One rigid segment.
#[derive(Clone, Debug)]
pub struct SegmentDef {
    /// Name.
    pub name: String,
    /// Parent segment index (`None` for the root).
    pub parent: Option<usize>,
    /// Joint centre in the parent frame (root: rest position in the world).
    pub joint: [f64; 3],
    /// Rest orientation relative to the parent, XYZ Euler angles in degrees.
    pub rest: [f64; 3],
    /// Motion amplitude of the joint about its X, Y, Z axes, degrees.
    pub rom: [f64; 3],
    /// Markers.
    pub markers: Vec<MarkerDef>,
}

/// A rig: segments in topological order (parents first).
#[derive(Clone, Debug)]
pub struct Rig {
    /// Segments.
    pub segments: Vec<SegmentDef>,
    /// Root translation amplitude (mm) and yaw amplitude (deg).
    pub root_motion: ([f64; 3], f64),
    /// The body stands on a floor: each frame is shifted vertically so its lowest marker
    /// stays at the rest pose's lowest height.
    pub grounded: bool,
}

struct Builder {
    segs: Vec<SegmentDef>,
}

impl Builder {
    fn seg(
        &mut self,
        name: &str,
        parent: Option<usize>,
        joint: [f64; 3],
        rest: [f64; 3],
        rom: [f64; 3],
    ) -> usize {
        self.segs.push(SegmentDef {
            name: name.into(),
            parent,
            joint,
            rest,
            rom,
            markers: Vec::new(),
        });
        self.segs.len() - 1
    }

    fn m(&mut self, seg: usize, label: &str, offset: [f64; 3]) {
        self.segs[seg].markers.push(MarkerDef {
            label: label.into(),
            offset,
            at_joint: false,
        });
    }

    fn joint_marker(&mut self, seg: usize, label: &str, offset: [f64; 3]) {
        self.segs[seg].markers.push(MarkerDef {
            label: label.into(),
            offset,
            at_joint: true,
        });
    }

    /// Three markers around a bone along -Z of length `len`, at 30, 55 and 80 % of it.
    fn limb(&mut self, seg: usize, prefix: &str, len: f64, r: f64, side: f64) {
        let (a, b, c) = (0.3 * len, 0.55 * len, 0.8 * len);
        self.m(seg, &format!("{prefix}A"), [r * 0.9, side * r * 0.4, -a]);
        self.m(seg, &format!("{prefix}B"), [-r * 0.3, side * r, -b]);
        self.m(seg, &format!("{prefix}C"), [r * 0.5, -side * r * 0.8, -c]);
    }
}

/// A human with 15 segments and 54 markers (6 of them at joints).
pub fn human() -> Rig {
    let mut b = Builder { segs: Vec::new() };
    let pelvis = b.seg(
        "pelvis",
        None,
        [0.0, 0.0, 950.0],
        [0.0; 3],
        [8.0, 8.0, 10.0],
    );
    b.m(pelvis, "LASI", [80.0, 120.0, 40.0]);
    b.m(pelvis, "RASI", [80.0, -120.0, 40.0]);
    b.m(pelvis, "LPSI", [-90.0, 50.0, 70.0]);
    b.m(pelvis, "RPSI", [-90.0, -50.0, 70.0]);
    let thorax = b.seg(
        "thorax",
        Some(pelvis),
        [0.0, 0.0, 120.0],
        [0.0; 3],
        [20.0, 20.0, 30.0],
    );
    b.m(thorax, "C7", [-90.0, 0.0, 430.0]);
    b.m(thorax, "T10", [-120.0, 0.0, 200.0]);
    b.m(thorax, "CLAV", [70.0, 0.0, 380.0]);
    b.m(thorax, "STRN", [110.0, 20.0, 230.0]);
    // Acromion markers ride on the thorax 45 mm above the shoulder centres.
    b.joint_marker(thorax, "LSHO", [0.0, 210.0, 440.0]);
    b.joint_marker(thorax, "RSHO", [0.0, -210.0, 440.0]);
    let head = b.seg(
        "head",
        Some(thorax),
        [0.0, 0.0, 480.0],
        [0.0; 3],
        [30.0, 30.0, 45.0],
    );
    b.m(head, "LFHD", [90.0, 70.0, 160.0]);
    b.m(head, "RFHD", [90.0, -70.0, 160.0]);
    b.m(head, "LBHD", [-80.0, 70.0, 140.0]);
    b.m(head, "RBHD", [-80.0, -70.0, 190.0]);
    for (side, s, sign) in [("l", "L", 1.0), ("r", "R", -1.0)] {
        let ua = b.seg(
            &format!("{side}_upperarm"),
            Some(thorax),
            [0.0, sign * 190.0, 400.0],
            [sign * -25.0, 0.0, 0.0],
            [60.0, 60.0, 45.0],
        );
        b.limb(ua, &format!("{s}UA"), 300.0, 50.0, sign);
        b.joint_marker(ua, &format!("{s}ELB"), [0.0, sign * 40.0, -300.0]);
        let fa = b.seg(
            &format!("{side}_forearm"),
            Some(ua),
            [0.0, 0.0, -300.0],
            [0.0, -20.0, 0.0],
            [5.0, 55.0, 50.0],
        );
        b.limb(fa, &format!("{s}FA"), 260.0, 40.0, sign);
        let hand = b.seg(
            &format!("{side}_hand"),
            Some(fa),
            [0.0, 0.0, -260.0],
            [0.0; 3],
            [40.0, 35.0, 10.0],
        );
        b.m(hand, &format!("{s}HDA"), [30.0, sign * 25.0, -40.0]);
        b.m(hand, &format!("{s}HDB"), [-25.0, sign * 30.0, -90.0]);
        b.m(hand, &format!("{s}HDC"), [20.0, -sign * 20.0, -150.0]);
        let th = b.seg(
            &format!("{side}_thigh"),
            Some(pelvis),
            [0.0, sign * 90.0, -60.0],
            [0.0; 3],
            [30.0, 45.0, 30.0],
        );
        b.limb(th, &format!("{s}TH"), 430.0, 70.0, sign);
        b.joint_marker(th, &format!("{s}KNE"), [0.0, sign * 50.0, -430.0]);
        let sh = b.seg(
            &format!("{side}_shank"),
            Some(th),
            [0.0, 0.0, -430.0],
            [0.0, 10.0, 0.0],
            [5.0, 50.0, 10.0],
        );
        b.limb(sh, &format!("{s}SH"), 420.0, 50.0, sign);
        let ft = b.seg(
            &format!("{side}_foot"),
            Some(sh),
            [0.0, 0.0, -420.0],
            [0.0, -10.0, 0.0],
            [15.0, 30.0, 15.0],
        );
        b.m(ft, &format!("{s}HEE"), [-60.0, 0.0, -50.0]);
        b.m(ft, &format!("{s}TOE"), [150.0, sign * 10.0, -60.0]);
        b.m(ft, &format!("{s}MT5"), [90.0, sign * 45.0, -40.0]);
    }
    Rig {
        segments: b.segs,
        root_motion: ([150.0, 150.0, 40.0], 60.0),
        grounded: true,
    }
}

/// A dog-like quadruped with 16 segments and 51 markers.
pub fn quadruped() -> Rig {
    let mut b = Builder { segs: Vec::new() };
    let pelvis = b.seg(
        "pelvis",
        None,
        [0.0, 0.0, 550.0],
        [0.0; 3],
        [8.0, 8.0, 10.0],
    );
    b.m(pelvis, "SACR", [-40.0, 0.0, 70.0]);
    b.m(pelvis, "LPEL", [20.0, 80.0, 30.0]);
    b.m(pelvis, "RPEL", [20.0, -80.0, 30.0]);
    b.m(pelvis, "LUMB", [120.0, 20.0, 80.0]);
    let thorax = b.seg(
        "thorax",
        Some(pelvis),
        [220.0, 0.0, 20.0],
        [0.0; 3],
        [15.0, 20.0, 25.0],
    );
    b.m(thorax, "THOR", [150.0, 0.0, 110.0]);
    b.m(thorax, "LRIB", [250.0, 110.0, 20.0]);
    b.m(thorax, "RRIB", [250.0, -110.0, 20.0]);
    b.m(thorax, "WITH", [380.0, 20.0, 120.0]);
    let head = b.seg(
        "head",
        Some(thorax),
        [450.0, 0.0, 120.0],
        [0.0; 3],
        [30.0, 35.0, 45.0],
    );
    b.m(head, "LEAR", [60.0, 60.0, 150.0]);
    b.m(head, "REAR", [60.0, -60.0, 150.0]);
    b.m(head, "SKUL", [20.0, 0.0, 190.0]);
    b.m(head, "NOSE", [230.0, 0.0, 110.0]);
    let tail = b.seg(
        "tail",
        Some(pelvis),
        [-120.0, 0.0, 60.0],
        [0.0, -20.0, 0.0],
        [30.0, 40.0, 40.0],
    );
    b.m(tail, "TAIA", [-80.0, 0.0, 25.0]);
    b.m(tail, "TAIB", [-180.0, 20.0, 5.0]);
    b.m(tail, "TAIC", [-280.0, -20.0, 20.0]);
    for (side, s, sign) in [("l", "L", 1.0), ("r", "R", -1.0)] {
        for (leg, p, parent, at, lens) in [
            (
                "fore",
                "F",
                thorax,
                [330.0, sign * 90.0, -60.0],
                [220.0, 200.0, 90.0],
            ),
            (
                "hind",
                "H",
                pelvis,
                [0.0, sign * 80.0, -50.0],
                [230.0, 220.0, 100.0],
            ),
        ] {
            let up = b.seg(
                &format!("{side}_{leg}_upper"),
                Some(parent),
                at,
                [0.0, 15.0, 0.0],
                [20.0, 45.0, 15.0],
            );
            b.limb(up, &format!("{s}{p}U"), lens[0], 45.0, sign);
            let lo = b.seg(
                &format!("{side}_{leg}_lower"),
                Some(up),
                [0.0, 0.0, -lens[0]],
                [0.0, -25.0, 0.0],
                [8.0, 45.0, 10.0],
            );
            b.limb(lo, &format!("{s}{p}L"), lens[1], 35.0, sign);
            let paw = b.seg(
                &format!("{side}_{leg}_paw"),
                Some(lo),
                [0.0, 0.0, -lens[1]],
                [0.0, 10.0, 0.0],
                [20.0, 40.0, 10.0],
            );
            b.m(paw, &format!("{s}{p}PA"), [25.0, sign * 25.0, -20.0]);
            b.m(paw, &format!("{s}{p}PB"), [-20.0, -sign * 20.0, -50.0]);
            b.m(paw, &format!("{s}{p}PC"), [60.0, 0.0, -lens[2] + 10.0]);
        }
    }
    Rig {
        segments: b.segs,
        root_motion: ([200.0, 150.0, 30.0], 45.0),
        grounded: true,
    }
}

/// A three-segment arm on a fixed base: 4 segments, 13 markers.
pub fn arm() -> Rig {
    let mut b = Builder { segs: Vec::new() };
    let base = b.seg("base", None, [0.0, 0.0, 1400.0], [0.0; 3], [0.0; 3]);
    b.m(base, "BAS1", [80.0, 60.0, 60.0]);
    b.m(base, "BAS2", [-80.0, 60.0, 90.0]);
    b.m(base, "BAS3", [0.0, -60.0, 130.0]);
    b.m(base, "BAS4", [60.0, 0.0, -60.0]);
    let ua = b.seg(
        "upperarm",
        Some(base),
        [0.0, 180.0, 0.0],
        [-20.0, 0.0, 0.0],
        [60.0, 60.0, 45.0],
    );
    b.limb(ua, "UA", 300.0, 50.0, 1.0);
    let fa = b.seg(
        "forearm",
        Some(ua),
        [0.0, 0.0, -300.0],
        [0.0, -30.0, 0.0],
        [5.0, 55.0, 50.0],
    );
    b.limb(fa, "FA", 260.0, 40.0, 1.0);
    let hand = b.seg(
        "hand",
        Some(fa),
        [0.0, 0.0, -260.0],
        [0.0; 3],
        [40.0, 35.0, 10.0],
    );
    b.m(hand, "HDA", [30.0, 25.0, -40.0]);
    b.m(hand, "HDB", [-25.0, 30.0, -90.0]);
    b.m(hand, "HDC", [20.0, -20.0, -150.0]);
    Rig {
        segments: b.segs,
        root_motion: ([0.0; 3], 0.0),
        grounded: false,
    }
}
