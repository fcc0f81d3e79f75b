"""Trajectory evaluation: association as evo does it, alignment, ATE; readers for CSV, TUM, bags."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from isana.errors import AlignmentError, BagError, InputFileError
from isana.io.trajectory import list_pose_topics, read_trajectory, split_source
from isana.localization.trajectory import Trajectory, associate, evaluate_ape


def brute_associate(est: Trajectory, ref: Trajectory, max_diff_s: float) -> list[tuple[int, int]]:
    """evo's matching_time_indices, literally: the shorter one's stamps against the longer one's."""
    swap = len(est) > len(ref)
    short, long_ = (ref.stamps_s, est.stamps_s) if swap else (est.stamps_s, ref.stamps_s)
    pairs = []
    for i, t in enumerate(short):
        diffs = np.abs(long_ - t)
        j = int(np.argmin(diffs))
        if diffs[j] <= max_diff_s:
            pairs.append((j, i) if swap else (i, j))
    return pairs


# stamps on a 10 ms grid, as sensors give them (equal distances then tie exactly, as in evo)
stamp_lists = st.lists(st.integers(0, 10_000), min_size=1, max_size=60, unique=True).map(
    lambda v: [x * 0.01 for x in sorted(v)])


@settings(deadline=None)  # a loaded CI machine must not fail a correct test
@given(stamp_lists, stamp_lists, st.floats(0.0, 2.0))
def test_association_matches_evos_nearest_stamp_rule(a, b, max_diff):
    est = Trajectory(np.array(a), np.zeros((len(a), 3)))
    ref = Trajectory(np.array(b), np.zeros((len(b), 3)))
    i_est, i_ref = associate(est, ref, max_diff_s=max_diff)
    assert list(zip(i_est.tolist(), i_ref.tolist())) == brute_associate(est, ref, max_diff)


def square_loop(n: int = 400) -> Trajectory:
    t = np.linspace(0, 100, n)
    u = t / 100 * 4
    x = np.clip(u, 0, 1) * 20 - np.clip(u - 2, 0, 1) * 20
    z = np.clip(u - 1, 0, 1) * 10 - np.clip(u - 3, 0, 1) * 10
    return Trajectory(t, np.column_stack([x, np.full(n, 1.5), z]), name="truth")


@settings(deadline=None, max_examples=30)
@given(st.floats(-math.pi, math.pi), st.floats(-30, 30), st.floats(-30, 30))
def test_a_rigidly_moved_copy_has_no_error_after_alignment(theta, tx, tz):
    ref = square_loop()
    p = ref.positions_m.copy()
    c, s = math.cos(theta), math.sin(theta)
    x, z = p[:, 0], p[:, 2]
    moved = np.column_stack([c * x - s * z + tx, p[:, 1] + 3.0, s * x + c * z + tz])
    est = Trajectory(ref.stamps_s + 0.001, moved, name="est")
    result = evaluate_ape(est, ref, plane="xz")
    assert result.n == len(ref)
    assert result.rmse_m < 1e-9
    unaligned = evaluate_ape(est, ref, plane="xz", align=False)
    shift = moved[:, [0, 2]] - p[:, [0, 2]]
    assert unaligned.rmse_m == pytest.approx(math.sqrt(np.mean(np.sum(shift**2, axis=1))), abs=1e-9)


def test_drift_shows_when_aligning_on_the_start_only():
    ref = square_loop()
    p = ref.positions_m.copy()
    drift = np.linspace(0, 0.2, len(p))  # heading drift growing to 0.2 rad
    x0, z0 = p[:, 0], p[:, 2]
    p[:, 0] = np.cos(drift) * x0 - np.sin(drift) * z0
    p[:, 2] = np.sin(drift) * x0 + np.cos(drift) * z0
    p[:, 0] += np.linspace(0, 0.5, len(p))  # and 0.5 m of translation drift by the end
    est = Trajectory(ref.stamps_s, p, name="vo")
    whole = evaluate_ape(est, ref, plane="xz")
    start = evaluate_ape(est, ref, plane="xz", align_first_s=10.0)
    assert start.aligned_on < whole.aligned_on
    assert start.errors_m[-1] > start.errors_m[10]
    assert start.rmse_m > whole.rmse_m
    # the loop ends where it began: the closure error is the drift of the end, in any alignment
    # (up to the 3-D alignment tilting the loop slightly out of the x–z plane)
    assert whole.closed_loop_m == pytest.approx(start.closed_loop_m, abs=1e-3)
    assert whole.closed_loop_m == pytest.approx(0.5, abs=1e-3)
    assert evaluate_ape(Trajectory(ref.stamps_s, ref.positions_m), ref, plane="xz").closed_loop_m < 1e-12
    d = whole.as_dict()
    assert {"n", "rmse_m", "mean_m", "median_m", "std_m", "min_m", "max_m", "final_m",
            "closed_loop_m"} <= set(d)
    json.dumps(d)


