"""``sslcombo figure dominant-region`` with an unknown scene names every scene it knows."""

from click.testing import CliRunner

from sslcombo.analysis.scenes import BUILTIN
from sslcombo.cli import main


def test_an_unknown_scene_lists_the_figures_arrangements_and_the_shipped_scenarios(tmp_path):
    res = CliRunner().invoke(main, ["figure", "dominant-region", "--scenario", "nope", "--out",
                                    str(tmp_path / "x.png")])
    assert res.exit_code != 0 and "Traceback" not in res.output
    assert "'nope'" in res.output and "experiment-1" in res.output
    for name in ("fig2", "fig4", "fig5", "eq3"):
        assert name in BUILTIN and f"'{name}'" in res.output


def test_only_the_arcs_that_are_the_region_edge_are_drawn():
    """A pair's Apollonius circle is the team boundary only where that teammate and that opponent
    are each their team's first; elsewhere another robot cuts it off (issue 18)."""
    import numpy as np

    from sslcombo.analysis.arrival import RobotMotion, arrival_times
    from sslcombo.analysis.boundary import apollonius_boundary
    from sslcombo.analysis.figures import edge_pieces

    ours = [RobotMotion((-1.0, 0.0), (0.0, 0.0), 3.0), RobotMotion((1.5, -1.0), (0.0, 0.0), 3.0)]
    theirs = [RobotMotion((0.5, 0.3), (0.0, 0.0), 2.0)]
    extent = (-3.0, 3.0, -2.0, 2.0)
    for i, ro in enumerate(ours):
        curve = apollonius_boundary(ro.pos, ro.acc, theirs[0].pos, theirs[0].acc)
        pieces = edge_pieces(curve, ours, theirs, i, 0, "paper", extent)
        kept = np.concatenate(pieces)
        t_ours = np.min([arrival_times(r, kept) for r in ours], axis=0)
        t_theirs = arrival_times(theirs[0], kept)
        assert np.allclose(t_ours, t_theirs, rtol=1e-6)  # every arc drawn is on the team boundary
        whole = curve.points(1440)
        inside = whole[(whole[:, 0] >= -3) & (whole[:, 0] <= 3) & (whole[:, 1] >= -2) & (whole[:, 1] <= 2)]
        assert len(kept) < 0.9 * len(inside)  # the other teammate cuts each circle: arcs, not circles
        t_other = arrival_times(ours[1 - i], inside)
        cut = inside[t_other < arrival_times(ro, inside) * (1 - 1e-6)]
        assert len(cut) and not any(np.isclose(kept, q).all(axis=1).any() for q in cut)
