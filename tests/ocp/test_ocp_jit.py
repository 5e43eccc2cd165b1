"""JIT compilation of the per-interval functions (handrim.ocp.jit): identical results, an on-disk
cache keyed by the generated code, safe concurrent compiles, and a clean fallback without a
compiler. Skipped where no C compiler is installed (except the fallback tests)."""

from __future__ import annotations

import logging
import multiprocessing as mp

import casadi as ca
import numpy as np
import pytest
from test_ocp_known_optimum import INERTIA, TOLERANCES, wheel_ocp

from handrim.ocp import Collocation, Mesh, Verifier, jit
from handrim.ocp.structured import interval_functions

needs_cc = pytest.mark.skipif(jit.find_compiler() is None, reason="no C compiler (gcc/cc) available")


@pytest.fixture(autouse=True)
def _fresh(monkeypatch):
    monkeypatch.delenv("HANDRIM_JIT", raising=False)  # the predictive/sweep conftests switch JIT off
    jit.reset_stats()
    jit._loaded.clear()
    yield
    jit._loaded.clear()


def _solve(ocp, mode, cache):
    tr = Collocation(ocp, Mesh((0.1, 0.3, 0.2, 0.25, 0.15), 3), {"jit": mode, "jit_cache_dir": str(cache)})
    return tr, tr.solve([INERTIA])


@needs_cc
@pytest.mark.parametrize("free_time", [False, True])
def test_compiled_solve_is_bit_identical_and_cached(tmp_path, free_time):
    ocp = wheel_ocp(free_time=free_time)
    tr0, ref = _solve(ocp, False, tmp_path)
    tr1, sol = _solve(ocp, True, tmp_path)
    assert not tr0.jit_compiled and tr1.jit_compiled
    assert sol.success and sol.iterations == ref.iterations
    for name in ("w", "lam_x", "lam_g"):
        assert np.array_equal(getattr(sol, name), getattr(ref, name)), name
    assert sol.objective == ref.objective
    libs = sorted(p.name for p in tmp_path.glob("*.so"))
    assert len(libs) == 8 and not list(tmp_path.glob(".*"))  # no temporary files left behind
    assert jit.STATS.compiled == 8 and jit.STATS.compile_s > 0
    # a new process (emulated: nothing loaded) finds every library in the cache
    jit.reset_stats()
    jit._loaded.clear()
    ocp2 = wheel_ocp(free_time=free_time)
    tr2, again = _solve(ocp2, "auto", tmp_path)
    assert tr2.jit_compiled and jit.STATS.compiled == 0 and jit.STATS.cache_hits == 8
    assert np.array_equal(again.w, ref.w)
    assert sorted(p.name for p in tmp_path.glob("*.so")) == libs


@needs_cc
def test_cached_libraries_are_loaded_without_the_symbolic_functions(tmp_path, monkeypatch):
    """With every library in the JIT cache, a new process (emulated) builds the transcription from
    the libraries alone: the NLP cache is never read or written (its folder stays empty, so the SX
    functions were neither deserialised nor derived) and the solve is the interpreted one's."""
    ocp = wheel_ocp(free_time=True)
    _tr0, ref = _solve(ocp, False, tmp_path)
    _solve(ocp, True, tmp_path / "jit")  # builds the 8 libraries
    nlp = tmp_path / "nlp"
    nlp.mkdir()
    monkeypatch.setenv("HANDRIM_NLP_CACHE", str(nlp))
    jit.reset_stats()
    jit._loaded.clear()
    tr, sol = _solve(wheel_ocp(free_time=True), "auto", tmp_path / "jit")
    assert tr.jit_compiled and jit.STATS.compiled == 0 and jit.STATS.cache_hits == 8
    assert not list(nlp.iterdir())
    assert sol.iterations == ref.iterations and np.array_equal(sol.w, ref.w)
    fns = interval_functions(ocp, 3, "true", tmp_path / "jit")
    assert (fns.n_local, fns.n_g, fns.n_boundary_local) == (
        interval_functions(ocp, 3).n_local,
        interval_functions(ocp, 3).n_g,
        interval_functions(ocp, 3).n_boundary_local,
    )
    # a missing library: the symbolic path (derive, store in the NLP cache, compile that one)
    jit._loaded.clear()
    next((tmp_path / "jit").glob("interval_hess_*.so")).unlink()
    tr3, sol3 = _solve(wheel_ocp(free_time=True), "auto", tmp_path / "jit")
    assert tr3.jit_compiled and jit.STATS.compiled == 1 and list(nlp.glob("*.json"))
    assert np.array_equal(sol3.w, ref.w)


