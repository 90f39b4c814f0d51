"""fbm from Python against the `fbm` command: the same models byte for byte on every fixture,
NaN as missing, clear errors for arrays of the wrong shape or dtype, the GIL released.

The command is $FBM_BIN (cargo test sets it; default: target/release/fbm), the fixtures are
the repository's (fixtures/); the quadruped as CSV is generated (quadruped_csv)."""

import json
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import fbm

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"
FILES = ["human.trc", "quadruped.trc", "arm.trc", "quadruped.c3d"]


def cli(*args: str) -> str:
    """stdout of the fbm command; fails the test with its stderr when it fails."""
    exe = os.environ.get("FBM_BIN", str(ROOT / "target" / "release" / "fbm"))
    out = subprocess.run([exe, "-q", *args], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.mark.parametrize("name", FILES)
def test_exact_model_equals_the_cli_and_the_golden_file(name):
    path = FIXTURES / name
    model = fbm.infer_file(path)
    assert model.to_json() == cli("infer", str(path), "-o", "-")
    assert model.to_json() == (FIXTURES / f"{name}.exact.json").read_text()


@pytest.mark.parametrize("name", FILES)
def test_streaming_model_equals_the_cli_and_the_replay(name):
    path = FIXTURES / name
    model = fbm.infer_file(path, mode="streaming")
    assert model.to_json() == cli("infer", str(path), "--streaming", "-o", "-")
    assert model.to_json() == (FIXTURES / f"{name}.streaming.json").read_text()


def quadruped_csv(folder: Path) -> Path:
    """The fixtures' quadruped as CSV, written into folder by `fbm synth` with the arguments
    fixtures/regenerate.sh gives quadruped.trc (the repository keeps it as TRC and C3D only)."""
    script = (FIXTURES / "regenerate.sh").read_text().splitlines()
    words = next(l for l in script if l.startswith("fbm synth") and "-o fixtures/quadruped.trc" in l).split()
    path = folder / "quadruped.csv"
    cli(*words[1 : words.index("-o")], "-o", str(path))
    return path


def test_a_csv_gives_the_models_of_the_cli_and_the_segments_of_the_trc(tmp_path):
    path = quadruped_csv(tmp_path)
    for mode, flags in (("exact", []), ("streaming", ["--streaming"])):
        model = fbm.infer_file(path, mode=mode)
        assert model.to_json() == cli("infer", str(path), *flags, "-o", "-")
        golden = fbm.Model.from_json((FIXTURES / f"quadruped.trc.{mode}.json").read_text())
        assert (model.segments, model.parents) == (golden.segments, golden.parents)
    assert fbm.infer(fbm.read(path)).to_json() == fbm.infer_file(path).to_json()


@pytest.mark.parametrize("name", FILES)
def test_arrays_of_a_read_recording_give_the_files_model(name):
    rec = fbm.read(FIXTURES / name)
    assert rec.points.dtype == np.float32
    assert rec.points.shape == (len(rec), len(rec.labels), 3)
    assert fbm.infer(rec).to_json() == fbm.infer_file(FIXTURES / name).to_json()


def test_parameters_reach_the_model_as_the_flags_do():
    path = FIXTURES / "human.trc"
    got = fbm.infer_file(path, split_ratio=0, up="+y", method="fbm-threshold", s_r=1.5)
    want = cli("infer", str(path), "--method", "fbm-threshold", "--up", "+y", "--s-r", "1.5", "-o", "-")
    # --split-ratio conflicts with --method on the command line; in Python it overrides it.
    doc = json.loads(want)
    assert got.to_dict()["params"]["split_ratio"] == 0
    assert got.to_dict()["params"]["s_r"] == doc["params"]["s_r"] == 1.5
    assert got.segments == [s["markers"] for s in doc["segments"]]
    assert fbm.default_params() == json.loads(fbm.infer_file(path).to_json())["params"]


def test_paper_method_equals_the_cli():
    path = FIXTURES / "quadruped.trc"
    assert fbm.infer_file(path, method="paper").to_json() == cli("infer", str(path), "--paper", "-o", "-")


def test_nan_is_missing_as_blank_cells_are_in_a_trc(tmp_path):
    """A TRC with blank cells read by the command, and the same samples as NaN in an array,
    give the same model."""
    rec = fbm.read(FIXTURES / "arm.trc")
    points = rec.points.copy()
    rng = np.random.default_rng(5)
    gaps = rng.random(points.shape[:2]) < 0.15
    points[gaps] = np.nan
    points[:, 3, :] = np.nan  # a marker never seen
    lines = (FIXTURES / "arm.trc").read_text().splitlines()
    header, rows = lines[:6], lines[6:]  # five header lines and a blank one
    out = []
    for f, row in enumerate(rows):
        cells = row.split("\t")
        for m in range(points.shape[1]):
            if np.isnan(points[f, m, 0]):
                cells[2 + 3 * m : 5 + 3 * m] = ["", "", ""]
        out.append("\t".join(cells))
    trc = tmp_path / "arm.trc"
    trc.write_text("\n".join(header + out) + "\n")
    from_file = json.loads(cli("infer", str(trc), "-o", "-"))
    from_array = fbm.infer(points, rec.labels, rec.rate, convention_up="+y", name="arm.trc").to_dict()
    assert from_array == from_file
    assert {"marker": rec.labels[3], "reason": "never present"} in from_array["excluded"]
    # A single NaN or inf coordinate makes the whole sample missing; float64 reads as float32.
    one = points.copy()
    one[gaps, 0:2] = 0.0
    one[gaps, 2] = np.inf
    assert fbm.infer(one.astype(np.float64), rec.labels, rec.rate, convention_up="+y", name="arm.trc").to_dict() == from_file


@pytest.mark.parametrize(
    "points, kind, words",
    [
        (np.zeros((10, 4, 3), dtype=np.int64), TypeError, "float32 or float64"),
        (np.zeros((10, 4, 3), dtype=np.float16), TypeError, "astype(numpy.float32)"),
        (np.zeros((10, 4), dtype=np.float32), ValueError, "(frames, markers, 3), not (10, 4)"),
        (np.zeros((10, 12), dtype=np.float32), ValueError, "reshape(-1, 4, 3)"),
        (np.zeros((4, 4, 10), dtype=np.float32), ValueError, "points[:3].transpose(2, 1, 0)"),
        (np.zeros((10, 4, 2), dtype=np.float32), ValueError, "not (10, 4, 2)"),
        ([[1.0, 2.0, 3.0]], TypeError, "must be a NumPy array"),
    ],
)
def test_wrong_arrays_say_what_to_pass(points, kind, words):
    with pytest.raises(kind) as e:
        fbm.infer(points, ["A", "B", "C", "D"], 100.0)
    assert words in str(e.value)


def test_wrong_arguments_say_what_is_wrong():
    rec = fbm.read(FIXTURES / "arm.trc")
    with pytest.raises(ValueError, match="3 labels for 13 markers"):
        fbm.infer(rec.points, rec.labels[:3], rec.rate)
    with pytest.raises(ValueError, match="positive number"):
        fbm.infer(rec.points, rec.labels, 0.0)
    with pytest.raises(ValueError, match="give labels and rate"):
        fbm.infer(rec.points)
    with pytest.raises(TypeError, match="unknown parameter `t_x`"):
        fbm.infer(rec, t_x=3)
    with pytest.raises(ValueError, match="parameter `gmm_domain`: unknown variant `cubic`"):
        fbm.infer(rec, gmm_domain="cubic")
    with pytest.raises(ValueError, match="unknown method `best`"):
        fbm.infer(rec, method="best")
    with pytest.raises(ValueError):
        fbm.infer(rec.points, rec.labels, rec.rate, convention_up="+w")


def test_tool_errors_are_fbm_errors_with_the_commands_message(tmp_path):
    missing = tmp_path / "walk.c3d"
    with pytest.raises(fbm.FbmError) as e:
        fbm.read(missing)
    assert str(missing) in str(e.value)
    bad = tmp_path / "bad.trc"
    bad.write_text("not a trc\n")
    out = subprocess.run(
        [os.environ.get("FBM_BIN", str(ROOT / "target" / "release" / "fbm")), "-q", "infer", str(bad)],
        capture_output=True,
        text=True,
    )
    with pytest.raises(fbm.FbmError) as e:
        fbm.infer_file(bad)
    assert out.stderr.strip() == f"error: {e.value}"
    # Inference errors too: a recording without motion is refused with the command's advice.
    still = np.zeros((300, 5, 3), dtype=np.float32) + np.arange(5, dtype=np.float32)[None, :, None] * 100
    with pytest.raises(fbm.FbmError, match="motion"):
        fbm.infer(still, list("ABCDE"), 100.0)


def test_the_gil_is_released_during_inference():
    rec = fbm.read(FIXTURES / "human.trc")
    done = threading.Event()
    result = {}

    def work():
        result["model"] = fbm.infer(rec, mode="streaming")
        done.set()

    t = threading.Thread(target=work)
    counted = 0
    t.start()
    while not done.is_set():
        counted += 1
    t.join()
    assert result["model"].segments
    # Python ran in this thread all along: held by the inference, the GIL would have let
    # through at most a few switch intervals' worth of iterations.
    assert counted > 10_000, counted


def test_model_round_trips_through_json_and_reads_as_dicts():
    model = fbm.infer_file(FIXTURES / "quadruped.trc")
    again = fbm.Model.from_json(model.to_json())
    assert again.to_json() == model.to_json()
    d = model.to_dict()
    assert d["format"] == "fbm-model/1"
    assert model.segments == [s["markers"] for s in d["segments"]]
    assert model.parents == [s["parent"] for s in d["segments"]]
    assert model.parents[model.root] is None
    assert model.tree() in cli("infer", str(FIXTURES / "quadruped.trc"))
    with pytest.raises(ValueError, match="fbm-model/1"):
        fbm.Model.from_json("{}")


def test_skeleton_equals_the_cli(tmp_path):
    path = FIXTURES / "human.trc"
    rec = fbm.read(path)
    sk = fbm.skeleton(rec, fbm.infer(rec))
    assert sk["json"] == cli("skeleton", str(path), "-o", "-")
    trc = tmp_path / "j.trc"
    cli("skeleton", str(path), "--trc", str(trc))
    joints = fbm.read(trc)
    assert sk["labels"] == joints.labels
    assert sk["trajectories"].shape == joints.points.shape
    # The TRC is written with 3 decimals.
    np.testing.assert_allclose(sk["trajectories"], joints.points, atol=6e-4, rtol=0, equal_nan=True)
    with pytest.raises(ValueError, match="score"):
        fbm.skeleton(rec, method="best")


def test_smooth_equals_the_cli(tmp_path):
    path = FIXTURES / "quadruped.trc"
    rec = fbm.read(path)
    smoothed, report = fbm.smooth(rec, cutoff_max=8.0)
    out, rep = tmp_path / "s.trc", tmp_path / "s.json"
    cli("smooth", str(path), "-o", str(out), "--report", str(rep), "--cutoff-max", "8")
    assert report == json.loads(rep.read_text())
    np.testing.assert_allclose(smoothed.points, fbm.read(out).points, atol=6e-4, rtol=0, equal_nan=True)
    assert not np.allclose(smoothed.points, rec.points, equal_nan=True)


def test_fill_equals_the_cli(tmp_path):
    path = tmp_path / "gappy.trc"
    cli("synth", "--frames", "800", "--gaps", "0.05", "--seed", "2", "-o", str(path), "--truth", str(tmp_path / "t.json"), "-q")
    rec = fbm.read(path)
    filled, report = fbm.fill(rec)
    out, rep = tmp_path / "f.trc", tmp_path / "f.json"
    cli("fill", str(path), "-o", str(out), "--report", str(rep))
    cli_report = json.loads(rep.read_text())
    assert report["gaps"] == cli_report["gaps"]
    assert report["artefacts"] == cli_report["artefacts"]
    assert report["method"] == "auto"
    np.testing.assert_allclose(filled.points, fbm.read(out).points, atol=6e-4, rtol=0, equal_nan=True)
    # Without the repair every present sample is kept as read.
    kept, kept_report = fbm.fill(rec, repair=False)
    assert all(a["repair"] == "left as recorded" for a in kept_report["artefacts"])
    present = ~np.isnan(rec.points)
    np.testing.assert_array_equal(kept.points[present], rec.points[present])
    assert np.isnan(rec.points).sum() > np.isnan(kept.points).sum()
    with pytest.raises(ValueError, match="artefact_k"):
        fbm.fill(rec, artefact_k=0)
    with pytest.raises(ValueError, match="unknown fill method"):
        fbm.fill(rec, method="spline")


def test_subject_and_label_equal_the_cli(tmp_path):
    one, two = tmp_path / "one.trc", tmp_path / "two.trc"
    for seed, path in [("1", one), ("2", two)]:
        cli("synth", "--frames", "1500", "--seed", seed, "-o", str(path), "--truth", str(tmp_path / "t.json"), "-q")
    who = fbm.subject(fbm.read(one))
    cli("infer", str(one), "--subject", str(tmp_path / "s.json"), "-q")
    from_cli = json.loads((tmp_path / "s.json").read_text())
    assert who["files"] == ["one.trc"]
    assert {**who, "files": None} == {**from_cli, "files": None}
    trial = fbm.read(two)
    named, report = fbm.label(trial, who)
    cli("label", str(two), "--model", str(tmp_path / "s.json"), "--report", str(tmp_path / "r.json"), "-q")
    report_cli = json.loads((tmp_path / "r.json").read_text())
    assert {**report, "file": None, "subject": None} == {**report_cli, "file": None, "subject": None}
    # Labelled by the subject, every channel keeps its own label (a generated subject's next trial).
    right = sum(f["last"] - f["first"] + 1 for f in report["fragments"] if f["label"] == f["channel"])
    assert right >= 0.99 * report["samples_total"]
    assert named.labels[: len(who["markers"])] == who["markers"]
    with pytest.raises(ValueError, match="scale"):
        fbm.label(trial, who, scale="bigger")
    with pytest.raises(ValueError, match="subject document"):
        fbm.label(trial, {"format": "fbm-model/1"})


def test_the_ezc3d_example_prints_the_files_tree():
    pytest.importorskip("ezc3d")
    path = FIXTURES / "quadruped.c3d"
    example = ROOT / "fbm-py" / "examples" / "ezc3d_tree.py"
    out = subprocess.run([sys.executable, str(example), str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    model = fbm.infer_file(path)
    # ezc3d's arrays give the same segments and tree as fbm's own reader.
    tree = model.tree().split("\n", 1)[1]
    assert tree in out.stdout


def test_reading_options_are_checked_and_one_pattern_is_a_string():
    path = FIXTURES / "arm.trc"
    for frames in [(20, 10), (0, 20)]:
        with pytest.raises(fbm.FbmError, match="counted from 1"):
            fbm.read(path, frames=frames)
    assert fbm.read(path, frames=(11, 20)).first_frame == 11
    assert len(fbm.read(path, frames=(11, 20))) == 10
    assert fbm.read(path, markers="BAS*").labels == ["BAS1", "BAS2", "BAS3", "BAS4"]
    with pytest.raises(ValueError, match="not a finite number"):
        fbm.infer_file(path, s_r=float("nan"))


def test_repeated_labels_are_renamed_as_the_readers_do():
    rec = fbm.read(FIXTURES / "arm.trc")
    labels = list(rec.labels)
    labels[12] = labels[0]
    model = fbm.infer(rec.points, labels, rec.rate, convention_up="+y")
    assert labels[0] + "#2" in model.markers
    assert any("appears more than once" in w for w in model.warnings)
    # Every marker sits in one segment at most.
    seen = [m for s in model.segments for m in s]
    assert len(seen) == len(set(seen))


def test_a_model_that_is_no_tree_is_refused():
    doc = fbm.infer_file(FIXTURES / "arm.trc").to_dict()
    bad_id = json.loads(json.dumps(doc))
    bad_id["segments"][1]["id"] = 7
    cycle = json.loads(json.dumps(doc))
    root = next(s["id"] for s in doc["segments"] if s["parent"] is None)
    child = next(s["id"] for s in doc["segments"] if s["parent"] == root)
    cycle["segments"][root]["parent"] = child
    twice = json.loads(json.dumps(doc))
    twice["segments"][1]["markers"].append(twice["segments"][0]["markers"][0])
    for bad, words in [(bad_id, "has id 7"), (cycle, "no parent|cycle"), (twice, "is in segments")]:
        with pytest.raises(ValueError, match=words):
            fbm.Model.from_json(json.dumps(bad))


@pytest.mark.parametrize("name", ["human.trc", "quadruped.c3d"])
def test_replay_equals_the_cli_replay_and_the_streaming_golden(name):
    path = FIXTURES / name
    model = fbm.replay(fbm.read(path))
    assert model.to_json() == cli("replay", str(path), "-o", "-")
    assert model.to_json() == (FIXTURES / f"{name}.streaming.json").read_text()
