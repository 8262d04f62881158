"""Scenarios as data: a TOML file a user can write, parsed into a frozen, validated ``Scenario``.

The one place that knows the scenario format: ``parse`` and ``validate`` read it, ``load_scenario``
finds a file or a shipped scenario, ``scenario_table`` and ``scenario_thetas`` write a scenario
back as a table that ``parse`` (with ``with_thetas``) turns into an equal one (recordings keep it).
Both the episode runner and the experiments build on this module; it imports neither.

A scenario says where A, B, C and the opponents stand, which field, robot profile, vision
profile and control mode of B to use, which play to run, the kick speeds, and how many trials
with which seed. See docs/scenarios.md for the format; the paper's three experiments ship in
``sslcombo/scenarios/``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path

from .ai_presets import parse_ai
from .data import load_table
from .errors import ConfigError
from .geometry.field import Field, load_field
from .profiles import load_robot_profile, load_vision_profile

B_CONTROLS = ("perpendicular", "along-pass-line")
PLAYS = ("auto", "shoot", "direct-pass", "123")
OPPONENT_KINDS = ("stationary-goalie", "active-goalie", "interceptor", "stationary", "man-marker", "pass-blocker")
ATTACKER_ROLES = ("A", "B", "C")
POSITIONINGS = ("fixed", "triangle", "play", "search")  #: "play" is the old name of "triangle"
ENGINES = ("mujoco", "rsim")  #: physics engines an episode can run on
REDIRECT_AIMS = ("settled", "spin")  #: how a calibrated AI aims a kick on a moving ball
#: most trials one run may ask for: a million episodes are days of CPU time on a workstation
#: (about 0.1-0.5 s each on one core); more is a typo, refused before anything is built
MAX_TRIALS = 1_000_000


@dataclass(frozen=True, slots=True)
class Placement:
    """A robot's start pose. [m], [rad]; theta None: face the ball (attackers) or the ball/goal."""

    x: float
    y: float
    theta: float | None = None


@dataclass(frozen=True, slots=True)
class OpponentSpec:
    """One opponent robot: its behaviour and start pose."""

    kind: str  #: one of OPPONENT_KINDS
    start: Placement


@dataclass(frozen=True, slots=True)
class Speeds:
    """Kick speeds [m/s]: A's pass, B's redirect (the kick added on contact), C's shot."""

    pass_: float
    redirect: float
    shot: float


@dataclass(frozen=True, slots=True)
class Scenario:
    """Everything an episode needs, besides the seed of the trial."""

    name: str
    description: str
    field_name: str  #: field preset name
    profile: str  #: robot profile of our robots
    opponent_profile: str  #: robot profile of the opponents
    speed_limit: float | None  #: [m/s] cap on our robots' speed (1.0 in the paper), None: profile's
    vision: str  #: vision profile name
    b_control: str  #: "perpendicular" or "along-pass-line"
    play: str  #: "auto" (the selection procedure) or a forced play
    #: "fixed": robots start where given and stay; "triangle" (alias "play"): the play positions B
    #: and C by the paper's rules; "search": by the real-time search over the success model
    positioning: str
    attackers: dict  #: role ("A", "B", "C") -> Placement; A holds the ball at its kicker
    opponents: tuple[OpponentSpec, ...]
    speeds: Speeds
    trials: int
    seed: int
    jitter: float  #: [m] 1-sigma jitter of every start position per trial
    timeout: float  #: [s] episode time limit
    source: str = ""  #: the file it was read from
    extra: dict = field(default_factory=dict)  #: free-form metadata kept in result files
    #: the plant profile the simulator runs on (``data/plants.toml``), hidden from the AI
    plant: str = "exact"
    #: plants drawn for a run: trial i runs on plant i % plants; 0: a new plant every trial
    plants: int = 10
    engine: str = "mujoco"  #: one of ENGINES
    #: what our AI believes about its robots and ball: "" the nominal models; "auto" a calibration
    #: made on each plant's own test bed before its trials (``calibration.auto``); or a
    #: calibration file's path (``sslcombo calibrate``)
    calibration: str = ""
    #: which calibrated redirect law B and C aim with: "settled" (the linear law fitted to the
    #: settled ball) or "spin" (the law at the kick plus the kept spin's bent path)
    redirect_aim: str = "spin"
    #: which AI plays (``ai_presets``): "ours", "paper-2006" or "paper-2006+IMPROVEMENT+..."
    ai: str = "ours"
    #: our world model predicts the ball through our own armed kickers between its last detection
    #: and now (``world.own_kicks``: latency compensation); False: only what vision has shown
    predict_kicks: bool = True

    @property
    def field(self) -> Field:
        return load_field(self.field_name)

    def with_(self, **changes) -> "Scenario":
        """A copy with some fields changed (validated again)."""
        new = replace(self, **changes)
        validate(new)
        return new

    def to_dict(self) -> dict:
        """A JSON-able description (for result files)."""
        return {
            "name": self.name, "field": self.field_name, "profile": self.profile,
            "opponent_profile": self.opponent_profile, "speed_limit": self.speed_limit,
            "vision": self.vision, "b_control": self.b_control, "play": self.play,
            "positioning": self.positioning,
            "attackers": {k: [p.x, p.y, p.theta] for k, p in self.attackers.items()},
            "opponents": [{"kind": o.kind, "start": [o.start.x, o.start.y, o.start.theta]} for o in self.opponents],
            "speeds": {"pass": self.speeds.pass_, "redirect": self.speeds.redirect, "shot": self.speeds.shot},
            "trials": self.trials, "seed": self.seed, "jitter": self.jitter, "timeout": self.timeout,
            "source": self.source, "plant": self.plant, "plants": self.plants, "engine": self.engine,
            "calibration": self.calibration, "redirect_aim": self.redirect_aim, "ai": self.ai,
            **({} if self.predict_kicks else {"predict_kicks": False}),
        }


