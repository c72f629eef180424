"""A puppet description: a TOML file next to a URDF (format: README, "Puppet description").

The URDF gives the kinematics; the TOML the bus, one servo per actuated joint
(or the joint is listed as passive), servos outside the IK chain (`ik = false`),
default pins, the reference posture and the home pose. Every mistake raises
DescriptionError naming the file and the entry.

The returned model's joint ranges and velocity limits are narrowed to what the
servos allow (tighter `min`/`max`, the servo's own range, `velocity_limit`), so
the IK never plans what the hardware would clip; passive joints are held at
their reference angle.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

import hw
import ik

TOP_KEYS = {
    "base", "name", "urdf", "bus", "servo", "pins", "passive", "reference", "home", "collision",
    "coupling", "balance", "obstacle", "floating_base", "priority", "style",
}  # fmt: skip
BALANCE_KEYS = {"enabled", "support", "margin"}
COUPLING_KEYS = {"joint", "master", "ratio", "offset"}
COLLISION_KEYS = {"enabled", "margin", "exclude", "shape"}
SHAPE_KEYS = {"link", "kind", "radius", "length", "size", "xyz", "rpy"}
OBSTACLE_KEYS = SHAPE_KEYS - {"link"} | {"name"}
SERVO_KEYS = {
    "joint",
    "id",
    "model",
    "offset",
    "direction",
    "min",
    "max",
    "velocity_limit",
    "acceleration_limit",
    "settings",
    "ik",
}
BUS_KEYS = {"port", "baudrate", "protocol"}


class DescriptionError(ValueError):
    """A puppet description that cannot work; the message names the file and the entry."""


@dataclass(frozen=True)
class BusConfig:
    """port: a device path or "sim"; baudrate (bps); protocol 1.0 or 2.0."""

    port: str = "sim"
    baudrate: int = 1_000_000
    protocol: float = 2.0


@dataclass(frozen=True)
class CollisionConfig:
    """The [collision] table: self-collision on or off, the margin (m) inside which
    pairs are watched, and link pairs never to check (beside those ik leaves out)."""

    enabled: bool = False
    margin: float = 0.01
    exclude: tuple[tuple[str, str], ...] = ()
    shapes: tuple[ik.Shape, ...] = ()  # [[collision.shape]]: replace a link's


@dataclass(frozen=True)
class BalanceConfig:
    """The [balance] table: the CoM kept over the `support` links' footprints, `margin`
    (m) inside their hull, for the UIs and every command (ik.PinDragSolver.balance)."""

    enabled: bool = False
    support: tuple[str, ...] = ()
    margin: float = 0.01


@dataclass(frozen=True)
class Coupling:
    """A [[coupling]] entry: q[joint] = ratio * q[master] + offset (rad or m), held by
    the solver above every task (ik.PinDragSolver.couple)."""

    joint: str
    master: str
    ratio: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True)
class Puppet:
    """A loaded puppet. home and reference are q (rad, model.joint_names order);
    `direct` names the servos outside the IK chain (driven directly by joint name),
    `direct_home` their home angles."""

    name: str
    path: Path
    model: ik.Model
    servos: list[hw.ServoSpec]
    bus: BusConfig
    home: np.ndarray
    reference: np.ndarray
    default_pins: tuple[str, ...] = ()
    passive: tuple[str, ...] = ()
    direct: tuple[str, ...] = ()
    direct_home: dict[str, float] = field(default_factory=dict)
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    couplings: tuple[Coupling, ...] = ()
    balance: BalanceConfig = field(default_factory=BalanceConfig)
    obstacles: tuple[ik.Obstacle, ...] = ()  # [[obstacle]]: fixed shapes, world frame
    priority: str = "drag_first"  # the solver's priority mode to start with
    style: Path | None = None  # a style file (ik.StyleModel) for what drags leave free

    def self_collision(self, self_pairs: bool = True) -> ik.collision.SelfCollision:
        """The model's watched pairs as this description refines them: its home pose,
        its exclusions, and its shapes ([[collision.shape]]), which replace the
        URDF's shapes of the links they name; and every link shape with each of its
        obstacles. self_pairs=False: the obstacle pairs only."""
        return self.model.self_collision(
            exclude=self.collision.exclude, home=self.home, shapes=self.collision_shapes,
            obstacles=self.obstacles, self_pairs=self_pairs,
        )  # fmt: skip

    @property
    def collision_shapes(self) -> tuple[ik.Shape, ...]:
        """The URDF's shapes, less those of the links this description gives shapes."""
        own = self.collision.shapes
        described = {shape.link for shape in own}
        return tuple(s for s in self.model.shapes if s.link not in described) + own

    def servo(self, joint: str) -> hw.ServoSpec:
        for spec in self.servos:
            if spec.joint == joint:
                return spec
        raise DescriptionError(f"{self.path}: no servo drives joint {joint!r}")


