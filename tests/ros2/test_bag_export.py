"""A run exported as a rosbag2 MCAP folder reads back equal to its timeseries.csv.

Two independent readers: rosbags (which wrote it) and mcap-ros2-support (the
MCAP project's own reader, which decodes with the schemas stored in the file).
"""

import json

import numpy as np
import pytest

from afstik.report.folder import read_run
from afstik.ros2 import ROSBAG2_VERSION, TOPICS, export_run
from afstik.ros2.messages import stamp_ns

TOL = 1e-12


def _rosbags_messages(bag):
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([bag]) as r:
        for c, ns, raw in r.messages():
            out.setdefault(c.topic, []).append((ns, r.deserialize(raw, c.msgtype)))
        types = {c.topic: c.msgtype for c in r.connections}
    return out, types


def _mcap_messages(mcap):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out = {}
    with open(mcap, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


def _rotation(quat_xyzw):
    """Rotation matrix of a ROS quaternion, written out (independent of afstik)."""
    x, y, z, w = quat_xyzw
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _xyz(v):
    return np.array([v.x, v.y, v.z])


def _xyzw(o):
    return np.array([o.x, o.y, o.z, o.w])


def _rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _expected_frames(run):
    """World placements of every link, computed here: (names, positions, rotations) per sample."""
    m = run.metrics
    q = run.q
    if m["robot"].startswith("planar"):
        a = np.ones(q.shape[1])
        out = []
        for qk in q:
            th = np.cumsum(qk)
            p = np.vstack([[0.0, 0.0], np.cumsum(a[:, None] * np.c_[np.cos(th), np.sin(th)], 0)])
            P = np.c_[p, np.zeros(len(p))]
            Rs = [_rot_z(v) for v in th] + [_rot_z(th[-1])]
            out.append((P, Rs))
        return [f"link{i + 1}" for i in range(q.shape[1])] + ["tool"], out
    import pinocchio as pin

    from afstik.kinematics import load_robot

    robot = load_robot(m["robot"], frame=m["settings"]["frame"])
    model, data = robot.model, robot.model.createData()
    ids = [i for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY]
    out = []
    for qk in q:
        pin.framesForwardKinematics(model, data, qk)
        out.append(
            (
                np.array([data.oMf[i].translation for i in ids]),
                [data.oMf[i].rotation.copy() for i in ids],
            )
        )
    return [model.frames[i].name for i in ids], out


def _check(run, msgs):
    """Every message of every topic against the run's columns (to TOL)."""
    t, axes = run.t, run.axes
    n = len(t)
    assert set(msgs) == set(TOPICS)
    assert all(len(v) == n for v in msgs.values())
    m = run.metrics
    planar = m["robot"].startswith("planar")
    names = (
        [f"joint{i + 1}" for i in range(run.q.shape[1])] if planar else m["settings"]["joint_names"]
    )
    qd = run.block(run.joint_columns("qd"))
    tau = run.block(run.joint_columns("tau")) if run.joint_columns("tau") else None
    link_names, frames = _expected_frames(run)
    R_ref = None if planar else np.array(m["settings"]["R_ref"])
    for k in range(n):
        ns = stamp_ns(t[k])
        for topic, seq in msgs.items():
            log_ns, msg = seq[k]
            assert log_ns == ns, topic
            if topic != "/tf" and not topic.startswith("/afstik"):
                assert msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec == ns
        js = msgs["/joint_states"][k][1]
        assert list(js.name) == names
        np.testing.assert_allclose(js.position, run.q[k], atol=TOL, rtol=0)
        np.testing.assert_allclose(js.velocity, qd[k], atol=TOL, rtol=0)
        if tau is None:
            assert len(js.effort) == 0
        else:
            np.testing.assert_allclose(js.effort, tau[k], atol=TOL, rtol=0)
        for topic, prefix in (("/target_pose", "xd_"), ("/tool_pose", "x_")):
            pose = msgs[topic][k][1]
            assert pose.header.frame_id == "world"
            p = _xyz(pose.pose.position)
            for i, a in enumerate("xyz"):
                if prefix + a in run.columns:
                    assert abs(p[i] - run.column(prefix + a)[k]) <= TOL
            if planar:
                assert p[2] == 0.0
            R = _rotation(_xyzw(pose.pose.orientation))
            if "phi" in axes:
                np.testing.assert_allclose(
                    R, _rot_z(run.column(prefix + "phi")[k]), atol=TOL, rtol=0
                )
            elif "rx" in axes:
                import pinocchio as pin

                r = run.block([prefix + a for a in ("rx", "ry", "rz")])[k]
                np.testing.assert_allclose(R, pin.exp3(r) @ R_ref, atol=TOL, rtol=0)
        tf = msgs["/tf"][k][1].transforms
        assert [x.child_frame_id for x in tf] == link_names
        P, Rs = frames[k]
        for j, x in enumerate(tf):
            assert x.header.frame_id == "world"
            assert x.header.stamp.sec * 10**9 + x.header.stamp.nanosec == ns
            np.testing.assert_allclose(_xyz(x.transform.translation), P[j], atol=TOL, rtol=0)
            np.testing.assert_allclose(
                _rotation(_xyzw(x.transform.rotation)), Rs[j], atol=TOL, rtol=0
            )
        for topic, prefix in (
            ("/afstik/error", "e_"),
            ("/afstik/kp", "kp_"),
            ("/afstik/kd", "kd_"),
        ):
            arr = msgs[topic][k][1]
            assert arr.layout.dim[0].label == ",".join(axes)
            assert arr.layout.dim[0].size == len(axes)
            want = [run.column(prefix + a)[k] for a in axes]
            np.testing.assert_allclose(arr.data, want, atol=TOL, rtol=0)


@pytest.mark.parametrize("which", ["planar_run", "panda_run", "panda_position_run"])
def test_export_reads_back_equal_to_timeseries(which, request, tmp_path):
    run_dir = request.getfixturevalue(which)
    bag = tmp_path / "bag"
    res = export_run(run_dir, bag)
    run = read_run(run_dir)
    assert res.messages == dict.fromkeys(TOPICS, len(run.t))
    via_rosbags, types = _rosbags_messages(bag)
    assert types == TOPICS
    _check(run, via_rosbags)
    _check(run, _mcap_messages(res.mcap))


def test_metadata_is_rosbag2_with_the_run_settings(panda_run, tmp_path):
    from rosbags.rosbag2 import Reader
    from ruamel.yaml import YAML

    bag = export_run(panda_run, tmp_path / "bag").path
    info = YAML(typ="safe").load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == ROSBAG2_VERSION
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["bag.mcap"]
    with Reader(bag) as r:
        assert r.message_count == 7 * len(read_run(panda_run).t)
    custom = info["custom_data"]
    doc = json.loads(custom["afstik.run"])
    assert doc["robot"] == "panda" and doc["settings"]["plant"] == "mujoco"
    assert "IAE" not in doc
    assert custom["afstik.version"]


def test_export_refuses_an_existing_out_and_a_non_run(panda_run, tmp_path):
    from afstik.errors import InputError

    (tmp_path / "taken").mkdir()
    with pytest.raises(InputError, match="OUT"):
        export_run(panda_run, tmp_path / "taken")
    with pytest.raises(InputError, match="DIR"):
        export_run(tmp_path / "taken", tmp_path / "new")
    assert not (tmp_path / "new").exists()