def _num(where: str, value, *, positive=False, nonneg=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"{where} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ConfigError(f"{where} must be > 0, got {value!r}")
    if nonneg and value < 0:
        raise ConfigError(f"{where} must be >= 0, got {value!r}")
    return float(value)


def _placement(where: str, t) -> Placement:
    if not isinstance(t, dict):
        raise ConfigError(f"{where} must be a table with x, y (and theta_deg), got {t!r}")
    unknown = set(t) - {"x", "y", "theta_deg"}
    if unknown:
        raise ConfigError(f"{where}: unknown keys {sorted(unknown)}; expected x, y, theta_deg")
    if "x" not in t or "y" not in t:
        raise ConfigError(f"{where} needs x and y [m]")
    theta = t.get("theta_deg")
    return Placement(_num(f"{where}.x", t["x"]), _num(f"{where}.y", t["y"]),
                     None if theta is None else math.radians(_num(f"{where}.theta_deg", theta)))


def _choice(where: str, value, options) -> str:
    if value not in options:
        raise ConfigError(f"{where} must be one of {list(options)}, got {value!r}")
    return value


def validate(s: Scenario) -> None:
    """Check a scenario as a whole: names resolve, robots inside the field and not overlapping."""
    fld = load_field(s.field_name)
    prof = load_robot_profile(s.profile)
    load_robot_profile(s.opponent_profile)
    load_vision_profile(s.vision)
    _choice("b_control", s.b_control, B_CONTROLS)
    _choice("play", s.play, PLAYS)
    _choice("positioning", s.positioning, POSITIONINGS)
    _choice("engine", s.engine, ENGINES)
    _choice("redirect_aim", s.redirect_aim, REDIRECT_AIMS)
    parse_ai(s.ai)
    if not isinstance(s.predict_kicks, bool):
        raise ConfigError(f"scenario {s.name!r}: predict_kicks must be true or false, got {s.predict_kicks!r}")
    if not isinstance(s.calibration, str):
        raise ConfigError(f"scenario {s.name!r}: calibration must be '', 'auto' or a file path, got {s.calibration!r}")
    plants = sorted(load_table("plants.toml"))
    if s.plant not in plants:
        raise ConfigError(f"scenario {s.name!r}: unknown plant profile {s.plant!r}; expected one of {plants}")
    if isinstance(s.plants, bool) or not isinstance(s.plants, int) or s.plants < 0:
        raise ConfigError(f"scenario {s.name!r}: plants must be an integer >= 0 (0: a new plant every trial), "
                          f"got {s.plants!r}")
    missing = [r for r in ATTACKER_ROLES if r not in s.attackers]
    if missing:
        raise ConfigError(f"scenario {s.name!r}: missing attacker roles {missing}; the plays need A, B and C")
    if not 1 <= s.trials <= MAX_TRIALS:
        raise ConfigError(f"scenario {s.name!r}: trials must be in [1, {MAX_TRIALS}], got {s.trials!r}")
    if s.seed < 0:
        raise ConfigError(f"scenario {s.name!r}: seed must be >= 0, got {s.seed!r}")
    for o in s.opponents:
        _choice("opponent kind", o.kind, OPPONENT_KINDS)
    spots = [(f"robot {k}", p) for k, p in s.attackers.items()] + [
        (f"opponent {i} ({o.kind})", o.start) for i, o in enumerate(s.opponents)]
    r = prof.radius
    for label, p in spots:
        if not fld.in_walls((p.x, p.y), margin=r):
            raise ConfigError(f"scenario {s.name!r}: {label} at ({p.x}, {p.y}) is outside the field "
                              f"{s.field_name} (|x| <= {fld.half_length + fld.boundary - r:.3f}, "
                              f"|y| <= {fld.half_width + fld.boundary - r:.3f})")
    for i in range(len(spots)):
        for j in range(i + 1, len(spots)):
            (la, a), (lb, b) = spots[i], spots[j]
            d = math.hypot(a.x - b.x, a.y - b.y)
            if d < 2 * r:
                raise ConfigError(f"scenario {s.name!r}: {la} and {lb} overlap ({d:.3f} m apart, "
                                  f"need >= {2 * r:.3f} m)")


def parse(data: dict, source: str = "<dict>") -> Scenario:
    """Build and validate a Scenario from a parsed TOML table."""
    known = {"name", "description", "field", "profile", "opponent_profile", "speed_limit", "vision",
             "b_control", "play", "positioning", "robots", "opponents", "speeds", "trials", "seed",
             "jitter", "timeout", "extra", "plant", "plants", "engine", "calibration", "redirect_aim", "ai",
             "predict_kicks"}
    unknown = set(data) - known
    if unknown:
        raise ConfigError(f"{source}: unknown keys {sorted(unknown)}; expected some of {sorted(known)}")
    try:
        robots = data["robots"]
        speeds = data["speeds"]
    except KeyError as exc:
        raise ConfigError(f"{source}: missing table [{exc.args[0]}]") from None
    if not isinstance(robots, dict):
        raise ConfigError(f"{source}: [robots] must be a table of A, B, C")
    unknown_roles = set(robots) - set(ATTACKER_ROLES)
    if unknown_roles:
        raise ConfigError(f"{source}: unknown robot roles {sorted(unknown_roles)}; expected A, B, C")
    if not isinstance(speeds, dict):
        raise ConfigError(f"{source}: [speeds] must be a table of pass, redirect, shot [m/s], got {speeds!r}")
    opp_list = data.get("opponents", [])
    if not isinstance(opp_list, list):
        raise ConfigError(f"{source}: opponents must be an array of tables ([[opponents]]), got {opp_list!r}")
    if not isinstance(data.get("extra", {}), dict):
        raise ConfigError(f"{source}: [extra] must be a table, got {data['extra']!r}")
    attackers = {k: _placement(f"robots.{k}", v) for k, v in robots.items()}
    opponents = []
    for i, o in enumerate(opp_list):
        if not isinstance(o, dict) or "kind" not in o:
            raise ConfigError(f"{source}: opponents[{i}] needs a kind, one of {list(OPPONENT_KINDS)}")
        kind = _choice(f"opponents[{i}].kind", o["kind"], OPPONENT_KINDS)
        opponents.append(OpponentSpec(kind, _placement(f"opponents[{i}]", {k: v for k, v in o.items() if k != "kind"})))
    for key in ("pass", "redirect", "shot"):
        if key not in speeds:
            raise ConfigError(f"{source}: [speeds] needs {key} [m/s]")
    speed_limit = data.get("speed_limit")
    trials = data.get("trials", 100)
    seed = data.get("seed", 0)
    for key, v in (("trials", trials), ("seed", seed)):
        if isinstance(v, bool) or not isinstance(v, int):
            raise ConfigError(f"{source}: {key} must be an integer, got {v!r}")
    s = Scenario(
        name=str(data.get("name", Path(source).stem)),
        description=str(data.get("description", "")),
        field_name=str(data.get("field", "f180-2006")),
        profile=str(data.get("profile", "cmrd2006")),
        opponent_profile=str(data.get("opponent_profile", data.get("profile", "cmrd2006"))),
        speed_limit=None if speed_limit is None else _num("speed_limit", speed_limit, positive=True),
        vision=str(data.get("vision", "realistic")),
        b_control=str(data.get("b_control", "perpendicular")),
        play=str(data.get("play", "auto")),
        positioning=str(data.get("positioning", "fixed")),
        attackers=attackers,
        opponents=tuple(opponents),
        speeds=Speeds(_num("speeds.pass", speeds["pass"], positive=True),
                      _num("speeds.redirect", speeds["redirect"], nonneg=True),
                      _num("speeds.shot", speeds["shot"], positive=True)),
        trials=trials,
        seed=seed,
        jitter=_num("jitter", data.get("jitter", 0.02), nonneg=True),
        timeout=_num("timeout", data.get("timeout", 10.0), positive=True),
        source=source,
        extra=dict(data.get("extra", {})),
        plant=str(data.get("plant", "exact")),
        plants=data.get("plants", 10),
        engine=str(data.get("engine", "mujoco")),
        calibration=str(data.get("calibration", "")),
        redirect_aim=str(data.get("redirect_aim", "spin")),
        ai=str(data.get("ai", "ours")),
        predict_kicks=data.get("predict_kicks", True),
    )
    validate(s)
    return s


def load_scenario(path: str | Path) -> Scenario:
    """Read a scenario TOML file, or a shipped one by name (e.g. 'experiment-1')."""
    p = Path(path)
    if not p.exists():
        shipped = resources.files("sslcombo.scenarios").joinpath(f"{path}.toml")
        if shipped.is_file():
            with shipped.open("rb") as fh:
                return parse(tomllib.load(fh), source=f"sslcombo/scenarios/{path}.toml")
        raise ConfigError(f"scenario file {str(path)!r} does not exist (and is not a shipped scenario; "
                          f"shipped: {shipped_names()})")
    if not p.is_file():
        raise ConfigError(f"scenario {str(p)!r} is not a file")
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"scenario file {str(p)!r} is not valid TOML: {exc}") from None
    except OSError as exc:
        raise ConfigError(f"cannot read scenario file {str(p)!r}: {exc.strerror}") from None
    return parse(data, source=str(p))


