"""`run.mcap` (src/sim/mcap.rs) read back with Python's `mcap` package,
independently of the Rust that wrote it: every channel with Foxglove's
well-known schemas for the 3-D scene and the frame transforms, one message
a logged cycle on each per-cycle channel, and the values equal to
`log.csv`'s."""

import csv
import json
import os
import subprocess

import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

REPOSITORY = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = os.path.join(REPOSITORY, "target", "release", "snakecross")

PER_CYCLE = {
    "/tf": "foxglove.FrameTransforms",
    "/head/pose": "foxglove.PoseInFrame",
    "/head/target": "foxglove.PoseInFrame",
    "/joints": "snakecross.Joints",
    "/status": "snakecross.Status",
}


@pytest.fixture(scope="module")
def condition1(tmp_path_factory):
    out = tmp_path_factory.mktemp("condition1")
    subprocess.run(
        [BINARY, "run", os.path.join(REPOSITORY, "scenarios", "condition1.toml"), "--out", str(out)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    with open(out / "log.csv") as f:
        rows = [r for r in csv.DictReader(f) if not r["t_s"].startswith("#")]
    messages = {}
    with open(out / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        protobuf = DecoderFactory()
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            if channel.message_encoding == "json":
                decoded = json.loads(message.data)
            else:
                decoded = protobuf.decoder_for(channel.message_encoding, schema)(message.data)
            messages.setdefault(channel.topic, []).append((message.log_time, decoded))
    return rows, schemas, messages


def test_every_channel_is_there_with_its_schema(condition1):
    _, schemas, _ = condition1
    expected = dict(PER_CYCLE, **{"/scene": "foxglove.SceneUpdate", "/events": "foxglove.Log"})
    assert schemas == expected


def test_every_logged_cycle_is_a_message_at_its_time(condition1):
    rows, _, messages = condition1
    times = [round(float(r["t_s"]) * 1e9) for r in rows]
    for topic in PER_CYCLE:
        assert [t for t, _ in messages[topic]] == times, topic


def test_the_joints_and_the_status_are_log_csv_s(condition1):
    rows, _, messages = condition1
    n = sum(1 for k in rows[0] if k.startswith("psi_") and not k.startswith("psi_dot"))
    for row, (_, joints), (_, status) in zip(rows, messages["/joints"], messages["/status"]):
        assert joints["psi"] == [float(row[f"psi_{j}_rad"]) for j in range(1, n + 1)]
        assert joints["psi_dot"] == [float(row[f"psi_dot_{j}_rad_s"]) for j in range(1, n + 1)]
        assert status["phase"] == row["phase"]
        assert (status["i_fe"], status["i_re"]) == (int(row["i_fe"]), int(row["i_re"]))
        margin = row["support_margin_m"]
        assert status["support_margin"] == (float(margin) if margin else None)
        assert status["w_hd"][:2] == [float(row["x_hd_m"]), float(row["y_hd_m"])]


def test_the_scene_moves_on_the_links_frames(condition1):
    rows, _, messages = condition1
    (_, scene), = messages["/scene"]
    ids = {e.id for e in scene.entities}
    n = sum(1 for k in rows[0] if k.startswith("load_")) // 2
    assert ids == {"terrain", "head path", "target path"} | {f"link{j}" for j in range(1, 2 * n + 1)} | {
        f"wheel{k}{s}" for k in range(1, n + 1) for s in "lr"
    }
    assert all(e.frame_locked for e in scene.entities)
    for row, (_, tf) in zip(rows, messages["/tf"]):
        head = next(t for t in tf.transforms if t.child_frame_id == "link1")
        assert head.parent_frame_id == "world"
        assert [head.translation.x, head.translation.y, head.translation.z] == [
            float(row["head_x_m"]),
            float(row["head_y_m"]),
            float(row["head_z_m"]),
        ]
        assert len(tf.transforms) == 4 * n
