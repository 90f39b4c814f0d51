//! Which of a file's point channels are markers, and why the others are left out: the drop
//! policy the C3D reader applies (computed quantities listed in a point group, unlabelled
//! channels, Plug-in Gait bone points, segment frame points, the centre of mass), on its own
//! so that labelling can apply the same policy to labels it assigns.

/// Point groups whose labels are not markers.
pub const NON_MARKER_GROUPS: [&str; 6] = [
    "ANGLES",
    "FORCES",
    "MOMENTS",
    "POWERS",
    "SCALARS",
    "REACTIONS",
];

/// The channels kept as markers and those left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Markers {
    /// Index and label of each channel kept, in file order.
    pub keep: Vec<(usize, String)>,
    /// Label (`#n` for an empty one) and reason of each channel left out.
    pub dropped: Vec<(String, String)>,
    /// Said when no channel has a label: they are all read as markers.
    pub warning: Option<String>,
}

/// The drop policy on `labels` (one per point channel), `non_marker` being the labels a
/// file's point groups list as computed quantities ([`NON_MARKER_GROUPS`]); `name` names the
/// file in the warning.
pub fn markers(
    labels: &[String],
    non_marker: &std::collections::BTreeSet<String>,
    name: &str,
) -> Markers {
    let mut out = Markers::default();
    // A file of unlabelled trajectories only (`*1` … `*10`, as Vicon writes before
    // labelling) is still a recording of markers: fbm needs no labels.
    // A file without POINT:LABELS (C3D.ORG's PhaseSpace sample) likewise: its channels are
    // named `M1` … by position, as empty labels are everywhere.
    let unlabelled_only = labels.iter().all(|l| l.is_empty() || l.starts_with('*'));
    if unlabelled_only {
        let shown = if labels.first().is_none_or(|l| l.is_empty()) {
            "M1"
        } else {
            &labels[0]
        };
        out.warning = Some(format!(
            "{name}: no point channel has a label; they were read as markers named {shown} …"
        ));
    }
    for (i, l) in labels.iter().enumerate() {
        let reason = if non_marker.contains(l) {
            Some("a computed quantity (listed in a POINT group of non-marker channels)")
        } else if !unlabelled_only && (l.is_empty() || l.starts_with('*')) {
            Some("an unlabelled channel")
        } else if is_model_output(l, labels) {
            Some("a model output (a Plug-in Gait bone point, a segment frame point or the centre of mass)")
        } else {
            None
        };
        match reason {
            Some(r) => out.dropped.push((
                if l.is_empty() {
                    format!("#{}", i + 1)
                } else {
                    l.clone()
                },
                r.to_string(),
            )),
            None => out.keep.push((i, l.clone())),
        }
    }
    out
}

/// Plug-in Gait writes each bone as four points `XXXO`, `XXXA`, `XXXL`, `XXXP` (origin and
/// three axis points) and the centre of mass as `CentreOfMass…`: computed, not measured.
pub fn is_model_output(label: &str, all: &[String]) -> bool {
    // Vicon Nexus prefixes every label with the subject (`A22:PELO`): the bone-point
    // pattern is read on the part after it, among labels of the same subject.
    let (subject, bare) = split_subject(label);
    if bare.starts_with("CentreOfMass") || is_axis_point(subject, bare, all) {
        return true;
    }
    let (stem, last) = match bare.char_indices().last() {
        Some((i, c)) if bare.len() == 4 => (&bare[..i], c),
        _ => return false,
    };
    "OALP".contains(last)
        && "OALP".chars().all(|c| {
            all.iter().any(|l| {
                let (s, b) = split_subject(l);
                s == subject && b.len() == 4 && b.starts_with(stem) && b.ends_with(c)
            })
        })
}

/// One of the four points a capture program writes to draw a segment's frame: `o_Trunk`,
/// `x_Trunk`, `y_Trunk` and `z_Trunk` (origin and axis tips), all four present.
fn is_axis_point(subject: &str, bare: &str, all: &[String]) -> bool {
    let Some(name) = ["o_", "x_", "y_", "z_"]
        .iter()
        .find_map(|p| bare.strip_prefix(p))
        .filter(|n| !n.is_empty())
    else {
        return false;
    };
    ["o_", "x_", "y_", "z_"]
        .iter()
        .all(|p| all.contains(&format!("{subject}{p}{name}")))
}

/// A label's subject prefix (up to and with its last `:`, empty when there is none) and the rest.
fn split_subject(label: &str) -> (&str, &str) {
    match label.rfind(':') {
        Some(i) => label.split_at(i + 1),
        None => ("", label),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn bone_points_are_model_outputs_with_or_without_a_subject_prefix() {
        let bare = labels(&["LASI", "PELO", "PELA", "PELL", "PELP", "LWRA"]);
        assert!(is_model_output("PELO", &bare));
        assert!(!is_model_output("LWRA", &bare), "a marker ending in A");
        let prefixed = labels(&["A22:LASI", "A22:PELO", "A22:PELA", "A22:PELL", "A22:PELP"]);
        assert!(is_model_output("A22:PELP", &prefixed));
        assert!(!is_model_output("A22:LASI", &prefixed));
        assert!(is_model_output("A22:CentreOfMass", &prefixed));
        // The four points must belong to one subject.
        let mixed = labels(&["A:PELO", "A:PELA", "B:PELL", "B:PELP"]);
        assert!(!is_model_output("A:PELO", &mixed));
    }

    #[test]
    fn segment_frame_points_are_model_outputs() {
        let all = labels(&["C7", "o_Trunk", "x_Trunk", "y_Trunk", "z_Trunk", "x_Global"]);
        assert!(is_model_output("o_Trunk", &all));
        assert!(is_model_output("z_Trunk", &all));
        assert!(
            !is_model_output("x_Global", &all),
            "three axis points are missing"
        );
        assert!(!is_model_output("C7", &all));
    }
}