def shipped_names() -> list[str]:
    """Names of the scenarios shipped in the package."""
    root = resources.files("sslcombo.scenarios")
    return sorted(f.name[:-5] for f in root.iterdir() if f.name.endswith(".toml"))


def scenario_table(s: Scenario) -> dict:
    """``s`` as a TOML-like table that ``parse`` turns back into an equal Scenario (headings in
    degrees, which may round by an ulp: ``scenario_thetas`` keeps them exactly)."""

    def place(p: Placement) -> dict:
        d = {"x": p.x, "y": p.y}
        if p.theta is not None:
            d["theta_deg"] = math.degrees(p.theta)
        return d

    t = {
        "name": s.name, "description": s.description, "field": s.field_name, "profile": s.profile,
        "opponent_profile": s.opponent_profile, "vision": s.vision, "b_control": s.b_control,
        "play": s.play, "positioning": s.positioning,
        "robots": {k: place(p) for k, p in s.attackers.items()},
        "opponents": [{"kind": o.kind, **place(o.start)} for o in s.opponents],
        "speeds": {"pass": s.speeds.pass_, "redirect": s.speeds.redirect, "shot": s.speeds.shot},
        "trials": s.trials, "seed": s.seed, "jitter": s.jitter, "timeout": s.timeout,
        "extra": dict(s.extra), "plant": s.plant, "plants": s.plants, "engine": s.engine,
        "calibration": s.calibration, "redirect_aim": s.redirect_aim, "ai": s.ai,
    }
    if not s.predict_kicks:
        t["predict_kicks"] = False
    if s.speed_limit is not None:
        t["speed_limit"] = s.speed_limit
    return t


def scenario_thetas(s: Scenario) -> dict:
    """The start headings [rad] of ``s`` exactly (None: face the ball), for ``with_thetas``."""
    return {"attackers": {k: p.theta for k, p in s.attackers.items()},
            "opponents": [o.start.theta for o in s.opponents]}


def with_thetas(s: Scenario, thetas: dict) -> Scenario:
    """``s`` with the start headings of ``scenario_thetas`` (a table read back from JSON)."""
    att, opp = thetas.get("attackers"), thetas.get("opponents")
    if not isinstance(att, dict) or not isinstance(opp, list) or len(opp) != len(s.opponents):
        raise ConfigError(f"scenario headings must be {{'attackers': {{role: rad}}, 'opponents': "
                          f"[{len(s.opponents)} x rad]}}, got {thetas!r}")
    attackers = {k: replace(p, theta=att.get(k)) for k, p in s.attackers.items()}
    opponents = tuple(OpponentSpec(o.kind, replace(o.start, theta=th)) for o, th in zip(s.opponents, opp))
    return replace(s, attackers=attackers, opponents=opponents)