@needs_cc
@pytest.mark.parametrize("method", ["adams", "bdf"])
def test_compiled_verification_dae_measures_what_the_interpreted_one_does(tmp_path, method):
    """The verification's DAE compiled with its derivatives (BDF's Newton iteration needs the
    Jacobian) gives the interpreted re-integration's numbers; the library is cached."""
    ocp = wheel_ocp()
    sol = Collocation(ocp, Mesh.uniform(8, 3)).solve([INERTIA])
    ref = Verifier(ocp, 3, rtol=1e-12, atol=1e-12, method=method).verify(sol, TOLERANCES)
    v = Verifier(ocp, 3, rtol=1e-12, atol=1e-12, method=method, jit=True, jit_cache_dir=tmp_path)
    assert v.compiled and jit.STATS.compiled == 1
    rep = v.verify(sol, TOLERANCES)
    assert rep.verified == ref.verified
    for name, value in ref.quantities.items():
        assert rep.quantities[name] == pytest.approx(value, rel=1e-9, abs=1e-15), name
    jit._loaded.clear()
    again = Verifier(wheel_ocp(), 3, rtol=1e-12, atol=1e-12, method=method, jit=True, jit_cache_dir=tmp_path)
    assert again.compiled and jit.STATS.compiled == 1 and jit.STATS.cache_hits == 1


@needs_cc
def test_compiled_functions_agree_bitwise_on_random_points(tmp_path):
    ocp = wheel_ocp(free_time=True)
    sx = interval_functions(ocp, 3)
    cj = interval_functions(ocp, 3, "true", tmp_path)
    assert cj.compiled and cj is not sx
    rng = np.random.default_rng(7)
    for name in ("F", "JG", "gradL", "H", "Fb", "Jb", "gradE", "Hb"):
        f, g = getattr(sx, name), getattr(cj, name)
        for _ in range(5):
            args = [rng.standard_normal(f.sparsity_in(i).shape) for i in range(f.n_in())]
            for a, b in zip(f.call(args), g.call(args)):
                assert np.array_equal(np.array(a), np.array(b)), name


def test_a_changed_problem_gets_another_library(tmp_path):
    if jit.find_compiler() is None:
        pytest.skip("no C compiler")
    a = interval_functions(wheel_ocp(weight=50.0, free_time=True), 3, "true", tmp_path)
    b = interval_functions(wheel_ocp(weight=60.0, free_time=True), 3, "true", tmp_path)
    assert a.compiled and b.compiled
    # the time weight is in the Mayer term only: the interval functions are shared, the boundary
    # functions that contain it are compiled again
    assert a.H is b.H and a.JG is b.JG and a.Fb is not b.Fb
    assert 8 < jit.STATS.compiled < 16
    assert len(list(tmp_path.glob("*.so"))) == jit.STATS.compiled


def _compile_in_child(cache: str, queue) -> None:
    try:
        x = ca.SX.sym("x", 40)
        expr = ca.vertcat(*[ca.sin(x[i]) * ca.exp(x[(i + 1) % 40]) for i in range(40)])
        f = ca.Function("concurrent_probe", [x], [ca.jacobian(expr, x)])
        g = jit.compile_function(f, "true", cache)
        queue.put((g is not f, float(np.array(g(np.linspace(0, 1, 40))).sum())))
    except Exception as exc:  # pragma: no cover - reported to the parent
        queue.put((False, repr(exc)))


@needs_cc
def test_concurrent_compiles_of_the_same_function_are_safe(tmp_path):
    ctx = mp.get_context("spawn")
    queue = ctx.Queue()
    procs = [ctx.Process(target=_compile_in_child, args=(str(tmp_path), queue)) for _ in range(3)]
    for p in procs:
        p.start()
    results = [queue.get(timeout=120) for _ in procs]
    for p in procs:
        p.join(timeout=120)
    assert all(ok for ok, _ in results), results
    assert len({v for _, v in results}) == 1
    assert len(list(tmp_path.glob("concurrent_probe_*.so"))) == 1
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # temporaries cleaned up


def test_no_compiler_falls_back_to_interpreted(tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(jit, "find_compiler", lambda: None)
    ocp = wheel_ocp()
    with caplog.at_level(logging.INFO, logger="handrim.ocp.jit"):
        tr, sol = _solve(ocp, True, tmp_path)
    assert sol.success and not tr.jit_compiled
    assert "no C compiler" in caplog.text
    assert jit.STATS.fallbacks > 0 and not list(tmp_path.glob("*.so"))
    ref = Collocation(wheel_ocp(), tr.mesh, {"jit": False}).solve([INERTIA])
    assert np.array_equal(sol.w, ref.w)


def test_compile_errors_and_bad_cache_fall_back(tmp_path, monkeypatch, caplog):
    if jit.find_compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setattr(jit, "FLAGS", jit.FLAGS + ("-fno-such-flag-for-handrim",))
    with caplog.at_level(logging.WARNING, logger="handrim.ocp.jit"):
        tr, sol = _solve(wheel_ocp(), True, tmp_path)
    assert sol.success and not tr.jit_compiled and "failed" in caplog.text
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setattr(jit, "FLAGS", jit.FLAGS[:-1])
    tr, sol = _solve(wheel_ocp(), True, blocker / "cache")
    assert sol.success and not tr.jit_compiled


def test_modes_and_environment_override(monkeypatch):
    assert [jit.parse_mode(v) for v in ("auto", True, False, "true", "no", "1")] == [
        "auto",
        "true",
        "false",
        "true",
        "false",
        "true",
    ]
    with pytest.raises(ValueError):
        jit.parse_mode("sometimes")
    monkeypatch.setenv("HANDRIM_JIT", "false")
    assert jit.effective_mode("auto") == "false"
    monkeypatch.setenv("HANDRIM_JIT_CACHE", "/some/where")
    assert str(jit.default_cache_dir()) == "/some/where"
