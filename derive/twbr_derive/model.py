"""The modelling vocabulary: a model is declared in the terms of the paper's Section 3.

A model file builds a :class:`Model` by declaring

* parameters (name, SI unit, default, meaning),
* generalized coordinates ``q`` (12) and their velocities ``q̇``,
* rigid bodies: mass, centroid position ``r(q)`` (1)–(5), orientation ``R(q)`` giving the
  angular velocity (6), and principal inertias (7),
* potentials (10)–(11), the dissipation function ``D`` (15), the inputs and the input map
  ``E(q)`` (16), the nonholonomic constraints ``A(q) q̇ = 0`` (17)–(18), and the independent
  quasi-velocities ``q̇r`` (22) as linear functions of ``q̇``,
* optionally, the equation numbers of a source (a paper) that the derived functions
  transcribe (``mdl.equations``), for the IR and the generated code's docs.

Nothing in here knows about a particular robot. Everything from ``T, U, D, E, A`` onward
(M, V, S, m, f, SE) is derived in :mod:`twbr_derive.lagrange` and :mod:`twbr_derive.routh`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import cast

import casadi as ca

Scalar = ca.SX | float
"""A symbolic expression or a number (ints are accepted as numbers)."""

NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")

RUST_KEYWORDS = frozenset(
    # strict (2021 edition)
    [
        "as",
        "async",
        "await",
        "break",
        "const",
        "continue",
        "crate",
        "dyn",
        "else",
        "enum",
        "extern",
        "false",
        "fn",
        "for",
        "if",
        "impl",
        "in",
        "let",
        "loop",
        "match",
        "mod",
        "move",
        "mut",
        "pub",
        "ref",
        "return",
        "self",
        "static",
        "struct",
        "super",
        "trait",
        "true",
        "type",
        "unsafe",
        "use",
        "where",
        "while",
        "abstract",
        "become",
        "box",
        "do",
        "final",
        "macro",
        "override",
        "priv",
        "typeof",
        "unsized",
        "virtual",
        "yield",
        "try",
        "gen",
    ]
)
"""Lower-case Rust keywords: none can be a generated identifier."""

GENERATED_NAMES = frozenset(["q", "qr_dot", "p", "u", "out", "_q", "_p", "_qr_dot"])
"""Argument and local names of the generated functions (codegen/src/emit.rs)."""

CRATE_ROOT_NAMES = frozenset(
    [
        "generated",
        "info",
        "model",
        "state_derivative",
        "linearize_fd",
        "parameter_jacobian_fd",
        "residual",
    ]
)
"""Items of the twbr-model crate root that a model module (named after the model) would
collide with."""

DERIVED_FUNCTIONS = (
    "mass_matrix",
    "forces",
    "input_matrix",
    "velocity_map",
    "energy",
    "residual_jacobian",
    "velocity_jacobian",
    "parameter_jacobian",
)
"""The functions of the IR, in its order: the names ``Model.equations`` accepts."""

TEMPORARY_RE = re.compile(r"^t[0-9]+$")  # tape temporaries t0, t1, … of the generated code


def identifier_problem(name: str, model_name: bool = False) -> str | None:
    """Why ``name`` cannot become a Rust identifier of the generated code, or None."""
    if not NAME_RE.match(name):
        return f"name {name!r} must be lower_snake_case"
    if name in RUST_KEYWORDS:
        return f"name {name!r} is a Rust keyword"
    if name in GENERATED_NAMES or TEMPORARY_RE.match(name):
        return f"name {name!r} is used by the generated code"
    if model_name and name in CRATE_ROOT_NAMES:
        return f"name {name!r} is used by the generated code (an item of the twbr-model crate)"
    return None


def equation_problem(function: str, numbers: object) -> str | None:
    """Why ``numbers`` cannot be the equation numbers of ``function``, or None."""
    if function not in DERIVED_FUNCTIONS:
        return f"{function!r} is not a derived function (one of {', '.join(DERIVED_FUNCTIONS)})"
    if not isinstance(numbers, str) or not numbers.strip():
        return f"{function}: the equation numbers must be a non-empty string, got {numbers!r}"
    if numbers != numbers.strip() or not numbers.isprintable():
        return (
            f"{function}: the equation numbers {numbers!r} must be one line, without outer spaces"
        )
    return None


UNIT_RE = re.compile(r"^(1|[A-Za-z]+(\^-?[0-9]+)?([*/][A-Za-z]+(\^-?[0-9]+)?)*)$")


class ModelError(Exception):
    """A mistake in a model declaration; the message names the model file and the item."""

    def __init__(self, model: str, item: str, problem: str) -> None:
        super().__init__(f"model {model}: {item}: {problem}")
        self.model = model
        self.item = item
        self.problem = problem


@dataclass(frozen=True)
class Quantity:
    """A named scalar of a model: a coordinate, a velocity, an input or a parameter."""

    name: str
    unit: str
    meaning: str
    latex: str
    symbol: ca.SX
    default: float | None = None
    positive: bool = False


@dataclass(frozen=True)
class Body:
    """A rigid body: centroid position r(q) in the fixed frame, orientation R(q), inertias."""

    name: str
    mass: ca.SX
    position: ca.SX  # 3×1, in {OXYZ}
    rotations: tuple[tuple[str, ca.SX], ...]  # R = R_1(a_1) R_2(a_2) …, body frame → {OXYZ}
    inertia: tuple[ca.SX, ca.SX, ca.SX]  # principal Jxx, Jyy, Jzz in the body frame (7)
    # The body it hangs from in a kinematic tree (articulated.py); None: a base body.
    parent: str | None = None


AXES = ("x", "y", "z")


@dataclass(frozen=True)
class RollingDisc:
    """A body that is a disc of ``radius`` about its body-frame ``axle`` axis, rolling
    without slip on the horizontal ground (its constraint rows are derived in
    :mod:`twbr_derive.contact`)."""

    body: str
    radius: ca.SX
    axle: str


SHAPE_DIMS: dict[str, tuple[str, ...]] = {
    "box": ("side along x", "side along y", "side along z"),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
}
"""The drawing shapes of ``Model.shape`` and the dimensions each takes, in order."""

COLOUR_RE = re.compile(r"^#[0-9a-f]{6}$")
CARGO_FEATURE_RE = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
"""A Cargo feature name a model may be gated by (``Model.cargo_feature``): kebab-case."""


@dataclass(frozen=True)
class Shape:
    """How a body is drawn (never part of the equations): a box, cylinder or sphere of
    ``dims`` centred on its centroid in its body frame, a cylinder along ``axis``."""

    body: str
    kind: str
    dims: tuple[ca.SX, ...]
    axis: str
    colour: str | None


def elementary_rotation(axis: str, angle: ca.SX) -> ca.SX:
    """The rotation matrix by ``angle`` about the fixed ``axis`` ('x', 'y' or 'z')."""
    c, s = ca.cos(angle), ca.sin(angle)
    if axis == "x":
        return ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, c, -s), ca.horzcat(0, s, c))
    if axis == "y":
        return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))
    return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))


def chain_rotation(rotations: Sequence[tuple[str, ca.SX]]) -> ca.SX:
    """R = R_1(a_1)·R_2(a_2)·… of a chain of elementary rotations (6)."""
    rot = ca.SX.eye(3)
    for axis, angle in rotations:
        rot = rot @ elementary_rotation(axis, angle)
    return rot


@dataclass
class Model:
    """A mechanical model under construction. See the module docstring."""

    name: str
    title: str
    source: str = ""
    description: str = ""
    parameters: list[Quantity] = field(default_factory=list)
    coordinates: list[Quantity] = field(default_factory=list)
    velocities: list[Quantity] = field(default_factory=list)
    quasi_velocities: list[Quantity] = field(default_factory=list)
    quasi_velocity_definitions: list[ca.SX] = field(default_factory=list)
    inputs: list[Quantity] = field(default_factory=list)
    bodies: list[Body] = field(default_factory=list)
    potentials: list[tuple[str, ca.SX]] = field(default_factory=list)
    gravity_accel: ca.SX | None = None
    dissipation_function: ca.SX | None = None
    input_matrix: ca.SX | None = None
    constraint_matrix: ca.SX | None = None
    rolling_discs: list[RollingDisc] = field(default_factory=list)
    shapes: list[Shape] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    equation_numbers: dict[str, str] = field(default_factory=dict)
    # The non-default Cargo feature of twbr-model that compiles this model in (None: always).
    feature: str | None = None
    # Set by the derivation (contact.with_rolling_constraints), never by a model file: why a
    # typed A disagrees with the rolling discs (then the contact forces are not derived).
    rolling_mismatch: str | None = None

    def __post_init__(self) -> None:
        problem = identifier_problem(self.name, model_name=True)
        if problem is not None:
            raise ModelError(self.name, "name", problem)

    # -- declarations -------------------------------------------------------------------------

    def _check_new(self, item: str, name: str, unit: str, quasi: bool = False) -> None:
        problem = identifier_problem(name)
        if problem is not None:
            raise ModelError(self.name, item, problem)
        # A quasi-velocity may share its name with the velocity it equals (alpha_dot).
        pool = self.quasi_velocities if quasi else self.all_quantities()
        taken = {q.name for q in pool}
        if name in taken:
            raise ModelError(self.name, item, f"name {name!r} is declared twice")
        if not unit or not UNIT_RE.match(unit):
            raise ModelError(
                self.name, item, f"unit {unit!r} must be SI like 'kg*m^2' or 'N*m/rad' or '1'"
            )

    def parameter(
        self,
        name: str,
        unit: str,
        default: float | None,
        meaning: str,
        latex: str,
        positive: bool = False,
    ) -> ca.SX:
        """Declares a parameter with its SI unit, default value and one-line meaning."""
        item = f"parameter {name}"
        self._check_new(item, name, unit)
        if default is None:
            raise ModelError(self.name, item, "has no default value")
        if not isinstance(default, (int, float)) or not math.isfinite(default):
            raise ModelError(self.name, item, f"default {default!r} is not a finite number")
        if positive and default <= 0:
            raise ModelError(self.name, item, f"must be positive, default is {default}")
        if not meaning:
            raise ModelError(self.name, item, "has no meaning text")
        sym = ca.SX.sym(name)
        self.parameters.append(Quantity(name, unit, meaning, latex, sym, float(default), positive))
        return sym

    def inertias(
        self, part: str, what: str, latex_part: str, values: tuple[float, ...], shape: str
    ) -> tuple[ca.SX, ca.SX, ca.SX]:
        """Declares the principal inertias ``j_<part>xx``, ``yy``, ``zz`` (7) of ``what``,
        with defaults ``values`` computed for the named ``shape``."""
        jxx, jyy, jzz = (
            self.parameter(
                f"j_{part}{a}",
                "kg*m^2",
                v,
                f"inertia of {what} about its {a[0]} axis ({shape})",
                f"J_{{{latex_part} {a}}}",
            )
            for a, v in zip(("xx", "yy", "zz"), values, strict=True)
        )
        return jxx, jyy, jzz

    def coordinate(self, name: str, unit: str, meaning: str, latex: str) -> ca.SX:
        """Declares a generalized coordinate (12); its velocity is ``name + '_dot'``."""
        item = f"coordinate {name}"
        self._check_new(item, name, unit)
        sym = ca.SX.sym(name)
        vel = ca.SX.sym(name + "_dot")
        self.coordinates.append(Quantity(name, unit, meaning, latex, sym))
        self.velocities.append(
            Quantity(name + "_dot", f"{unit}/s", f"rate of {name}", rf"\dot{{{latex}}}", vel)
        )
        return sym

    def dot(self, coordinate: ca.SX) -> ca.SX:
        """The velocity symbol q̇ of a declared coordinate."""
        for q, v in zip(self.coordinates, self.velocities):
            if ca.is_equal(q.symbol, coordinate):
                return v.symbol
        raise ModelError(self.name, "dot()", f"{coordinate} is not a declared coordinate")

    def input(self, name: str, unit: str, meaning: str, latex: str) -> ca.SX:
        """Declares an input (a motor torque of (16))."""
        item = f"input {name}"
        self._check_new(item, name, unit)
        sym = ca.SX.sym(name)
        self.inputs.append(Quantity(name, unit, meaning, latex, sym))
        return sym

    def quasi_velocity(
        self, name: str, unit: str, meaning: str, latex: str, definition: ca.SX
    ) -> None:
        """Declares an independent quasi-velocity (22) as a linear function of q̇."""
        item = f"quasi-velocity {name}"
        self._check_new(item, name, unit, quasi=True)
        sym = ca.SX.sym("qr_" + name)
        self.quasi_velocities.append(Quantity(name, unit, meaning, latex, sym))
        self.quasi_velocity_definitions.append(ca.SX(definition))

    def body(
        self,
        name: str,
        mass: Scalar,
        position: Sequence[Scalar] | ca.SX,
        rotations: Sequence[tuple[str, Scalar]],
        inertia: tuple[Scalar, Scalar, Scalar],
        parent: str | None = None,
    ) -> None:
        """Declares a rigid body (kinetic energy (8) enters T (9)).

        ``rotations`` lists elementary rotations about fixed axes, outermost first:
        ``[("z", alpha), ("y", theta)]`` is R = Rz(α)·Ry(θ), "turning θ around Y and then α
        around Z" as the paper words (6).

        ``parent`` (optional) names an earlier body this one hangs from by one joint: a
        model whose bodies form such a tree also gets its forward dynamics by the
        articulated-body recursion (``articulated.py``), O(bodies) instead of m's O(k³)
        factorisation. The joints are read off the positions and rotations, not typed in.
        """
        pos = ca.vertcat(*position) if isinstance(position, (list, tuple)) else position
        pos = cast(ca.SX, pos)
        item = f"body {name}"
        if pos.shape != (3, 1):
            raise ModelError(self.name, item, f"position must be 3×1, got {pos.shape}")
        for axis, angle in rotations:
            if axis not in AXES:
                raise ModelError(self.name, item, f"rotation axis {axis!r} is not x, y or z")
            if ca.SX(angle).shape != (1, 1):
                raise ModelError(self.name, item, "a rotation angle must be a scalar")
        if len(inertia) != 3:
            raise ModelError(self.name, item, "inertia must be (Jxx, Jyy, Jzz)")
        if parent is not None and parent not in (b.name for b in self.bodies):
            raise ModelError(self.name, item, f"parent {parent!r} is not a body declared before it")
        rots = tuple((axis, ca.SX(angle)) for axis, angle in rotations)
        j = (ca.SX(inertia[0]), ca.SX(inertia[1]), ca.SX(inertia[2]))
        self.bodies.append(Body(name, ca.SX(mass), pos, rots, j, parent))

    def gravity(self, g: ca.SX) -> None:
        """Uniform gravity g along −Z: U^G = Σ m g z (10)."""
        self.gravity_accel = ca.SX(g)

    def potential(self, name: str, expr: ca.SX) -> None:
        """An additional potential energy, e.g. the waist spring U^E (11)."""
        self.potentials.append((name, ca.SX(expr)))

    def dissipation(self, expr: ca.SX) -> None:
        """The dissipation function D(q, q̇) (15); its q̇-gradient enters (13)."""
        self.dissipation_function = ca.SX(expr)

    def input_map(self, e: ca.SX) -> None:
        """The input map E(q), n×m, so the generalized force is E(q) u (16).

        A model without inputs declares none and omits this (or passes an n×0 matrix)."""
        self.input_matrix = ca.SX(e)

    def constraints(self, a: ca.SX) -> None:
        """The nonholonomic constraints A(q) q̇ = 0, A r×n (17)–(18), typed in.

        When rolling discs are declared too, this A is used and compared with theirs."""
        self.constraint_matrix = ca.SX(a)

    def rolling_disc(self, body: str, radius: Scalar, axle: str = "y") -> None:
        """The declared ``body`` is a disc of ``radius`` whose axle is its body-frame ``axle``
        axis, rolling without slip on the ground plane: the material point at the contact
        has zero velocity. Its rows of A(q) (17) are derived (:mod:`twbr_derive.contact`)."""
        item = f"rolling_disc {body}"
        if not any(b.name == body for b in self.bodies):
            raise ModelError(
                self.name, item, f"no body named {body!r} (declare it with mdl.body first)"
            )
        if axle not in AXES:
            raise ModelError(self.name, item, f"axle {axle!r} is not x, y or z")
        if any(d.body == body for d in self.rolling_discs):
            raise ModelError(self.name, item, "declared twice")
        r = ca.SX(radius)
        if r.shape != (1, 1):
            raise ModelError(self.name, item, "the radius must be a scalar")
        self.rolling_discs.append(RollingDisc(body, r, axle))

    def shape(
        self,
        body: str,
        kind: str,
        dims: Sequence[Scalar],
        colour: str | None = None,
        axis: str = "z",
    ) -> None:
        """How the declared ``body`` is drawn by ``twbr animate``: a ``"box"`` (dims: the
        sides along its body-frame x, y, z), a ``"cylinder"`` (radius, length, along its
        body-frame ``axis``) or a ``"sphere"`` (radius), centred on its centroid, in
        ``colour`` (``"#rrggbb"``). Drawing only: it never enters the equations. Without
        it a body is drawn as the box of its mass and principal inertias, a rolling disc
        as a disc of its radius."""
        item = f"shape {body}"
        if not any(b.name == body for b in self.bodies):
            raise ModelError(
                self.name, item, f"no body named {body!r} (declare it with mdl.body first)"
            )
        if any(s.body == body for s in self.shapes):
            raise ModelError(self.name, item, "declared twice")
        if any(d.body == body for d in self.rolling_discs):
            raise ModelError(
                self.name, item, "is a rolling disc, drawn as a disc of its radius and axle"
            )
        if kind not in SHAPE_DIMS:
            raise ModelError(
                self.name, item, f"kind {kind!r} is not one of {', '.join(SHAPE_DIMS)}"
            )
        want = SHAPE_DIMS[kind]
        if len(dims) != len(want):
            raise ModelError(
                self.name, item, f"a {kind} takes {len(want)} dims ({', '.join(want)})"
            )
        exprs = tuple(ca.SX(d) for d in dims)
        coordinates = [c.symbol for c in self.coordinates]
        for d in exprs:
            if d.shape != (1, 1):
                raise ModelError(self.name, item, "every dim must be a scalar")
            if any(ca.depends_on(d, c) for c in coordinates):
                raise ModelError(self.name, item, "a dim may depend on parameters only")
        if axis not in AXES:
            raise ModelError(self.name, item, f"axis {axis!r} is not x, y or z")
        if colour is not None and not COLOUR_RE.match(colour):
            raise ModelError(
                self.name, item, f"colour {colour!r} must be '#rrggbb' (lower-case hex)"
            )
        self.shapes.append(Shape(body, kind, exprs, axis, colour))

    def equations(self, **numbers: str) -> None:
        """The equation numbers of the source that the derived functions transcribe, by
        function name (:data:`DERIVED_FUNCTIONS`), e.g. ``mass_matrix="(26)–(27)"``.

        Optional: a model that transcribes no printed equations declares none. The numbers
        go into the IR (``model.equations``) and the docs of the generated functions."""
        item = "equations"
        if not numbers:
            raise ModelError(self.name, item, "names no function")
        for function, text in numbers.items():
            problem = equation_problem(function, text)
            if problem is not None:
                raise ModelError(self.name, item, problem)
            if function in self.equation_numbers:
                raise ModelError(self.name, item, f"{function}: declared twice")
            self.equation_numbers = {**self.equation_numbers, function: text}

    def cargo_feature(self, name: str) -> None:
        """Makes the generated module opt-in: compiled only with the non-default Cargo
        feature ``name`` of twbr-model (which its Cargo.toml must declare), for a model
        whose generated code is too large for every build. Everything is still derived and
        generated (Rust and C) and checked by ``regen --check``; only the Rust module and its
        entry in ``MODELS`` are behind ``#[cfg(feature = "name")]``. Written to the IR
        (``model.cargo_feature``)."""
        item = "cargo_feature"
        if not CARGO_FEATURE_RE.match(name):
            raise ModelError(
                self.name, item, f"{name!r} must be a kebab-case name, e.g. 'segments-32'"
            )
        if name in ("std", "default"):
            raise ModelError(self.name, item, f"{name!r} is a default feature of twbr-model")
        if self.feature is not None:
            raise ModelError(self.name, item, "declared twice")
        self.feature = name

    def note(self, text: str) -> None:
        """Records a reading of the paper (e.g. a misprint) in the IR."""
        self.notes.append(text)

    # -- views --------------------------------------------------------------------------------

    def all_quantities(self) -> list[Quantity]:
        return (
            self.parameters
            + self.coordinates
            + self.velocities
            + self.quasi_velocities
            + self.inputs
        )

    def q(self) -> ca.SX:
        return ca.vertcat(*[c.symbol for c in self.coordinates])

    def q_dot(self) -> ca.SX:
        return ca.vertcat(*[v.symbol for v in self.velocities])

    def qr_dot(self) -> ca.SX:
        return ca.vertcat(*[v.symbol for v in self.quasi_velocities])

    def u(self) -> ca.SX:
        return ca.vertcat(*[i.symbol for i in self.inputs])

    def p(self) -> ca.SX:
        return ca.vertcat(*[p.symbol for p in self.parameters])

    def e(self) -> ca.SX:
        """The input map E(q) (16); n×0 for a model without inputs that declares none."""
        if self.input_matrix is None:
            return ca.SX(len(self.coordinates), 0)
        return self.input_matrix

    def sizes(self) -> tuple[int, int, int, int]:
        """(n, k, m, np): coordinates, quasi-velocities, inputs, parameters."""
        return (
            len(self.coordinates),
            len(self.quasi_velocities),
            len(self.inputs),
            len(self.parameters),
        )
