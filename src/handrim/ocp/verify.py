"""Independent verification of a collocation solution by re-integration (CasADi CVODES).

IPOPT can report success on a discretisation whose dynamics are poor, so every solution is
re-integrated with a variable-step BDF integrator (SUNDIALS CVODES, tolerances far below the
collocation error) using the *explicit* dynamics of :meth:`OCP.set_verification` — for a closed
chain, the index-1 system solved for accelerations and multipliers at each instant — which the
transcription never sees. The control inside each interval is the polynomial the transcription
implies (degree ``d − 1`` through the collocation values).

Two re-integrations are made:

* **per interval**: from the collocation state at the start of each interval; the deviation at
  the interval's collocation points is the local error estimate that also drives mesh
  refinement;
* **whole horizon**: from the initial state only, chaining the intervals; its deviation shows
  how local errors accumulate (and how unstable the dynamics are) and is reported, not tested.

Reported as well: the invariant drift (e.g. loop-closure residual ``|Φ|`` in metres) at the
solution's nodes and along both re-integrations, and the cost recomputed by quadrature (a CVODES
quadrature state) along both. ``verified`` is true when the largest per-interval deviation of
the monitored states is below ``deviation_tol`` and the drift at the nodes and along the
whole-horizon re-integration is below ``drift_tol``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from handrim.ocp.collocation import OCPSolution
from handrim.ocp.problem import OCP


@dataclass
class VerificationReport:
    verified: bool
    reasons: list[str]
    deviation_tol: float
    drift_tol: float
    interval_errors: np.ndarray          # per interval, max |Δx| over monitored states
    max_interval_deviation: float
    interval_deviation_by_state: dict[str, float]
    horizon_deviation_by_state: dict[str, float]
    max_horizon_deviation: float
    drift_nodes: float
    drift_interval: float
    drift_horizon: float
    objective_nlp: float
    objective_interval_quadrature: float
    objective_horizon_quadrature: float
    horizon_states: np.ndarray           # re-integrated states at the solution's nodes
    time_s: float = 0.0
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        rel = lambda a: abs(a - self.objective_nlp) / max(abs(self.objective_nlp), 1e-300)  # noqa: E731
        return {
            "verified": bool(self.verified),
            "reasons": list(self.reasons),
            "deviation_tolerance": self.deviation_tol,
            "drift_tolerance_m": self.drift_tol,
            "max_interval_deviation": self.max_interval_deviation,
            "interval_deviation_by_state": self.interval_deviation_by_state,
            "max_horizon_deviation": self.max_horizon_deviation,
            "horizon_deviation_by_state": self.horizon_deviation_by_state,
            "closure_drift_nodes_m": self.drift_nodes,
            "closure_drift_interval_m": self.drift_interval,
            "closure_drift_horizon_m": self.drift_horizon,
            "objective_nlp": self.objective_nlp,
            "objective_interval_quadrature": self.objective_interval_quadrature,
            "objective_horizon_quadrature": self.objective_horizon_quadrature,
            "objective_rel_diff_interval": rel(self.objective_interval_quadrature),
            "objective_rel_diff_horizon": rel(self.objective_horizon_quadrature),
            **self.extra,
        }


class Verifier:
    """Re-integrates solutions of one OCP at one collocation degree (integrator built once)."""

    def __init__(self, ocp: OCP, degree: int, rtol: float = 1e-12, atol: float = 1e-12,
                 max_num_steps: int = 100000):
        if ocp.verification is None:
            raise ValueError("the OCP has no explicit dynamics for verification (set_verification)")
        self.ocp = ocp
        self.degree = degree
        fun = ocp.functions()
        tau = np.asarray(ca.collocation_points(degree, "radau"), dtype=float)
        self.tau = tau
        nx, nu, npar = ocp.nx, ocp.nu, ocp.np
        xs = ca.SX.sym("xs", nx)          # scaled state
        s = ca.SX.sym("s")                # normalised time in the interval
        h = ca.SX.sym("h")
        Uc = ca.SX.sym("Uc", nu, degree)  # control values at the collocation points
        p = ca.SX.sym("p", npar)
        basis = []
        for j in range(degree):
            lj = ca.SX(1)
            for m in range(degree):
                if m != j:
                    lj *= (s - tau[m]) / (tau[j] - tau[m])
            basis.append(lj)
        u = Uc @ ca.vertcat(*basis) if nu else ca.SX(0, 1)
        x = xs * ocp.x_scale
        xdot, z = fun["explicit"](x, u, p)
        L = fun["lagrange"](x, u, z if z.numel() == ocp.nz else ca.SX.zeros(ocp.nz), p)
        dae = {"x": xs, "t": s, "p": ca.vertcat(p, h, ca.vec(Uc)), "ode": h * xdot / ocp.x_scale, "quad": h * L}
        opts = {"abstol": atol, "reltol": rtol, "max_num_steps": max_num_steps}
        self.integrator = ca.integrator("reintegrate", "cvodes", dae, 0.0, list(tau), opts)
        self._fun = fun

    def _params(self, sol: OCPSolution, k: int) -> np.ndarray:
        d = self.degree
        h = sol.tf * sol.mesh.fractions[k]
        return np.concatenate([sol.p, [h], sol.U[:, k * d:(k + 1) * d].T.reshape(-1)])

    def interval_errors(self, sol: OCPSolution) -> np.ndarray:
        """Per-interval max deviation of the monitored states (the mesh-refinement estimate)."""
        return self._per_interval(sol)[0]

    def _per_interval(self, sol: OCPSolution):
        ocp, d, N = self.ocp, self.degree, sol.mesh.n_intervals
        mon = ocp.verification.monitored
        P = np.column_stack([self._params(sol, k) for k in range(N)])
        X0 = np.column_stack([sol.X[:, k * d] / ocp.x_scale for k in range(N)])
        F = self.integrator.map(N)
        try:
            res = F(x0=X0, p=P)
        except RuntimeError:
            return np.full(N, np.inf), np.full((ocp.nx, N * d), np.nan), np.full(N, np.nan)
        XF = np.array(res["xf"]) * ocp.x_scale[:, None]     # nx × (N·d), grouped by interval
        QF = np.array(res["qf"]).reshape(-1, N * d)
        dev = np.abs(XF - sol.X[:, 1:])
        errors = dev[mon].reshape(len(mon), N, d).max(axis=(0, 2))
        quad = QF[:, d - 1::d].sum(axis=0) if QF.size else np.zeros(N)
        return errors, XF, quad

    def _horizon(self, sol: OCPSolution):
        ocp, d, N = self.ocp, self.degree, sol.mesh.n_intervals
        x = sol.X[:, 0] / ocp.x_scale
        XF = np.full((ocp.nx, N * d), np.nan)
        quad = 0.0
        for k in range(N):
            try:
                res = self.integrator(x0=x, p=self._params(sol, k))
            except RuntimeError:
                return XF, np.nan, f"whole-horizon re-integration failed in interval {k}"
            xk = np.array(res["xf"]) * ocp.x_scale[:, None]
            XF[:, k * d:(k + 1) * d] = xk
            q = np.array(res["qf"]).reshape(-1)
            quad += float(q[-1]) if q.size else 0.0
            x = xk[:, -1] / ocp.x_scale
        return XF, quad, None

    def verify(self, sol: OCPSolution, deviation_tol: float = 1e-4, drift_tol: float = 1e-8) -> VerificationReport:
        t0 = time.perf_counter()
        ocp = self.ocp
        names = ocp.state_names
        mon = ocp.verification.monitored
        reasons: list[str] = []
        errors, XF_int, quad_int = self._per_interval(sol)
        XF_hor, quad_hor, failure = self._horizon(sol)
        if failure:
            reasons.append(failure)
        inv = self._fun["invariants"]
        npts = sol.X.shape[1]

        def drift(X):
            if inv.numel_out(0) == 0 or not np.all(np.isfinite(X)):
                return 0.0 if inv.numel_out(0) == 0 else np.inf
            phi = np.array(inv.map(X.shape[1])(X, np.tile(sol.p[:, None], (1, X.shape[1]))))
            return float(np.max(np.abs(phi)))

        d_nodes = drift(sol.X)
        d_int = drift(XF_int)
        d_hor = drift(XF_hor)
        dev_int = np.abs(XF_int - sol.X[:, 1:])
        dev_hor = np.abs(XF_hor - sol.X[:, 1:])
        by_state_int = {names[i]: float(np.max(dev_int[i])) for i in range(ocp.nx)}
        by_state_hor = {names[i]: float(np.max(dev_hor[i])) for i in range(ocp.nx)}
        max_int = float(np.max(errors)) if errors.size else 0.0
        max_hor = float(np.max(dev_hor[mon])) if np.all(np.isfinite(dev_hor)) else np.inf
        # the Mayer term at the re-integrated end point
        E = self._fun["boundary"]
        mayer_col = float(E(sol.X[:, 0], sol.X[:, -1], sol.tf, sol.p)[1])
        mayer_hor = float(E(sol.X[:, 0], XF_hor[:, -1], sol.tf, sol.p)[1]) if np.all(np.isfinite(XF_hor[:, -1])) else np.nan
        obj_int = float(np.sum(quad_int)) + mayer_col
        obj_hor = float(quad_hor) + mayer_hor
        if not (max_int < deviation_tol):
            reasons.append(f"per-interval state deviation {max_int:.3g} >= tolerance {deviation_tol:.1e}")
        if not (d_nodes < drift_tol):
            reasons.append(f"closure drift at the solution nodes {d_nodes:.3g} >= {drift_tol:.1e}")
        if not (d_hor < drift_tol):
            reasons.append(f"closure drift along the re-integration {d_hor:.3g} >= {drift_tol:.1e}")
        if not sol.success:
            reasons.insert(0, f"solver status {sol.status}")
        verified = not reasons
        return VerificationReport(
            verified=verified, reasons=reasons, deviation_tol=deviation_tol, drift_tol=drift_tol,
            interval_errors=errors, max_interval_deviation=max_int,
            interval_deviation_by_state=by_state_int, horizon_deviation_by_state=by_state_hor,
            max_horizon_deviation=max_hor, drift_nodes=d_nodes, drift_interval=d_int, drift_horizon=d_hor,
            objective_nlp=float(sol.objective), objective_interval_quadrature=obj_int,
            objective_horizon_quadrature=obj_hor,
            horizon_states=np.hstack([sol.X[:, :1], XF_hor]) if npts else XF_hor,
            time_s=time.perf_counter() - t0)