def test_the_similarity_mode_removes_a_scale_error():
    ref = square_loop()
    est = Trajectory(ref.stamps_s, ref.positions_m * 0.5, name="mono")
    assert evaluate_ape(est, ref, plane="xz").rmse_m > 1.0
    scaled = evaluate_ape(est, ref, plane="xz", scale=True)
    assert scaled.rmse_m < 1e-9
    assert scaled.scale == pytest.approx(2.0)


def test_disjoint_stamps_are_refused():
    ref = square_loop()
    est = Trajectory(ref.stamps_s + 1000.0, ref.positions_m, name="late")
    with pytest.raises(AlignmentError, match=r"only 0 poses have stamps within 0\.01 s"):
        evaluate_ape(est, ref)
    assert evaluate_ape(est, ref, offset_s=-1000.0).rmse_m < 1e-9


def test_csv_and_tum_files_are_read(tmp_path):
    csv_path = tmp_path / "est.csv"
    csv_path.write_text("t,x_m,y_m\n0.0,1.0,2.0\n0.5,1.5,2.5\n")
    traj = read_trajectory(csv_path)
    assert traj.planar("xy").tolist() == [[1.0, 2.0], [1.5, 2.5]]
    ns_path = tmp_path / "ns.csv"
    ns_path.write_text("stamp_ns,x,y,z\n1000000000,1,2,3\n")
    assert read_trajectory(ns_path).stamps_s.tolist() == [1.0]
    tum = tmp_path / "est.txt"
    tum.write_text("# timestamp tx ty tz qx qy qz qw\n1.0 0 1 2 0 0 0 1\n2.0 3 4 5 0 0 0 1\n")
    assert read_trajectory(tum).positions_m.tolist() == [[0, 1, 2], [3, 4, 5]]
    bad = tmp_path / "bad.csv"
    bad.write_text("t,x,y\n0,1,oops\n")
    with pytest.raises(InputFileError, match=r"bad.csv:2: expected numbers"):
        read_trajectory(bad)
    with pytest.raises(InputFileError, match="needs a time column"):
        (tmp_path / "nohead.csv").write_text("a,b,c\n1,2,3\n")
        read_trajectory(tmp_path / "nohead.csv")
    with pytest.raises(InputFileError, match="no such trajectory file"):
        read_trajectory(tmp_path / "missing.csv")


def test_a_source_names_its_topic_after_a_hash():
    assert split_source("run.bag#ORB-SLAM") == (split_source("run.bag")[0], "ORB-SLAM")
    assert split_source("a/b.csv") == (split_source("a/b.csv")[0], None)