def bundled() -> list[str]:
    """Names of the puppets that ship with the package."""
    folder = resources.files("puppet") / "models"
    return sorted(
        p.name[:-5]
        for p in folder.iterdir()
        if p.name.endswith(".toml") and not p.name.endswith((".keyframes.toml", ".show.toml"))
    )


def is_bundled(puppet: Puppet) -> bool:
    """Whether `puppet` is one of the package's own (its description in the package)."""
    folder = Path(str(resources.files("puppet") / "models")).resolve()
    return puppet.path.resolve().parent == folder


def locate(path_or_name: str | Path) -> Path:
    """A description's path: an existing file, or the name of a bundled puppet."""
    candidate = Path(path_or_name)
    if candidate.is_file():
        return candidate
    name = str(path_or_name)
    if name in bundled():
        return Path(str(resources.files("puppet") / "models" / f"{name}.toml"))
    raise DescriptionError(
        f"no puppet {name!r}: no such file, and the bundled puppets are {', '.join(bundled())}"
    )


def load(path_or_name: str | Path = "marionette") -> Puppet:
    """Load and validate a puppet description (a path, or a bundled puppet's name)."""
    path = locate(path_or_name)
    return _Loader(path, _read_based(path, ())).puppet()


PATH_KEYS = ("urdf", "style")  # file names, relative to the description that gives them


def read_toml(path: Path) -> dict[str, Any]:
    """The TOML file at `path` as a table; DescriptionError naming the file if it is
    not TOML or cannot be read."""
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as error:
        raise DescriptionError(f"{path}: invalid TOML: {error}") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DescriptionError(f"{path}: cannot read it: {error}") from None


def _read_based(path: Path, seen: tuple[Path, ...]) -> dict[str, Any]:
    """The description at `path`, on top of its `base` (another description, by path
    relative to it or a bundled name): each top-level key it gives replaces the
    base's whole (a table, or every entry of an array of tables). The base's file
    names stay relative to the base."""
    data = read_toml(path)
    base = data.pop("base", None)
    if base is None:
        return data
    if not isinstance(base, str):
        raise DescriptionError(f"{path}: top level: 'base' must be a string, not {_kind(base)}")
    relative = path.parent / base
    base_path = locate(relative if relative.is_file() else base)
    if base_path.resolve() in seen + (path.resolve(),):
        raise DescriptionError(f"{path}: top level: 'base' {base!r} comes back to this file")
    under = _read_based(base_path, seen + (path.resolve(),))
    for key in PATH_KEYS:
        if isinstance(under.get(key), str) and (base_path.parent / under[key]).exists():
            under[key] = str((base_path.parent / under[key]).resolve())
    return under | data


def _kind(value: Any) -> str:
    return {
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        str: "a string",
        list: "a list",
        dict: "a table",
    }.get(type(value), type(value).__name__)


