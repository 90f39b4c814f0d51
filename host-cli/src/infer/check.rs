//! `fbm check`: compares a model with an expected (golden) one and explains the differences.

use serde_json::Value;

/// Paths where `got` differs from `expected`, with both values, at most `limit` of them;
/// numbers within `tolerance` (relative to the larger magnitude, 0 = exact) count as equal.
/// The segments and parents are listed first: they are what a reader checks before digits.
pub fn differences(expected: &Value, got: &Value, limit: usize, tolerance: f64) -> Vec<String> {
    let mut out = Vec::new();
    let mut w = Walk {
        out: &mut out,
        limit,
        tolerance,
    };
    for key in ["segments", "order"] {
        if let (Some(e), Some(g)) = (expected.get(key), got.get(key)) {
            w.walk(&format!(".{key}"), e, g);
        }
    }
    let (mut e, mut g) = (expected.clone(), got.clone());
    for v in [&mut e, &mut g] {
        if let Value::Object(m) = v {
            m.remove("segments");
            m.remove("order");
        }
    }
    w.walk("", &e, &g);
    out
}

struct Walk<'a> {
    out: &'a mut Vec<String>,
    limit: usize,
    tolerance: f64,
}

impl Walk<'_> {
    fn walk(&mut self, path: &str, e: &Value, g: &Value) {
        if let (Some(a), Some(b)) = (e.as_f64(), g.as_f64()) {
            let scale = a.abs().max(b.abs());
            if (a - b).abs() <= self.tolerance * scale {
                return;
            }
        }
        walk(path, e, g, self);
    }

    fn push(&mut self, s: String) {
        if self.out.len() < self.limit {
            self.out.push(s);
        }
    }
}

fn walk(path: &str, e: &Value, g: &Value, w: &mut Walk) {
    match (e, g) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in a {
                let p = format!("{path}.{k}");
                match b.get(k) {
                    Some(x) => w.walk(&p, v, x),
                    None => w.push(format!("{p}: expected {v}, missing")),
                }
            }
            for k in b.keys().filter(|k| !a.contains_key(*k)) {
                w.push(format!("{path}.{k}: not expected, got {}", b[k]));
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                w.push(format!(
                    "{path}: expected {} entries, got {}",
                    a.len(),
                    b.len()
                ));
            }
            for (i, (v, x)) in a.iter().zip(b).enumerate() {
                w.walk(&format!("{path}[{i}]"), v, x);
            }
        }
        _ if e != g => w.push(format!("{path}: expected {e}, got {g}")),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn names_each_difference_by_path() {
        let e = json!({"a": 1, "s": [{"id": 0, "m": ["X", "Y"]}], "gone": true});
        let g = json!({"a": 2, "s": [{"id": 0, "m": ["X"]}], "new": 1});
        let d = differences(&e, &g, 10, 0.0);
        assert_eq!(
            d,
            vec![
                ".a: expected 1, got 2",
                ".gone: expected true, missing",
                ".s[0].m: expected 2 entries, got 1",
                ".new: not expected, got 1",
            ]
        );
        assert!(differences(&e, &e, 10, 0.0).is_empty());
        assert_eq!(differences(&e, &g, 2, 0.0), d[..2]);
    }

    #[test]
    fn segments_come_first_and_close_numbers_pass_within_the_tolerance() {
        let e = json!({"t": 10.0, "segments": [{"m": ["A"]}]});
        let g = json!({"t": 10.004, "segments": [{"m": ["B"]}]});
        let d = differences(&e, &g, 10, 0.0);
        assert_eq!(d[0], ".segments[0].m[0]: expected \"A\", got \"B\"");
        assert_eq!(d.len(), 2);
        // 0.04 % apart: equal at a tolerance of 1e-3, not at 1e-5.
        assert_eq!(differences(&e, &g, 10, 1e-3).len(), 1);
        assert_eq!(differences(&e, &g, 10, 1e-5).len(), 2);
    }
}
