"""Issue 21, review for instructors: the trainee from the header, progress across sessions by
date, non-arrivals counted apart, every column explained, a rounded CSV, a plot with a legend and
readable labels, and trainee / date / route / result per log for the app's list.

Built from real ``isana sim --headless --log`` walks (plus one walk written with the records)."""

from __future__ import annotations

import csv
import io
import json
import re
import stat
import struct
from pathlib import Path

import pytest

from isana.io.log import read_log
from isana.review import (
    format_csv,
    format_table,
    review_log,
    session_summaries,
    trainee_progress,
)
from isana.review.plot import progress_figure, reviews_figure
from isana.review.report import TABLE_COLUMNS
from tests.review.logs import arrived, header, instructor_logs, pose, route, written_session


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    return instructor_logs(tmp_path_factory.mktemp("instructor"))


def _legend_texts(ax) -> list[str]:
    legend = ax.get_legend()
    return [t.get_text() for t in legend.get_texts()] if legend is not None else []


def test_the_trainee_comes_from_the_log_header(logs, isana_cli):
    assert read_log(logs["ana-1"]).header["trainee"] == "Ana Lopez"  # written by sim --trainee
    proc = isana_cli("review", str(logs["ana-1"]), str(logs["bob-1"]), "--json")
    assert proc.returncode == 0, proc.stderr
    assert [d["trainee"] for d in json.loads(proc.stdout)] == ["Ana Lopez", "Bob"]
    assert review_log(logs["ana-1"]).trainee != "unknown"


def test_review_by_trainee_shows_progress_across_sessions_in_date_order(logs, isana_cli):
    given = [logs["ana-3"], logs["bob-1"], logs["ana-1"], logs["ana-4"], logs["ana-2"]]
    proc = isana_cli("review", "--trainee", "ana lopez", *map(str, given))
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "Progress of Ana Lopez: 4 sessions, 3 arrived, 1 did not arrive"
    assert lines[1].split()[:4] == ["Session", "Date", "Route", "Result"]
    rows = lines[2:6]
    assert [r.split()[0] for r in rows] == ["ana-1", "ana-2", "ana-3", "ana-4"]
    assert [r.split()[1] for r in rows] == ["2026-12-01", "2026-12-08", "2026-12-15", "2026-12-22"]
    assert "Bob" not in proc.stdout and "bob-1" not in proc.stdout
    assert "did not arrive" in rows[2]
    coached = rows[3].split()
    assert coached[-4:] == ["1", "20.0", "5.0", "2"]  # errors, time, off course, help requests
    doc = json.loads(isana_cli("review", "--trainee", "Ana Lopez", "--json", *map(str, given)).stdout)
    assert [s["date"] for s in doc["sessions"]] == ["2026-12-01", "2026-12-08", "2026-12-15", "2026-12-22"]
    assert [s["help_requests"] for s in doc["sessions"]] == [0, 0, 0, 2]
    assert [s["walking_errors"] for s in doc["sessions"]][-1] == 1


def test_an_unknown_trainee_is_refused_in_one_line_naming_who_is_there(logs, isana_cli):
    proc = isana_cli("review", "--trainee", "Carla", str(logs["ana-1"]), str(logs["bob-1"]))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("isana: ")
    assert "Carla" in proc.stderr and "Ana Lopez" in proc.stderr and "Bob" in proc.stderr


def test_a_session_that_never_arrived_has_no_travel_time_and_stays_out_of_the_averages(logs, isana_cli):
    stopped, walked = review_log(logs["ana-3"]), review_log(logs["ana-1"])
    assert not stopped.arrived and stopped.travel_time_s is None
    assert stopped.time_walked_s > 5.0  # it ran, but that is not a travel time
    assert walked.arrived and walked.travel_time_s is not None
    table = format_table([walked, stopped]).splitlines()
    assert table[2].split()[:3] == ["ana-3", "0", "-"]
    average = table[3].split()
    assert average[0] == "Average" and float(average[2]) == round(walked.travel_time_s, 1)
    assert average[-1] == "1/2"
    progress = trainee_progress([walked, stopped], "Ana Lopez").as_json()
    assert progress["mean_travel_time_s"] == pytest.approx(walked.travel_time_s)
    assert (progress["arrived"], progress["did_not_arrive"]) == (1, 1)
    doc = json.loads(isana_cli("review", str(logs["ana-3"]), "--json").stdout)
    assert doc["travel_time_s"] is None and doc["arrived"] is False
    compared = json.loads(isana_cli("review", str(logs["ana-1"]), str(logs["ana-3"]), "--compare",
                                    "trainee", "--json").stdout)
    assert compared["groups"][0]["mean_travel_time_s"] == pytest.approx(walked.travel_time_s, abs=1e-6)


