//! Biovision hierarchy (BVH) files: a joint tree with offsets, then one line of channel
//! values per frame. Written with the common channel layout (root: X/Y/Z position then
//! Z, X, Y rotation; joints: Z, X, Y rotation, degrees, R = R_z R_x R_y) that Blender,
//! MotionBuilder and most viewers read; parsed back (for tests and round trips) and played
//! by forward kinematics.

use crate::bail;
use crate::error::{Context, Result};
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;

/// A BVH skeleton and its motion.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Joint names, parents before children (depth first).
    pub names: Vec<String>,
    /// Parent joint of each (None for the root, the first).
    pub parents: Vec<Option<usize>>,
    /// Offset of each joint from its parent in the rest pose (the root's: its rest position).
    pub offsets: Vec<[f64; 3]>,
    /// End-site offset of each leaf joint.
    pub ends: Vec<Option<[f64; 3]>>,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Per frame: the root's position, then Z, X, Y rotation (degrees) of every joint in order.
    pub frames: Vec<Vec<f64>>,
}

/// A 3 × 3 rotation (nalgebra's, as the exports use).
pub type Mat = Matrix3<f64>;

/// R = R_z(z) R_x(x) R_y(y), angles in degrees.
pub fn from_zxy(z: f64, x: f64, y: f64) -> Mat {
    let (sz, cz) = z.to_radians().sin_cos();
    let (sx, cx) = x.to_radians().sin_cos();
    let (sy, cy) = y.to_radians().sin_cos();
    let rz = Mat::new(cz, -sz, 0.0, sz, cz, 0.0, 0.0, 0.0, 1.0);
    let rx = Mat::new(1.0, 0.0, 0.0, 0.0, cx, -sx, 0.0, sx, cx);
    let ry = Mat::new(cy, 0.0, sy, 0.0, 1.0, 0.0, -sy, 0.0, cy);
    rz * rx * ry
}

/// The Z, X, Y angles (degrees) of `r` = R_z R_x R_y (x in [−90°, 90°]; at ±90° z takes all
/// of the turn about the vertical and y is 0).
pub fn to_zxy(r: &Mat) -> [f64; 3] {
    let x = r[(2, 1)].clamp(-1.0, 1.0).asin();
    let (z, y) = if x.cos() > 1e-9 {
        ((-r[(0, 1)]).atan2(r[(1, 1)]), (-r[(2, 0)]).atan2(r[(2, 2)]))
    } else {
        (r[(1, 0)].atan2(r[(0, 0)]), 0.0)
    };
    [z.to_degrees(), x.to_degrees(), y.to_degrees()]
}

impl Bvh {
    /// Joint positions in frame `f` by forward kinematics (the root first), in file units.
    pub fn positions(&self, f: usize) -> Vec<[f64; 3]> {
        let row = &self.frames[f];
        let mut global: Vec<(Mat, [f64; 3])> = Vec::with_capacity(self.names.len());
        for j in 0..self.names.len() {
            let a = 3 + 3 * j;
            let local = from_zxy(row[a], row[a + 1], row[a + 2]);
            let g = match self.parents[j] {
                None => (local, [row[0], row[1], row[2]]),
                Some(p) => {
                    let (pr, pp) = global[p];
                    let o = pr * Vector3::from(self.offsets[j]);
                    (pr * local, [pp[0] + o[0], pp[1] + o[1], pp[2] + o[2]])
                }
            };
            global.push(g);
        }
        global.into_iter().map(|(_, p)| p).collect()
    }

    /// The file text.
    pub fn render(&self) -> String {
        let mut s = String::from("HIERARCHY\n");
        self.render_joint(&mut s, 0, 0);
        let _ = writeln!(s, "MOTION\nFrames: {}", self.frames.len());
        let _ = writeln!(s, "Frame Time: {:.8}", self.frame_time);
        for row in &self.frames {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
            let _ = writeln!(s, "{}", cells.join(" "));
        }
        s
    }

    fn render_joint(&self, s: &mut String, j: usize, depth: usize) {
        let pad = "  ".repeat(depth);
        let o = self.offsets[j];
        let (kind, channels) = match self.parents[j] {
            None => (
                "ROOT",
                "6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
            ),
            Some(_) => ("JOINT", "3 Zrotation Xrotation Yrotation"),
        };
        let _ = writeln!(s, "{pad}{kind} {}\n{pad}{{", self.names[j]);
        let _ = writeln!(s, "{pad}  OFFSET {:.4} {:.4} {:.4}", o[0], o[1], o[2]);
        let _ = writeln!(s, "{pad}  CHANNELS {channels}");
        for c in (0..self.names.len()).filter(|&c| self.parents[c] == Some(j)) {
            self.render_joint(s, c, depth + 1);
        }
        if let Some(e) = self.ends[j] {
            let _ = writeln!(
                s,
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {:.4} {:.4} {:.4}\n{pad}  }}",
                e[0], e[1], e[2]
            );
        }
        let _ = writeln!(s, "{pad}}}");
    }
}

