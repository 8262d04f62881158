"""The ``sslcombo figure`` group: the analysis figures (``figure dominant-region``) and the
positioning figure (``figure positioning``: the triangle's and the search's spots over the
success model's heat map). It lives here, above both ``analysis`` and ``stp``."""

from __future__ import annotations

import click
import numpy as np

from ..analysis.cli import dominant_region
from ..errors import SslComboError


@click.group(name="figure")
def figure() -> None:
    """Draw analysis figures as PNG."""


figure.add_command(dominant_region)


@figure.command(name="positioning")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True,
              help="Seed of the random situation (experiments.situations_positioning).")
@click.option("--situation", type=click.IntRange(min=0), default=0, show_default=True,
              help="Which situation of that seed (0 = the first drawn).")
@click.option("--model", "model_path", type=click.Path(dir_okay=False), default=None,
              help="A success model file [default: the shipped one].")
@click.option("--out", required=True, type=click.Path(dir_okay=False), help="PNG file to write.")
def positioning(seed: int, situation: int, model_path: str | None, out: str) -> None:
    """The triangle's and the search's B and C over the success model's heat map."""
    from ..stp.success_model import load_success_model
    from .positioning_figure import choices, draw_positioning
    from .situations_positioning import draw_situation

    try:
        rng = np.random.default_rng(seed)
        sit = [draw_situation(rng) for _ in range(situation + 1)][-1]
        ch = choices(sit, model=load_success_model(model_path))
        s = draw_positioning(ch, out, f"random situation {situation} of seed {seed}: triangle (squares) vs search "
                                      f"(circles); sslcombo figure positioning --seed {seed} --situation {situation}")
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(f"wrote {s['path']}")
    for k in ("triangle", "search"):
        if k in s:
            c = s[k]
            click.echo(f"  {k}: B ({c['b'][0]:.2f}, {c['b'][1]:.2f}), C ({c['c'][0]:.2f}, {c['c'][1]:.2f}), "
                       f"kicks {c['pass_speed']:.2f} / {c['redirect_speed']:.2f} m/s, model P(success) {c['p']:.2f}")
        else:
            click.echo(f"  {k}: no spot")
