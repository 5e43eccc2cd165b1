"""Structure-exploiting NLP assembly: derivatives per mesh interval, mapped and assembled in MX.

A Radau transcription is a repetition of one *interval* pattern. Instead of differentiating the
whole NLP graph (cost linear in the mesh size, paid again for every mesh of a refinement), the
interval's constraint/cost function and its exact first and second derivatives are generated
once per problem (small SX functions), evaluated over all intervals with ``Function.map`` and
assembled with constant sparse selection matrices:

    g  = vec(G_k)                                  J  = blockdiag(∂G_k/∂v_k) · S
    f  = Σ L_k + E                                 ∇f = Sᵀ vec(∇L_k) + S_bᵀ ∇E
    ∇²ℒ = Sᵀ blockdiag(∇²(σ L_k + μ_kᵀ G_k)) S + S_bᵀ ∇²(σ E + μ_bᵀ g_b) S_b

where ``v_k = S_k w`` are the interval's local variables (its start state, its collocation-point
states/controls/algebraics and, for a free final time, ``tf``). The blocks come out of the map
already in block-diagonal nonzero order, so the assembly is a sparsity reinterpretation and two
sparse products. The result is handed to IPOPT as custom ``jac_g``/``grad_f``/``hess_lag``
functions: exact, identical to differentiating the full graph (tested against the plain SX
assembly), built in a fraction of a second for any mesh, and shared by the cold and warm solvers.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from handrim.ocp.problem import OCP


@dataclass
class IntervalFunctions:
    F: ca.Function  # (v, tfc, frac, p) -> (G, L)
    JG: ca.Function  # (v, tfc, frac, p) -> dG/dv
    gradL: ca.Function  # (v, tfc, frac, p) -> dL/dv
    H: ca.Function  # (v, tfc, frac, p, sigma, mu) -> d²(σL + μᵀG)/dv²
    Fb: ca.Function  # (vb, tfc, p) -> (gb, E)
    Jb: ca.Function
    gradE: ca.Function
    Hb: ca.Function
    n_local: int
    n_g: int
    n_boundary_local: int
    compiled: bool = False  # JIT-compiled (handrim.ocp.jit) rather than interpreted


_FUNCTIONS = ("F", "JG", "gradL", "H", "Fb", "Jb", "gradE", "Hb")
#: each function's CasADi name (the JIT library's) and the part of the problem it depends on
_NAMES = {
    "F": "interval",
    "JG": "interval_jac",
    "gradL": "interval_grad",
    "H": "interval_hess",
    "Fb": "boundary_s",
    "Jb": "boundary_jac",
    "gradE": "boundary_grad",
    "Hb": "boundary_hess",
}
_GROUP = {n: ("interval" if _NAMES[n].startswith("interval") else "boundary") for n in _FUNCTIONS}
#: SX function options: common-subexpression elimination (measured on the push problem: the interval
#: Hessian 43 101 → 34 848 instructions, ~15 % faster interpreted, ~30 % quicker to compile)
_SX_OPTS = {"cse": True}


def interval_functions(ocp: OCP, degree: int, jit: str = "false", jit_cache_dir=None) -> IntervalFunctions:
    """Per-interval functions and derivatives of ``ocp`` at collocation degree ``degree`` (cached
    on the OCP), JIT-compiled when ``jit`` is ``auto``/``true`` and a C compiler is available
    (:mod:`handrim.ocp.jit`; falls back to the interpreted functions, logged)."""
    import handrim.ocp.jit as _jit

    mode = _jit.effective_mode(jit)
    cache = ocp.__dict__.setdefault("_interval_cache", {})
    key = (degree, ocp.free_final_time, mode, str(jit_cache_dir) if mode != "false" else None)
    if key in cache and cache[key][0] is ocp._functions:
        return cache[key][1]
    if mode != "false":
        from handrim.ocp import nlp_cache

        keys = nlp_cache.part_keys(ocp, degree)  # the boundary functions do not depend on the dynamics
        source = {n: f"{keys[_GROUP[n]]}:{n}" for n in _FUNCTIONS}
        # every library already built: load them, without deserialising the SX functions at all
        found = {n: _jit.cached_library(_NAMES[n], source[n], mode, jit_cache_dir) for n in _FUNCTIONS}
        if all(f is not None for f in found.values()):
            out = IntervalFunctions(
                **found,
                n_local=int(found["F"].size1_in(0)),
                n_g=int(found["F"].size1_out(0)),
                n_boundary_local=int(found["Fb"].size1_in(0)),
                compiled=True,
            )
            cache[key] = (ocp._functions, out)
            return out
        sx = _interpreted_interval_functions(ocp, degree)
        compiled = {
            name: _jit.compile_function(getattr(sx, name), mode, jit_cache_dir, source_key=source[name])
            for name in _FUNCTIONS
        }
        out = replace(sx, **compiled, compiled=all(compiled[n] is not getattr(sx, n) for n in _FUNCTIONS))
        cache[key] = (ocp._functions, out)
        return out
    out = _interpreted_interval_functions(ocp, degree)
    cache[key] = (ocp._functions, out)
    return out


def _interpreted_interval_functions(ocp: OCP, degree: int) -> IntervalFunctions:
    """The SX interval functions (no JIT, whatever ``$HANDRIM_JIT`` says: the JIT path compiles
    these), from the on-disk cache when this exact problem was transcribed before
    (:mod:`handrim.ocp.nlp_cache`: deriving the exact Jacobian and Hessian is most of a build)."""
    from handrim.ocp import nlp_cache

    cache = ocp.__dict__.setdefault("_interval_cache", {})
    key = (degree, ocp.free_final_time, "false", None)
    if key in cache and cache[key][0] is ocp._functions:
        return cache[key][1]
    disk_key = nlp_cache.problem_key(ocp, degree)
    stored = nlp_cache.load(disk_key)
    if stored is not None:
        funcs, sizes = stored
        out = IntervalFunctions(*(funcs[n] for n in _FUNCTIONS), *sizes)
        cache[key] = (ocp._functions, out)
        return out
    out = _derive_interval_functions(ocp, degree)
    nlp_cache.store(disk_key, {n: getattr(out, n) for n in _FUNCTIONS}, (out.n_local, out.n_g, out.n_boundary_local))
    cache[key] = (ocp._functions, out)
    return out


def _derive_interval_functions(ocp: OCP, degree: int) -> IntervalFunctions:
    """Build the interval functions and their exact derivatives from the OCP's SX statement."""
    fun = ocp.functions()
    nx, nu, nz, npar = ocp.nx, ocp.nu, ocp.nz, ocp.np
    d = degree
    tau = ca.collocation_points(d, "radau")
    C, _D, B = ca.collocation_coeff(tau)
    C, B = np.array(C), np.array(B).ravel()
    xs, us, zs = ocp.x_scale, ocp.u_scale, ocp.z_scale
    nv = nx + nu + nz
    free = ocp.free_final_time

    X0 = ca.SX.sym("X0", nx)
    V = ca.SX.sym("V", nv * d)
    TFv = ca.SX.sym("TF")
    tfc = ca.SX.sym("tfc")
    frac = ca.SX.sym("frac")
    P = ca.SX.sym("P", npar)
    TF = TFv if free else tfc
    tf = TF * ocp.tf_scale
    h = tf * frac
    pts = ca.reshape(V, nv, d)
    XR = ca.diag(xs) @ pts[:nx, :] if nx else pts[:nx, :]
    UR = ca.diag(us) @ pts[nx : nx + nu, :] if nu else pts[nx : nx + nu, :]
    ZR = ca.diag(zs) @ pts[nx + nu :, :] if nz else pts[nx + nu :, :]
    XDOT, ALG, PATH, L = fun["dynamics"].map(d)(XR, UR, ZR, ca.repmat(P, 1, d))
    Zk = ca.horzcat(X0 * xs, XR)
    blocks = [(Zk @ C - h * XDOT) / ca.repmat(xs, 1, d)]
    if ALG.numel():
        blocks.append(ALG / ca.repmat(ocp.alg_scale, 1, d))
    _plb, _pub, pscale = ocp.path_bounds()
    if PATH.numel():
        blocks.append(PATH / ca.repmat(pscale, 1, d))
    G = ca.vec(ca.vertcat(*blocks))
    Lk = h * ca.dot(L.T, B) / ocp.objective_scale
    v = ca.vertcat(X0, V, TFv) if free else ca.vertcat(X0, V)
    ins = [v, tfc, frac, P]
    names = ["v", "tfc", "frac", "p"]
    sigma = ca.SX.sym("sigma")
    mu = ca.SX.sym("mu", G.numel())
    lag = sigma * Lk + ca.dot(mu, G)
    Hk, _ = ca.hessian(lag, v)
    F = ca.Function(_NAMES["F"], ins, [G, Lk], names, ["G", "L"], _SX_OPTS)
    JG = ca.Function(_NAMES["JG"], ins, [ca.jacobian(G, v)], names, ["JG"], _SX_OPTS)
    gL = ca.Function(_NAMES["gradL"], ins, [ca.gradient(Lk, v)], names, ["gL"], _SX_OPTS)
    H = ca.Function(_NAMES["H"], ins + [sigma, mu], [Hk], names + ["sigma", "mu"], ["H"], _SX_OPTS)

    # boundary: start state, end state (the last collocation state), final time
    x0 = ca.SX.sym("x0", nx)
    xf = ca.SX.sym("xf", nx)
    vb = ca.vertcat(x0, xf, TFv) if free else ca.vertcat(x0, xf)
    bnd, E = fun["boundary"](x0 * xs, xf * xs, tf, P)
    _blb, _bub, bscale = ocp.boundary_bounds()
    gb = bnd / bscale if bnd.numel() else ca.SX(0, 1)
    Eb = E / ocp.objective_scale
    mub = ca.SX.sym("mub", gb.numel())
    Hbk, _ = ca.hessian(sigma * Eb + ca.dot(mub, gb), vb)
    bins = [vb, tfc, P]
    Fb = ca.Function(_NAMES["Fb"], bins, [gb, Eb], _SX_OPTS)
    Jb = ca.Function(_NAMES["Jb"], bins, [ca.jacobian(gb, vb)], _SX_OPTS)
    gE = ca.Function(_NAMES["gradE"], bins, [ca.gradient(Eb, vb)], _SX_OPTS)
    Hb = ca.Function(_NAMES["Hb"], bins + [sigma, mub], [Hbk], _SX_OPTS)
    return IntervalFunctions(F, JG, gL, H, Fb, Jb, gE, Hb, int(v.numel()), int(G.numel()), int(vb.numel()))


