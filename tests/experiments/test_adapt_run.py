"""An adapting run (``--adapt``): trials in order, each on the state the one before left, the state in
the file and the journal, and a resumed run that goes on exactly where it stopped. The episodes are
real (experiment 3 on a drawn `varied` plant): the learnt redirect law moves towards the plant's."""

from sslcombo.adapt import store
from sslcombo.adapt.learner import Adaptation
from sslcombo.experiments.montecarlo import run_trials
from sslcombo.experiments.trials import trial_plant
from sslcombo.kick_model import RedirectModel
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.scenario import load_scenario
from sslcombo.sim.config import RobotSpec
from sslcombo.sim.plant import draw_plant, load_plant_profile
from sslcombo.world.ball_model import load_ball


def plant_of(s):
    _, seed = trial_plant(s, 0)
    return draw_plant(load_plant_profile(s.plant), seed, ball=load_ball(), vision=load_vision_profile(s.vision),
                      robots=[RobotSpec("blue", 0, load_robot_profile(s.profile))])


def test_adapting_run_carries_the_state_in_order_learns_and_resumes(tmp_path):
    # seed 12: its plant 0 resets the spin and keeps only 0.38 of the tangential component (nominal 0.9)
    s = load_scenario("experiment-3").with_(name="exp3-adapt-test", plant="varied", plants=1, seed=12)
    full = run_trials(s, tmp_path / "full", trials=3, adapt=tmp_path / "full.json")
    recs = full.records
    assert full.workers == 1 and full.backend == "sequential" and [r["trial"] for r in recs] == [0, 1, 2]
    beds = store.load(tmp_path / "full.json")
    assert list(beds) == [recs[-1]["adapt_bed"]] and beds[recs[-1]["adapt_bed"]].to_dict() == recs[-1]["adapt_state"]
    counts = [r["adapt_state"]["accepted"] + r["adapt_state"]["rejected"] for r in recs]
    assert counts == sorted(counts) and counts[-1] >= 5  # each trial went on from the one before
    learnt = Adaptation.from_dict(recs[-1]["adapt_state"]).redirect()
    true = plant_of(s).redirect
    nominal = RedirectModel()
    assert abs(learnt.tangential_keep - true.tangential_keep) < 0.35 * abs(nominal.tangential_keep - true.tangential_keep)
    assert recs[-1]["metrics"]["adapt"]["accepted"] == recs[-1]["adapt_state"]["accepted"]
    # interrupted after one trial, then resumed: the same trials and the same state, bit for bit
    part = run_trials(s, tmp_path / "part", trials=3, adapt=tmp_path / "part.json", stop_after=1)
    assert not part.complete and len(part.records) == 1
    again = run_trials(s, tmp_path / "part", trials=3, adapt=tmp_path / "part.json")
    assert [r["adapt_state"] for r in again.records] == [r["adapt_state"] for r in recs]
    assert [r["cls"] for r in again.records] == [r["cls"] for r in recs]
