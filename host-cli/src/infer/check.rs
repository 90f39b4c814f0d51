//! `fbm check`: compares a model with an expected (golden) one and explains the differences.

use serde_json::Value;

/// Paths where `got` differs from `expected`, with both values, at most `limit` of them.
pub fn differences(expected: &Value, got: &Value, limit: usize) -> Vec<String> {
    let mut out = Vec::new();
    walk("", expected, got, &mut out, limit);
    out
}

fn walk(path: &str, e: &Value, g: &Value, out: &mut Vec<String>, limit: usize) {
    match (e, g) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in a {
                let p = format!("{path}.{k}");
                match b.get(k) {
                    Some(w) => walk(&p, v, w, out, limit),
                    None if out.len() < limit => out.push(format!("{p}: expected {v}, missing")),
                    None => {}
                }
            }
            for k in b.keys().filter(|k| !a.contains_key(*k)) {
                if out.len() < limit {
                    out.push(format!("{path}.{k}: not expected, got {}", b[k]));
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() && out.len() < limit {
                out.push(format!(
                    "{path}: expected {} entries, got {}",
                    a.len(),
                    b.len()
                ));
            }
            for (i, (v, w)) in a.iter().zip(b).enumerate() {
                walk(&format!("{path}[{i}]"), v, w, out, limit);
            }
        }
        _ if e != g && out.len() < limit => out.push(format!("{path}: expected {e}, got {g}")),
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
        let d = differences(&e, &g, 10);
        assert_eq!(
            d,
            vec![
                ".a: expected 1, got 2",
                ".gone: expected true, missing",
                ".s[0].m: expected 2 entries, got 1",
                ".new: not expected, got 1",
            ]
        );
        assert!(differences(&e, &e, 10).is_empty());
        assert_eq!(differences(&e, &g, 2), d[..2]);
    }
}
