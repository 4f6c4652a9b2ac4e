"""The symbolic crossing model: vehicles moving over a simply supported span, with all its modes.

The span (:mod:`wheelhop.model.physics.span`) carries N modes phi_k(x) = sin(k pi x / L), k = 1..N,
and any number of vehicles (:mod:`wheelhop.model.physics.vehicles`), each with one contact point
or several, contact point j at x_j(t) = x0_j + v_j t (its offset behind its vehicle's reference
point included) with its own contact state s_j. Each vehicle kind gives its own block
(:mod:`wheelhop.model.physics.vehicle_kind`); the model loops over vehicles and contact points and
never asks a kind. Off the span (x < 0 or x > L) the deck is rigid: phi_k = 0 there. Contact
point j loads mode k with

    F_kj = load_factor * psi_kj R_j,

R_j its contact force and psi_kj the mode's value under the load: phi_k(x_j) for a point contact,
and for the quarter car's patch the pressure law's integral over the part of the patch that is on
the span: sin(k pi x_j / L) R(beta_k^2) when the whole patch is on it (the closed form of
:mod:`wheelhop.model.physics.pressure`), 8-point Gauss-Legendre over the overlap while it enters
or leaves. Each patch is a symbol in the model's expressions, and :meth:`CrossingModel.expressions`
puts in either form: the clipped one (exact everywhere) for the patches that may straddle a span
end (centre within the vehicle's ``patch_reach`` of it), the closed one for the others, so that
the segments of a crossing where no patch straddles an end run a right-hand side without the
quadrature (:meth:`~wheelhop.model.solvers.crossing.CrossingProblem.segments`). The tyre sees the deck under the patch centre, w_C = sum T_k phi_k(x_j), at the rate

    dw_C/dt = sum T_k' phi_k(x_j) + v_j sum T_k phi_k'(x_j)         (the convective term),

and a mass riding the deck in contact (a contact point with ``riding``, e.g. a moving mass) has the
acceleration a_j = w_tt + 2 v_j w_xt + v_j^2 w_xx at x_j: its force is affine in a_j, so its
inertia couples the modes (a rank-one term per riding point, solved in closed form by the
Woodbury identity).

The model is symbolic in time t, the state x = [T; T'; vehicle states], the contact states s and
``base`` (span values, g, the road's shape parameters and each vehicle's values and kinematics),
and is built once per structure and road shape. With the contact fixed at mid-span and the road
moving beneath it, it is the paper's model with the even modes added (they stay at rest).

A moving mass rides the deck itself (it reads no road profile). Crossing an edge of a deflected
span, its vertical velocity jumps to the slope's, V w_x (the drive's work, which the model does not
carry: E jumps by 1/2 m (V w_x)^2 there). Its contact acceleration sums the modes' accelerations,
so with many modes and a rough excitation it follows their high frequencies and may bounce.

Energy (J and W): E = 1/2 (mu L/2) sum (T_k'^2 + omega_k^2 T_k^2) plus each vehicle's kinetic,
elastic and gravity energy (a moving force: -P w_C), and within a contact mode

    dE/dt = - D + P_road + P_patch + P_convective,
    P_road = - sum R_j r_j',  P_convective = - sum R_j v_j w_x(x_j),
    P_patch = sum_k T_k' F_k - sum_j R_j w_t(x_j)   (zero for point loads with load_factor 1).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import Checked, choice, integer
from wheelhop.model.native import interruptible
from wheelhop.model.physics.contact import CONTACT_LAWS, contact_law
from wheelhop.model.physics.pressure import PRESSURE_LAWS, PressureLaw, pressure_law
from wheelhop.model.physics.profile import RoadProfile
from wheelhop.model.physics.vehicle_kind import ContactPoint, CrossingVehicle, DeckPoint, VehicleBlock
from wheelhop.model.physics.vehicles import VEHICLES

#: The span's entries of ``base``, then g and the N modes' damping ratios.
SPAN_VALUES = ("L", "EI", "mu", "kS", "cS", "rayleigh_a", "rayleigh_b", "load_factor")
#: Each vehicle's entries of ``base`` after its kind's values: its position and road kinematics.
KINEMATICS = ("x0", "v", "xi0", "w")
#: Gauss-Legendre points over a patch partly on the span.
PATCH_POINTS = 8
#: Expression sets (one per set of clipped patches, :meth:`CrossingModel.expressions`) a model keeps.
EXPRESSIONS_KEPT = 64

#: The vehicles' signals at an output point: per contact point (nc,) ``position``, ``R``,
#: ``R_if_contact``, ``wC``, ``dz``, ``rC``; per vehicle (nv,) ``body_acc``, ``axle_acc``.
VEHICLE_SIGNALS = ("position", "R", "R_if_contact", "wC", "body_acc", "axle_acc", "dz", "rC")
#: Span signals.
SPAN_SIGNALS = ("w_mid", "acc_mid", "energy")
#: The signals at output points, in the order of the crossing problem's ``signal_function``: then the
#: modal accelerations ``Tdd`` and their time derivatives ``Tddd`` (N,).
CROSSING_SIGNALS = VEHICLE_SIGNALS + SPAN_SIGNALS + ("Tdd", "Tddd")
#: The integrals carried as quadratures.
CROSSING_INTEGRANDS = ("dissipated", "road_work", "patch_work", "convective_work")


@dataclass(frozen=True)
class CrossingStructure(Checked):
    """What fixes the shape of the crossing model.

    Parameters
    ----------
    N : int
        Number of span modes, all of them: sin(k pi x / L), k = 1..N; 0: none, the vehicles alone
        on the rigid road (the deck is rigid everywhere; the state is the vehicles').
    kinds : tuple of str
        The vehicles' kinds in order, names in :data:`~wheelhop.model.physics.vehicles.VEHICLES`
        (``"quarter-car"``, ``"sprung-mass"``, ``"force"``, ``"mass"``, ``"axles"``, ...).
    shapes : tuple of tuple of int
        The vehicles' shapes in order (``Passage.shape``: the number of axles of each body of a
        vehicle with axles, ``()`` for a kind of one structure); empty: not given, as for a
        structure of kinds of one structure each (:func:`~wheelhop.model.solvers.crossing.simulate_crossing`
        takes them from the traffic, :meth:`fitted` from passages).
    pressure_law : str
        The quarter cars' pressure law over the patch.
    contact : {"unilateral", "paper", "bonded"}
        The contact law of the vehicles that can lose contact (quarter cars and masses; a mass
        under the paper's rule is unilateral).
    """

    N: int = integer(20, "number of span modes", minimum=0, maximum=400)
    kinds: tuple[str, ...] = field(default=("quarter-car",))
    shapes: tuple[tuple[int, ...], ...] = field(default=())
    pressure_law: str = choice("uniform", "pressure law over the contact patch", PRESSURE_LAWS.choices)
    contact: str = choice("unilateral", "contact law of the contact points that can lose contact", CONTACT_LAWS.choices)

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.kinds, tuple) or not self.kinds:
            raise ParameterError("kinds", self.kinds, "must be a non-empty tuple of vehicle kinds")
        for kind in self.kinds:
            VEHICLES[kind]
        if not isinstance(self.shapes, tuple) or not all(isinstance(s, tuple) for s in self.shapes):
            raise ParameterError("shapes", self.shapes, "must be a tuple of the vehicles' shapes (tuples of int)")
        if self.shapes:
            if len(self.shapes) != len(self.kinds):
                raise ParameterError("shapes", self.shapes, f"must be one shape per kind ({len(self.kinds)})")
            for kind, shape in zip(self.kinds, self.shapes):
                VEHICLES[kind].of_shape(shape)

    @checked()
    def fitted(self, passages: tuple[Any, ...]) -> CrossingStructure:
        """This structure with the kinds and shapes of ``passages`` (:class:`~wheelhop.model.physics.vehicles.Passage`)."""
        kinds, shapes = tuple(p.kind for p in passages), tuple(p.shape for p in passages)
        shapes = () if all(shape == () for shape in shapes) else shapes  # kinds of one structure: not given
        return self if (self.kinds, self.shapes) == (kinds, shapes) else dataclasses.replace(self, kinds=kinds, shapes=shapes)

    @property
    def classes(self) -> tuple[type[CrossingVehicle], ...]:
        """The vehicles' classes: each kind's class of its shape."""
        shapes = self.shapes or ((),) * len(self.kinds)
        return tuple(VEHICLES[k].of_shape(shape) for k, shape in zip(self.kinds, shapes))

    @property
    def contacts(self) -> tuple[tuple[int, ContactPoint], ...]:
        """Every contact point, as (vehicle, point), vehicle by vehicle: one contact state each."""
        return tuple((j, point) for j, cls in enumerate(self.classes) for point in cls.contact_points)

    @property
    def switching(self) -> tuple[bool, ...]:
        """Whether each contact point's state can switch."""
        law = contact_law(self.contact)
        return tuple(point.switching and law.switching for _, point in self.contacts)

    @property
    def riding(self) -> bool:
        """Whether a contact point's mass rides the deck (its inertia couples the modes)."""
        return any(point.riding is not None for _, point in self.contacts)


def harmonics(theta: ca.SX, N: int) -> tuple[ca.SX, ca.SX]:
    """(sin k theta, cos k theta) for k = 1..N, by the angle-addition recurrence from one sine and
    one cosine (the trigonometric calls had been most of the right-hand side's cost; the
    recurrence's rounding grows like k eps)."""
    if N == 0:
        return ca.SX(0, 1), ca.SX(0, 1)
    s1, c1 = ca.sin(theta), ca.cos(theta)
    S, C = [s1], [c1]
    for _ in range(N - 1):
        S.append(S[-1] * c1 + C[-1] * s1)
        C.append(C[-1] * c1 - S[-2] * s1)
    return ca.vertcat(*S), ca.vertcat(*C)


@checked()
def patch_shape(law: PressureLaw, kappa: ca.SX, xc: ca.SX, dC2: ca.SX, L: ca.SX) -> ca.SX:
    """psi_k: the pressure-weighted mean of sin(kappa_k x) over the part of the patch (centre
    ``xc``, squared length ``dC2``) that is on the span [0, L] (see the module docstring);
    kappa_k = k pi / L."""
    N = kappa.numel()
    a = 0.5 * ca.sqrt(ca.fmax(dC2, 1e-16))
    on = ca.logic_and(xc - a >= 0.0, xc + a <= L)
    closed = harmonics(math.pi * xc / L, N)[0] * law.shape_ratio(kappa * kappa * dC2 / 4.0)
    lo, hi = ca.fmax(-a, -xc), ca.fmin(a, L - xc)
    width = ca.fmax(hi - lo, 0.0)
    nodes, weights = np.polynomial.legendre.leggauss(PATCH_POINTS)
    total = 0.0
    for node, wt in zip(nodes, weights):
        xi = 0.5 * (lo + hi) + 0.5 * width * node
        total = total + wt * law.shape(xi, 2.0 * a) * harmonics(math.pi * (xc + xi) / L, N)[0]
    partial = 0.5 * width * total / (law.i0_factor * 2.0 * a)
    return ca.if_else(on, closed, partial)


class CrossingModel:
    """The symbolic crossing model of a structure on a road shape (see the module docstring).

    Attributes
    ----------
    t, x, s, u, base : casadi.SX
        Time [s], state, contact states (one per contact point, :attr:`contacts`), actuator forces
        (one per contact point, :attr:`DeckPoint.actuator`; 0 where no actuator acts) [N], base values.
    xdot : casadi.SX
        The first-order right-hand side.
    guards : casadi.SX
        Each contact point's guard [N], positive while its state holds (+1 for those that never switch).
    signals : dict of casadi.SX
        :data:`VEHICLE_SIGNALS` (vectors over contact points or vehicles) and :data:`SPAN_SIGNALS`.
    integrands : casadi.SX
        :data:`CROSSING_INTEGRANDS`.
    """

    def __init__(self, structure: CrossingStructure, road: RoadProfile) -> None:
        self.structure = structure
        self.road_key = road.key
        self.n_theta = road.theta.size
        N, classes = structure.N, structure.classes
        self.N, self.nv = N, len(classes)
        self.contacts = structure.contacts
        self.nc = len(self.contacts)
        law = pressure_law(structure.pressure_law)
        self.law = law
        # -- the layout of base and x ------------------------------------------------------------
        names = [*SPAN_VALUES, "g"] + [f"zeta{k}" for k in range(1, N + 1)] + [f"theta{i}" for i in range(self.n_theta)]
        self.vehicle_offsets: list[int] = []
        self.kinematics_offsets: list[int] = []
        for j, cls in enumerate(classes):
            self.vehicle_offsets.append(len(names))
            self.kinematics_offsets.append(len(names) + len(cls.crossing_values))
            names += [f"{v}_{j}" for v in cls.crossing_values + KINEMATICS]
        self.base_names = names
        state_names = [f"T{k}" for k in range(1, N + 1)] + [f"dT{k}" for k in range(1, N + 1)]
        self.state_offsets: list[int] = []
        for j, cls in enumerate(classes):
            self.state_offsets.append(len(state_names))
            state_names += [f"{v}_{j}" for v in cls.crossing_states]
        self.state_names = state_names
        self.nx = len(state_names)

        self.t = ca.SX.sym("t")
        self.x = ca.SX.sym("x", self.nx)
        self.s = ca.SX.sym("s", self.nc)
        self.u = ca.SX.sym("u", self.nc)  # an actuator force at each contact point (DeckPoint.actuator)
        self.base = ca.SX.sym("base", len(names))
        b = {n: self.base[i] for i, n in enumerate(names)}
        L, EI, mu, lf, g = b["L"], b["EI"], b["mu"], b["load_factor"], b["g"]
        zetas = self.base[len(SPAN_VALUES) + 1 : len(SPAN_VALUES) + 1 + N]
        theta = self.base[len(SPAN_VALUES) + 1 + N : len(SPAN_VALUES) + 1 + N + self.n_theta]
        T, Td = self.x[:N], self.x[N : 2 * N]
        kappa = ca.DM(np.arange(1, N + 1) * math.pi) / L
        omega2 = (EI * kappa**4 + b["kS"]) / mu
        damping = 2.0 * zetas * ca.sqrt(omega2) + b["rayleigh_a"] + b["rayleigh_b"] * EI * kappa**4 / mu + b["cS"] / mu
        modal_mass = 0.5 * mu * L

        xi, th = ca.SX.sym("xi"), ca.SX.sym("theta", self.n_theta)
        height = road.symbolic(xi, th)
        road_fn = ca.Function("road", [xi, th], [height, ca.jacobian(height, xi)])
        contact = contact_law(structure.contact)
        switching_law = contact if contact.switching else CONTACT_LAWS["unilateral"]  # its guard is replaced by +1 below

        # -- each vehicle's block, at its contact points -------------------------------------------
        points: list[DeckPoint] = []
        blocks: list[VehicleBlock] = []
        #: Each patch asked for: (contact point, its symbol (N,), the clipped form, the whole-patch form).
        self._patches: list[tuple[int, ca.SX, ca.SX, ca.SX]] = []
        starts: list[ca.SX] = []
        reaches: list[ca.SX] = []
        acc = ca.SX.sym("a", self.nc)  # the deck's acceleration following each point, resolved below
        c = 0
        for j, cls in enumerate(classes):
            o = self.vehicle_offsets[j]
            val = {n: self.base[o + i] for i, n in enumerate(cls.crossing_values + KINEMATICS)}
            own: list[DeckPoint] = []
            for d in cls.contact_offsets(val):
                # A point d behind the reference point: as far back along its path on the span and on the road.
                # (A vehicle fixed at mid-span, v = 0, faces the way the road moves beneath it, w.)
                heading = ca.if_else(val["v"] == 0.0, ca.sign(val["w"]), ca.sign(val["v"]))
                x0, xi0 = (val["x0"], val["xi0"]) if _is_zero(d) else (val["x0"] - heading * d, val["xi0"] - ca.sign(val["w"]) * d)
                xj = x0 + val["v"] * self.t
                on = ca.logic_and(xj >= 0.0, xj <= L)
                sines, cosines = harmonics(math.pi * xj / L, N)
                phi = on * sines
                dphi = on * kappa * cosines
                ddphi = -on * kappa**2 * sines
                h, slope = road_fn(xi0 + val["w"] * self.t, theta)
                own.append(DeckPoint(x=xj, v=val["v"], phi=phi, dphi=dphi, ddphi=ddphi, wC=ca.dot(phi, T), wt=ca.dot(phi, Td), wx=ca.dot(dphi, T),
                                     rC=-h, rCd=-val["w"] * slope, s=self.s[c], acc=acc[c], law=switching_law,
                                     patch=functools.partial(self._patch, c, xj, phi, kappa, L), actuator=self.u[c]))  # fmt: skip
                starts.append(x0)
                c += 1
            reaches += list(cls.patch_reach(val))
            y = self.x[self.state_offsets[j] : self.state_offsets[j] + len(cls.crossing_states)]
            block = cls.crossing_block(val, y, own, g)
            if len(block.contacts) != len(own):
                raise ParameterError(
                    "vehicle", VEHICLES.name_of(cls.kind_class()), f"gave {len(block.contacts)} contacts for its {len(own)} contact points"
                )
            points += own
            blocks.append(block)
        outputs = [out for block in blocks for out in block.contacts]

        # -- the span's accelerations, with the riding masses' inertia (Woodbury) -----------------
        # A riding point's force is affine in the deck's acceleration under it: R = R0 - M a, with
        # a = phi . T'' + 2 v phi' . T' + v^2 phi'' . T.
        convective = [2.0 * p.v * ca.dot(p.dphi, Td) + p.v**2 * ca.dot(p.ddphi, T) for p in points]
        riding = [i for i, (_, point) in enumerate(self.contacts) if point.riding is not None]
        at_rest = ca.substitute([out.R for out in outputs], [acc], [ca.vertcat(*convective)]) if riding else [out.R for out in outputs]
        F = ca.SX.zeros(N)
        for i, (out, R0) in enumerate(zip(outputs, at_rest)):
            F += lf * out.psi * (R0 if i in riding else out.R)
        rhs = -damping * Td - omega2 * T + F / modal_mass
        if riding:
            Phi = ca.horzcat(*[points[i].phi for i in riding])
            Psi = ca.horzcat(*[outputs[i].psi for i in riding])
            inertia = interruptible(lambda: ca.vertcat(*[-ca.jacobian(outputs[i].R, acc[i]) for i in riding]))
            if ca.depends_on(inertia, acc):
                raise ParameterError("vehicle", "riding contact", "its contact force must be affine in the deck's acceleration")
            cm = lf / modal_mass
            K = ca.SX.eye(len(riding)) + ca.mtimes(cm * ca.mtimes(Phi.T, Psi), ca.diag(inertia))
            Tdd = rhs - cm * ca.mtimes(Psi, inertia * ca.solve(K, ca.mtimes(Phi.T, rhs)))
        else:
            Tdd = rhs
        deck_acc = ca.vertcat(*[ca.dot(p.phi, Tdd) + conv for p, conv in zip(points, convective)])

        def resolved(exprs: list[ca.SX]) -> list[ca.SX]:
            return ca.substitute(exprs, [acc], [deck_acc]) if riding else exprs

        ydot = resolved([block.ydot for block in blocks])
        R = resolved([out.R for out in outputs])
        R_if = resolved([out.R_if for out in outputs])
        guards = resolved([out.guard if on else ca.SX(1.0) for out, on in zip(outputs, structure.switching)])
        body, axle = resolved([block.body for block in blocks]), resolved([block.axle for block in blocks])
        energy, dissipation = resolved([block.energy for block in blocks]), resolved([block.dissipation for block in blocks])

        xdot = ca.vertcat(Td, Tdd, *ydot)
        guards_all = ca.vertcat(*guards)
        F_total = sum((lf * out.psi * Rc for out, Rc in zip(outputs, R)), ca.SX.zeros(N))
        mid = ca.sin(kappa * L / 2.0)
        beam_energy = 0.5 * modal_mass * (ca.sumsqr(Td) + ca.dot(omega2, T * T))
        signals: dict[str, ca.SX] = {
            "position": ca.vertcat(*[p.x for p in points]),
            "R": ca.vertcat(*R),
            "R_if_contact": ca.vertcat(*R_if),
            "wC": ca.vertcat(*[p.wC for p in points]),
            "body_acc": ca.vertcat(*body),
            "axle_acc": ca.vertcat(*axle),
            "dz": ca.vertcat(*resolved([out.dz for out in outputs])),
            "rC": ca.vertcat(*[p.rC for p in points]),
            "w_mid": ca.dot(mid, T),
            "acc_mid": ca.dot(mid, Tdd),
            "energy": beam_energy + sum(energy, ca.SX(0.0)),
        }
        integrands = ca.vertcat(
            modal_mass * ca.dot(damping, Td * Td) + sum(dissipation, ca.SX(0.0)),
            sum(resolved([out.road_power for out in outputs]), ca.SX(0.0)),
            ca.dot(Td, F_total) - sum((Rc * p.wt for Rc, p in zip(R, points)), ca.SX(0.0)),
            -sum((Rc * p.v * p.wx for Rc, p in zip(R, points)), ca.SX(0.0)),
        )
        self._points = points
        #: The expressions with a symbol for each patch's shape: :meth:`expressions` puts in its forms.
        self._symbolic = {"xdot": xdot, "guards": guards_all, "integrands": integrands, **signals}
        #: The contact points with a patch (whose partial, clipped form :meth:`expressions` can leave out).
        self.patched = tuple(sorted({c for c, *_ in self._patches}))
        self._variants: dict[tuple[int, ...], dict[str, ca.SX]] = {}
        general = self.expressions(self.patched)
        self.xdot, self.guards, self.integrands = general["xdot"], general["guards"], general["integrands"]
        self.signals: dict[str, ca.SX] = {name: general[name] for name in signals}
        self.patch_window = ca.Function("patch_window", [self.base], [ca.vertcat(*starts), ca.vertcat(*[p.v for p in points]),
                                                                      ca.vertcat(*[ca.SX(r) for r in reaches]), L])  # fmt: skip

    def _patch(self, c: int, xj: ca.SX, phi: ca.SX, kappa: ca.SX, L: ca.SX, dC2: ca.SX) -> ca.SX:
        """A symbol standing for the shape psi (N,) of a patch of squared length dC2 centred at
        contact point c (``DeckPoint.patch``): its clipped form is :func:`patch_shape`, its
        whole-patch form the closed one, phi_k(x_j) R(beta_k^2) (0 off the span)."""
        symbol = ca.SX.sym(f"psi_{len(self._patches)}", self.N)
        whole = phi * self.law.shape_ratio(kappa * kappa * dC2 / 4.0)
        self._patches.append((c, symbol, patch_shape(self.law, kappa, xj, dC2, L), whole))
        return symbol

    @checked()
    def expressions(self, clipped: tuple[int, ...]) -> dict[str, ca.SX]:
        """``xdot``, ``guards``, ``integrands`` and the signals with the patches of the contact
        points in ``clipped`` in their clipped form (:func:`patch_shape`: partly on the span, exact
        everywhere) and every other patch in its whole-patch closed form, which is exact while the
        patch is wholly on the span or wholly off it (the cheaper right-hand side of a segment of
        the crossing where no patch straddles a span end; kept per key, at most
        :data:`EXPRESSIONS_KEPT`)."""
        key = tuple(sorted(set(clipped) & set(self.patched)))
        if key not in self._variants:
            names = list(self._symbolic)
            exprs = list(self._symbolic.values())
            if self._patches:
                symbols = [sym for _, sym, _, _ in self._patches]
                forms = [general if c in key else whole for c, _, general, whole in self._patches]
                exprs = ca.substitute(exprs, symbols, forms)
            if len(self._variants) >= EXPRESSIONS_KEPT:
                self._variants.pop(next(iter(self._variants)))
            self._variants[key] = dict(zip(names, exprs))
        return self._variants[key]

    @functools.cached_property
    def kinematics(self) -> ca.Function:
        """``(phi, wt, wx) = kinematics(t, x, base)``: each contact point's mode values (N, nc),
        and the deck's velocity and slope under it (nc,) [m/s, -]."""
        e = self._points
        return ca.Function("kinematics", [self.t, self.x, self.base],
                           [ca.horzcat(*[p.phi for p in e]), ca.vertcat(*[p.wt for p in e]), ca.vertcat(*[p.wx for p in e])])  # fmt: skip

    @functools.cached_property
    def loaded_shape(self) -> ca.Function:
        """``psi = loaded_shape(xc, dC2, L)``: the patch's mode values (N,) of :func:`patch_shape`."""
        xc, dC2, L = ca.SX.sym("xc"), ca.SX.sym("dC2"), ca.SX.sym("L")
        kappa = ca.DM(np.arange(1, self.N + 1) * math.pi) / L
        return ca.Function("loaded_shape", [xc, dC2, L], [patch_shape(self.law, kappa, xc, dC2, L)])


def _is_zero(d: object) -> bool:
    """Whether an offset is a structural zero (a number 0, or an SX constant 0)."""
    return (isinstance(d, ca.SX) and d.is_zero()) or (not isinstance(d, ca.SX) and float(d) == 0.0)  # type: ignore[arg-type]


@checked()
def build_crossing_model(structure: CrossingStructure, road: RoadProfile, cache: Cache | None = None) -> CrossingModel:
    """The crossing model of a structure on a road shape, built once per pair (kept in ``cache``)."""
    if not isinstance(structure, CrossingStructure):
        raise ParameterError("structure", type(structure).__name__, "must be a CrossingStructure")
    key = ("crossing-model", structure, road.key, road.theta.size)
    return (default_cache if cache is None else cache).get(key, lambda: CrossingModel(structure, road))
