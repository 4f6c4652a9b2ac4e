"""The symbolic vehicle-road model: Eqs. (9), (12), (18), (24)-(34) built in CasADi.

The model is symbolic in everything that can vary at run time: the generalised coordinates q of
Eq. (30) and their rates, the contact state s, the road input (r_C and its rate), the actuator force
u and the physical parameters. Only the structure is fixed when it is built: the number of beam
modes N, the pressure law and the load-width form. Numbers enter when a Function is called, so one
model serves every parameter set (as PyBaMM keeps a model apart from its parameter values).

Sign conventions (see the notes to the paper): every displacement is positive **downward**, measured
from the natural position (springs free, wheel touching the undeformed road); the road input
r_C = -(height of the road surface above the nominal road), so a bump compresses the tyre.
The actuator force u acts between body and wheel in parallel with k1 and c1; u > 0 pushes the body
up and the wheel down.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from wheelhop.model.arguments import checked
from wheelhop.model.cache import Cache, default_cache
from wheelhop.model.errors import ParameterError
from wheelhop.model.fields import Checked, choice, integer
from wheelhop.model.physics.parameters import Parameters
from wheelhop.model.physics.pressure import PRESSURE_LAWS, load_ratio, patch_length_squared, pressure_law

#: Physical parameters the symbolic model depends on, in the order of its parameter vector ``p``.
MODEL_PARAMETERS: tuple[str, ...] = (
    "m1", "k1", "c1", "m2", "k2", "c2", "r0", "bL",
    "E", "L", "b", "h", "rho", "kS", "cS", "g",
)  # fmt: skip


#: Width that divides the contact load in the beam equation: the paper's b_L, or the beam width b.
LOAD_WIDTH_FORMS = ("paper", "consistent")
TRUNCATIONS = ("dropped", "static")


@dataclass(frozen=True)
class Structure(Checked):
    """What fixes the shape of the symbolic model: beam modes, pressure law, load-width form.

    Parameters
    ----------
    N : int
        Number of beam modes (0: a rigid road).
    pressure_law : {"uniform", "parabola", "cosine", "cosine2"}
        Pressure distribution over the contact patch (section 2.2).
    load_width : {"paper", "consistent"}
        Width dividing the beam load: the paper's b_L, or the beam width b.
    truncation : {"dropped", "static"}
        The symmetric modes above N: dropped (the paper's Galerkin truncation), or kept by their
        quasi-static response at the contact point (the mode-acceleration method): the residual
        flexibility rho_N acts in series with the tyre, one extra state (see
        :attr:`QuarterCarModel.residual_flexibility`).
    """

    N: int = integer(5, "number of beam modes (0: rigid road)", minimum=0)
    pressure_law: str = choice("uniform", "pressure law over the contact patch", PRESSURE_LAWS.choices)
    load_width: str = choice("paper", "width dividing the beam load: paper (bL) or consistent (b)", LOAD_WIDTH_FORMS)
    truncation: str = choice("dropped", "modes above N: dropped, or static (their quasi-static response, in series with the tyre)",
                             TRUNCATIONS)  # fmt: skip

    @property
    def static_correction(self) -> bool:
        """Whether the modes above N are kept by their quasi-static response."""
        return self.truncation == "static"

    @checked()
    def refuse_static_correction(self, user: str, solver: bool = False) -> None:
        """Raise ParameterError if the static correction is on: ``user`` (a solver, with
        ``solver``) does not support it."""
        if self.static_correction:
            way = "use IDAS, or truncation = 'dropped'" if solver else "use truncation = 'dropped'"
            raise ParameterError("truncation", self.truncation, f"is not supported by {user}: {way}")


#: Terms of the residual-flexibility series beyond N. Measured against 2e5 terms over patch lengths
#: 0.05-0.45 m and the four laws: rho_N within 2e-4 for N <= 5, 4e-3 for N = 20, 3e-2 for N = 50
#: (where rho_N itself moves the results by less than 1e-5).
RESIDUAL_TERMS = 100


@checked()
def mode_signs(N: int) -> np.ndarray:
    """sin((2l-1) pi / 2) = (-1)^(l+1) for l = 1..N: each mode's value at mid-span (Eq. 24)."""
    return np.array([1.0 if l % 2 == 1 else -1.0 for l in range(1, N + 1)])


class QuarterCarModel:
    """Symbolic quarter car on a Galerkin-reduced road beam (Eq. 29).

    Parameters
    ----------
    structure : Structure
        Number of beam modes N, pressure law and load-width form.

    Attributes
    ----------
    n : int
        Number of generalised coordinates, N + 2.
    q, qd : casadi.SX
        Generalised coordinates [u1, u2, T_1..T_N] [m] and their rates [m/s].
    x : casadi.SX
        First-order state [q; qd], and the residual deflection w_r [m] with ``truncation =
        "static"``.
    s : casadi.SX
        Contact state parameter: 1 in contact, 0 in flight (Eq. 3).
    rC, rCd : casadi.SX
        Road input at the patch centre [m] (positive down) and its time rate [m/s].
    u : casadi.SX
        Actuator force between body and wheel [N].
    p : casadi.SX
        Parameter vector, entries named by :data:`MODEL_PARAMETERS`.
    par : dict of casadi.SX
        The entries of ``p`` by name.
    """

    @checked()
    def __init__(self, structure: Structure | None = None) -> None:
        self.structure = structure or Structure()
        N = self.structure.N
        self.N = N
        self.n = N + 2
        self.pressure = pressure_law(self.structure.pressure_law)

        self.p = ca.vertcat(*[ca.SX.sym(name) for name in MODEL_PARAMETERS])
        par = {name: self.p[i] for i, name in enumerate(MODEL_PARAMETERS)}
        self.par = par
        self.q = ca.SX.sym("q", self.n)
        self.qd = ca.SX.sym("qd", self.n)
        self.static_correction = self.structure.static_correction
        #: The quasi-static deflection of the modes above N under the patch centre [m] (a state
        #: with ``truncation = "static"``, else 0).
        self.w_r = ca.SX.sym("w_r") if self.static_correction else ca.SX(0)
        self.x = ca.vertcat(self.q, self.qd, self.w_r) if self.static_correction else ca.vertcat(self.q, self.qd)
        #: Size of the first-order state: 2 n, plus w_r with the static correction.
        self.nx = self.x.numel()
        self.s = ca.SX.sym("s")
        self.rC = ca.SX.sym("rC")
        self.rCd = ca.SX.sym("rCd")
        self.u = ca.SX.sym("u")

        m1, k1, c1, m2, k2, c2 = (par[k] for k in ("m1", "k1", "c1", "m2", "k2", "c2"))
        rho, h, g, L, cS = (par[k] for k in ("rho", "h", "g", "L", "cS"))
        sign = ca.DM(mode_signs(N))
        T, Td = self.q[2:], self.qd[2:]

        width = par["bL"] if self.structure.load_width == "paper" else par["b"]
        # Eqs. (24)-(25): beam deflection of the N modes and its rate under the patch centre.
        wC_modes = ca.dot(sign, T) if N else ca.SX(0)
        wCd_modes = ca.dot(sign, Td) if N else ca.SX(0)
        # Eq. (9): tyre deflection, and the tyre's spring-damper force if it is in contact.
        self.dz = self.q[1] - wC_modes - self.w_r - self.rC
        dzd_modes = self.qd[1] - wCd_modes - self.rCd
        self.dC2 = patch_length_squared(self.dz, par["r0"])
        if self.static_correction:
            # The modes above N at rest under the load: w_r = g_r + rho_N(dC) Q, with the tyre law
            # Q = k2 dz + c2 (dz_N' - w_r') this gives w_r' exactly (no derivative of rho_N):
            # c2 w_r' = k2 dz + c2 dz_N' - (w_r - g_r) / rho_N. In flight Q = 0, so w_r = g_r.
            self.residual_flexibility, self.residual_gravity = self._residual(width)
            w_r_rate = dzd_modes + (k2 * self.dz - (self.w_r - self.residual_gravity) / self.residual_flexibility) / c2
            self.w_r_dot = self.s * w_r_rate
        else:
            self.residual_flexibility, self.residual_gravity, self.w_r_dot = ca.SX(0), ca.SX(0), ca.SX(0)
        self.wC = wC_modes + self.w_r
        self.wCd = wCd_modes + self.w_r_dot
        self.dzd = dzd_modes - self.w_r_dot
        # In contact with the static correction this is (w_r - g_r) / rho_N: the series spring's force.
        self.Q_if_contact = k2 * self.dz + c2 * self.dzd
        self.Q = self.s * self.Q_if_contact  # Eq. (3)

        k = np.arange(1, N + 1)
        self.H = par["kS"] + par["E"] * (par["b"] * h**3 / 12.0) * ((2 * k - 1) * math.pi) ** 4 / (par["b"] * L**4)
        # mu_k is built on a free symbol for d_C^2 and then tied to the state; the untied form
        # (the patch frozen at a given length) is what the paper's fixed-step procedure uses.
        self.dC2_frozen = ca.SX.sym("dC2_frozen")
        mu_frozen = ca.vertcat(*[2.0 * load_ratio(self.pressure, int(kk), self.dC2_frozen, L) / (width * L) for kk in k])
        mu_frozen = self.s * mu_frozen if N else ca.SX(0, 1)  # Eq. (27)
        self.mu = ca.substitute(mu_frozen, self.dC2_frozen, self.dC2)
        self.gravity_modal = 4.0 * rho * g * h / ((2 * k - 1) * math.pi) if N else np.zeros(0)

        self.M, self.C, self.K, self.F = self._assemble(self.mu, self.H)
        self.B_u = ca.DM([-1.0, 1.0] + [0.0] * N)

        # The right-hand side, written from the forces (O(N)) rather than by multiplying the dense
        # matrices (O(N^2)); tests check the two agree.
        suspension = k1 * (self.q[0] - self.q[1]) + c1 * (self.qd[0] - self.qd[1]) + self.u
        acc_body = (m1 * g - suspension) / m1
        acc_wheel = (m2 * g + suspension - self.Q) / m2
        acc_beam = (self.gravity_modal - self.H * T - cS * Td + mu_frozen * self.Q_if_contact) / (rho * h)
        qdd_frozen = ca.vertcat(acc_body, acc_wheel, acc_beam) if N else ca.vertcat(acc_body, acc_wheel)
        self.xdot_frozen_patch = ca.vertcat(self.qd, qdd_frozen, self.w_r_dot) if self.static_correction else ca.vertcat(self.qd, qdd_frozen)
        self.xdot = ca.substitute(self.xdot_frozen_patch, self.dC2_frozen, self.dC2)
        self.qdd = self.xdot[self.n : 2 * self.n]
        self.body_acc = acc_body

    @functools.cached_property
    def residual(self) -> ca.Function:
        """``(g_r, rho_N) = residual(q, w_r, rC, p)``: the modes above N at the patch centre, their
        sag under the beam's weight [m] and flexibility [m/N] (the static correction only)."""
        return ca.Function("residual", [self.q, self.w_r, self.rC, self.p], [self.residual_gravity, self.residual_flexibility])

    def _residual(self, width: ca.SX) -> tuple[ca.SX, ca.SX]:
        """rho_N(dC) = sum over l > N of phi_l(x_C) mu_l / H_l [m/N], the flexibility at the patch
        centre of the symmetric modes above N under the patch's pressure, and g_r [m], their
        deflection there under the beam's own weight (the static response of each mode, Eq. (29)
        without inertia and damping), summed over :data:`RESIDUAL_TERMS` modes."""
        par = self.par
        L, h = par["L"], par["h"]
        l = np.arange(self.N + 1, self.N + RESIDUAL_TERMS + 1)
        c = (2 * l - 1) * math.pi
        H = par["kS"] + par["E"] * h**3 / 12.0 * ca.DM(c**4) / L**4
        ratio = self.pressure.shape_ratio(ca.DM((c / 2.0) ** 2) * self.dC2 / (L * L))  # (-1)^(l+1) I_l / I_0
        flexibility = ca.sum1(2.0 * ratio / (width * L * H))
        gravity = ca.sum1(ca.DM(np.where(l % 2 == 1, 4.0, -4.0) / c) * par["rho"] * par["g"] * h / H)
        return flexibility, gravity

    # -- Eqs. (31)-(34) -----------------------------------------------------------------------------

    def _assemble(self, mu: ca.SX, H: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
        """M, C, K, F of Eqs. (31)-(34) for given mu_k and H_k, with the corrected rows of C."""
        par, N, n, s = self.par, self.N, self.n, self.s
        m1, k1, c1, m2, k2, c2 = (par[k] for k in ("m1", "k1", "c1", "m2", "k2", "c2"))
        rho, h, g, cS = (par[k] for k in ("rho", "h", "g", "cS"))
        sign = mode_signs(N)
        M = ca.SX(n, n)
        C = ca.SX(n, n)
        K = ca.SX(n, n)
        M[0, 0], M[1, 1] = m1, m2
        C[0, 0], C[0, 1], C[1, 0], C[1, 1] = c1, -c1, -c1, c1 + s * c2
        K[0, 0], K[0, 1], K[1, 0], K[1, 1] = k1, -k1, -k1, k1 + s * k2
        excitation = k2 * self.rC + c2 * self.rCd
        F = [m1 * g, m2 * g + s * excitation]
        for i in range(N):
            r = 2 + i
            M[r, r] = rho * h
            C[1, r], K[1, r] = -s * c2 * sign[i], -s * k2 * sign[i]
            C[r, 1], K[r, 1] = -mu[i] * c2, -mu[i] * k2
            for j in range(N):
                C[r, 2 + j] = mu[i] * c2 * sign[j]
                K[r, 2 + j] = mu[i] * k2 * sign[j]
            C[r, r] += cS
            K[r, r] += H[i]
            F.append(4.0 * rho * g * h / ((2 * i + 1) * math.pi) - mu[i] * excitation)
        return M, C, K, ca.vertcat(*F)

    # -- casadi Functions ----------------------------------------------------------------------------

    @functools.cached_property
    def rhs(self) -> ca.Function:
        """``xdot = rhs(x, s, rC, rCd, u, p)``: the first-order form of Eq. (29)."""
        return ca.Function(
            "rhs",
            [self.x, self.s, self.rC, self.rCd, self.u, self.p],
            [self.xdot],
            ["x", "s", "rC", "rCd", "u", "p"],
            ["xdot"],
        )

    @functools.cached_property
    def rhs_frozen_patch(self) -> ca.Function:
        """``xdot = rhs_frozen_patch(x, s, rC, rCd, u, dC2, p)``: Eq. (29) with the patch length (hence
        mu_k) held at sqrt(dC2) instead of following the state, as in the paper's procedure."""
        return ca.Function(
            "rhs_frozen_patch",
            [self.x, self.s, self.rC, self.rCd, self.u, self.dC2_frozen, self.p],
            [self.xdot_frozen_patch],
            ["x", "s", "rC", "rCd", "u", "dC2", "p"],
            ["xdot"],
        )

    @functools.cached_property
    def matrices(self) -> dict[str, ca.Function]:
        """``{"M", "C", "K", "F"}``: Functions of Eqs. (31)-(34), each on the inputs it needs.

        M(p); C(q, s, rC, p); K(q, s, rC, p); F(q, s, rC, rCd, u, p). C, K and F depend on q because
        the patch length, hence mu_k, follows the tyre deflection. F includes the actuator force
        through ``B_u u``.
        """
        qi = [self.q, self.s, self.rC]
        qn = ["q", "s", "rC"]
        # With the static correction, the patch length (through dz) also depends on w_r: these are
        # the matrices of the N modes at w_r = 0.
        M, C, K, F = ca.substitute([self.M, self.C, self.K, self.F + self.B_u * self.u], [self.w_r], [ca.SX(0)]) if self.static_correction else (
            self.M, self.C, self.K, self.F + self.B_u * self.u)  # fmt: skip
        return {
            "M": ca.Function("M", [self.p], [M], ["p"], ["M"]),
            "C": ca.Function("C", [*qi, self.p], [C], [*qn, "p"], ["C"]),
            "K": ca.Function("K", [*qi, self.p], [K], [*qn, "p"], ["K"]),
            "F": ca.Function("F", [*qi, self.rCd, self.u, self.p], [F], [*qn, "rCd", "u", "p"], ["F"]),
        }

    @functools.cached_property
    def signals(self) -> dict[str, ca.SX]:
        """The model's named signals, in the symbols (x, s, rC, rCd, u, p).

        ``body_acc`` [m/s^2], ``Q`` (the tyre force s (k2 dz + c2 dz'), Eq. 3) [N], ``Q_if_contact``
        (k2 dz + c2 dz', what the contact guards test) [N], ``dz``, ``dzd`` (tyre deflection and its
        rate, Eq. 9) [m, m/s], ``wC``, ``wCd`` (beam deflection under the patch centre and its rate,
        Eqs. 24-25) [m, m/s], ``dC2`` (squared patch length) [m^2], ``travel`` (u1 - u2, positive in
        compression) [m].
        """
        return {
            "body_acc": self.body_acc,
            "Q": self.Q,
            "Q_if_contact": self.Q_if_contact,
            "dz": self.dz,
            "dzd": self.dzd,
            "wC": self.wC,
            "wCd": self.wCd,
            "dC2": self.dC2,
            "travel": self.q[0] - self.q[1],
        }

    @functools.cached_property
    def outputs(self) -> ca.Function:
        """The named :attr:`signals` as one Function of (x, s, rC, rCd, u, p)."""
        return ca.Function(
            "outputs", [self.x, self.s, self.rC, self.rCd, self.u, self.p], list(self.signals.values()),
            ["x", "s", "rC", "rCd", "u", "p"], list(self.signals),
        )  # fmt: skip

    @checked()
    def parameter_vector(self, params: Parameters) -> np.ndarray:
        """Numeric value of ``p`` for a parameter set (called on every run: the fields' paths are
        looked up once per model, not by name each time)."""
        values = []
        for path in self._parameter_paths:
            obj: object = params
            for part in path:
                obj = getattr(obj, part)
            values.append(float(obj))  # type: ignore[arg-type]
        return np.array(values)

    @functools.cached_property
    def _parameter_paths(self) -> list[tuple[str, ...]]:
        index = Parameters.field_index()
        return [index[name][0] for name in MODEL_PARAMETERS]

    def state_names(self) -> list[str]:
        """Names of the entries of ``x``: u1, u2, T1..TN, their rates, and w_r with the static
        correction."""
        q = ["u1", "u2"] + [f"T{l}" for l in range(1, self.N + 1)]
        return q + [f"d{name}" for name in q] + (["w_r"] if self.static_correction else [])

    def display_matrices(self) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX, ca.SX, ca.SX]:
        """M, C, K, F written with symbols mu_k and H_k, as printed in Eqs. (31)-(34).

        Returns the four matrices and the two symbol vectors mu and H.
        """
        mu = ca.vertcat(*[ca.SX.sym(f"mu_{k}") for k in range(1, self.N + 1)]) if self.N else ca.SX(0, 1)
        H = ca.vertcat(*[ca.SX.sym(f"H_{k}") for k in range(1, self.N + 1)]) if self.N else ca.SX(0, 1)
        return (*self._assemble(mu, H), mu, H)


@checked()
def beam_deflection(T: np.ndarray, x: np.ndarray, L: float) -> np.ndarray:
    """w(x, t) of Eq. (18) [m] from modal amplitudes.

    Parameters
    ----------
    T : array, shape (N,) or (N, nt)
        Modal amplitudes T_l [m], one column per time.
    x : array, shape (nx,)
        Positions along the beam [m], 0 <= x <= L.
    L : float
        Beam length [m].

    Returns
    -------
    array, shape (nx,) or (nx, nt)
    """
    T = np.asarray(T, dtype=float)
    x = np.asarray(x, dtype=float)
    N = T.shape[0]
    modes = np.sin(np.outer(x, 2 * np.arange(1, N + 1) - 1) * math.pi / L)
    return modes @ T


@checked()
def build_model(structure: Structure | None = None, cache: Cache | None = None) -> QuarterCarModel:
    """The symbolic model of a structure, built once per structure and kept in ``cache``
    (default :data:`wheelhop.model.cache.default_cache`)."""
    structure = structure or Structure()
    if not isinstance(structure, Structure):
        raise ParameterError("structure", type(structure).__name__, "must be a Structure")
    return (default_cache if cache is None else cache).get(("model", structure), lambda: QuarterCarModel(structure))
