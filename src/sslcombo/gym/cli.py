"""``sslcombo gym``: evaluate policies on the Gymnasium environments, train one (``docs/gym.md``)."""

from __future__ import annotations

import click

from ..errors import SslComboError


@click.group(name="gym")
def gym() -> None:
    """The Gymnasium environments sslcombo/Redirect-v0 and sslcombo/OneTwoThree-v0."""


def _options(plant: str, vision: str | None, field: str | None, keeper: str | None, env: str) -> dict:
    opts = {"plant": plant}
    if vision:
        opts["vision"] = vision
    if field:
        opts["field"] = field
    if keeper:
        if env not in ("123", "sslcombo/OneTwoThree-v0"):
            raise click.BadParameter("--keeper is an option of the 123 environment only", param_hint="--keeper")
        opts["keeper"] = keeper
    return opts


@gym.command(name="evaluate")
@click.option("--env", "env_name", default="redirect", show_default=True,
              help="redirect (sslcombo/Redirect-v0) or 123 (sslcombo/OneTwoThree-v0).")
@click.option("--policy", "policies", multiple=True, default=("hand-made",), show_default=True,
              help="hand-made, still, random, or a trained model's .zip; repeat to compare.")
@click.option("--plant", "plants", multiple=True, default=("varied", "rsim-like"), show_default=True,
              help="Plant profile(s) the simulator runs on; repeat for several.")
@click.option("--episodes", type=click.IntRange(min=1), default=100, show_default=True)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Episode i is reset(seed=SEED+i): the same episodes for every policy.")
@click.option("--vision", default=None, help="Vision profile [default: the base scenario's, realistic].")
@click.option("--field", default=None, help="Field preset [default: the base scenario's, f180-2006].")
@click.option("--keeper", type=click.Choice(["stationary", "active"]), default=None,
              help="The 123 environment's keeper [default: stationary].")
@click.option("--out", type=click.Path(dir_okay=False), default=None, help="Write the results here (JSON).")
def evaluate(env_name, policies, plants, episodes, seed, vision, field, keeper, out) -> None:
    """Success per episode of each policy on each plant, with 95 % Wilson intervals."""
    from rich.console import Console
    from rich.table import Table

    from .evaluate import evaluate as run, write

    entries = []
    table = Table(title=f"{env_name}: success over {episodes} episodes (seeds {seed}..{seed + episodes - 1})")
    for col in ("plant", "policy", "success", "rate (95 % CI)", "failures", "steps/s"):
        table.add_column(col)
    try:
        for plant in plants:
            for policy in policies:
                e = run(env_name, policy, episodes=episodes, seed=seed,
                        **_options(plant, vision, field, keeper, env_name))
                entries.append(e)
                lo, hi = e["ci95"]
                fails = ", ".join(f"{k} {v}" for k, v in sorted(e["outcomes"].items()) if k != "success")
                table.add_row(plant, policy, f"{e['success']}/{e['episodes']}",
                              f"{100 * e['rate']:.0f} % ({100 * lo:.0f}-{100 * hi:.0f})", fails or "-",
                              f"{e['steps_per_s']:.0f}")
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    Console().print(table)
    if out:
        click.echo(f"wrote {write(entries, out)}")


@gym.command(name="train")
@click.option("--env", "env_name", default="redirect", show_default=True, help="redirect or 123.")
@click.option("--algo", type=click.Choice(["ppo", "sac"]), default="ppo", show_default=True)
@click.option("--steps", type=click.IntRange(min=1), default=200_000, show_default=True,
              help="The budget: environment steps (10 ms each).")
@click.option("--plant", default="varied", show_default=True, help="Plant profile to train on.")
@click.option("--plants", type=click.IntRange(min=0), default=50, show_default=True,
              help="Plants in the training pool (0: a fresh plant every episode).")
@click.option("--n-envs", type=click.IntRange(min=1), default=1, show_default=True,
              help="Environments in parallel (processes when > 1).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True)
@click.option("--keeper", type=click.Choice(["stationary", "active"]), default=None)
@click.option("--residual", type=float, default=None,
              help="Learn a correction of the hand-made skill bounded by this share of the limits (e.g. 0.3) "
                   "instead of the whole action.")
@click.option("--out", type=click.Path(dir_okay=False), required=True, help="The model file (.zip).")
def train(env_name, algo, steps, plant, plants, n_envs, seed, keeper, residual, out) -> None:
    """Train a policy with Stable-Baselines3 on CPU (needs the train extra)."""
    from .evaluate import env_id
    from .train import train as run

    try:
        rec = run(env_id(env_name), out, algo=algo, steps=steps, seed=seed, n_envs=n_envs, plants=plants,
                  residual=residual, **_options(plant, None, None, keeper, env_name))
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    rate = rec["last_episodes_success"]
    click.echo(f"trained {algo} for {steps} steps in {rec['wall_s']:.0f} s ({rec['steps_per_s']:.0f} steps/s); "
               f"success over its last {rec['last_episodes']} training episodes: "
               f"{'-' if rate is None else f'{100 * rate:.0f} %'}; wrote {out}")


@gym.command(name="figure")
@click.argument("evaluations", nargs=-1, required=True, type=click.Path(exists=True, dir_okay=False))
@click.option("--monitor", "monitors", multiple=True, type=click.Path(exists=True, dir_okay=False),
              help="A training's monitor file (<model>.0.monitor.csv); repeat for several.")
@click.option("--title", default="", help="The figure's title (say the command and the commit).")
@click.option("--out", type=click.Path(dir_okay=False), required=True, help="The figure (.png).")
def figure(evaluations, monitors, title, out) -> None:
    """Plot evaluation files (and training curves); print the trial-for-trial pairs on each plant."""
    from .figure import label, paired, plot, read_entries

    try:
        path = plot(evaluations, out, monitors=monitors, title=title)
        entries = read_entries(evaluations)
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    for plant in dict.fromkeys(e["options"].get("plant") for e in entries):
        cell = [e for e in entries if e["options"].get("plant") == plant]
        for other in cell[1:]:
            p = paired(cell[0], other)
            click.echo(f"{plant}: over {p['episodes']} shared seeds, only {label(cell[0])} won {p['only_a']}, "
                       f"only {label(other)} won {p['only_b']}, both {p['both']}")
    click.echo(f"wrote {path}")
