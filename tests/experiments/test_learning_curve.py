"""The learning study's aggregation: per-plant windows, their mean, the plants' names, the files."""

from sslcombo.experiments.learning import markdown, plant_label, plot, reached, windows


def _records(plants: int, episodes: int, ok) -> list[dict]:
    """Trial j * plants + k = episode j on plant k; ``ok(k, j)`` says whether it scored."""
    out = []
    for j in range(episodes):
        for k in range(plants):
            spin = k % 2 == 1
            out.append({"trial": j * plants + k, "cls": "success" if ok(k, j) else "missed_redirect",
                        "metrics": {"plant": {"redirect": {"keep_spin": spin, "normal_damping": 0.2,
                                                           "tangential_keep": 0.8}}}})
    out.append({"trial": episodes * plants, "cls": "error"})  # errors are left out of every window
    return out


def test_windows_per_plant_and_their_mean(tmp_path):
    plants, episodes, window = 2, 8, 4
    recs = _records(plants, episodes, lambda k, j: k == 0 or j >= 4)  # plant 1 learns after 4 episodes
    mean = windows(recs, plants, window)
    p0, p1 = (windows(recs, plants, window, k) for k in range(plants))
    assert [p["rate"] for p in p0] == [1.0, 1.0] and [p["rate"] for p in p1] == [0.0, 1.0]
    assert [p["rate"] for p in mean] == [0.5, 1.0] and [p["trials"] for p in mean] == [8, 8]
    assert mean[0]["episodes"] == [1, 4] and mean[1]["ci95"][0] < 1.0 == mean[1]["ci95"][1]
    assert reached(mean) == {"episodes": [5, 8], "rate": 1.0} and reached(p0)["episodes"] == [1, 4]
    assert reached(windows(recs, plants, window, 1), target=1.01) is None
    labels = [plant_label(recs, plants, k) for k in range(plants)]
    assert labels[0].startswith("plant 0 (spin reset") and labels[1].startswith("plant 1 (spin kept")
    assert plant_label([], plants, 0) == "plant 0"
    per_plant = {"online adaptation": [p0, p1], "nominal models": [p0, p0]}
    curves = {"nominal models": windows(recs, plants, window, 0), "online adaptation": mean}
    doc = {"curves": curves, "per_plant": per_plant, "plant_labels": labels, "plants": plants, "plant": "varied",
           "episodes": episodes, "reached": reached(mean), "command": "sslcombo study learning", "code": "abc"}
    md = markdown(doc, "experiment-3")
    assert "| 5–8 | 100 % (" in md and "episodes 5–8 (100 %)" in md and "| plant 1 (spin kept" in md
    assert "0 / 100 | 100 / 100" in md
    png = plot(curves, per_plant, labels, tmp_path / "learning.png", "t", window)
    assert png.stat().st_size > 10_000
