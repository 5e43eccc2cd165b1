"""Independent verification of a collocation solution by re-integration (CasADi CVODES).

IPOPT can report success on a discretisation whose dynamics are poor, so every solution is
re-integrated with a variable-step, variable-order integrator (SUNDIALS CVODES, tolerances far below the
collocation error) using the *explicit* dynamics of :meth:`OCP.set_verification` — for a closed
chain, the index-1 system solved for accelerations and multipliers at each instant — which the
transcription never sees. The control inside each interval is the polynomial the transcription
implies (degree ``d − 1`` through the collocation values).

Integrator method (``method``): ``"adams"`` (default) is CVODES's variable-order Adams–Moulton
method with functional iteration — no Jacobian, about 2.5× cheaper than BDF on the push problem
at the same tolerances, because the re-integrated dynamics are not stiff at these step sizes. Where
functional iteration fails (a stiff stretch), that call is repeated with BDF and Newton iteration
and the report says so (``integrator.fallbacks``); ``"bdf"`` uses BDF throughout. With ``jit``
(the solver's setting), the DAE and its derivatives are compiled C (:mod:`handrim.ocp.jit`,
cached on disk), which halves the time again; values are those of the interpreted DAE.

Two re-integrations are made:

* **per interval**: from the collocation state at the start of each interval; the deviation at
  the interval's collocation points is the local error estimate that also drives mesh
  refinement;
* **whole horizon**: from the initial state only, chaining the intervals — the trajectory the
  optimal controls really produce. Its deviation from the collocation states measures how the
  local errors accumulate through the (unstable) dynamics.

Deviations are reported per named state *group* (e.g. ``angle`` in rad, ``speed`` in rad/s) as
``interval_<group>_deviation_<unit>`` and ``horizon_<group>_deviation_<unit>``; each invariant of
the problem (e.g. ``closure_position_m`` = max |Φ(q)|, ``closure_velocity_m_s`` = max |J q̇|) as its
largest magnitude over the solution's nodes and both re-integrations; the cost recomputed by
quadrature (a CVODES quadrature state) along both re-integrations as ``objective_quadrature_rel``,
the larger relative difference from the NLP's objective. Every quantity for which the caller
gives a tolerance becomes a **check** ``{name, value, tolerance, passed}``, and so does
``solver_status`` (passes only for IPOPT's ``Solve_Succeeded``). ``verified`` is true exactly when
every check passed; the reasons name the failing checks.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from handrim.ocp import jit as _jit
from handrim.ocp.collocation import OCPSolution
from handrim.ocp.problem import OCP

#: the only IPOPT status that counts as a solved problem
SOLVED_STATUS = "Solve_Succeeded"
#: bump when the compiled verification DAE's layout changes (part of its JIT cache key)
VERIFY_FORMAT = 1
#: CVODES step limit of one Adams call before that call is repeated with BDF
ADAMS_MAX_STEPS = 20000


@dataclass(frozen=True)
class Check:
    """One verification check: the measured ``value`` against ``tolerance`` (``passed``)."""

    name: str
    value: float | str
    tolerance: float | str
    passed: bool

    def to_dict(self) -> dict:
        def clean(v):
            return None if isinstance(v, float) and not math.isfinite(v) else v

        return {"name": self.name, "value": clean(self.value), "tolerance": self.tolerance, "passed": bool(self.passed)}

    def describe(self) -> str:
        if isinstance(self.value, str):
            return f"{self.name} {self.value} (needs {self.tolerance})"
        return f"{self.name} {self.value:.3g} > tolerance {self.tolerance:.1e}"


@dataclass
class VerificationReport:
    verified: bool
    checks: list[Check]
    quantities: dict[str, float]  # every measured quantity, checked or not
    interval_deviations: dict[str, np.ndarray]  # group -> per-interval max deviation
    interval_deviation_by_state: dict[str, float]
    horizon_deviation_by_state: dict[str, float]
    closure: dict[str, dict[str, float]]  # invariant -> {nodes, interval, horizon}
    objective_nlp: float
    objective_interval_quadrature: float
    objective_horizon_quadrature: float
    horizon_states: np.ndarray  # re-integrated states at the solution's nodes
    time_s: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def reasons(self) -> list[str]:
        """One line per failing check."""
        return [c.describe() for c in self.checks if not c.passed]

    @property
    def failed_checks(self) -> list[str]:
        return [c.name for c in self.checks if not c.passed]

    def check(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)

    def to_dict(self) -> dict:
        def clean(v):
            return None if not math.isfinite(v) else float(v)

        return {
            "verified": bool(self.verified),
            "checks": [c.to_dict() for c in self.checks],
            "failed_checks": self.failed_checks,
            "reasons": self.reasons,
            "quantities": {k: clean(v) for k, v in self.quantities.items()},
            "interval_deviation_by_state": self.interval_deviation_by_state,
            "horizon_deviation_by_state": self.horizon_deviation_by_state,
            "closure": {k: {kk: clean(vv) for kk, vv in v.items()} for k, v in self.closure.items()},
            "objective_nlp": self.objective_nlp,
            "objective_interval_quadrature": clean(self.objective_interval_quadrature),
            "objective_horizon_quadrature": clean(self.objective_horizon_quadrature),
            **self.extra,
        }


class Verifier:
    """Re-integrates solutions of one OCP at one collocation degree (integrator built once)."""

    def __init__(
        self,
        ocp: OCP,
        degree: int,
        rtol: float,
        atol: float,
        max_num_steps: int = 100000,
        method: str = "adams",
        jit: str | bool | None = "false",
        jit_cache_dir=None,
    ):
        if ocp.verification is None:
            raise ValueError("the OCP has no explicit dynamics for verification (set_verification)")
        if method not in ("adams", "bdf"):
            raise ValueError(f"verification method {method!r}: use 'adams' or 'bdf'")
        self.ocp = ocp
        self.degree = degree
        fun = ocp.functions()
        tau = np.asarray(ca.collocation_points(degree, "radau"), dtype=float)
        self.tau = tau
        nx, nu, npar = ocp.nx, ocp.nu, ocp.np
        xs = ca.SX.sym("xs", nx)  # scaled state
        s = ca.SX.sym("s")  # normalised time in the interval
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
        if z.numel() != ocp.nz:
            raise ValueError(
                f"the verification's z has {z.numel()} entries, the OCP {ocp.nz}: the cost "
                "quadrature needs every algebraic variable"
            )
        L = fun["lagrange"](x, u, z, p)
        pp = ca.vertcat(p, h, ca.vec(Uc))
        dae = {"x": xs, "t": s, "p": pp, "ode": h * xdot / ocp.x_scale, "quad": h * L}
        self.compiled = False
        mode = _jit.effective_mode(jit)
        if mode != "false":
            # the DAE (and the derivatives CVODES takes of it) as compiled C: same values, about
            # 2x less time per re-integration than the SX virtual machine (docs/method.md §8.5)
            none = ca.SX(0, 1)
            fn = ca.Function(
                "verify_dae",
                [s, xs, none, pp, none],
                [dae["ode"], none, dae["quad"], none],
                ["t", "x", "z", "p", "u"],
                ["ode", "alg", "quad", "zero"],
            )
            # keyed by the exact DAE (its serialisation carries the model, scales, control basis
            # and parameter layout), so no change to this file can load an old library
            key = hashlib.sha256(f"verify format {VERIFY_FORMAT}\0casadi {ca.__version__}\0".encode())
            key.update(fn.serialize().encode())
            compiled = _jit.compile_function(
                fn, mode, jit_cache_dir, source_key=f"verify:{key.hexdigest()}", derivatives=True
            )
            if compiled is not fn:
                dae, self.compiled = compiled, True
        opts = {"abstol": atol, "reltol": rtol, "max_num_steps": max_num_steps}
        self.method = method
        self._bdf_args = ("reintegrate_bdf", "cvodes", dae, 0.0, list(tau), opts)
        self._bdf: ca.Function | None = None
        if method == "adams":
            # a stiff stretch shows as a convergence failure or as step exhaustion (a converged
            # interval takes about 70 steps): give up early there and let BDF take that call
            adams = {
                **opts,
                "linear_multistep_method": "adams",
                "nonlinear_solver_iteration": "functional",
                "max_num_steps": min(max_num_steps, ADAMS_MAX_STEPS),
            }
            self.integrator = ca.integrator("reintegrate", "cvodes", dae, 0.0, list(tau), adams)
        else:
            self.integrator = self.bdf
        self.fallbacks = 0  # calls of the last verify() repeated with BDF
        self._maps: dict[tuple[str, int], ca.Function] = {}
        self._last_interval: tuple | None = None  # (integrator, solution key, re-integration, fallbacks)
        self._fun = fun
        self.groups = ocp.verification.groups

    def forget(self) -> None:
        """Drop the kept interval re-integration (a benchmark timing a fresh verification)."""
        self._last_interval = None

    @property
    def bdf(self) -> ca.Function:
        """The BDF integrator (built on first use: with Adams it is only the fallback)."""
        if self._bdf is None:
            self._bdf = ca.integrator(*self._bdf_args)
        return self._bdf

    def _param_matrix(self, sol: OCPSolution) -> np.ndarray:
        """The integrator's parameters per interval, one column each: the NLP parameters, the
        interval's length and its controls at the collocation points (point by point)."""
        d, N = self.degree, sol.mesh.n_intervals
        h = sol.tf * np.asarray(sol.mesh.fractions, dtype=float)
        U = sol.U.reshape(-1, N, d).transpose(1, 2, 0).reshape(N, -1)  # row k: u(τ_1), …, u(τ_d)
        return np.vstack([np.tile(sol.p[:, None], (1, N)), h[None, :], U.T])

    # -- per interval ------------------------------------------------------------------------
    def interval_deviations(self, sol: OCPSolution) -> dict[str, np.ndarray]:
        """Per-interval max deviation of each state group (the mesh-refinement estimate)."""
        return self._per_interval(sol)[0]

    def _per_interval(self, sol: OCPSolution):
        # the mesh refinement asks for the interval deviations of a solution and then verifies the
        # same solution: the last result is kept for the integrator that made it, keyed by what it
        # depends on (the solution's values, not its identity)
        key = (sol.mesh, sol.tf, sol.p.tobytes(), sol.X.tobytes(), sol.U.tobytes())
        last = self._last_interval
        if last is not None and last[0] is self.integrator and last[1] == key:
            self.fallbacks += last[3]  # counted as if integrated again
            return last[2]
        before = self.fallbacks
        out = self._reintegrate_intervals(sol)
        self._last_interval = (self.integrator, key, out, self.fallbacks - before)
        return out

    def _reintegrate_intervals(self, sol: OCPSolution):
        ocp, d, N = self.ocp, self.degree, sol.mesh.n_intervals
        P = self._param_matrix(sol)
        X0 = np.column_stack([sol.X[:, k * d] / ocp.x_scale for k in range(N)])
        try:
            res = self._call(X0, P, N)
        except RuntimeError:
            inf = {g: np.full(N, np.inf) for g in self.groups}
            return inf, np.full((ocp.nx, N * d), np.nan), np.full(N, np.nan)
        XF = np.array(res["xf"]) * ocp.x_scale[:, None]  # nx × (N·d), grouped by interval
        QF = np.array(res["qf"]).reshape(-1, N * d)
        dev = np.abs(XF - sol.X[:, 1:])
        per_group = {g: dev[idx].reshape(len(idx), N, d).max(axis=(0, 2)) for g, (idx, _unit) in self.groups.items()}
        quad = QF[:, d - 1 :: d].sum(axis=0) if QF.size else np.zeros(N)
        return per_group, XF, quad

    def _call(self, x0, p, n_map: int | None = None):
        """One integrator call (mapped over ``n_map`` intervals if given); a failure of the Adams
        method is repeated once with BDF."""

        def run(f: ca.Function):
            if n_map is None:
                return f(x0=x0, p=p)
            key = (f.name(), n_map)
            if key not in self._maps:
                self._maps[key] = f.map(n_map)
            return self._maps[key](x0=x0, p=p)

        try:
            return run(self.integrator)
        except RuntimeError:
            if self.method != "adams":
                raise
            self.fallbacks += 1
            return run(self.bdf)

    # -- whole horizon -----------------------------------------------------------------------
    def _horizon(self, sol: OCPSolution):
        """The whole-horizon re-integration: ``(states at the collocation points, cost quadrature,
        failure message or None)``. One chained call (``mapaccum`` over the intervals, each started
        from the previous one's end exactly as the loop below starts it); when that call fails,
        the loop interval by interval, which repeats a failed Adams call with BDF and says where
        the re-integration broke down."""
        ocp, d, N = self.ocp, self.degree, sol.mesh.n_intervals
        P = self._param_matrix(sol)
        try:
            out = self._chain(N, P.shape[0])(sol.X[:, 0] / ocp.x_scale, P)
        except RuntimeError:
            return self._horizon_by_interval(sol, P)
        XF = np.array(out[1]) * ocp.x_scale[:, None]
        q = np.array(out[2]).reshape(-1, N * d)
        quad = 0.0
        if q.size:
            for k in range(N):  # summed in the loop's order
                quad += float(q[-1, k * d + d - 1])
        return XF, quad, None

    def _chain(self, n: int, n_p: int) -> ca.Function:
        """``(x0, P) -> (end states, states at the collocation points, quadratures)`` of ``n``
        chained intervals of the integrator (``n_p`` parameters per interval). The state handed on
        is the end state unscaled and scaled again, as the loop does it in numpy, so both give the
        same numbers."""
        f = self.integrator
        key = (f"chain:{f.name()}", n)
        if key not in self._maps:
            x = ca.MX.sym("x", self.ocp.nx)
            p = ca.MX.sym("p", n_p)
            res = f(x0=x, p=p)
            scale = ca.DM(self.ocp.x_scale)
            handed_on = (res["xf"][:, -1] * scale) / scale
            step = ca.Function("reintegrate_step", [x, p], [handed_on, res["xf"], res["qf"]])
            self._maps[key] = step.mapaccum("reintegrate_chain", n)
        return self._maps[key]

    def _horizon_by_interval(self, sol: OCPSolution, P: np.ndarray | None = None):
        ocp, d, N = self.ocp, self.degree, sol.mesh.n_intervals
        P = self._param_matrix(sol) if P is None else P
        x = sol.X[:, 0] / ocp.x_scale
        XF = np.full((ocp.nx, N * d), np.nan)
        quad = 0.0
        for k in range(N):
            try:
                res = self._call(x, P[:, k])
            except RuntimeError:
                return XF, np.nan, f"whole-horizon re-integration failed in interval {k}"
            xk = np.array(res["xf"]) * ocp.x_scale[:, None]
            XF[:, k * d : (k + 1) * d] = xk
            q = np.array(res["qf"]).reshape(-1)
            quad += float(q[-1]) if q.size else 0.0
            x = xk[:, -1] / ocp.x_scale
        return XF, quad, None

    def _invariant_max(self, name: str, X: np.ndarray, p: np.ndarray) -> float:
        if not np.all(np.isfinite(X)):
            return math.inf
        key = (f"invariant:{name}", X.shape[1])
        if key not in self._maps:  # one mapped function per invariant and trajectory length
            self._maps[key] = self._fun["invariants"][name].map(X.shape[1])
        phi = np.array(self._maps[key](X, np.tile(p[:, None], (1, X.shape[1]))))
        return float(np.max(np.abs(phi))) if phi.size else 0.0

    def horizon_contributions(
        self, sol: OCPSolution, report: VerificationReport, tolerances: Mapping[str, float]
    ) -> np.ndarray:
        """Each interval's share of ``report``'s whole-horizon deviation of ``sol``, in multiples of
        the horizon tolerances (``horizon_<group>_deviation_<unit>`` in ``tolerances``; see
        :func:`horizon_error_contributions`). The per-interval re-integration is the kept one."""
        scale = np.full(self.ocp.nx, np.inf)
        for g, (idx, unit) in self.groups.items():
            tol = tolerances.get(f"horizon_{g}_deviation_{unit}")
            if tol is not None:
                scale[list(idx)] = float(tol)
        d, n = self.degree, sol.mesh.n_intervals
        ends = np.arange(n) * d + d - 1
        x_end = sol.X[:, 1:][:, ends]
        XF_int = self._per_interval(sol)[1]
        XF_hor = report.horizon_states[:, 1:]
        local = (XF_int[:, ends] - x_end) / scale[:, None]
        horizon = (XF_hor[:, ends] - x_end) / scale[:, None]
        if not (np.all(np.isfinite(local)) and np.all(np.isfinite(horizon))):
            return np.full(n, np.inf)
        return horizon_error_contributions(local, horizon)

    # -- the verdict -------------------------------------------------------------------------
    def verify(self, sol: OCPSolution, tolerances: Mapping[str, float]) -> VerificationReport:
        """Re-integrate ``sol`` and check every quantity named in ``tolerances`` (plus the solver
        status). Unknown names raise ``KeyError`` (a typo must not silently drop a check)."""
        t0 = time.perf_counter()
        ocp = self.ocp
        names = ocp.state_names
        self.fallbacks = 0
        per_group, XF_int, quad_int = self._per_interval(sol)
        XF_hor, quad_hor, failure = self._horizon(sol)
        dev_int = np.abs(XF_int - sol.X[:, 1:])
        dev_hor = np.abs(XF_hor - sol.X[:, 1:])
        finite_int = np.all(np.isfinite(dev_int))
        finite_hor = np.all(np.isfinite(dev_hor))
        quantities: dict[str, float] = {}
        for g, (idx, unit) in self.groups.items():
            quantities[f"interval_{g}_deviation_{unit}"] = float(np.max(per_group[g])) if per_group[g].size else 0.0
            quantities[f"horizon_{g}_deviation_{unit}"] = float(np.max(dev_hor[idx])) if finite_hor else math.inf
        closure: dict[str, dict[str, float]] = {}
        for name in self._fun["invariants"]:
            c = {
                "nodes": self._invariant_max(name, sol.X, sol.p),
                "interval": self._invariant_max(name, XF_int, sol.p),
                "horizon": self._invariant_max(name, XF_hor, sol.p),
            }
            closure[name] = c
            quantities[name] = max(c.values())
        # the cost recomputed along both re-integrations (Mayer term at the re-integrated end point)
        E = self._fun["boundary"]
        mayer_col = float(E(sol.X[:, 0], sol.X[:, -1], sol.tf, sol.p)[1])
        mayer_hor = (
            float(E(sol.X[:, 0], XF_hor[:, -1], sol.tf, sol.p)[1]) if np.all(np.isfinite(XF_hor[:, -1])) else math.nan
        )
        obj_int = float(np.sum(quad_int)) + mayer_col
        obj_hor = float(quad_hor) + mayer_hor
        scale = max(abs(float(sol.objective)), 1e-300)
        rel = [abs(o - float(sol.objective)) / scale for o in (obj_int, obj_hor)]
        quantities["objective_quadrature_rel"] = max(rel) if all(math.isfinite(r) for r in rel) else math.inf

        checks = [Check("solver_status", str(sol.status), SOLVED_STATUS, sol.status == SOLVED_STATUS)]
        for name, tol in tolerances.items():
            if name not in quantities:
                raise KeyError(f"no verification quantity {name!r}; this problem measures {sorted(quantities)}")
            value = quantities[name]
            checks.append(Check(name, value, float(tol), bool(math.isfinite(value) and value <= float(tol))))
        extra = {"reintegration_failure": failure} if failure else {}
        extra["integrator"] = {"method": self.method, "fallbacks": self.fallbacks}
        if not finite_int:
            extra["interval_reintegration_failure"] = "a per-interval re-integration failed"
        verified = all(c.passed for c in checks)
        return VerificationReport(
            verified=verified,
            checks=checks,
            quantities=quantities,
            interval_deviations=per_group,
            interval_deviation_by_state={
                names[i]: float(np.max(dev_int[i])) if finite_int else math.inf for i in range(ocp.nx)
            },
            horizon_deviation_by_state={
                names[i]: float(np.max(dev_hor[i])) if finite_hor else math.inf for i in range(ocp.nx)
            },
            closure=closure,
            objective_nlp=float(sol.objective),
            objective_interval_quadrature=obj_int,
            objective_horizon_quadrature=obj_hor,
            horizon_states=np.hstack([sol.X[:, :1], XF_hor]),
            time_s=time.perf_counter() - t0,
            extra=extra,
        )


