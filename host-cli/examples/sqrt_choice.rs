//! What micromath's fast approximations would do to the ranges (docs/embedded.md): R^E with
//! `F32Ext::sqrt` instead of the correctly rounded square root, R^C with `F32Ext::inv` and
//! `F32Ext::invsqrt` instead of the division, as exact type-7 percentile ranges, against the
//! ranges of the core's own arithmetic on the same generated recording.
//! Usage: cargo run --release -p fbm --example sqrt_choice -- [FRAMES]
use fbm::infer::pipeline;
use fbm::infer::settings::Settings;
use fbm::study::synth::{generate, RigKind, SynthOptions};
use fbm_nostd::ranges::{self, MarkerSample};
use micromath::F32Ext;

fn range(mut v: Vec<f32>, lo: f32, hi: f32) -> f32 {
    v.sort_by(f32::total_cmp);
    let n = v.len() as u32;
    let at = |i: u32| v[i as usize];
    ranges::percentile_type7(n, hi, at) - ranges::percentile_type7(n, lo, at)
}

fn report(what: &str, mut err: Vec<f64>) {
    err.sort_by(f64::total_cmp);
    let q = |p: f64| err[((err.len() - 1) as f64 * p) as usize] * 100.0;
    println!(
        "{what:<44} range error median {:.2} %, p95 {:.2} %, max {:.2} %",
        q(0.5),
        q(0.95),
        q(1.0)
    );
}

fn main() {
    let frames = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5000);
    let (rec, _) = generate(&SynthOptions {
        rig: RigKind::Human,
        frames,
        noise: 1.0,
        gaps: 0.1,
        seed: 1,
        ..SynthOptions::default()
    });
    let p = Settings::default().params(&rec).unwrap();
    let (_, samples) = pipeline::marker_pass(&rec, &p).unwrap();
    let m = rec.markers();
    let frames: Vec<&[MarkerSample]> = samples.chunks_exact(m).collect();
    let (le, lc) = (p.levels_e, p.levels_c);
    let mut e_sqrt = Vec::new();
    let mut c_inv = Vec::new();
    let mut c_invsqrt = Vec::new();
    for a in 0..m {
        for b in a + 1..m {
            let (mut d, mut d_fast) = (Vec::new(), Vec::new());
            let (mut c, mut c1, mut c2) = (Vec::new(), Vec::new(), Vec::new());
            for f in &frames {
                let (sa, sb) = (&f[a], &f[b]);
                if let Some(x) = ranges::distance(sa, sb) {
                    let g = [
                        sa.pos[0] - sb.pos[0],
                        sa.pos[1] - sb.pos[1],
                        sa.pos[2] - sb.pos[2],
                    ];
                    d.push(x);
                    d_fast.push(F32Ext::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]));
                }
                if let Some(x) = ranges::cosine(sa, sb) {
                    let dot =
                        sa.grad[0] * sb.grad[0] + sa.grad[1] * sb.grad[1] + sa.grad[2] * sb.grad[2];
                    let w = 0.5 * (sa.len + sb.len);
                    let cos1 = (dot * F32Ext::inv(sa.len * sb.len)).clamp(-1.0, 1.0);
                    let n2 = sa.len * sa.len * sb.len * sb.len;
                    let cos2 = (dot * F32Ext::invsqrt(n2)).clamp(-1.0, 1.0);
                    c.push(x);
                    c1.push(w * (1.0 - cos1));
                    c2.push(w * (1.0 - cos2));
                }
            }
            if d.len() < 16 || c.len() < 16 {
                continue;
            }
            let (re, rc) = (range(d, le.lo, le.hi), range(c, lc.lo, lc.hi));
            e_sqrt.push(((range(d_fast, le.lo, le.hi) - re) / re).abs() as f64);
            c_inv.push(((range(c1, lc.lo, lc.hi) - rc) / rc).abs() as f64);
            c_invsqrt.push(((range(c2, lc.lo, lc.hi) - rc) / rc).abs() as f64);
        }
    }
    report("R^E, micromath sqrt for the distance", e_sqrt);
    report("R^C, micromath inv for the cosine's division", c_inv);
    report("R^C, micromath invsqrt for the cosine's norm", c_invsqrt);
}