class _Loader:
    """Turns the parsed TOML into a Puppet, one checked entry at a time."""

    def __init__(self, path: Path, data: dict[str, Any]) -> None:
        self.path, self.data = path, data

    def fail(self, where: str, message: str) -> DescriptionError:
        return DescriptionError(f"{self.path}: {where}: {message}")

    def get(
        self,
        table: dict,
        key: str,
        types: tuple[type, ...],
        where: str,
        default: Any = None,
        required: bool = False,
    ) -> Any:
        if key not in table:
            if required:
                raise self.fail(where, f"'{key}' is missing")
            return default
        value = table[key]
        if isinstance(value, bool) and bool not in types or not isinstance(value, types):
            wanted = " or ".join(_kind(t()) for t in types)
            raise self.fail(where, f"'{key}' must be {wanted}, not {_kind(value)} {value!r}")
        return value

    def unknown(self, table: dict, allowed: set[str], where: str) -> None:
        extra = sorted(set(table) - allowed)
        if extra:
            raise self.fail(
                where, f"unknown key '{extra[0]}' (allowed: {', '.join(sorted(allowed))})"
            )

    def puppet(self) -> Puppet:
        data = self.data
        self.unknown(data, TOP_KEYS, "top level")
        name = self.get(data, "name", (str,), "top level", required=True)
        model = self._model()
        bus = self._bus()
        entries = self.get(data, "servo", (list,), "top level", required=True)
        servos, direct = self._servos(entries, model, bus)
        passive = tuple(self.get(data, "passive", (list,), "top level", default=[]))
        self._check_coverage(model, servos, passive)
        servos = self._narrow(model, servos)
        reference, _ = self._pose("reference", model, servos, direct)
        home, direct_home = self._pose("home", model, servos, direct)
        if model.floating_base:  # it starts standing where home puts it
            if "base_z" not in self.get(data, "home", (dict,), "top level", default={}):
                home[2] -= _lowest_point(model, home)
            reference[:6] = home[:6]
        for joint in passive:
            i = model.joint_index(joint)
            model.lower[i] = model.upper[i] = reference[i]
        pins = tuple(self._pins(model))
        return Puppet(
            name,
            self.path,
            model,
            servos,
            bus,
            home,
            reference,
            pins,
            passive,
            tuple(direct),
            direct_home,
            self._collision(model),
            self._couplings(model),
            self._balance(model),
            self._obstacles(model),
            self._priority(),
            self._style(model),
        )

    def _style(self, model: ik.Model) -> Path | None:
        name = self.get(self.data, "style", (str,), "top level", default=None)
        if name is None:
            return None
        path = style_path(name, self.path.parent)
        try:
            style = ik.StyleModel.load(path)
        except ik.StyleError as error:
            raise self.fail("style", str(error)) from None
        missing = [j for j in style.joint_names if j not in model.joint_names]
        if missing:
            raise self.fail("style", f"{path}: joint {missing[0]!r} is not in the URDF")
        return path

    def _priority(self) -> str:
        mode = self.get(self.data, "priority", (str,), "top level", default="drag_first")
        if mode not in ik.solver.PRIORITIES:
            allowed = " or ".join(ik.solver.PRIORITIES)
            raise self.fail("priority", f"must be {allowed}, not {mode!r}")
        return mode

    def _collision(self, model: ik.Model) -> CollisionConfig:
        table = self.get(self.data, "collision", (dict,), "top level", default={})
        self.unknown(table, COLLISION_KEYS, "[collision]")
        enabled = self.get(table, "enabled", (bool,), "[collision]", False)
        margin = float(self.get(table, "margin", (int, float), "[collision]", 0.01))
        if not 0.0 < margin <= 0.05:
            raise self.fail("[collision]", f"margin must be > 0 and at most 0.05 m, not {margin}")
        pairs = self.get(table, "exclude", (list,), "[collision]", default=[])
        exclude = []
        for k, pair in enumerate(pairs, start=1):
            if not (isinstance(pair, list) and len(pair) == 2):
                raise self.fail("[collision]", f"exclude #{k} must be two link names, not {pair!r}")
            for link in pair:
                if link not in model.link_names:
                    raise self.fail(
                        "[collision]", f"exclude #{k}: {link!r} is not a link of {model.name!r}"
                    )
            exclude.append((pair[0], pair[1]))
        entries = self.get(table, "shape", (list,), "[collision]", default=[])
        shapes = tuple(self._shape(entry, k, model) for k, entry in enumerate(entries, start=1))
        return CollisionConfig(enabled, margin, tuple(exclude), shapes)

    def _shape(self, entry, k: int, model: ik.Model) -> ik.Shape:
        """One [[collision.shape]]: link, kind (sphere: radius; capsule: radius and
        length along its z; box: size), and its pose in the link frame (xyz m, rpy
        rad as in URDF)."""
        where = f"[[collision.shape]] #{k}"
        if not isinstance(entry, dict):
            raise self.fail(where, f"must be a table, not {_kind(entry)} {entry!r}")
        self.unknown(entry, SHAPE_KEYS, where)
        link = self.get(entry, "link", (str,), where, required=True)
        if link not in model.link_names:
            raise self.fail(where, f"{link!r} is not a link of {model.name!r}")
        return self._geometry(entry, link, where)

    def _obstacles(self, model: ik.Model) -> tuple[ik.Obstacle, ...]:
        """The [[obstacle]] entries: name, then as [[collision.shape]] (kind, size,
        radius, length), its pose xyz (m) and rpy (rad) in the world frame."""
        out, names = [], set(model.link_names)
        for where, entry in self._tables("obstacle", OBSTACLE_KEYS):
            name = self.get(entry, "name", (str,), where, required=True)
            if not name.strip():
                raise self.fail(where, "'name' must not be empty")
            if name in names:
                whose = "a link's" if name in model.link_names else "another obstacle's"
                raise self.fail(where, f"'name' {name!r} is {whose}")
            names.add(name)
            out.append(ik.Obstacle(self._geometry(entry, name, where)))
        return tuple(out)

    def _tables(self, key: str, allowed: set[str]):
        """("[[key]] #k", entry) of each top-level [[key]] entry, each a table with
        no keys but `allowed`."""
        entries = self.get(self.data, key, (list,), "top level", default=[])
        for k, entry in enumerate(entries, start=1):
            where = f"[[{key}]] #{k}"
            if not isinstance(entry, dict):
                raise self.fail(where, f"must be a table, not {_kind(entry)} {entry!r}")
            self.unknown(entry, allowed, where)
            yield where, entry

    def _geometry(self, entry: dict, owner: str, where: str) -> ik.Shape:
        """The shape an entry gives (kind, size, radius, length, xyz, rpy), on `owner`."""
        kind = self.get(entry, "kind", (str,), where, required=True)
        if kind not in ("sphere", "capsule", "box"):
            raise self.fail(where, f"kind must be sphere, capsule or box, not {kind!r}")
        needed = {"sphere": ("radius",), "capsule": ("radius", "length"), "box": ("size",)}
        for key in {"radius", "length", "size"} - set(needed[kind]):
            if key in entry:
                raise self.fail(where, f"a {kind} takes {', '.join(needed[kind])}, not '{key}'")
        origin = np.eye(4)
        origin[:3, 3] = self._triple(entry, "xyz", where, positive=False)
        rpy = self._triple(entry, "rpy", where, positive=False)
        origin[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()  # URDF's fixed axes
        if kind == "box":
            return ik.Shape.box(owner, self._triple(entry, "size", where), origin)
        radius = self._length(entry, "radius", where)
        if kind == "sphere":
            return ik.Shape.sphere(owner, radius, origin)
        half_length = self._length(entry, "length", where) / 2
        return ik.Shape.capsule(owner, radius, half_length, origin)

    def _length(self, entry: dict, key: str, where: str) -> float:
        value = float(self.get(entry, key, (int, float), where, required=True))
        if not 0.0 < value <= 10.0:
            raise self.fail(where, f"'{key}' must be > 0 and at most 10 m, not {value}")
        return value

    def _triple(self, entry: dict, key: str, where: str, positive: bool = True) -> np.ndarray:
        value = self.get(entry, key, (list,), where, required=positive, default=[0, 0, 0])
        if len(value) != 3 or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        ):
            raise self.fail(where, f"'{key}' must be three numbers, not {value!r}")
        out = np.array(value, float)
        if not np.all(np.isfinite(out)) or (positive and not np.all((out > 0) & (out <= 10))):
            limits = "each > 0 and at most 10 m" if positive else "finite"
            raise self.fail(where, f"'{key}' must be {limits}, not {value!r}")
        return out

    def _model(self) -> ik.Model:
        urdf = self.get(self.data, "urdf", (str,), "top level", required=True)
        source = (self.path.parent / urdf).resolve()
        if not source.is_file():
            raise self.fail("urdf", f"{urdf!r} does not exist (looked for {source})")
        floating = self.get(self.data, "floating_base", (bool,), "top level", default=False)
        try:
            return ik.load_urdf(source, floating_base=floating)
        except ik.ModelError as error:
            raise self.fail("urdf", str(error)) from None

    def _bus(self) -> BusConfig:
        table = self.get(self.data, "bus", (dict,), "top level", default={})
        self.unknown(table, BUS_KEYS, "[bus]")
        port = self.get(table, "port", (str,), "[bus]", "sim")
        baudrate = self.get(table, "baudrate", (int,), "[bus]", 1_000_000)
        protocol = float(self.get(table, "protocol", (int, float), "[bus]", 2.0))
        if protocol not in (1.0, 2.0) or baudrate <= 0:
            raise self.fail(
                "[bus]",
                f"protocol must be 1.0 or 2.0 and baudrate > 0, not {protocol} and {baudrate}",
            )
        return BusConfig(port, baudrate, protocol)

    def _servos(self, entries: list, model: ik.Model, bus: BusConfig):
        servos: list[hw.ServoSpec] = []
        direct: list[str] = []
        seen_ids: dict[int, str] = {}
        for k, entry in enumerate(entries, start=1):
            where = f"servo #{k}"
            if not isinstance(entry, dict):
                raise self.fail(where, f"must be a table, not {_kind(entry)}")
            self.unknown(entry, SERVO_KEYS, where)
            joint = self.get(entry, "joint", (str,), where, required=True)
            where = f"servo #{k} (joint {joint!r})"
            in_ik = self.get(entry, "ik", (bool,), where, True)
            known = joint in model.joint_names
            if in_ik and not known:
                raise self.fail(
                    where,
                    f"the URDF {model.name!r} has no actuated joint {joint!r} "
                    "(a servo outside the IK chain needs ik = false)",
                )
            if not in_ik and known:
                raise self.fail(
                    where,
                    "the joint is in the URDF, so it is part of the IK chain; drop ik = false",
                )
            if joint in [s.joint for s in servos]:
                raise self.fail(where, "a second servo for the same joint")
            spec = self._spec(entry, joint, where)
            if not spec.servo.supports_baudrate(bus.baudrate):
                raise self.fail(
                    where,
                    f"the {spec.model} cannot run at {bus.baudrate} bps (the [bus] baudrate)",
                )
            if spec.servo.protocol != bus.protocol:
                raise self.fail(
                    where,
                    f"the {spec.model} speaks Protocol {spec.servo.protocol}, "
                    f"the bus {bus.protocol}",
                )
            if spec.id in seen_ids:
                raise self.fail(
                    where, f"ID {spec.id} is also the ID of joint {seen_ids[spec.id]!r}"
                )
            seen_ids[spec.id] = joint
            servos.append(spec)
            if not in_ik:
                direct.append(joint)
        return servos, direct

    def _spec(self, entry: dict, joint: str, where: str) -> hw.ServoSpec:
        number = (int, float)
        settings = self.get(entry, "settings", (dict,), where, None)
        try:
            return hw.ServoSpec(
                joint=joint,
                id=self.get(entry, "id", (int,), where, required=True),
                model=self.get(entry, "model", (str,), where, required=True),
                offset=self.get(entry, "offset", (int,), where),
                direction=self.get(entry, "direction", (int,), where, 1),
                min_angle=_float(self.get(entry, "min", number, where)),
                max_angle=_float(self.get(entry, "max", number, where)),
                velocity_limit=_float(self.get(entry, "velocity_limit", number, where)),
                acceleration_limit=_float(self.get(entry, "acceleration_limit", number, where)),
                settings=settings,
            )
        except hw.SpecError as error:
            raise self.fail(where, str(error).removeprefix(f"joint {joint!r}: ")) from None

    def _check_coverage(self, model: ik.Model, servos: list[hw.ServoSpec], passive) -> None:
        driven = {spec.joint for spec in servos}
        for joint in passive:
            if not isinstance(joint, str) or joint not in model.joint_names:
                raise self.fail("passive", f"{joint!r} is not an actuated joint of the URDF")
            if joint in driven:
                raise self.fail("passive", f"joint {joint!r} has a servo, so it is not passive")
        for joint in model.joint_names:
            if joint not in driven and joint not in passive and joint not in ik.BASE_COORDS:
                raise self.fail(
                    "servo",
                    f"actuated joint {joint!r} has no servo "
                    "(list it in passive = [...] if it has none on purpose)",
                )

    def _pose(self, key: str, model: ik.Model, servos: list[hw.ServoSpec], direct: list[str]):
        table = self.get(self.data, key, (dict,), "top level", default={})
        q = np.clip(np.zeros(model.nq), model.lower, model.upper)
        direct_angles = {
            joint: float(np.clip(0.0, *self._direct_range(servos, joint))) for joint in direct
        }
        for joint, value in table.items():
            where = f"[{key}] {joint}"
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise self.fail(where, f"must be an angle in rad, not {_kind(value)} {value!r}")
            if joint in direct:
                low, high = self._direct_range(servos, joint)
                direct_angles[joint] = self._within(where, float(value), low, high)
                continue
            if joint not in model.joint_names:
                raise self.fail(where, f"no joint {joint!r} in the URDF or the servos")
            i = model.joint_index(joint)
            q[i] = self._within(where, float(value), model.lower[i], model.upper[i])
        return q, direct_angles

    def _within(self, where: str, value: float, low: float, high: float) -> float:
        if not low - 1e-9 <= value <= high + 1e-9:
            raise self.fail(
                where, f"{value} rad is outside the joint's range [{low:.4f}, {high:.4f}]"
            )
        return value

    @staticmethod
    def _direct_range(servos: list[hw.ServoSpec], joint: str) -> tuple[float, float]:
        return next(spec.angle_range for spec in servos if spec.joint == joint)

    def _narrow(self, model: ik.Model, servos: list[hw.ServoSpec]) -> list[hw.ServoSpec]:
        """Joint ranges and velocity limits: the URDF's, narrowed to the servos'; and
        each servo's velocity limit narrowed to its joint's, so that hw caps every step
        at the tighter of the two. The servos' own ranges (their EEPROM limits) stay
        as the description gives them: a joint pushed past its URDF range by hand
        must be able to come back at its speed, not jump to the range's end."""
        narrowed = []
        for spec in servos:
            if spec.joint not in model.joint_names:
                narrowed.append(spec)
                continue
            i = model.joint_index(spec.joint)
            low, high = spec.angle_range
            model.lower[i] = max(model.lower[i], low)
            model.upper[i] = min(model.upper[i], high)
            if model.lower[i] > model.upper[i]:
                raise self.fail(
                    f"servo (joint {spec.joint!r})", "its range and the URDF's do not overlap"
                )
            model.velocity_limit[i] = min(model.velocity_limit[i], spec.speed_limit)
            speed = float(model.velocity_limit[i])
            narrowed.append(dataclasses.replace(spec, velocity_limit=speed))
        return narrowed

    def _couplings(self, model: ik.Model) -> tuple[Coupling, ...]:
        out, coupled = [], set()
        for where, entry in self._tables("coupling", COUPLING_KEYS):
            names = [
                self.get(entry, key, (str,), where, required=True) for key in ("joint", "master")
            ]
            for key, name in zip(("joint", "master"), names, strict=True):
                if name not in model.joint_names:
                    raise self.fail(
                        where, f"{key} {name!r} is not a joint of the URDF {model.name!r}"
                    )
            joint, master = names
            if joint == master or joint in coupled:
                why = "is coupled to itself" if joint == master else "is coupled twice"
                raise self.fail(where, f"joint {joint!r} {why}")
            ratio, offset = (
                float(self.get(entry, key, (int, float), where, default=value))
                for key, value in (("ratio", 1.0), ("offset", 0.0))
            )
            for key, value in (("ratio", ratio), ("offset", offset)):
                if not np.isfinite(value):
                    raise self.fail(where, f"'{key}' must be a finite number, not {value!r}")
            coupled.add(joint)
            out.append(Coupling(joint, master, ratio, offset))
        return tuple(out)

    def _balance(self, model: ik.Model) -> BalanceConfig:
        table = self.get(self.data, "balance", (dict,), "top level", default={})
        self.unknown(table, BALANCE_KEYS, "[balance]")
        enabled = self.get(table, "enabled", (bool,), "[balance]", default=False)
        support = self.get(table, "support", (list,), "[balance]", default=[])
        margin = float(self.get(table, "margin", (int, float), "[balance]", default=0.01))
        for link in support:
            if not isinstance(link, str) or link not in model.link_names:
                raise self.fail("[balance]", f"support {link!r} is not a link of the URDF")
        if enabled and not support:
            raise self.fail("[balance]", "'support' must name the links it stands on")
        if not (np.isfinite(margin) and 0 <= margin <= 0.1):
            raise self.fail("[balance]", f"'margin' must be in [0, 0.1] m, not {margin!r}")
        config = BalanceConfig(enabled, tuple(support), margin)
        if enabled:  # a support without shapes, a model without mass: said now
            try:
                ik.PinDragSolver(model, compiled=False).balance(config.support, margin)
            except ValueError as error:
                raise self.fail("[balance]", str(error)) from None
        return config

    def _pins(self, model: ik.Model) -> list[str]:
        pins = self.get(self.data, "pins", (list,), "top level", default=[])
        for link in pins:
            if not isinstance(link, str) or link not in model.link_names:
                raise self.fail("pins", f"{link!r} is not a link of the URDF {model.name!r}")
        return pins


def style_path(name: str | Path, folder: Path | None = None) -> Path:
    """A style file by path (relative to `folder`, a description's), or a bundled one
    by name ("marionette-wave": puppet/models/marionette-wave.style)."""
    path = Path(name)
    if folder is not None and not path.is_absolute():
        path = folder / path
    if not path.exists() and Path(name).parent == Path("."):
        bundled = Path(str(resources.files("puppet") / "models")) / f"{Path(name).stem}.style"
        if bundled.exists():
            return bundled
    return path


def _lowest_point(model: ik.Model, q: np.ndarray) -> float:
    """The lowest z (world, m) of the model's shapes at q: a box's lowest corner, a
    sphere's or capsule's core less its radius (0 with no shapes)."""
    kin = model.kinematics(q)
    lowest = np.inf
    for shape in model.shapes:
        pose = kin.pose(model.link_index(shape.link)) @ shape.origin
        reach = np.abs(pose[2, :3]) @ shape.half  # the core's half height along world z
        lowest = min(lowest, pose[2, 3] - reach - shape.radius)
    return float(lowest) if np.isfinite(lowest) else 0.0


def _float(value: int | float | None) -> float | None:
    return None if value is None else float(value)
