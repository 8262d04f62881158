"""The ``sslcombo`` command line.

Subcommands live next to the code they drive and are imported only when used, so that
``sslcombo --help`` stays fast and one area's import error cannot break another's command.
"""

from __future__ import annotations

import importlib

import click

from . import __version__

#: subcommand name -> "module:attribute" of a click command or group
SUBCOMMANDS = {
    "demo-pass": ("sslcombo.sim.cli:demo_pass", "Simulate one pass between two robots and print what happened."),
    "figure": ("sslcombo.experiments.figure_cli:figure", "Draw figures (dominant region, positioning) as PNG."),
    "reproduce": ("sslcombo.experiments.cli:reproduce", "Reproduce the paper's Table 1 (the main job)."),
    "run": ("sslcombo.experiments.cli:run", "Run any scenario file for N trials."),
    "study": ("sslcombo.experiments.cli:study", "Studies beyond the paper (2x2, angle, distance, opponents)."),
    "episode": ("sslcombo.runner.cli:episode", "Run one episode of a scenario and save its recording."),
    "sim": ("sslcombo.protocol.cli:sim", "The embedded simulator as a standard SSL simulator."),
    "ai": ("sslcombo.protocol.cli:ai", "Our AI as a standalone team process on the SSL protocols."),
    "calibrate": ("sslcombo.protocol.calibrate_cli:calibrate", "Measure a test bed's ball, kickers, redirect and robots."),
    "view": ("sslcombo.viewer.cli:view", "Start the web viewer."),
    "gym": ("sslcombo.gym.cli:gym", "Gymnasium environments: evaluate policies on them, train one."),
}


class LazyGroup(click.Group):
    """A click group that imports a subcommand's module only when it is invoked."""

    def list_commands(self, ctx):
        return sorted(SUBCOMMANDS)

    def get_command(self, ctx, name):
        if name not in SUBCOMMANDS:
            return None
        target, short_help = SUBCOMMANDS[name]
        module_name, attr = target.split(":")
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name and exc.name.startswith(module_name):

                @click.command(name=name, help=short_help)
                def missing():
                    raise click.ClickException(f"'{name}' is not available in this build ({exc})")

                return missing
            raise
        return getattr(module, attr)

    def resolve_command(self, ctx, args):
        name, cmd, rest = super().resolve_command(ctx, args)
        ctx.meta["sslcombo.subcommand_args"] = list(rest)  # the group's callback sees whether it is --help
        return name, cmd, rest

    def format_commands(self, ctx, formatter):
        rows = [(name, SUBCOMMANDS[name][1]) for name in self.list_commands(ctx)]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


#: subcommands that run compiled kernels: the first one on a fresh install compiles them, saying so
COMPILING = ("demo-pass", "figure", "reproduce", "run", "study", "episode", "sim", "ai", "calibrate", "view")


@click.group(cls=LazyGroup)
@click.version_option(__version__, prog_name="sslcombo")
@click.pass_context
def main(ctx) -> None:
    """sslcombo: cooperative passing and shooting for the RoboCup Small Size League."""
    if ctx.invoked_subcommand in COMPILING and "--help" not in ctx.meta.get("sslcombo.subcommand_args", ()):
        from .kernels import ensure_compiled

        ensure_compiled()


if __name__ == "__main__":
    main()