def write_pose_bag(path, topics):
    """A ROS1 bag with PoseStamped and Odometry topics, written with rosbags' own writer."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    Point = store.types["geometry_msgs/msg/Point"]
    Quat = store.types["geometry_msgs/msg/Quaternion"]
    PoseT = store.types["geometry_msgs/msg/Pose"]
    PoseStamped = store.types["geometry_msgs/msg/PoseStamped"]
    Odometry = store.types["nav_msgs/msg/Odometry"]
    PoseCov = store.types["geometry_msgs/msg/PoseWithCovariance"]
    TwistCov = store.types["geometry_msgs/msg/TwistWithCovariance"]
    Twist = store.types["geometry_msgs/msg/Twist"]
    Vector3 = store.types["geometry_msgs/msg/Vector3"]
    with Writer(path) as writer:
        for topic, msgtype, offset in topics:
            conn = writer.add_connection(topic, msgtype, typestore=store)
            for i in range(20):
                t = 1.0 + i * 0.1
                stamp = Time(sec=int(t), nanosec=round((t % 1) * 1e9))
                header = Header(seq=i, stamp=stamp, frame_id="map")
                pose = PoseT(position=Point(x=t + offset, y=2 * t, z=0.0),
                             orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0))
                if msgtype.endswith("PoseStamped"):
                    msg = PoseStamped(header=header, pose=pose)
                else:
                    zero = Vector3(x=0.0, y=0.0, z=0.0)
                    msg = Odometry(header=header, child_frame_id="base",
                                   pose=PoseCov(pose=pose, covariance=np.zeros(36)),
                                   twist=TwistCov(twist=Twist(linear=zero, angular=zero),
                                                  covariance=np.zeros(36)))
                writer.write(conn, round(t * 1e9), store.serialize_ros1(msg, msgtype))


def test_pose_topics_are_read_from_a_real_bag(tmp_path):
    bag = tmp_path / "poses.bag"
    write_pose_bag(bag, [("/truth", "geometry_msgs/msg/PoseStamped", 0.0),
                         ("/odom", "nav_msgs/msg/Odometry", 0.5)])
    assert list_pose_topics(bag) == {"/truth": "geometry_msgs/msg/PoseStamped",
                                     "/odom": "nav_msgs/msg/Odometry"}
    truth = read_trajectory(f"{bag}#/truth")
    odom = read_trajectory(bag, "odom")  # the leading slash is optional
    assert len(truth) == len(odom) == 20
    assert truth.stamps_s[3] == pytest.approx(1.3)
    assert odom.positions_m[0].tolist() == pytest.approx([1.5, 2.0, 0.0])
    result = evaluate_ape(odom, truth)
    assert result.rmse_m < 1e-9  # a pure offset is removed by the alignment
    with pytest.raises(BagError, match="2 pose topics"):
        read_trajectory(bag)
    with pytest.raises(BagError, match="no pose topic '/nope'"):
        read_trajectory(bag, "/nope")


def test_evo_example_bag_gives_evos_figures(shared_data):
    """ORB-SLAM and S-PTAM against ground truth, aligned in 3-D, error on the x–z plane:
    ``evo_ape bag evo_ROS_example.bag groundtruth ORB-SLAM -a --project_to_plane xz`` (evo 1.38.1,
    which projects after aligning) gives RMSE 5.471946 m, and 6.243755 m for S-PTAM."""
    bag = shared_data / "rosbags" / "evo_ROS_example.bag"
    ref = read_trajectory(bag, "groundtruth")
    orb = evaluate_ape(read_trajectory(bag, "ORB-SLAM"), ref, plane="xz")
    sptam = evaluate_ape(read_trajectory(bag, "S-PTAM"), ref, plane="xz")
    assert (orb.n, sptam.n) == (2550, 1667)
    assert orb.rmse_m == pytest.approx(5.471946, abs=1e-5)
    assert sptam.rmse_m == pytest.approx(6.243755, abs=1e-5)


def test_nav2_mcap_odometry_against_amcl_gives_evos_figures(shared_data):
    """A ROS 2 MCAP (Nav2 TurtleBot simulation): odometry against AMCL on the floor plane.

    ``evo_ape bag2 ... /amcl_pose /odom -a --t_max_diff 0.05`` (evo 1.38.1) reports 134 pairs,
    RMSE 0.495838 m, max 0.845632 m, SSE 32.944628 m².
    """
    bag = shared_data / "rosbags" / "evo_nav2_turtlebot.mcap"
    result = evaluate_ape(read_trajectory(bag, "/odom"), read_trajectory(bag, "/amcl_pose"), max_diff_s=0.05)
    d = result.as_dict()
    assert d["n"] == 134
    assert d["rmse_m"] == pytest.approx(0.495838, abs=1e-6)
    assert d["max_m"] == pytest.approx(0.845632, abs=1e-6)
    assert d["sse_m2"] == pytest.approx(32.944628, abs=1e-5)
