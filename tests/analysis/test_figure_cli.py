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