def _selection(rows: list[np.ndarray], ncols: int) -> ca.DM:
    """Sparse 0/1 matrix picking ``w[idx]`` for the concatenated index lists."""
    idx = np.concatenate(rows).astype(np.int64)
    sp = ca.Sparsity.triplet(int(idx.size), int(ncols), list(range(idx.size)), idx.tolist())
    return ca.DM(sp, 1.0)


def _blockdiag(sp: ca.Sparsity, n: int) -> ca.Sparsity:
    return ca.diagcat(*([ca.DM(sp, 1.0)] * n)).sparsity()


def build_structured_nlp(
    ocp: OCP, mesh, n_variables: int, jit: str = "false", jit_cache_dir=None
) -> tuple[dict, dict, IntervalFunctions]:
    """MX NLP ``{x, p, f, g}``, the custom derivative functions for ``nlpsol`` options and the
    per-interval functions used (``jit``: see :func:`interval_functions`)."""
    nx, nu, nz, npar = ocp.nx, ocp.nu, ocp.nz, ocp.np
    d, N = mesh.degree, mesh.n_intervals
    nv = nx + nu + nz
    free = ocp.free_final_time
    fns = interval_functions(ocp, d, jit, jit_cache_dir)
    tfc = float(ocp.tf_bounds[0] / ocp.tf_scale)
    frac = ca.DM(np.asarray(mesh.fractions)).T
    tf_idx = np.array([n_variables - 1]) if free else np.zeros(0, dtype=int)

    rows = []
    for k in range(N):
        start = np.arange(nx) if k == 0 else nx + (k * d - 1) * nv + np.arange(nx)
        body = nx + k * d * nv + np.arange(d * nv)
        rows.append(np.concatenate([start, body, tf_idx]))
    S = _selection(rows, n_variables)
    last = nx + (N * d - 1) * nv + np.arange(nx)
    Sb = _selection([np.arange(nx), last, tf_idx], n_variables)

    w = ca.MX.sym("w", n_variables)
    p = ca.MX.sym("p", npar)
    nloc = fns.n_local
    Vloc = ca.reshape(ca.mtimes(S, w), nloc, N)
    Pm = ca.repmat(p, 1, N)
    vb = ca.mtimes(Sb, w)

    def objective_and_constraints(F, Fb):
        G_all, L_all = F.map(N)(Vloc, tfc, frac, Pm)
        gb, E = Fb(vb, tfc, p)
        return ca.sum2(L_all) + E, ca.vertcat(ca.vec(G_all), gb)

    # compiled functions have no CasADi derivatives: the solver is built with no_nlp_grad (see
    # Collocation._solver), every derivative IPOPT needs comes from the functions below
    f, g = objective_and_constraints(fns.F, fns.Fb)
    nlp = {"x": w, "p": p, "f": f, "g": g}

    # Jacobian of g
    JGm = fns.JG.map(N)(Vloc, tfc, frac, Pm)
    J_bd = ca.sparsity_cast(JGm, _blockdiag(fns.JG.sparsity_out(0), N))
    J = ca.vertcat(ca.mtimes(J_bd, S), ca.mtimes(fns.Jb(vb, tfc, p), Sb))
    jac_g = ca.Function("nlp_jac_g", [w, p], [g, J], ["x", "p"], ["g", "jac_g_x"])
    # gradient of f
    gLm = fns.gradL.map(N)(Vloc, tfc, frac, Pm)
    grad = ca.mtimes(S.T, ca.vec(gLm)) + ca.mtimes(Sb.T, fns.gradE(vb, tfc, p))
    grad_f = ca.Function("nlp_grad_f", [w, p], [f, grad], ["x", "p"], ["f", "grad_f_x"])
    # Hessian of the Lagrangian (upper triangle)
    lam_f = ca.MX.sym("lam_f")
    lam_g = ca.MX.sym("lam_g", g.numel())
    ng = fns.n_g
    mu = ca.reshape(lam_g[: N * ng], ng, N)
    mub = lam_g[N * ng :]
    Hm = fns.H.map(N)(Vloc, tfc, frac, Pm, ca.repmat(lam_f, 1, N), mu)
    H_bd = ca.sparsity_cast(Hm, _blockdiag(fns.H.sparsity_out(0), N))
    Hb = fns.Hb(vb, tfc, p, lam_f, mub)
    Hfull = ca.mtimes(ca.mtimes(S.T, H_bd), S) + ca.mtimes(ca.mtimes(Sb.T, Hb), Sb)
    hess = ca.Function(
        "nlp_hess_l", [w, p, lam_f, lam_g], [ca.triu(Hfull)], ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]
    )
    return nlp, {"jac_g": jac_g, "grad_f": grad_f, "hess_lag": hess}, fns