def horizon_error_contributions(local: np.ndarray, horizon: np.ndarray) -> np.ndarray:
    """Each interval's share of the whole-horizon deviation, from the two re-integrations.

    ``local[:, k]`` and ``horizon[:, k]`` are the deviations from the collocation state at the end
    of interval ``k`` of the per-interval re-integration (which starts from the collocation state,
    so it is interval ``k``'s own error δ_k) and of the whole-horizon one (e_k), each component
    divided by its horizon tolerance (a component without one: 0).

    To first order e_k = Φ_k e_{k−1} + δ_k. The growth of the carried error, a_k = ‖e_k − δ_k‖ /
    ‖e_{k−1}‖ (max norm; 1 where e_{k−1} = 0), stands in for the transition matrix Φ_k along the
    error the re-integration actually carries, so δ_k reaches the end of interval m ≥ k as
    ‖δ_k‖ Π_{j=k+1..m} a_j. Returns c_k = ‖δ_k‖ · max_{m≥k} Π_{j=k+1..m} a_j, in multiples of the
    horizon tolerance, scaled so that the predicted worst deviation, max_m Σ_{k≤m} ‖δ_k‖ Π a_j,
    equals the measured max_k ‖e_k‖ (the triangle inequality overstates it: errors partly cancel).
    """
    local = np.asarray(local, float)
    horizon = np.asarray(horizon, float)
    n = local.shape[1]
    if n == 0:
        return np.zeros(0)
    own = np.abs(local).max(axis=0)  # ‖δ_k‖
    size = np.abs(horizon).max(axis=0)  # ‖e_k‖
    carried = np.abs(horizon[:, 1:] - local[:, 1:]).max(axis=0)  # ‖e_k − δ_k‖, k ≥ 1
    growth = np.ones(n)
    before = size[:-1]
    growth[1:] = np.where(before > 0, carried / np.where(before > 0, before, 1.0), 1.0)
    log_gain = np.cumsum(np.log(np.maximum(growth, 1e-300)))  # log Π_{j≤m} a_j
    # max over m ≥ k of Π_{j=k+1..m} a_j = exp(max_{m≥k} log_gain_m − log_gain_k)
    reach = np.exp(np.maximum.accumulate(log_gain[::-1])[::-1] - log_gain)
    share = own * reach
    predicted = np.zeros(n)  # Σ_{k≤m} ‖δ_k‖ Π_{j=k+1..m} a_j, by the recursion P_m = a_m P_{m−1} + ‖δ_m‖
    acc = 0.0
    for m in range(n):
        acc = growth[m] * acc + own[m]
        predicted[m] = acc
    worst = float(predicted.max())
    return share * (float(size.max()) / worst) if worst > 0 else share


def normalised_interval_errors(deviations: Mapping[str, np.ndarray], tolerances: Mapping[str, float]) -> np.ndarray:
    """Per-interval error as a multiple of its tolerance, the worst group: ``max_g e_g / tol_g``
    (≤ 1 everywhere = the mesh meets every group's tolerance). Groups without a tolerance are ignored."""
    ratios = [np.asarray(deviations[g], float) / float(tol) for g, tol in tolerances.items()]
    if not ratios:
        raise ValueError("no mesh tolerance given")
    return np.max(np.vstack(ratios), axis=0)
