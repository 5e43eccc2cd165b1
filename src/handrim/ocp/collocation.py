"""Legendre–Gauss–Radau direct collocation of an :class:`~handrim.ocp.problem.OCP` (CasADi + IPOPT).

Transcription (per mesh interval ``k`` of length ``h_k = tf · f_k``, degree ``d``):

* state nodes: ``x(0)`` and the states at the ``d`` Radau points ``τ_1 < … < τ_d = 1`` of every
  interval; the last point of interval ``k`` is the first node of interval ``k + 1`` (shared
  variable, no continuity constraint needed);
* controls and algebraic variables at the collocation points only;
* collocation equations ``Σ_r C_rj X_kr − h_k f(X_kj, U_kj, Z_kj, p) = 0``, algebraic equations
  and path constraints at every collocation point; the cost integral by the Radau quadrature
  weights. The control inside an interval is the degree ``d − 1`` polynomial through its
  collocation values — the verifier re-integrates exactly that control.

The NLP is a pure SX graph, so IPOPT gets an exact sparse Hessian of the Lagrangian. Decision
variables are ``value / scale`` (O(1) numbers), constraints are divided by their scales. The OCP
parameters ``p`` are NLP parameters: one built transcription serves any number of solves, and a
solve can be warm-started from a previous one on the same mesh (primal and dual values, IPOPT's
``warm_start_init_point``) — the basis of the seat sweeps.

Failures are values: :meth:`Collocation.solve` never raises on a solver failure; it returns an
:class:`OCPSolution` whose ``status``/``reason`` say what happened.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

from handrim.ocp.mesh import Mesh
from handrim.ocp.problem import OCP

#: IPOPT return statuses counted as a solved problem. IPOPT's "acceptable" level (a looser
#: tolerance after many slow iterations, constraint violation up to 1e-2 by default) is not one.
SUCCESS_STATUSES = {"Solve_Succeeded"}

#: IPOPT return status -> outcome of the solve, as results report it
OUTCOMES = {
    "Solve_Succeeded": "solved",
    "Solved_To_Acceptable_Level": "solved_acceptable",
    "Maximum_Iterations_Exceeded": "iteration_limit",
    "Maximum_CpuTime_Exceeded": "time_limit",
    "Maximum_WallTime_Exceeded": "time_limit",
    "Infeasible_Problem_Detected": "infeasible",
}


def solver_outcome(status: str) -> str:
    """``solved``, ``solved_acceptable``, ``iteration_limit``, ``time_limit``, ``infeasible``
    (IPOPT's local infeasibility) or ``failed`` (every other IPOPT status, evaluation errors)."""
    return OUTCOMES.get(status, "failed")


_REASONS = {
    "Solve_Succeeded": "optimal solution found",
    "Solved_To_Acceptable_Level": "solved to IPOPT's acceptable (looser) tolerance",
    "Infeasible_Problem_Detected": "IPOPT detected a locally infeasible problem",
    "Search_Direction_Becomes_Too_Small": "search direction too small (stalled)",
    "Diverging_Iterates": "iterates diverging",
    "Maximum_Iterations_Exceeded": "maximum number of iterations exceeded",
    "Maximum_CpuTime_Exceeded": "CPU-time limit exceeded",
    "Maximum_WallTime_Exceeded": "wall-time limit exceeded",
    "Restoration_Failed": "feasibility restoration failed (likely infeasible)",
    "Error_In_Step_Computation": "error in step computation",
    "Invalid_Number_Detected": "NaN or Inf in a function evaluation",
    "Not_Enough_Degrees_Of_Freedom": "too few degrees of freedom",
    "Invalid_Problem_Definition": "invalid problem definition",
}


@dataclass
class SolverOptions:
    """IPOPT settings of a transcription (exact Hessian always). ``warm_*`` apply to
    warm-started re-solves.

    Every field is ``None`` unless set: ``None`` means *not passed to IPOPT* (IPOPT's own default;
    for a ``warm_*`` field, the cold solve's setting). The pipeline builds its options from the
    validated config (``predictive.solver``, whose schema holds handrim's values and their
    reasons), so no handrim default is written here.
    """

    tol: float | None = None
    constr_viol_tol: float | None = None
    acceptable_tol: float | None = None
    max_iter: int | None = None
    max_wall_time: float | None = None
    mu_strategy: str | None = None
    linear_solver: str | None = None
    nlp_scaling_method: str | None = None
    warm_mu_init: float | None = None
    warm_bound_push: float | None = None
    warm_mu_strategy: str | None = None
    warm_ipopt: dict[str, Any] = field(default_factory=dict)  # further IPOPT options of warm-started solves only
    #: barrier parameter and bound pushes of the re-solve after a mesh refinement, which starts from
    #: the previous round's primal-dual point interpolated onto the finer mesh (already optimal up to
    #: the discretisation change); otherwise as a warm solve
    refine_mu_init: float | None = None
    refine_bound_push: float | None = None
    refine_ipopt: dict[str, Any] = field(default_factory=dict)  # on top of warm_ipopt, for that re-solve only
    #: JIT compilation of the per-interval functions: "auto" (when a C compiler is found), "true",
    #: "false"/None (see handrim.ocp.jit; results are identical either way); the library cache folder
    jit: str | bool | None = None
    jit_cache_dir: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    #: IPOPT option name of each plain field
    _IPOPT_NAMES = (
        "tol",
        "constr_viol_tol",
        "acceptable_tol",
        "max_iter",
        "max_wall_time",
        "mu_strategy",
        "linear_solver",
        "nlp_scaling_method",
    )

    @classmethod
    def from_dict(cls, d: dict | None) -> SolverOptions:
        d = dict(d or {})
        known = {k: d.pop(k) for k in list(d) if k in cls.__dataclass_fields__}
        opts = cls(**known)
        opts.extra.update(d)
        return opts

    def ipopt(self, warm: bool | str) -> dict[str, Any]:
        """IPOPT options of a cold (``False``), warm (``True``) or ``"refine"`` solve (a warm solve
        with the ``refine_*`` barrier parameter and bound pushes where set)."""
        o: dict[str, Any] = {"print_level": 0, "sb": "yes", "hessian_approximation": "exact"}
        for name in self._IPOPT_NAMES:
            value = getattr(self, name)
            if value is not None:
                o[name] = int(value) if name == "max_iter" else value
        if warm:
            refine = warm == "refine"
            mu_init = self.refine_mu_init if refine and self.refine_mu_init is not None else self.warm_mu_init
            push = self.refine_bound_push if refine and self.refine_bound_push is not None else self.warm_bound_push
            if self.warm_mu_strategy:
                o["mu_strategy"] = self.warm_mu_strategy
            o["warm_start_init_point"] = "yes"
            if mu_init is not None:
                o["mu_init"] = mu_init
            if push is not None:
                for key in (
                    "warm_start_bound_push",
                    "warm_start_bound_frac",
                    "warm_start_slack_bound_push",
                    "warm_start_slack_bound_frac",
                    "warm_start_mult_bound_push",
                ):
                    o[key] = push
        o.update(self.extra)
        if warm:
            o.update(self.warm_ipopt or {})
        if warm == "refine":
            o.update(self.refine_ipopt or {})
        return o


@dataclass
class Guess:
    """An initial guess sampled at normalised times ``s`` in [0, 1] (linearly interpolated)."""

    s: np.ndarray
    X: np.ndarray  # nx × len(s)
    U: np.ndarray | None  # nu × len(s)
    Z: np.ndarray | None  # nz × len(s)
    tf: float


def _lagrange_weights(nodes: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Matrix ``W[i, j] = ℓ_j(s_i)`` of the Lagrange basis through ``nodes``."""
    s = np.atleast_1d(np.asarray(s, dtype=float))
    W = np.ones((s.size, nodes.size))
    for j, nj in enumerate(nodes):
        for m, nm in enumerate(nodes):
            if m != j:
                W[:, j] *= (s - nm) / (nj - nm)
    return W


@dataclass
class OCPSolution:
    """A solved (or failed) transcription: values in physical units, solver stats, warm-start data.

    ``t`` holds every state node (``0`` then each interval's collocation points), ``X`` the states
    there; ``U`` and ``Z`` live at the collocation points ``t[1:]``.
    """

    status: str
    success: bool
    reason: str
    iterations: int
    objective: float
    solve_time: float
    mesh: Mesh
    tf: float
    p: np.ndarray
    t: np.ndarray
    X: np.ndarray
    U: np.ndarray
    Z: np.ndarray
    w: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    state_names: list[str]
    control_names: list[str]
    algebraic_names: list[str]
    warm_started: bool = False

    # -- structure ----------------------------------------------------------------------------
    @property
    def d(self) -> int:
        return self.mesh.degree

    @property
    def mesh_times(self) -> np.ndarray:
        return self.mesh.breakpoints * self.tf

    def interval_nodes(self, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """States at ``[start, τ_1 … τ_d]`` of interval ``k``, controls and algebraics at ``τ_j``."""
        d = self.d
        xs = self.X[:, k * d : k * d + d + 1]
        return xs, self.U[:, k * d : (k + 1) * d], self.Z[:, k * d : (k + 1) * d], self.t[k * d : k * d + d + 1]

    def _locate(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        b = self.mesh.breakpoints
        s = np.clip(t / self.tf, 0.0, 1.0)
        k = np.clip(np.searchsorted(b, s, side="right") - 1, 0, self.mesh.n_intervals - 1)
        f = np.asarray(self.mesh.fractions)
        return k, (s - b[k]) / f[k]

    def _interp(self, t, which: str) -> np.ndarray:
        k_all, tau_loc = self._locate(t)
        tau = self.mesh.tau
        nodes = np.concatenate([[0.0], tau]) if which == "X" else tau
        # every point at once: its interval's node values (columns k·d …) times its basis weights
        cols = k_all[:, None] * self.d + np.arange(nodes.size)
        return np.einsum("npj,pj->np", getattr(self, which)[:, cols], _lagrange_weights(nodes, tau_loc))

    def x_at(self, t) -> np.ndarray:
        """States at times ``t`` from the collocation polynomials."""
        return self._interp(t, "X")

    def u_at(self, t) -> np.ndarray:
        """Controls at times ``t`` from the degree ``d − 1`` polynomial of each interval."""
        return self._interp(t, "U")

    def z_at(self, t) -> np.ndarray:
        return self._interp(t, "Z")

    def named(self, name: str) -> np.ndarray:
        """The node values of a named state (``t``), control or algebraic variable (``t[1:]``)."""
        for names, data in ((self.state_names, self.X), (self.control_names, self.U), (self.algebraic_names, self.Z)):
            if name in names:
                return data[names.index(name)]
        raise KeyError(name)


class Collocation:
    """An LGR transcription of ``ocp`` on ``mesh``; build once, :meth:`solve` many times."""

    def __init__(self, ocp: OCP, mesh: Mesh, options: SolverOptions | dict | None = None, backend: str = "structured"):
        t_start = time.perf_counter()
        self.ocp = ocp
        self.mesh = mesh
        self.options = options if isinstance(options, SolverOptions) else SolverOptions.from_dict(options)
        nx, nu, nz = ocp.nx, ocp.nu, ocp.nz
        d, N = mesh.degree, mesh.n_intervals
        self.tau = mesh.tau
        C, D, B = ca.collocation_coeff(list(self.tau))
        C, B = np.array(C), np.array(B).reshape(-1)
        self.quadrature_weights = B
        xs, us, zs = ocp.x_scale, ocp.u_scale, ocp.z_scale
        free_tf = ocp.free_final_time

        self.backend = backend
        nv = nx + nu + nz
        self.n_variables = nx + N * d * nv + (1 if free_tf else 0)
        self.jit_compiled = False  # per-interval functions JIT-compiled (structured backend only)
        if backend == "structured":
            from handrim.ocp.structured import build_structured_nlp

            self._nlp, self._derivatives, fns = build_structured_nlp(
                ocp, mesh, self.n_variables, self.options.jit, self.options.jit_cache_dir
            )
            self.jit_compiled = fns.compiled
        elif backend == "sx":
            self._nlp, self._derivatives = self._build_sx(ocp, mesh, C, B), {}
        else:
            raise ValueError(f"unknown backend {backend!r} (structured or sx)")
        self.n_constraints = int(self._nlp["g"].numel())
        na = int(ocp.alg.numel())
        plb, pub, pscale = ocp.path_bounds()
        self.rows_per_point = nx + na + int(pscale.size)  # defects, algebraic rows, path rows
        blb, bub, bscale = ocp.boundary_bounds()

        # bounds of the scaled variables
        xlb, xub = ocp.x_bounds.lb / xs, ocp.x_bounds.ub / xs
        x0lb = np.maximum(ocp.x_bounds.lb, ocp.x0_bounds.lb) / xs
        x0ub = np.minimum(ocp.x_bounds.ub, ocp.x0_bounds.ub) / xs
        xflb = np.maximum(ocp.x_bounds.lb, ocp.xf_bounds.lb) / xs
        xfub = np.minimum(ocp.x_bounds.ub, ocp.xf_bounds.ub) / xs
        ulb, uub = ocp.u_bounds.lb / us, ocp.u_bounds.ub / us
        zlb, zub = ocp.z_bounds.lb / zs, ocp.z_bounds.ub / zs
        LB = np.tile(np.concatenate([xlb, ulb, zlb]), (N * d, 1))
        UB = np.tile(np.concatenate([xub, uub, zub]), (N * d, 1))
        LB[-1, :nx], UB[-1, :nx] = xflb, xfub
        lbw = [x0lb, LB.reshape(-1)]
        ubw = [x0ub, UB.reshape(-1)]
        if free_tf:
            lbw.append([ocp.tf_bounds[0] / ocp.tf_scale])
            ubw.append([ocp.tf_bounds[1] / ocp.tf_scale])
        self.lbw = np.concatenate(lbw)
        self.ubw = np.concatenate(ubw)
        if np.any(self.lbw > self.ubw):
            bad = np.where(self.lbw > self.ubw)[0][:5]
            raise ValueError(f"inconsistent variable bounds at NLP indices {bad.tolist()}")
        # per collocation point: defects and algebraic rows (= 0), then the path rows, whose
        # bounds may depend on the point's normalised time (OCP.add_path(from_s=…))
        s_points = (
            mesh.breakpoints[:-1, None] + np.asarray(self.tau)[None, :] * np.asarray(mesh.fractions)[:, None]
        ).ravel()
        PLB, PUB = ocp.path_bounds_at(s_points)
        zero = np.zeros((nx + na, N * d))
        pt_lb = np.vstack([zero, PLB / pscale[:, None] if plb.size else np.zeros((0, N * d))])
        pt_ub = np.vstack([zero, PUB / pscale[:, None] if pub.size else np.zeros((0, N * d))])
        self.lbg = np.concatenate([pt_lb.T.reshape(-1), blb / bscale if blb.size else np.zeros(0)])
        self.ubg = np.concatenate([pt_ub.T.reshape(-1), bub / bscale if bub.size else np.zeros(0)])

        self._solvers: dict[tuple[bool, int | None], ca.Function] = {}
        self._solver(warm=False)
        self.build_time = time.perf_counter() - t_start

    @staticmethod
    def _build_sx(ocp: OCP, mesh: Mesh, C: np.ndarray, B: np.ndarray) -> dict:
        """The whole NLP as one SX graph (IPOPT's derivatives generated from it by CasADi)."""
        fun = ocp.functions()
        nx, nu, nz, npar = ocp.nx, ocp.nu, ocp.nz, ocp.np
        d, N = mesh.degree, mesh.n_intervals
        xs, us, zs = ocp.x_scale, ocp.u_scale, ocp.z_scale
        free_tf = ocp.free_final_time
        X0 = ca.SX.sym("X0", nx)
        XC = ca.SX.sym("XC", nx, N * d)
        UC = ca.SX.sym("UC", nu, N * d)
        ZC = ca.SX.sym("ZC", nz, N * d)
        TF = ca.SX.sym("TF") if free_tf else None
        P = ca.SX.sym("P", npar)
        tf = TF * ocp.tf_scale if free_tf else ca.SX(ocp.tf_bounds[0])
        X0r = X0 * xs
        XR = ca.diag(xs) @ XC if nx else XC
        UR = ca.diag(us) @ UC if nu else UC
        ZR = ca.diag(zs) @ ZC if nz else ZC
        XDOT, ALG, PATH, L = fun["dynamics"].map(N * d)(XR, UR, ZR, ca.repmat(P, 1, N * d))
        frac = np.asarray(mesh.fractions)
        XS = ca.horzcat(X0r, XR)
        defects = []
        for k in range(N):
            Zk = XS[:, k * d : k * d + d + 1]
            defects.append((Zk @ C - tf * frac[k] * XDOT[:, k * d : (k + 1) * d]) / ca.repmat(xs, 1, d))
        g_blocks = [ca.horzcat(*defects)]
        if ALG.numel():
            g_blocks.append(ALG / ca.repmat(ocp.alg_scale, 1, N * d))
        _plb, _pub, pscale = ocp.path_bounds()
        if PATH.numel():
            g_blocks.append(PATH / ca.repmat(pscale, 1, N * d))
        G_points = ca.vec(ca.vertcat(*g_blocks))
        bnd, E = fun["boundary"](X0r, XR[:, -1], tf, P)
        _blb, _bub, bscale = ocp.boundary_bounds()
        g = ca.vertcat(G_points, bnd / bscale) if bnd.numel() else G_points
        weights = np.concatenate([frac[k] * B for k in range(N)])
        J = (tf * ca.dot(L.T, weights) + E) / ocp.objective_scale
        w = ca.vertcat(X0, ca.vec(ca.vertcat(XC, UC, ZC)), *([TF] if free_tf else []))
        return {"x": w, "p": P, "f": J, "g": g}

    # -- solvers ---------------------------------------------------------------------------
    def _solver(self, warm: bool | str, max_iter: int | None = None) -> ca.Function:
        """The IPOPT solver of a cold (``False``), warm (``True``) or ``"refine"`` solve."""
        key = (warm, max_iter)
        if key not in self._solvers:
            ipopt = self.options.ipopt(warm)
            if max_iter is not None:
                ipopt["max_iter"] = int(max_iter)
            opts = {"ipopt": ipopt, "print_time": False, "error_on_fail": False, **self._derivatives}
            if self.backend == "structured":
                # f, g and the multipliers as IPOPT reports them at its final iterate, instead of a
                # re-evaluation through CasADi's "nlp_grad" (a reverse-mode derivative of the whole
                # NLP graph, built for every solver; the parameter multipliers are never used) —
                # which JIT-compiled interval functions could not provide. Same in both modes, so
                # compiled and interpreted solves give identical results.
                opts.update(no_nlp_grad=True, calc_f=False, calc_g=False, calc_lam_p=False, calc_lam_x=False)
            name = {False: "ocp", True: "ocp_warm", "refine": "ocp_refine"}[warm]
            self._solvers[key] = ca.nlpsol(name, "ipopt", self._nlp, opts)
        return self._solvers[key]

    def prepare_warm(self) -> None:
        """Build the warm-start solver now (so its construction is not timed as a solve)."""
        self._solver(warm=True)

    # -- packing -----------------------------------------------------------------------------
    def _pack(self, X: np.ndarray, U: np.ndarray, Z: np.ndarray, tf: float) -> np.ndarray:
        ocp, N, d = self.ocp, self.mesh.n_intervals, self.mesh.degree
        X = np.asarray(X, float).reshape(ocp.nx, N * d + 1)
        U = np.asarray(U, float).reshape(ocp.nu, N * d)
        Z = np.asarray(Z, float).reshape(ocp.nz, N * d)
        pts = np.vstack([X[:, 1:] / ocp.x_scale[:, None], U / ocp.u_scale[:, None], Z / ocp.z_scale[:, None]])
        w = [X[:, 0] / ocp.x_scale, pts.T.reshape(-1)]
        if ocp.free_final_time:
            w.append([tf / ocp.tf_scale])
        return np.concatenate(w)

    def _unpack(self, w: np.ndarray):
        ocp, N, d = self.ocp, self.mesh.n_intervals, self.mesh.degree
        nx, nu, nz = ocp.nx, ocp.nu, ocp.nz
        x0 = w[:nx] * ocp.x_scale
        pts = w[nx : nx + (nx + nu + nz) * N * d].reshape(N * d, nx + nu + nz).T
        X = np.hstack([x0[:, None], pts[:nx] * ocp.x_scale[:, None]])
        U = pts[nx : nx + nu] * ocp.u_scale[:, None]
        Z = pts[nx + nu :] * ocp.z_scale[:, None]
        tf = float(w[-1] * ocp.tf_scale) if ocp.free_final_time else float(ocp.tf_bounds[0])
        return X, U, Z, tf

    def node_times(self, tf: float) -> np.ndarray:
        return self.mesh.node_positions() * tf

    def guess_from(self, guess) -> np.ndarray:
        """Scaled initial point from ``None``, a :class:`Guess` or any :class:`OCPSolution`."""
        ocp, N, d = self.ocp, self.mesh.n_intervals, self.mesh.degree
        s_nodes = self.mesh.node_positions()
        if guess is None:
            tf = 0.5 * (ocp.tf_bounds[0] + ocp.tf_bounds[1])
            X = np.zeros((ocp.nx, N * d + 1))
            U = np.zeros((ocp.nu, N * d))
            Z = np.zeros((ocp.nz, N * d))
        elif isinstance(guess, OCPSolution):
            tf = guess.tf
            t = s_nodes * tf
            X = guess.x_at(t)
            # controls/algebraics: evaluate inside the interval that owns each collocation point
            U = guess.u_at(t[1:] - 1e-12 * tf) if ocp.nu else np.zeros((0, N * d))
            Z = guess.z_at(t[1:] - 1e-12 * tf) if ocp.nz else np.zeros((0, N * d))
        elif isinstance(guess, Guess):
            tf = float(guess.tf)

            def lin(A, n):
                if A is None:
                    return np.zeros((n, s_nodes.size))
                A = np.atleast_2d(np.asarray(A, float))
                return np.vstack([np.interp(s_nodes, guess.s, row) for row in A]) if n else np.zeros((0, s_nodes.size))

            X = lin(guess.X, ocp.nx)
            U = lin(guess.U, ocp.nu)[:, 1:]
            Z = lin(guess.Z, ocp.nz)[:, 1:]
        else:
            raise TypeError(f"unsupported guess type {type(guess).__name__}")
        tf = float(np.clip(tf, *ocp.tf_bounds))
        w = self._pack(X, U, Z, tf)
        return np.clip(w, self.lbw, self.ubw)

    # -- solve -------------------------------------------------------------------------------
    def solve(
        self,
        p=None,
        guess=None,
        warm: OCPSolution | None = None,
        warm_primal: bool = False,
        max_iter: int | None = None,
    ) -> OCPSolution:
        """Solve for parameters ``p``.

        ``warm`` (a solution on the same mesh) warm-starts primal and dual values (IPOPT's
        ``warm_start_init_point`` with small bound pushes). Otherwise ``guess`` (``None``, a
        :class:`Guess` or a solution on any mesh, interpolated) initialises the primal values.
        With ``warm_primal`` and a solution as the guess — the re-solve after mesh refinement,
        whose guess is already optimal up to discretisation error — the interpolated primal point
        and the multipliers carried over by :meth:`interpolated_duals` start a ``"refine"`` solve
        (``refine_mu_init``, ``refine_bound_push``); if that fails, the primal point alone (zero
        duals, warm options), then a cold solve. ``max_iter`` overrides the configured iteration
        limit for this solve. Iterations and times of every attempt are summed.
        """
        ocp = self.ocp
        p = np.zeros(ocp.np) if p is None else np.asarray(p, float).reshape(-1)
        use_warm = warm is not None and warm.w.size == self.n_variables and warm.mesh == self.mesh
        args = {"lbx": self.lbw, "ubx": self.ubw, "lbg": self.lbg, "ubg": self.ubg, "p": p}
        if use_warm:
            args.update(x0=np.clip(warm.w, self.lbw, self.ubw), lam_x0=warm.lam_x, lam_g0=warm.lam_g)
        else:
            args["x0"] = self.guess_from(warm if warm is not None else guess)
            src = warm if warm is not None else guess
            if warm_primal and isinstance(src, OCPSolution):
                tries: list[OCPSolution] = []
                duals = self.interpolated_duals(src)
                if duals is not None:
                    lam = {"lam_x0": duals[0], "lam_g0": duals[1]}
                    tries.append(self._run(self._solver("refine", max_iter), {**args, **lam}, p, warm_started=True))
                if not tries or not tries[-1].success:
                    tries.append(self._run(self._solver(True, max_iter), args, p, warm_started=True))
                if not tries[-1].success:
                    tries.append(self._run(self._solver(False, max_iter), args, p, warm_started=False))
                last = tries[-1]
                last.solve_time = sum(t.solve_time for t in tries)
                last.iterations = sum(max(t.iterations, 0) for t in tries)
                return last
        return self._run(self._solver(use_warm, max_iter), args, p, warm_started=use_warm)

    def interpolated_duals(self, sol: OCPSolution) -> tuple[np.ndarray, np.ndarray] | None:
        """The multipliers ``(lam_x, lam_g)`` of ``sol`` (a solution of the same OCP on another mesh
        of the same degree) carried onto this mesh; ``None`` when ``sol`` has none to carry.

        From the KKT conditions of the transcription, a collocation-defect multiplier is
        ``B_j`` times a smooth function of time (the scaled costate), and the multipliers of the
        algebraic rows, the path rows and the bounds of a collocation point's variables are
        ``f_k B_j`` times a smooth density. Each density is divided out at ``sol``'s points,
        evaluated at this mesh's points by the degree ``d − 1`` polynomial of the old interval
        that holds them (as the controls are) and multiplied back. Multipliers of the initial
        state, of the final state's own bounds, of ``t_f`` and of the boundary rows are copied.
        A warm start, not an identity: IPOPT corrects the point (measured on sweep seats: 6–11
        iterations from ``refine_mu_init`` 1e-8 against 15–23 from zero duals).
        """
        ocp, mesh, old = self.ocp, self.mesh, sol.mesh
        d, m, nx = mesh.degree, self.rows_per_point, ocp.nx
        nv = nx + ocp.nu + ocp.nz
        n_old = old.n_intervals * d
        n_bnd = self.n_constraints - mesh.n_intervals * d * m
        if (
            old.degree != d
            or sol.lam_g.size != n_old * m + n_bnd
            or sol.lam_x.size != self.n_variables - (mesh.n_intervals * d - n_old) * nv
            or not (np.any(sol.lam_g) or np.any(sol.lam_x))
        ):
            return None
        B = self.quadrature_weights
        f_old = np.repeat(np.asarray(old.fractions), d)
        w_old = np.tile(B, old.n_intervals)
        lam_g = sol.lam_g[: n_old * m].reshape(n_old, m) / (f_old * w_old)[:, None]
        lam_g[:, :nx] *= f_old[:, None]  # defect rows: B_j times the density, no f_k
        lam_x = sol.lam_x[nx : nx + n_old * nv].reshape(n_old, nv) / (f_old * w_old)[:, None]
        final_state = sol.lam_x[nx + (n_old - 1) * nv : nx + (n_old - 1) * nv + nx].copy()
        lam_x[-1, :nx] = 0.0  # the final state's bounds: a point value, not a density (copied below)
        # this mesh's collocation points in sol's intervals, located as guess_from locates the
        # controls (a point on a breakpoint belongs to the interval it ends)
        s_new = mesh.node_positions()[1:]
        k, local = sol._locate((s_new - 1e-12) * sol.tf)
        W = _lagrange_weights(old.tau, local)
        rows = k[:, None] * d + np.arange(d)  # each new point's old interval's collocation points
        G = np.einsum("pj,pjm->pm", W, lam_g[rows])
        X = np.einsum("pj,pjm->pm", W, lam_x[rows])
        f_new = np.repeat(np.asarray(mesh.fractions), d)
        w_new = np.tile(B, mesh.n_intervals)
        G *= (f_new * w_new)[:, None]
        G[:, :nx] /= f_new[:, None]
        X *= (f_new * w_new)[:, None]
        X[-1, :nx] = final_state
        lam_g_new = np.concatenate([G.reshape(-1), sol.lam_g[n_old * m :]])
        lam_x_new = np.concatenate([sol.lam_x[:nx], X.reshape(-1), sol.lam_x[nx + n_old * nv :]])
        return lam_x_new, lam_g_new

    def _run(self, solver: ca.Function, args: dict, p: np.ndarray, warm_started: bool) -> OCPSolution:
        ocp = self.ocp
        t0 = time.perf_counter()
        try:
            res = solver(**args)
            stats = solver.stats()
            status = str(stats.get("return_status", "unknown"))
            iterations = int(stats.get("iter_count", -1))
            w = np.array(res["x"]).reshape(-1)
            lam_x = np.array(res["lam_x"]).reshape(-1)
            lam_g = np.array(res["lam_g"]).reshape(-1)
            objective = float(res["f"]) * ocp.objective_scale
            reason = _REASONS.get(status, status)
        except RuntimeError as exc:  # evaluation errors inside IPOPT
            status, iterations, reason = "Error", -1, f"solver error: {exc}"
            w, lam_x, lam_g, objective = args["x0"], np.zeros(self.n_variables), np.zeros(self.n_constraints), np.nan
        elapsed = time.perf_counter() - t0
        success = status in SUCCESS_STATUSES and np.all(np.isfinite(w))
        X, U, Z, tf = self._unpack(w)
        return OCPSolution(
            status=status,
            success=bool(success),
            reason=reason,
            iterations=iterations,
            objective=objective,
            solve_time=elapsed,
            mesh=self.mesh,
            tf=tf,
            p=p.copy(),
            t=self.node_times(tf),
            X=X,
            U=U,
            Z=Z,
            w=w,
            lam_x=lam_x,
            lam_g=lam_g,
            state_names=list(ocp.state_names),
            control_names=list(ocp.control_names),
            algebraic_names=list(ocp.algebraic_names),
            warm_started=warm_started,
        )


def with_status(solution: OCPSolution, status: str, reason: str) -> OCPSolution:
    """A copy of ``solution`` marked as failed with ``status``/``reason``."""
    return replace(solution, status=status, success=False, reason=reason)


class TranscriptionCache:
    """One problem's NLP per mesh, each built on first use and kept: a warm start needs the NLP on
    its source solution's mesh, and the sweep's and the explorer's sources sit on a few refined
    meshes that recur. ``known``: transcriptions already built (e.g. the base solve's)."""

    def __init__(self, ocp, options: SolverOptions, known: Iterable[Collocation] = ()):
        self.ocp = ocp
        self.options = options
        self._by_mesh: dict[Mesh, Collocation] = {tr.mesh: tr for tr in known}

    def __call__(self, mesh: Mesh) -> Collocation:
        if mesh not in self._by_mesh:
            tr = Collocation(self.ocp, mesh, self.options)
            tr.prepare_warm()  # built for warm starts: not timed as part of the first one
            self._by_mesh[mesh] = tr
        return self._by_mesh[mesh]

    def __len__(self) -> int:
        return len(self._by_mesh)
