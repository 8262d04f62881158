"""``sslcombo view``: start the web viewer on a recording, a results folder, a live run or live vision."""

from __future__ import annotations

import asyncio
import logging
import signal
from pathlib import Path

import click

from ..errors import SslComboError

log = logging.getLogger("sslcombo.viewer")


def make_server(path: str | None, *, live_scenario: str | None = None, seed: int = 0,
                vision_port: int | None = None, vision_address: str | None = None, vision_interface: str = "127.0.0.1",
                field: str = "div-b", host: str = "127.0.0.1", port: int = 0, speed: float = 1.0,
                model: str = "bang-bang", resolution: float = 0.05):
    """The ``ViewerServer`` for the command line's choice of source (exactly one)."""
    from .results import ResultsFolder
    from .server import ViewerServer
    from .sources import EpisodeSource, RecordingSource, VisionSource

    chosen = [x for x in (path, live_scenario, vision_port) if x is not None]
    if len(chosen) != 1:
        raise click.UsageError("give exactly one source: a RECORDING file or results folder, "
                               "--live-scenario FILE, or --vision-port PORT")
    kw = dict(host=host, port=port, speed=speed, dominant_model=model, dominant_resolution=resolution)
    if path is not None:
        p = Path(path)
        if p.is_dir():
            return ViewerServer(results=ResultsFolder(p), **kw)
        return ViewerServer(source=RecordingSource(p), **kw)
    if live_scenario is not None:
        from ..scenario import load_scenario

        return ViewerServer(source=EpisodeSource(load_scenario(live_scenario), seed), **kw)
    from ..geometry.field import load_field
    from ..protocol.ports import VISION_GROUP, Endpoint
    from .vision import NetworkVision

    fallback = load_field(field)
    receiver = NetworkVision(Endpoint(vision_address or VISION_GROUP, vision_port), (vision_interface,), fallback)
    return ViewerServer(source=VisionSource(receiver, fallback), **kw)


async def _serve(server) -> None:
    url = await server.start()
    click.echo(f"sslcombo viewer: {url}  (Ctrl-C to stop)", err=False)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError):
            pass
    try:
        await stop.wait()
    finally:
        await server.close()


@click.command(name="view")
@click.argument("path", required=False, type=click.Path(exists=True, dir_okay=True))
@click.option("--live-scenario", metavar="FILE", help="Run this scenario (file or shipped name) on the embedded "
              "simulator and show it live.")
@click.option("--seed", default=0, show_default=True, help="Episode seed of --live-scenario.")
@click.option("--vision-port", type=click.IntRange(1, 65535), default=None,
              help="Show live SSL vision received on this UDP port (ssl-vision: 10006, simulators: 10020).")
@click.option("--vision-address", default=None, help="Multicast group (or unicast address) of --vision-port "
              "[default: 224.5.23.2].")
@click.option("--vision-interface", default="127.0.0.1", show_default=True,
              help="IPv4 address of the interface on which to join the vision multicast group (a local "
                   "simulator: 127.0.0.1; a real field: the address of the network card, or 0.0.0.0 for the "
                   "kernel's default).")
@click.option("--field", default="div-b", show_default=True,
              help="Field preset drawn for live vision until a geometry packet arrives.")
@click.option("--host", default="127.0.0.1", show_default=True,
              help="Interface to bind; anything but loopback exposes the viewer to the network.")
@click.option("--port", default=0, show_default=True, type=click.IntRange(0, 65535), help="TCP port (0: any free).")
@click.option("--speed", default=1.0, show_default=True, type=click.FloatRange(0.05, 16.0),
              help="Playback speed (1: real time; 0.25: slowed down four times).")
@click.option("--model", default="bang-bang", show_default=True,
              type=click.Choice(["paper", "reachable-disc", "bang-bang"]), help="Dominant-region arrival-time model.")
@click.option("--resolution", default=0.05, show_default=True, type=click.FloatRange(0.01, 0.5),
              help="Dominant-region grid cell [m].")
@click.option("-v", "--verbose", is_flag=True, help="Log every refused message and page connection.")
def view(path, live_scenario, seed, vision_port, vision_address, vision_interface, field, host, port, speed, model,
         resolution, verbose):
    """Start the web viewer and print its address.

    PATH is a recording (.json or .json.gz) or a `reproduce`/`run` output folder (the results
    browser). A broken recording still starts the viewer: the page and the log say what is wrong.
    """
    logging.basicConfig(level=logging.DEBUG if verbose else logging.INFO,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    if not verbose:
        logging.getLogger("sslcombo.viewer.ws").setLevel(logging.WARNING)
    if host not in ("127.0.0.1", "localhost", "::1"):
        log.warning("binding to %s: anyone who can reach this machine can open the viewer", host)
    try:
        server = make_server(path, live_scenario=live_scenario, seed=seed, vision_port=vision_port,
                             vision_address=vision_address, vision_interface=vision_interface, field=field,
                             host=host, port=port, speed=speed, model=model, resolution=resolution)
        asyncio.run(_serve(server))
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    except OSError as exc:
        raise click.ClickException(f"cannot start the viewer on {host}:{port}: {exc.strerror or exc}") from None
