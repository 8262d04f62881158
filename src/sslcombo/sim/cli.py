"""``sslcombo demo-pass``: one simulated pass between two robots, and a printout of what happened."""

from __future__ import annotations

import math

import click
import numpy as np

from ..frames import KickMode, RobotCommand


def run_pass(distance: float = 2.0, speed: float = 3.0, receive: str = "kick-back", back_speed: float = 2.0,
             profile: str = "cmrd2006", field: str = "f180-2006", vision: str = "realistic", seed: int = 0,
             timeout: float = 6.0) -> dict:
    """Simulate A (at rest, ball at its kicker) passing to B ``distance`` [m] away; return what happened.

    ``receive``: "kick-back" (B's kicker armed ON_CONTACT, kicking back at ``back_speed``) or
    "stop" (B armed with a zero-speed kick: the ball keeps only the damped rebound).
    """
    from ..errors import InputError
    from .config import SimConfig, robot_specs
    from .simulator import Simulator

    if receive not in ("kick-back", "stop"):
        raise InputError(f"receive must be 'kick-back' or 'stop', got {receive!r}")
    cfg = SimConfig.from_names(field, vision)
    specs = robot_specs(profile, blue=2)
    sim = Simulator(cfg, specs, np.random.default_rng(seed))
    p = specs[0].profile
    ax, bx = -distance / 2, distance / 2
    ball_x = ax + p.kicker_offset + cfg.ball.radius + 0.002
    sim.arrange({("blue", 0): (ax, 0.0, 0.0), ("blue", 1): (bx, 0.0, math.pi)}, ball=(ball_x, 0.0))
    b_speed = back_speed if receive == "kick-back" else 0.0
    events, speeds, times = [], [], []
    t_kick = t_arrive = None
    arrive_pos = arrive_speed = None
    out_speed = None
    steps = int(round(timeout / cfg.control_dt))
    for k in range(steps):
        cmds = [RobotCommand("blue", 0, kick_speed=speed, kick_mode=KickMode.IMMEDIATE) if t_kick is None
                else RobotCommand("blue", 0),
                RobotCommand("blue", 1, kick_speed=b_speed, kick_mode=KickMode.ON_CONTACT)]
        before = sim.data.qvel[0:2].copy()
        obs = sim.step(cmds)
        speeds.append(float(np.hypot(*obs.truth.ball_vel)))
        times.append(obs.time)
        for e in obs.events:
            events.append(e)
            if e.kind == "kick" and e.robot_id == 0 and t_kick is None:
                t_kick = e.t
            if e.kind in ("kick", "touch") and e.robot_id == 1 and t_arrive is None:
                t_arrive = e.t
                arrive_pos = e.detail["pos"]
                arrive_speed = float(np.hypot(*e.detail.get("v_in", e.detail.get("ball_vel", before))))
                if e.kind == "kick":
                    out_speed = float(np.hypot(*e.detail["v_out"]))
        if any(e.kind in ("goal", "out") for e in obs.events):
            break
        if t_arrive is not None and obs.time > t_arrive + 1.0:
            break
        if t_kick is not None and speeds[-1] < 1e-3 and obs.time > t_kick + 0.5:
            break
    kick = next((e for e in events if e.kind == "kick" and e.robot_id == 0), None)
    travel = distance - 2 * p.kicker_offset - 2 * cfg.ball.radius - 0.002
    predicted = float(cfg.ball.time_to_distance(kick.detail["speed"], travel)) if kick else math.nan
    return {"distance": distance, "commanded_speed": speed, "kick": kick, "t_kick": t_kick, "t_arrive": t_arrive,
            "travel_time": (t_arrive - t_kick) if (t_arrive is not None and t_kick is not None) else None,
            "predicted_travel_time": predicted, "arrive_pos": arrive_pos, "arrive_speed": arrive_speed,
            "out_speed": out_speed, "events": events, "final_ball": sim.truth().ball_pos.tolist(),
            "time": sim.time, "receive": receive}