/// Parses a file in the layout [`Bvh::render`] writes (any joint names, any nesting).
pub fn parse(text: &str, name: &str) -> Result<Bvh> {
    let mut tokens = text.split_whitespace().peekable();
    let mut b = Bvh {
        names: Vec::new(),
        parents: Vec::new(),
        offsets: Vec::new(),
        ends: Vec::new(),
        frame_time: 0.0,
        frames: Vec::new(),
    };
    let mut stack: Vec<Option<usize>> = Vec::new();
    let mut in_end = false;
    let number = |t: Option<&str>| -> Result<f64> {
        t.context("unexpected end")?
            .parse::<f64>()
            .context("a number was expected")
    };
    while let Some(t) = tokens.next() {
        match t {
            "HIERARCHY" | "{" => {}
            "ROOT" | "JOINT" => {
                let parent = stack.last().copied().flatten();
                b.names
                    .push(tokens.next().context("joint name")?.to_string());
                b.parents.push(parent);
                b.offsets.push([0.0; 3]);
                b.ends.push(None);
                stack.push(Some(b.names.len() - 1));
            }
            "End" => {
                tokens.next();
                in_end = true;
            }
            "OFFSET" => {
                let o = [
                    number(tokens.next())?,
                    number(tokens.next())?,
                    number(tokens.next())?,
                ];
                match (in_end, stack.last().copied().flatten()) {
                    (true, Some(j)) => b.ends[j] = Some(o),
                    (false, Some(j)) => b.offsets[j] = o,
                    _ => bail!(Format, "{name}: OFFSET outside a joint"),
                }
            }
            "CHANNELS" => {
                let n = number(tokens.next())? as usize;
                for _ in 0..n {
                    tokens.next();
                }
            }
            "}" => {
                if in_end {
                    in_end = false;
                } else {
                    stack.pop();
                }
            }
            "MOTION" => break,
            other => bail!(Format, "{name}: unexpected `{other}` in the hierarchy"),
        }
    }
    let mut next = |what: &str| tokens.next().with_context(|| format!("{name}: {what}"));
    next("Frames:")?;
    let frames = number(Some(next("frame count")?))? as usize;
    next("Frame")?;
    next("Time:")?;
    b.frame_time = number(Some(next("frame time")?))?;
    let width = 3 + 3 * b.names.len();
    for f in 0..frames {
        let row = (0..width)
            .map(|_| number(tokens.next()))
            .collect::<Result<Vec<f64>>>()
            .with_context(|| format!("{name}: frame {} is short", f + 1))?;
        b.frames.push(row);
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_round_trip() {
        for (z, x, y) in [(10.0, 20.0, 30.0), (-170.0, -80.0, 45.0), (0.0, 0.0, 0.0)] {
            let r = from_zxy(z, x, y);
            let back = to_zxy(&r);
            let r2 = from_zxy(back[0], back[1], back[2]);
            for i in 0..3 {
                for j in 0..3 {
                    assert!((r[(i, j)] - r2[(i, j)]).abs() < 1e-12);
                }
            }
            assert!((back[0] - z).abs() < 1e-9 && (back[1] - x).abs() < 1e-9);
        }
    }

    #[test]
    fn writes_parses_and_plays() {
        let b = Bvh {
            names: vec!["S0".into(), "S1".into(), "S2".into()],
            parents: vec![None, Some(0), Some(1)],
            offsets: vec![[0.0, 1000.0, 0.0], [0.0, -100.0, 0.0], [0.0, -400.0, 0.0]],
            ends: vec![None, None, Some([0.0, -50.0, 0.0])],
            frame_time: 0.01,
            frames: vec![
                vec![
                    0.0, 1000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                ],
                vec![
                    5.0, 1000.0, 0.0, 0.0, 0.0, 0.0, 90.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                ],
            ],
        };
        let text = b.render();
        let back = parse(&text, "t.bvh").unwrap();
        assert_eq!(back, b);
        let p = back.positions(1);
        // The middle joint turned 90° about Z: the last joint swings from −y to +x.
        assert!(
            (p[2][0] - 405.0).abs() < 1e-9 && (p[2][1] - 900.0).abs() < 1e-9,
            "{p:?}"
        );
    }
}
