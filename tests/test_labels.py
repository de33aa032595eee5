"""The tidy label table: upstream quirks fixed, counts as REFERENCE.md states them."""
import pandas as pd
import pytest

from ptool import load_labels


def test_quirks_are_fixed(tmp_path):
    web = tmp_path / "raw" / "toolweb"
    artec = tmp_path / "raw" / "toolartec"
    web.mkdir(parents=True)
    artec.mkdir()
    (web / "groundtruth_hammering_nail.csv").write_text(
        "Hammer_1_3dwh.ply,0.6,4,600\nspoon_1_3dwh.ply,0.05,1,50\n"
        "Fork_2_3dwh.ply,0.1,2,100\nFork_2_3dwh.ply,0.2,2,200\n")
    (web / "hammer_1_3dwh.ply").write_text("ply\n")
    (artec / "groundtruth_cutting_lasagna.csv").write_text(
        "1,knife_artec,0.1,4\n2,ladle_artec_artec,0.061,1\n")
    labels = load_labels(tmp_path / "raw")
    assert list(labels.columns) == ["dataset", "tool", "task", "rating", "mass_kg", "has_cloud",
                                    "source"]
    rows = {(r.dataset, r.tool): r for r in labels.itertuples()}
    assert set(rows) == {("toolweb", "hammer_1_3dwh"), ("toolweb", "spoon_1_3dwh"),
                         ("toolartec", "knife_artec"), ("toolartec", "ladle_artec")}
    assert rows["toolweb", "hammer_1_3dwh"].has_cloud
    assert not rows["toolweb", "spoon_1_3dwh"].has_cloud
    assert rows["toolartec", "ladle_artec"].rating == 1
    assert rows["toolartec", "knife_artec"].mass_kg == pytest.approx(0.1)


def test_real_toolartec_counts_match_reference(tmp_path, mirror):
    raw = tmp_path / "toolartec"
    raw.mkdir()
    for f in (mirror / "toolartec").glob("groundtruth_*.csv"):
        (raw / f.name).write_bytes(f.read_bytes())
    labels = load_labels(tmp_path)
    counts = labels.pivot_table(index="task", columns="rating", values="tool", aggfunc="count")
    expected = {"hammering_nail": [19, 22, 5, 4], "lifting_pancake": [19, 12, 11, 8],
                "rolling_dough": [32, 7, 5, 6], "cutting_lasagna": [15, 10, 11, 14]}
    for task, row in expected.items():
        assert list(counts.loc[task]) == row
    assert labels.groupby("task").tool.nunique().eq(50).all()
    assert "ladle_artec" in set(labels[labels.task == "cutting_lasagna"].tool)


def test_gazebo_ratings_are_derived_from_toolweb_alone(repo_root, mirror, tmp_path):
    """The comparison ratings from the authors' simulator are what scripts/toolweb_labels.py
    makes from the authors' ToolWeb runs: regenerating them gives the committed file byte for
    byte."""
    from scripts.toolweb_labels import main

    main([str(mirror / "toolweb"), str(tmp_path / "labels.csv")])
    committed = repo_root / "data/labels/gazebo/toolweb_rolling_cutting.csv"
    assert (tmp_path / "labels.csv").read_bytes() == committed.read_bytes()
    extra = pd.read_csv(committed)
    clouds = {p.name.removesuffix(".ply.gz") for p in (mirror / "toolweb").glob("*.ply.gz")}
    for task in ("rolling_dough", "cutting_lasagna"):
        rows = extra[extra.task == task]
        assert len(set(rows.tool) & clouds) >= 100 and set(rows.rating) == {1, 2, 3, 4}
    assert not extra.source.str.contains("artec").any()
    assert (extra.mass_kg > 0).all()


def test_hand_labels_rate_every_toolweb_tool_and_are_the_ones_used(repo_root, mirror, tmp_path):
    """The pipeline's rolling and cutting ratings are the hand labels (the mirror's file,
    unchanged), each with the tool's ToolWeb mass; the Gazebo-derived ones are not read."""
    hand = repo_root / "data/labels/toolweb_rolling_cutting_hand.csv"
    assert hand.read_bytes() == (mirror / "labels" / hand.name).read_bytes()
    raw = tmp_path / "raw" / "toolweb"
    raw.mkdir(parents=True)
    for name in ("groundtruth_hammering_nail.csv", "groundtruth_lifting_pancake.csv",
                 "groundtruth_scooping_grains.csv"):
        (raw / name).write_bytes((mirror / "toolweb" / name).read_bytes())
    (tmp_path / "labels").mkdir()
    for f in (repo_root / "data/labels").glob("toolweb_*.csv"):
        (tmp_path / "labels" / f.name).write_bytes(f.read_bytes())
    labels = load_labels(tmp_path / "raw")
    ours = labels[labels.task.isin(["rolling_dough", "cutting_lasagna"])]
    assert ours.groupby("task").tool.nunique().eq(116).all()
    assert ours.source.str.startswith("hand label").all()
    assert ours.mass_kg.notna().all() and (ours.mass_kg > 0).all()
    counts = ours.groupby("task").rating.value_counts().unstack()
    assert list(counts.loc["rolling_dough"]) == [85, 18, 8, 5]
    assert list(counts.loc["cutting_lasagna"]) == [60, 36, 12, 8]