def _value_text(v) -> str:
    if isinstance(v, bool) or not isinstance(v, (int, float, list, tuple)):
        return str(v).replace("_", " ")
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_value_text(x) for x in v) + ")"
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def detail_text(detail: dict) -> str:
    """An event's detail for people: rounded, with units (``kick at 2.02 m/s (commanded 2.00) ...``)."""
    parts = []
    order = ("mode", "speed", "commanded_speed", "direction", "pos")
    for k, v in sorted(detail.items(), key=lambda kv: order.index(kv[0]) if kv[0] in order else len(order)):
        if k in ("v_in", "v_out", "ball_vel"):
            continue  # the speeds are shown as numbers already
        if k == "speed":
            parts.append(f"at {v:.2f} m/s")
        elif k == "commanded_speed":
            parts.append(f"(commanded {v:.2f} m/s)")
        elif k == "direction":
            parts.append(f"towards {math.degrees(v):.1f} deg")
        elif k == "pos":
            parts.append(f"ball at ({v[0]:.3f}, {v[1]:.3f}) m")
        elif k == "t_trigger":
            parts.append(f"triggered at {v:.3f} s")
        elif k == "face":
            parts.append("on the kicker face" if v else "on the body")
        elif k == "mode":
            parts.append(str(v).replace("_", " "))
        else:
            parts.append(f"{k.replace('_', ' ')} {_value_text(v)}")
    return ", ".join(parts)


@click.command(name="demo-pass")
@click.option("--distance", default=2.0, show_default=True, help="Distance A to B [m].")
@click.option("--speed", default=3.0, show_default=True, help="A's kick speed [m/s].")
@click.option("--receive", type=click.Choice(["kick-back", "stop"]), default="kick-back", show_default=True,
              help="What B does: kick the ball back on contact, or only stop it.")
@click.option("--back-speed", default=2.0, show_default=True, help="B's kick-back speed [m/s].")
@click.option("--profile", default="cmrd2006", show_default=True, help="Robot profile.")
@click.option("--vision", default="realistic", show_default=True, help="Vision profile.")
@click.option("--seed", default=0, show_default=True, help="Random seed.")
def demo_pass(distance, speed, receive, back_speed, profile, vision, seed):
    """Simulate one pass between two robots on the f180-2006 field and print what happened."""
    from rich.console import Console
    from rich.table import Table

    from ..errors import SslComboError

    try:
        r = run_pass(distance, speed, receive, back_speed, profile, vision=vision, seed=seed)
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from exc
    con = Console()
    con.print(f"[bold]Pass on f180-2006[/bold]: A at ({-distance / 2:.2f}, 0) m kicks to B at "
              f"({distance / 2:.2f}, 0) m; B receives with [bold]{receive}[/bold] (profile {profile}, vision "
              f"{vision}, seed {seed})")
    t = Table(show_header=True, header_style="bold")
    t.add_column("quantity")
    t.add_column("value", justify="right")
    k = r["kick"]
    fmt = lambda v, u="", d=3: "-" if v is None else f"{v:.{d}f} {u}".strip()  # noqa: E731
    t.add_row("commanded kick speed", fmt(speed, "m/s", 2))
    t.add_row("actual kick speed (with kick error)", fmt(k.detail["speed"] if k else None, "m/s"))
    t.add_row("ball speed on arrival at B", fmt(r["arrive_speed"], "m/s"))
    t.add_row("travel time (simulated)", fmt(r["travel_time"], "s"))
    t.add_row("travel time (two-phase model)", fmt(r["predicted_travel_time"], "s"))
    ap = r["arrive_pos"]
    t.add_row("arrived at", "-" if ap is None else f"({ap[0]:.3f}, {ap[1]:.3f}) m")
    t.add_row("ball speed after B", fmt(r["out_speed"], "m/s"))
    fb = r["final_ball"]
    t.add_row("ball at the end", f"({fb[0]:.3f}, {fb[1]:.3f}) m at t = {r['time']:.2f} s")
    con.print(t)
    ev = Table(title="events", show_header=True, header_style="bold")
    for col in ("t [s]", "kind", "robot", "detail"):
        ev.add_column(col)
    for e in r["events"]:
        who = f"{e.team} {e.robot_id}" if e.robot_id is not None else (e.team or "-")
        ev.add_row(f"{e.t:.3f}", e.kind, who, detail_text(e.detail))
    con.print(ev)
    if r["t_arrive"] is None:
        con.print("[red]the ball did not reach B[/red]")