def test_every_column_and_cut_off_are_explained_in_the_footer_and_the_docs(logs, repo_root):
    reviews = [review_log(p) for p in logs.values()]
    text = format_table(reviews)
    footer = text.split("\n\n", 1)[1].splitlines()
    for title, _, _ in TABLE_COLUMNS:
        assert any(line.startswith(f"{title}: ") for line in footer), title
    cut = next(line for line in footer if line.startswith("Cut off: "))
    assert "guidance" in cut and "interrupted or replaced" in cut
    assert any("did not arrive" in line for line in footer if line.startswith("Average"))
    docs = (repo_root / "docs" / "REVIEW.md").read_text(encoding="utf-8")
    for title, _, _ in TABLE_COLUMNS:
        assert f"**{title}**" in docs, title
    for title in ("Date", "Route", "Result", "Help"):
        assert f"**{title}**" in docs, title


def test_the_csv_is_rounded(tmp_path, logs):
    # 5.3 - 1.1 is 4.199999999999999 in floating point
    short = written_session(tmp_path / "short.jsonl", header(),
                            [route(1.1, [(0.0, 0.0, 1), (5.0, 0.0, 1)], length_m=5.0),
                             pose(1.1, 0.0, 0.0), pose(5.3, 4.2, 0.0), arrived(5.3)])
    r = review_log(short)
    assert r.travel_time_s == 5.3 - 1.1 != 4.2
    text = format_csv([r, *(review_log(p) for p in logs.values())])
    assert "4.199999999999999" not in text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert rows[0]["travel_time_s"] == "4.2"
    for row in rows:
        for key, cell in row.items():
            if re.fullmatch(r"-?\d+\.\d+", cell):
                assert len(cell.split(".")[1]) <= 2, (key, cell)
    assert rows[3]["travel_time_s"] == ""  # ana-3 did not arrive


def test_the_map_plot_has_a_legend_for_every_marker_and_readable_room_labels(logs):
    from isana.io.mapfile import load_map

    review = review_log(logs["ana-1"])
    smap = load_map(read_log(logs["ana-1"]).header["map"])
    fig = reviews_figure([review], maps={review.log: smap})
    ax = fig.axes[0]
    legend = _legend_texts(ax)
    for label in ("doors", "points of interest", "elevators and stairs", "route", "walked", "off course",
                  "walking error", "start", "end", "utterances (finished)", "cut off (not finished)"):
        assert label in legend, label
    labels = [t for t in ax.texts if t.get_text() in {"Lobby", "101", "Corridor"}]
    assert {t.get_text() for t in labels} == {"Lobby", "101", "Corridor"}
    assert min(t.get_fontsize() for t in labels) >= 8


def test_the_progress_plot_has_four_panels_over_dates_each_with_a_legend(logs, tmp_path, isana_cli):
    reviews = [review_log(p) for p in logs.values()]
    fig = progress_figure(trainee_progress(reviews, "Ana Lopez"))
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["Walking errors", "Travel time (arrivals only)", "Time off course", "Requests for help"]
    for ax in fig.axes:
        assert "did not arrive" in " ".join(_legend_texts(ax))
        ticks = [t.get_text() for t in ax.get_xticklabels()]
        assert [t.split("\n")[0] for t in ticks] == ["2026-12-01", "2026-12-08", "2026-12-15", "2026-12-22"]
    out = tmp_path / "progress.png"
    proc = isana_cli("review", "--trainee", "Ana Lopez", "--plot", str(out), "--plot-size", "1000x800",
                     *map(str, logs.values()))
    assert proc.returncode == 0, proc.stderr
    assert struct.unpack(">II", out.read_bytes()[16:24]) == (1000, 800)
    assert stat.S_IMODE(out.stat().st_mode) == 0o600


def test_each_log_is_summarized_with_trainee_date_route_and_result(logs, tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text("not a log\n", encoding="utf-8")
    summaries = session_summaries([logs["ana-1"], logs["ana-3"], bad])
    first, stopped, unreadable = summaries
    assert (first.trainee, first.date, first.route) == ("Ana Lopez", "2026-12-01", "Lobby to 101")
    assert first.result == "arrived"
    assert stopped.result == "did not arrive" and stopped.travel_time_s is None
    assert first.line().startswith("Ana Lopez, 2026-12-01, Lobby to 101: arrived, 0 walking errors, ")
    assert unreadable.result.startswith("cannot be read") and unreadable.name == "bad"
