"""The named outputs of a quarter-car run: the signals at output points and the integrals the
solvers carry (shared by the problem that computes them and the result that holds them)."""

from __future__ import annotations

#: The signals the linearisation differentiates (deviations from the static state are its outputs).
LINEAR_OUTPUTS = ("body_acc", "Q", "travel", "dz", "wC")

#: The integrals the solvers carry as quadratures, with the unit of the integral.
INTEGRANDS: dict[str, str] = {
    "acc_sq": "m^2/s^3",  # body acceleration squared
    "Q_sq": "N^2 s",  # tyre force squared
    "flight": "s",  # 1 - s: time in flight
    "dissipated": "J",  # dissipated power
    "road_work": "J",  # power of the road profile
    "actuator_work": "J",  # power of the actuator
    "patch_work": "J",  # power of the patch-load mismatch
}

#: The output signals a simulation reports at each output point, in the order of
#: :attr:`~wheelhop.model.solvers.problem.DrivenProblem.signal_function`.
SIGNALS = ("qdd", "body_acc", "Q", "Q_if_contact", "dz", "dzd", "dC2", "wC", "wCd", "travel", "energy", "rC", "rCd")
