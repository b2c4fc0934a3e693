"""Periodic steady state x(0) = x(T) by direct collocation in CasADi, and Floquet stability.

Generic: works for any right-hand side ``rhs(x, u, p, eps) -> dx/dt`` written so that it accepts
CasADi symbols (the 8-DOF gear model of :mod:`gearopt.dynamics.model`, the Kahraman & Singh
benchmark of :mod:`gearopt.dynamics.kahraman_singh`). ``x`` is the state (n_x,), ``u`` the values
of the known excitation at the time point (n_u,), evaluated OUTSIDE the expression graph at the
collocation times and passed in as parameters, ``p`` the parameter vector (n_p,), ``eps`` the
width of the smooth dead-zone [same unit as the dead-zone's argument].

Method (physics notes §7; Biegler, *Nonlinear Programming*, SIAM 2010, ch. 10): one period is cut
into N intervals of length h = T/N; on each the state is the Lagrange polynomial through the
interval start and d collocation points τ_j (Legendre or Radau, ``casadi.collocation_points``).
The unknowns are the N(d+1) node states; the equations are the collocation conditions
ẋ(t_kj) = f(x_kj, u_kj, p, ε) (d per interval, ``casadi.collocation_coeff``), continuity of the
polynomial into the next interval's start, and periodicity (the last interval continues into the
first). No phase condition is needed for a forced system. The square system is solved by the
CasADi Newton rootfinder (with line search; ``"kinsol"`` or IPOPT as alternatives).

The expression graph is built ONCE per structure (rhs, n_x, n_u, n_p, N, d, scheme, solver) and
cached (:func:`periodic_problem`); the period T, the parameters p, the excitation samples U, ε
and the state scaling are inputs of the compiled function, so a second solve (another design,
another speed, another ε) costs a solve and not a build. The right-hand side is evaluated on all
N·d collocation points at once with ``Function.map``; the Newton solver (a sparse LU, csparse)
takes its Jacobian from the structure of the equations (:mod:`gearopt.dynamics.colloc_jacobian`:
∂f/∂x per point, scattered into the sparse pattern; ~0.03 s to build for the 16-state gear model
at N = 24, d = 3, against ~0.02-0.05 s per solve), or with ``jacobian="ad"`` from differentiating
the graph expanded to scalar (SX) operations (~0.35 s; that rootfinder is cached on disk per
structure, :mod:`gearopt.dynamics.casadi_cache`).

Floquet multipliers: eigenvalues of the monodromy matrix M = Φ_{N-1} ⋯ Φ_0 of the collocation
discretisation, Φ_k = ∂x_{k+1,0}/∂x_{k,0} from the Jacobian of the collocation equations of
interval k (the variational equations discretised by the same collocation scheme; they converge
to the exact multipliers as N, d grow). :func:`monodromy_by_integration` is the independent check
(scipy ``solve_ivp`` of the variational equations with the CasADi Jacobian of the rhs).
"""

from __future__ import annotations

import dataclasses
import functools
import time as _time
from dataclasses import dataclass, field
from typing import Callable

import casadi as ca
import numpy as np
from gearopt._lazy import pandas as pd

from gearopt.dynamics.casadi_numpy import numpy_call
from gearopt.errors import InputError, SolverError
from gearopt.kept import Kept

SCHEMES = ("legendre", "radau")
SOLVERS = ("newton", "kinsol", "ipopt")
#: where the Newton solves take ∂R/∂z from (see PeriodicProblem)
JACOBIANS = ("structural", "ad")
#: the one the solves use (get_problem): "ad" is the cross-check (tests, studies/bench_cold_start.py)
DEFAULT_JACOBIAN = "structural"


# --------------------------------------------------------------------------------------------
# Smooth dead-zone, usable with numpy and CasADi arguments
# --------------------------------------------------------------------------------------------
def _is_casadi(*args) -> bool:
    return any(isinstance(a, (ca.SX, ca.MX, ca.DM)) for a in args)


def softplus(u, eps):
    """Numerically stable ε·log(1 + e^(u/ε)) = max(u, 0) + ε·log1p(e^(−|u|/ε)) (physics notes §7).

    ``u`` [any unit], ``eps`` [same unit] > 0; numpy or CasADi arguments. Tends to max(u, 0) as
    ε → 0, with max error ε·log 2 at u = 0.
    """
    if _is_casadi(u, eps):
        return ca.fmax(u, 0) + eps * ca.log1p(ca.exp(-ca.fabs(u) / eps))
    u = np.asarray(u, dtype=float)
    return np.maximum(u, 0.0) + eps * np.log1p(np.exp(-np.abs(u) / eps))


def dead_zone(u, half_width, eps=None):
    """Dead-zone (backlash) function f(u) = u − b for u > b, 0 for |u| ≤ b, u + b for u < −b.

    ``u`` [m or nondimensional], ``half_width`` b [same unit] ≥ 0. ``eps`` None gives the exact
    (piecewise linear) function, numpy only; a float or CasADi symbol gives the smooth form
    softplus(u − b) − softplus(−u − b) (Kahraman & Singh 1990, J. Sound Vib. 142:49 for the
    function; physics notes §7 for the smoothing).
    """
    if eps is None:
        u = np.asarray(u, dtype=float)
        return np.where(u > half_width, u - half_width, np.where(u < -half_width, u + half_width, 0.0))
    return softplus(u - half_width, eps) - softplus(-u - half_width, eps)


# --------------------------------------------------------------------------------------------
# The collocation grid
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CollocationGrid:
    """N intervals × degree d over one period, phases in [0, 1).

    Attributes
    ----------
    n_intervals, degree : int
        N and d.
    scheme : str
        "legendre" or "radau".
    tau : numpy.ndarray
        (d+1,) nodes within an interval, τ_0 = 0 then the collocation points [fraction of h].
    C : numpy.ndarray
        (d+1, d) derivative coefficients: h ẋ(τ_j) = Σ_r C[r, j] x_r.
    D : numpy.ndarray
        (d+1,) continuity coefficients: x(τ = 1) = Σ_r D[r] x_r.
    """

    n_intervals: int
    degree: int
    scheme: str
    tau: np.ndarray = field(repr=False)
    C: np.ndarray = field(repr=False)
    D: np.ndarray = field(repr=False)

    @classmethod
    def make(cls, n_intervals: int, degree: int, scheme: str = "legendre") -> "CollocationGrid":
        """The grid (kept per (N, d, scheme): every solve asks for it; its arrays are read-only)."""
        _check_grid(n_intervals, degree, scheme)
        return _grid(cls, int(n_intervals), int(degree), str(scheme))

    @property
    def node_phase(self) -> np.ndarray:
        """(N, d+1) phase t/T of every node (interval starts in column 0; read-only, kept)."""
        v = self.__dict__.get("_node_phase")
        if v is None:
            k = np.arange(self.n_intervals)[:, None]
            v = (k + self.tau[None, :]) / self.n_intervals
            v.setflags(write=False)
            object.__setattr__(self, "_node_phase", v)
        return v

    @property
    def collocation_phase(self) -> np.ndarray:
        """(N·d,) phase t/T of the collocation points, interval by interval (read-only, kept)."""
        v = self.__dict__.get("_collocation_phase")
        if v is None:
            v = self.node_phase[:, 1:].ravel()
            v.setflags(write=False)
            object.__setattr__(self, "_collocation_phase", v)
        return v

    def lagrange_basis(self, s) -> np.ndarray:
        """Values (len(s), d+1) of the interval's Lagrange basis at local coordinates s ∈ [0, 1]."""
        s = np.asarray(s, dtype=float)
        tau = self.tau
        out = np.ones((s.size, tau.size))
        for r in range(tau.size):
            for q in range(tau.size):
                if q != r:
                    out[:, r] *= (s - tau[q]) / (tau[r] - tau[q])
        return out


@functools.lru_cache(maxsize=32)
def _grid(cls, n_intervals: int, degree: int, scheme: str) -> "CollocationGrid":
    tau = ca.collocation_points(degree, scheme)
    C, D, _ = ca.collocation_coeff(tau)
    g = cls(n_intervals, degree, scheme, np.r_[0.0, tau], np.array(C.full()), np.array(D.full()).ravel())
    for a in (g.tau, g.C, g.D):
        a.setflags(write=False)
    return g


def _check_grid(n_intervals, degree, scheme):
    if int(n_intervals) != n_intervals or n_intervals < 2:
        raise InputError("n_intervals", n_intervals, "an integer >= 2")
    if int(degree) != degree or not 1 <= degree <= 9:
        raise InputError("degree", degree, "an integer in [1, 9]")
    if scheme not in SCHEMES:
        raise InputError("scheme", scheme, f"one of {SCHEMES}")


# --------------------------------------------------------------------------------------------
# The compiled problem (built once per structure)
# --------------------------------------------------------------------------------------------
class PeriodicProblem:
    """The collocation equations of one model structure, compiled once.

    Use :func:`periodic_problem` (cached) rather than the constructor. ``solve`` takes the period,
    the parameters, the excitation samples and ε as numbers.
    """

    def __init__(self, rhs: Callable, n_x: int, n_u: int, n_p: int, n_intervals: int, degree: int,
                 scheme: str = "legendre", solver: str = "newton", fixed_eps: float | None = None,
                 null_mode: bool = False, expand: bool = True, jacobian: str = "structural"):
        if solver not in SOLVERS:
            raise InputError("solver", solver, f"one of {SOLVERS}")
        if jacobian not in JACOBIANS:
            raise InputError("jacobian", jacobian, f"one of {JACOBIANS}")
        t0 = _time.perf_counter()
        self.rhs, self.n_x, self.n_u, self.n_p = rhs, int(n_x), int(n_u), int(n_p)
        self.grid = CollocationGrid.make(n_intervals, degree, scheme)
        self.solver = solver
        self.fixed_eps = fixed_eps
        self.null_mode = bool(null_mode)
        N, d, nx = self.grid.n_intervals, self.grid.degree, self.n_x
        n_c = N * d

        # rhs on one point, as an SX function of (x, u, p, eps)
        xs, us, ps, es = ca.SX.sym("x", nx), ca.SX.sym("u", self.n_u), ca.SX.sym("p", self.n_p), ca.SX.sym("eps")
        f_expr = rhs(xs, us, ps, es if fixed_eps is None else float(fixed_eps))
        f_expr = ca.vertcat(*f_expr) if isinstance(f_expr, (list, tuple)) else ca.SX(f_expr)
        if f_expr.shape != (nx, 1):
            raise InputError("rhs", f"output shape {f_expr.shape}", f"a vector of {nx} entries")
        self.f = ca.Function("f", [xs, us, ps, es], [f_expr])
        self.f_jac = ca.Function("f_jac", [xs, us, ps, es], [ca.jacobian(f_expr, xs)])
        fmap = self.f.map(n_c)
        jmap = self.f_jac.map(n_c)

        # unknowns: scaled node states, column k(d+1)+r = node r of interval k
        n_z = nx * N * (d + 1) + (1 if null_mode else 0)
        Z = ca.MX.sym("z", n_z)
        T = ca.MX.sym("T")
        P = ca.MX.sym("p", self.n_p)
        U = ca.MX.sym("U", self.n_u, n_c)
        E = ca.MX.sym("eps")
        S = ca.MX.sym("x_scale", nx)
        X = ca.diag(S) @ ca.reshape(Z[:nx * N * (d + 1)], nx, N * (d + 1))
        colloc_cols = [k * (d + 1) + r for k in range(N) for r in range(1, d + 1)]
        Xc = X[:, colloc_cols]
        F = fmap(Xc, U, ca.repmat(P, 1, n_c), ca.repmat(E, 1, n_c))
        h = T / N
        Kc, Kd = self._coefficient_matrices()
        R_col = X @ Kc - h * F                       # nx × N d
        R_con = X @ Kd                               # nx × N (continuity + periodicity)
        extra = []
        if null_mode:
            # an ignorable (rigid-body) mode: unknown constant acceleration α along b removes the
            # solvability condition, the anchor a·x(0) = 0 fixes the free shift (see solve)
            Bn = ca.MX.sym("null_b", nx)
            An = ca.MX.sym("null_a", nx)
            As = ca.MX.sym("alpha_scale")
            R_col = R_col + h * (Z[-1] * As) * ca.repmat(Bn, 1, n_c)
            anchor = ca.dot(An, X[:, 0]) / ca.dot(ca.fabs(An), S)
            extra = [Bn, An, As]
        R = ca.vec(ca.diag(1.0 / S) @ ca.horzcat(R_col, R_con))
        if null_mode:
            R = ca.vertcat(R, anchor)
        Pall = ca.vertcat(T, P, ca.vec(U), E, S, *extra)
        self.residual = ca.Function("collocation_residual", [Z, Pall], [R])
        self.jacobians = ca.Function("colloc_jac", [Z, Pall], [jmap(Xc, U, ca.repmat(P, 1, n_c), ca.repmat(E, 1, n_c))])
        self._Z, self._Pall, self._R = Z, Pall, R
        # The Newton solves take their Jacobian from the structure of the equations
        # (jacobian="structural", gearopt.dynamics.colloc_jacobian: ∂f/∂x per point, mapped and
        # scattered; ~0.02 s to build) or from differentiating the residual expanded to a scalar
        # (SX) graph (jacobian="ad": the same matrix to rounding, ~0.3 s to build, so that one is
        # cached on disk); the MX Jacobian of the unexpanded graph evaluates ~4x slower than
        # either. A sparse LU (csparse) replaces the rootfinder's default QR (~5x).
        self.expand = bool(expand)
        self.jacobian = jacobian
        self._Kc_Kd = (Kc, Kd)
        self._newton = None
        self._nlp = None
        self._rootfinders: dict = {}
        self.rootfinder_source = None  # "built", "disk" or "memory" (gearopt.dynamics.casadi_cache)
        self.build_time = _time.perf_counter() - t0
        if solver != "ipopt":
            self._rootfinder(1e-10, 50)  # the default one, so that the first solve is a solve only

    def _coefficient_matrices(self):
        g = self.grid
        N, d = g.n_intervals, g.degree
        rows, cols, vals = [], [], []
        for k in range(N):
            for r in range(d + 1):
                for j in range(d):
                    if g.C[r, j] != 0.0:
                        rows.append(k * (d + 1) + r); cols.append(k * d + j); vals.append(g.C[r, j])
        Kc = ca.DM.triplet(rows, cols, ca.DM(vals), N * (d + 1), N * d)
        rows, cols, vals = [], [], []
        for k in range(N):
            for r in range(d + 1):
                rows.append(k * (d + 1) + r); cols.append(k); vals.append(g.D[r])
            rows.append(((k + 1) % N) * (d + 1)); cols.append(k); vals.append(-1.0)
        Kd = ca.DM.triplet(rows, cols, ca.DM(vals), N * (d + 1), N)
        return Kc, Kd

    def _ipopt(self):
        """IPOPT on the feasibility problem min 0 s.t. residual = 0 (built on first use)."""
        if self._nlp is None:
            nlp = {"x": self._Z, "p": self._Pall, "f": 0, "g": self._R}
            self._nlp = ca.nlpsol("periodic_ipopt", "ipopt", nlp, {
                "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.max_iter": 300,
                "ipopt.tol": 1e-12, "ipopt.constr_viol_tol": 1e-12, "error_on_fail": False})
        return self._nlp

    def _rootfinder(self, tol: float, max_iter: int):
        key = (float(tol), int(max_iter))
        if key not in self._rootfinders:
            t0 = _time.perf_counter()
            plugin = self.solver
            opts = {"error_on_fail": False, "max_iter": int(max_iter), "linear_solver": "csparse"}
            if plugin == "newton":
                opts.update(abstol=tol, abstolStep=1e-14, line_search=True)
            else:  # kinsol
                opts.update(abstol=tol, strategy="linesearch", print_level=0)
            if self.jacobian == "structural":
                from gearopt.dynamics.colloc_jacobian import newton_functions

                if self._newton is None:
                    self._newton = newton_functions(self, self._Z, self._Pall, *self._Kc_Kd)
                g, jac = self._newton
                self._rootfinders[key] = ca.rootfinder("periodic_" + plugin, plugin, g,
                                                       dict(opts, jacobian_function=jac))
                self.rootfinder_source = "built"
            else:
                from gearopt.dynamics.casadi_cache import cached_function, function_key

                residual = self.residual.expand() if self.expand else self.residual
                # cached on disk by exactly what it depends on: the residual (the whole
                # structure), the plugin and its options (gearopt.dynamics.casadi_cache)
                disk_key = function_key([self.residual.serialize(), plugin, repr(sorted(opts.items())), self.expand])
                self._rootfinders[key], self.rootfinder_source = cached_function(
                    disk_key, lambda: ca.rootfinder("periodic_" + plugin, plugin, residual, opts))
            self.build_time += _time.perf_counter() - t0
        return self._rootfinders[key]

    # ------------------------------------------------------------------
    def collocation_times(self, period: float) -> np.ndarray:
        """(N·d,) times [s] at which the excitation samples U must be given."""
        return self.grid.collocation_phase * float(period)

    def node_times(self, period: float) -> np.ndarray:
        """(N, d+1) times [s] of all nodes."""
        return self.grid.node_phase * float(period)

    def _pack(self, period, p, U, eps, x_scale, null=None):
        n_c = self.grid.n_intervals * self.grid.degree
        p = np.asarray(p, dtype=float).ravel()
        U = np.asarray(U, dtype=float).reshape(self.n_u, n_c)
        if p.size != self.n_p:
            raise InputError("p", f"{p.size} values", f"{self.n_p} parameters")
        parts = [[float(period)], p, U.ravel(order="F"), [float(eps)], x_scale]
        if self.null_mode:
            if null is None:
                raise InputError("null_mode", None, "(b, a) vectors of the ignorable mode")
            b, a = (np.asarray(v, dtype=float).ravel() for v in null)
            # α scale: a typical acceleration along b, from the scale of the velocities it drives
            nz = np.abs(b) > 0
            a_s = float(np.min(x_scale[nz] / np.abs(b[nz]))) * 2 * np.pi / float(period)
            parts += [b, a, [a_s]]
        return np.concatenate(parts)

    def solve(self, period: float, p, U, eps: float, guess, *, x_scale=None, tol: float = 1e-10,
              max_iter: int = 50, what: str = "periodic steady state", fallback: bool = True,
              null=None, floquet: bool = True) -> "PeriodicSolution":
        """Solve the collocation equations.

        Parameters
        ----------
        period : float
            T [s] (or nondimensional time).
        p : array_like
            (n_p,) parameters.
        U : array_like
            (n_u, N·d) excitation values at :meth:`collocation_times`.
        eps : float
            Smoothing width of the dead-zones (> 0).
        guess : array_like
            (n_x, N, d+1) node states, e.g. ``PeriodicSolution.nodes`` of a neighbouring solve, or
            from :func:`guess_from_function`.
        x_scale : array_like, optional
            (n_x,) typical magnitude of each state; unknowns and residuals are scaled by it.
        tol : float
            Tolerance on the max-norm of the scaled residual given to the rootfinder. A solution is
            accepted when its residual, recomputed here, is at most max(10·tol, 1e-8) (the
            rootfinder's own stopping test differs slightly from this max-norm); the achieved
            residual is returned in :attr:`PeriodicSolution.residual`, anything above the bound
            raises :class:`~gearopt.errors.SolverError`.
        fallback : bool
            If the Newton rootfinder fails, retry with IPOPT (feasibility problem) from the same
            guess before raising :class:`~gearopt.errors.SolverError`.
        floquet : bool
            Compute the Floquet multipliers (False: ``multipliers`` None, e.g. for the iterates of
            the friction loop; :meth:`multipliers` computes them later for the one that counts).
        """
        if not np.isfinite(period) or period <= 0:
            raise InputError("period", period, "a positive finite number", "s")
        if self.fixed_eps is None and not eps > 0:
            raise InputError("eps", eps, "a positive number")
        N, d, nx = self.grid.n_intervals, self.grid.degree, self.n_x
        guess = np.asarray(guess, dtype=float)
        if guess.shape != (nx, N, d + 1):
            raise InputError("guess", f"shape {guess.shape}", f"shape {(nx, N, d + 1)}")
        if x_scale is None:
            x_scale = np.maximum(np.abs(guess).max(axis=(1, 2)), 1e-12)
        x_scale = np.asarray(x_scale, dtype=float).ravel()
        if x_scale.size != nx or np.any(~(x_scale > 0)):
            raise InputError("x_scale", x_scale, f"{nx} positive values")
        params = self._pack(period, p, U, eps, x_scale, null)
        z0 = (guess / x_scale[:, None, None]).transpose(1, 2, 0).ravel()  # column-major (nx, N(d+1))
        if self.null_mode:
            z0 = np.concatenate([z0, [0.0]])
        t0 = _time.perf_counter()
        solvers = [self.solver] + (["ipopt"] if fallback and self.solver != "ipopt" else [])
        failures = []
        for solver in solvers:
            z, status, iters = self._run(solver, z0, params, tol, max_iter)
            res = numpy_call(self.residual, z, params)[0].ravel()
            resid = float(np.max(np.abs(res))) if np.all(np.isfinite(res)) else float("inf")
            if np.all(np.isfinite(z)) and resid <= max(tol * 10.0, 1e-8):
                break
            failures.append(f"{solver}: status {status}, max scaled collocation residual {resid:.3g} "
                            f"after {iters} iterations")
        else:
            raise SolverError(
                "casadi " + "/".join(solvers), what, str(status),
                "; ".join(failures) + f" (N={N}, d={d}, eps={eps:g}, T={period:g})",
            )
        if failures:
            status = f"{status} (after {'; '.join(failures)})"
        solve_time = _time.perf_counter() - t0
        alpha = float(z[-1] * params[-1]) if self.null_mode else 0.0
        nodes = z[:nx * N * (d + 1)].reshape(N, d + 1, nx).transpose(2, 0, 1) * x_scale[:, None, None]
        U = np.asarray(U, dtype=float).reshape(self.n_u, N * d)
        mult = self._floquet(z, params, nodes, float(period), null) if floquet else None
        return PeriodicSolution(
            grid=self.grid, period=float(period), nodes=nodes, U=U, p=np.asarray(p, float).ravel(),
            eps=float(eps), status=str(status), iterations=iters, residual=resid,
            multipliers=mult, solve_time=solve_time, build_time=self.build_time, x_scale=x_scale, alpha=alpha,
        )

    def _run(self, solver, z0, params, tol, max_iter):
        if solver == "ipopt":
            nlp = self._ipopt()
            sol = nlp(x0=z0, p=params, lbg=0, ubg=0)
            st = nlp.stats()
            return np.array(sol["x"]).ravel(), st.get("return_status", "?"), int(st.get("iter_count", -1))
        rf = self._rootfinder(tol, max_iter)
        z = np.array(rf(z0, params)).ravel()  # the ordinary call: it records rf.stats()
        st = rf.stats()
        status = st.get("return_status", "success" if st.get("success") else "failed")
        return z, status, int(st.get("iter_count", -1))

    def multipliers(self, sol: "PeriodicSolution", null=None) -> np.ndarray:
        """The Floquet multipliers of a solution of this problem (solved with ``floquet=False``),
        the same numbers :meth:`solve` gives."""
        params = self._pack(sol.period, sol.p, sol.U, sol.eps, sol.x_scale, null)
        z = (sol.nodes / sol.x_scale[:, None, None]).transpose(1, 2, 0).ravel()
        if self.null_mode:
            z = np.concatenate([z, [sol.alpha / params[-1]]])
        return self._floquet(z, params, sol.nodes, sol.period, null)

    def _floquet(self, z, params, nodes, period, null=None):
        """Floquet multipliers from the collocation discretisation of the variational equations."""
        M = self._monodromy(z, params, period)
        if null is None:
            return np.linalg.eigvals(M)
        return _quotient_eigvals(M, *null)

    def _monodromy(self, z, params, period):
        """The monodromy matrix M = Φ_{N−1}⋯Φ_0 (n_x, n_x) of the collocation discretisation of
        the variational equations about the unknowns ``z`` (see :func:`_interval_maps`)."""
        g = self.grid
        N, d, nx = g.n_intervals, g.degree, self.n_x
        A = numpy_call(self.jacobians, z, params)[0].reshape(nx, N * d, nx)  # (i, point, j)
        A = A.transpose(1, 0, 2).reshape(N, d, nx, nx)  # A[k, j] = ∂f/∂x at colloc point (k, j)
        Phi = _interval_maps(A, g.C, g.D, period / N)
        M = Phi[0]
        for k in range(1, N):
            M = Phi[k] @ M
        return M


def _interval_maps(A, C, D, h):
    """Φ_k (N, n_x, n_x): the collocation map of the variational equations X' = A(t) X over each
    interval k (X(t_k) = I to X(t_{k+1})), from A (N, d, n_x, n_x) at the collocation points, the
    grid's C, D and the interval length h.

    Per interval the equations j = 1..d read Σ_r C[r,j] X_r − h A_j X_j = 0 (X_0 = I), all N
    intervals in one batched solve. When every A_j is a first-order form of a second-order system,
    A = [[0, I], [A21, A22]] exactly (x = [q; v], q̇ = v), the velocity rows give
    V_j = (1/h) Σ_s C[s,j] Q_s and the position parts Q_j solve the half-size system
    Σ_s (B[s,j] I − h C[s,j] A22_j − δ_sj h² A21_j) Q_s = −B[0,j] Q_0 − h C[0,j] (V_0 − A22_j Q_0),
    B = C C[1:, :] (block elimination: the same solution, an eighth of the LU's work), solved for
    Q_s − Q_0 (see below).""" 
    N, d, nx = A.shape[0], A.shape[1], A.shape[2]
    hh = nx // 2
    I = np.eye(nx)
    if (nx == 2 * hh and hh and not A[:, :, :hh, :hh].any()
            and np.array_equal(A[:, :, :hh, hh:], np.broadcast_to(np.eye(hh), (N, d, hh, hh)))):
        A21, A22 = A[:, :, hh:, :hh], A[:, :, hh:, hh:]  # (N, d, hh, hh)
        Ih = np.eye(hh)
        B = C @ C[1:, :]  # (d+1, d): B[s, j] = Σ_r C[s, r] C[r+1, j]
        # K[k, j, :, s, :] = B[s+1, j] I − h C[s+1, j] A22_kj − δ_sj h² A21_kj, all blocks at once
        K = (B[1:, :].T[:, None, :, None] * Ih[None, :, None, :])[None] - (
            (h * C[1:, :].T)[None, :, None, :, None] * A22[:, :, :, None, :])
        jj = np.arange(d)
        K[:, jj, :, jj, :] -= (h * h * A21).transpose(1, 0, 2, 3)
        # unknowns ΔQ_s = Q_s − Q_0 (Q_0 = [I, 0]): Σ_s C[s,j] = 0 and Σ_s B[s,j] = 0 turn the
        # right-hand side into h (h A21_j Q_0 − C[0,j] V_0), and V_r = (1/h) Σ_s C[s,r] ΔQ_s has
        # no cancellation (Q_s = Q_0 + O(h))
        R = np.zeros((N, d, hh, nx))
        R[:, :, :, :hh] = h * h * A21
        R[:, :, :, hh:] = -h * C[0, :][None, :, None, None] * Ih
        dQ = np.linalg.solve(K.reshape(N, d * hh, d * hh), R.reshape(N, d * hh, nx)).reshape(N, d, hh, nx)
        Q0 = I[:hh]
        # Φ = D0 I + Σ_r D_r X_r with X_r = [Q_0 + ΔQ_r; V_r]
        w = C[1:, :] @ D[1:]  # Σ_r C[s, r] D_r for s = 1..d
        Phi = np.empty((N, nx, nx))
        Phi[:, :hh] = (D[0] + D[1:].sum()) * Q0 + np.einsum("r,krij->kij", D[1:], dQ)
        Phi[:, hh:] = D[0] * I[hh:] + np.einsum("s,ksij->kij", w, dQ) / h
        return Phi
    J = np.broadcast_to(np.kron(C[1:, :].T, I), (N, d * nx, d * nx)).copy()
    for j in range(d):
        J[:, j * nx:(j + 1) * nx, j * nx:(j + 1) * nx] -= h * A[:, j]
    rhs0 = -np.kron(C[0, :][:, None], I)
    dXc = np.linalg.solve(J, np.broadcast_to(rhs0, (N, d * nx, nx)))  # (N, d nx, nx)
    return D[0] * I + np.einsum("r,krij->kij", D[1:], dXc.reshape(N, d, nx, nx))


def _quotient_eigvals(M, b, a):
    """Floquet multipliers without those of an ignorable mode: the monodromy M acts on the
    quotient space by the invariant subspace span{r1 = shift along the mode, r2 = b (its
    velocity) if invariant}; r1 is the position part of the mode (b moved from the velocity to the
    position rows), the functional a (and its velocity twin) define the complement."""
    n = M.shape[0]
    h = n // 2
    b = np.asarray(b, float).ravel()
    a = np.asarray(a, float).ravel()
    r1 = np.concatenate([b[h:], np.zeros(h)])
    a1 = a
    a2 = np.concatenate([np.zeros(h), a[:h]])
    R, A = [r1], [a1]
    # velocity of the mode: in the invariant subspace if M b ∈ span{r1, b}
    Rb = np.column_stack([r1, b])
    c = np.linalg.lstsq(Rb, M @ b, rcond=None)[0]
    if np.linalg.norm(Rb @ c - M @ b) <= 1e-8 * max(np.linalg.norm(M @ b), 1e-300):
        R.append(b)
        A.append(a2)
    R, A = np.column_stack(R), np.column_stack(A)
    P = np.eye(n) - R @ np.linalg.solve(A.T @ R, A.T)
    Q = np.linalg.svd(A.T)[2][A.shape[1]:].T  # orthonormal basis of ker(Aᵀ)
    return np.linalg.eigvals(Q.T @ P @ M @ Q)


def periodic_problem(rhs: Callable, n_x: int, n_u: int, n_p: int, n_intervals: int, degree: int,
                     scheme: str = "legendre", solver: str = "newton", null_mode: bool = False,
                     jacobian: str = "structural") -> PeriodicProblem:
    """The compiled collocation problem of a structure, built on first use and cached.

    ε is an input of the compiled function when ``rhs`` accepts a CasADi symbol for it; if it does
    not (it converts ε to a float), use :func:`periodic_problem_fixed_eps`.
    """
    return _build_problem(rhs, int(n_x), int(n_u), int(n_p), int(n_intervals), int(degree), str(scheme), str(solver),
                          bool(null_mode), str(jacobian))


@functools.lru_cache(maxsize=32)
def _build_problem(rhs, n_x, n_u, n_p, n_intervals, degree, scheme, solver, null_mode, jacobian="structural"):
    return PeriodicProblem(rhs, n_x, n_u, n_p, n_intervals, degree, scheme, solver, null_mode=null_mode,
                           jacobian=jacobian)


@functools.lru_cache(maxsize=32)
def periodic_problem_fixed_eps(rhs, n_x, n_u, n_p, n_intervals, degree, scheme, solver, eps, null_mode=False,
                               jacobian="structural"):
    """As :func:`periodic_problem`, with ε fixed in the graph (for a rhs that needs a float ε)."""
    return PeriodicProblem(rhs, n_x, n_u, n_p, n_intervals, degree, scheme, solver, fixed_eps=eps,
                           null_mode=null_mode, jacobian=jacobian)


def get_problem(rhs, n_x, n_u, n_p, n_intervals, degree, scheme="legendre", solver="newton", eps=None,
                null_mode=False, jacobian=None):
    """The cached problem; falls back to a fixed-ε build if ``rhs`` rejects a symbolic ε.
    ``jacobian`` None: :data:`DEFAULT_JACOBIAN`."""
    jacobian = DEFAULT_JACOBIAN if jacobian is None else jacobian
    try:
        return periodic_problem(rhs, n_x, n_u, n_p, n_intervals, degree, scheme, solver, bool(null_mode), jacobian)
    except (TypeError, NotImplementedError, RuntimeError) as exc:  # rhs needs a numeric eps
        if eps is None:
            raise SolverError("casadi", "building the collocation graph", "rhs rejected a symbolic eps",
                              str(exc)) from exc
        return periodic_problem_fixed_eps(rhs, n_x, n_u, n_p, n_intervals, degree, scheme, solver, float(eps),
                                          bool(null_mode), jacobian)


# --------------------------------------------------------------------------------------------
# The solution
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class PeriodicSolution:
    """A periodic solution on a collocation grid.

    Attributes
    ----------
    grid : CollocationGrid
    period : float
        T [s].
    nodes : numpy.ndarray
        (n_x, N, d+1) node states (SI).
    U : numpy.ndarray
        (n_u, N·d) excitation samples used.
    p : numpy.ndarray
        Parameters used.
    eps : float
        Dead-zone smoothing width used.
    status : str
        Solver return status.
    iterations : int
        Newton (or IPOPT) iterations.
    residual : float
        Max-norm of the scaled collocation residual at the solution.
    multipliers : numpy.ndarray or None
        Floquet multipliers (complex, n_x); None when the solve skipped them
        (:func:`with_multipliers` adds them).
    solve_time, build_time : float
        Wall time of the (last) solve and of building the graph (once per structure) [s].
    x_scale : numpy.ndarray
        State scaling used.
    eps_steps : int
        Number of solves of the ε-continuation (1 for a direct solve).
    alpha : float
        With an ignorable mode (``null``): the constant acceleration α along b that makes the
        rest periodic (for the gear model, the mean net torque on the free rigid-body rotation,
        e.g. the friction loss, over its inertia) [state-derivative units].
    """

    grid: CollocationGrid
    period: float
    nodes: np.ndarray = field(repr=False)
    U: np.ndarray = field(repr=False)
    p: np.ndarray = field(repr=False)
    eps: float
    status: str
    iterations: int
    residual: float
    multipliers: np.ndarray = field(repr=False)
    solve_time: float
    build_time: float
    x_scale: np.ndarray = field(repr=False, default=None)
    eps_steps: int = 1
    alpha: float = 0.0

    @property
    def floquet_max_abs(self) -> float:
        """Largest |Floquet multiplier|; > 1 means the periodic solution is unstable (NaN when the
        multipliers were not computed)."""
        if self.multipliers is None:
            return float("nan")
        return float(np.max(np.abs(self.multipliers)))

    @property
    def stable(self) -> bool:
        return self.floquet_max_abs < 1.0

    def state(self, t) -> np.ndarray:
        """(n_x, len(t)) state at times t [s] (any; wrapped into one period), from the collocation
        polynomials."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k, L = _state_basis(self.grid, self.period, t)
        return np.einsum("xnr,nr->xn", self.nodes[:, k, :], L)

    def uniform(self, n_samples: int) -> tuple[np.ndarray, np.ndarray]:
        """(time (n,), state (n_x, n)) at t_j = j T / n over one period (endpoint excluded)."""
        t = np.arange(int(n_samples)) * self.period / int(n_samples)
        return t, self.state(t)

    def to_frame(self, n_samples: int = 256) -> pd.DataFrame:
        t, x = self.uniform(n_samples)
        df = pd.DataFrame(x.T, columns=[f"x{i}" for i in range(x.shape[0])])
        df.insert(0, "time_s", t)
        return df


_BASIS = Kept(8)  # (grid, period, times) -> (interval index, Lagrange basis)


def _state_basis(grid: CollocationGrid, period: float, t: np.ndarray):
    """(interval k (n,), Lagrange basis (n, d+1)) of the times ``t`` [s] on ``grid`` over ``period``:
    the friction loop and the response sample every solution of a study at the same times over
    the same period, so a few are kept, keyed by the exact grid, period and times (the same
    numbers as computing them afresh)."""
    def make():
        N = grid.n_intervals
        ph = np.mod(t / period, 1.0) * N
        k = np.minimum(np.floor(ph).astype(int), N - 1)
        return k, grid.lagrange_basis(ph - k)  # (n,), (n, d+1)

    key = (grid.n_intervals, grid.degree, grid.scheme, float(period), t.shape, t.tobytes()) if t.size <= 4096 else None
    return _BASIS.get(key, make)


def guess_from_function(grid: CollocationGrid, period: float, fun: Callable) -> np.ndarray:
    """Node guess (n_x, N, d+1) from a function ``fun(t) -> (n_x, n)`` of time [s]."""
    t = grid.node_phase.ravel() * period
    x = np.asarray(fun(t), dtype=float)
    return x.reshape(x.shape[0], grid.n_intervals, grid.degree + 1)


def guess_nodes(grid: CollocationGrid, period: float, guess) -> np.ndarray:
    """Node guess (n_x, N, d+1) on ``grid`` over the period ``period`` [s] from a neighbouring
    :class:`PeriodicSolution` (its nodes if the grid is the same, else its polynomial evaluated
    at the same phases), a function of time ``fun(t) -> (n_x, n)``, or node values."""
    if isinstance(guess, PeriodicSolution):
        same = (guess.grid.n_intervals, guess.grid.degree, guess.grid.scheme) == (
            grid.n_intervals, grid.degree, grid.scheme)
        if same:
            return guess.nodes
        x = guess.state(grid.node_phase.ravel() * guess.period)
        return x.reshape(x.shape[0], grid.n_intervals, grid.degree + 1)
    if callable(guess):
        return guess_from_function(grid, period, guess)
    return np.asarray(guess, dtype=float)


def harmonic_guess(rhs: Callable, x0, p, period: float, u_fun: Callable, eps: float,
                   n_samples: int = 256) -> Callable:
    """The linearised harmonic solution as a function of time, for an initial guess.

    Linearises ``rhs`` about the state ``x0`` (e.g. the static deflection) with the mean
    excitation: ẋ ≈ f(x0, u(t)) + A (x − x0), A = ∂f/∂x(x0, ū); solves this linear time-invariant
    system harmonic by harmonic, (i n ω I − A) X_n = G_n, with G the Fourier coefficients of
    f(x0, u(t)) over one period (least squares for n = 0 if A is singular).
    ``u_fun(t) -> (n_u, n)`` gives the excitation at times t [s].
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    p = np.asarray(p, dtype=float).ravel()
    n_x = x0.size
    n_samples = int(n_samples)
    t = np.arange(n_samples) * period / n_samples
    Us = np.asarray(u_fun(t), dtype=float)
    n_u = Us.shape[0]
    f = _rhs_functions(rhs, n_x, n_u, p.size, float(eps))
    A = numpy_call(f, x0, Us.mean(axis=1), p)[1]
    fmap = _rhs_map(rhs, n_x, n_u, p.size, float(eps), n_samples)
    G = numpy_call(fmap, np.repeat(x0[:, None], n_samples, 1), Us, np.repeat(p[:, None], n_samples, 1))[0]
    Gh = np.fft.rfft(G, axis=1) / n_samples
    w = 2 * np.pi / period
    n_h = (n_samples - 1) // 2  # the harmonics the guess uses
    Xh = np.zeros((Gh.shape[0], n_h + 1), dtype=Gh.dtype)
    Xh[:, 0] = np.linalg.lstsq(-A, Gh[:, 0], rcond=None)[0]
    n = np.arange(1, n_h + 1)
    if n.size:  # all harmonics in one batched solve: (i n ω I − A) X_n = G_n
        try:
            Xh[:, 1:] = _harmonic_solve(A, 1j * n * w, Gh[:, 1:n_h + 1])
        except np.linalg.LinAlgError as exc:  # an undamped mode exactly at a harmonic
            Mn = 1j * (n * w)[:, None, None] * np.eye(n_x)[None] - A[None]
            bad = [int(k) for k in n if np.linalg.cond(Mn[k - 1]) > 1 / np.finfo(float).eps]
            raise SolverError("numpy linalg", "the linearised harmonic guess", "singular",
                              f"i n ω I − A singular at harmonic n = {bad[0] if bad else '?'} ({exc}); "
                              "give a guess") from exc
    Xn = Xh[:, 1:]
    wn = np.arange(1, n_h + 1) * w
    base = x0 + Xh[:, 0].real

    Xr, Xi = np.ascontiguousarray(Xn.real), np.ascontiguousarray(Xn.imag)

    def fun(tt):  # base + 2 Re(Σ X_n e^{i n ω t}), in real arithmetic
        tt = np.atleast_1d(np.asarray(tt, dtype=float))
        c, s = _harmonic_trig(float(period), n_h, wn, tt)
        return base[:, None] + 2.0 * (Xr @ c - Xi @ s)

    return fun


_TRIG = Kept(8)  # (period, n_h, times) -> (cos, sin) of the harmonic guess (_harmonic_trig)


def _harmonic_trig(period: float, n_h: int, wn: np.ndarray, tt: np.ndarray):
    """cos and sin (n_h, n) of the phases n ω t (``wn`` = n ω, n = 1..n_h, ω = 2π/``period``) at the
    times ``tt``: the harmonic guess is evaluated at the nodes of the same grid over the same
    period for every design of a study (a few are kept, read-only, keyed by the exact period and
    times; the same numbers as computing them afresh)."""
    def make():
        th = wn[:, None] * tt[None, :]
        return np.cos(th), np.sin(th)

    return _TRIG.get((period, n_h, tt.shape, tt.tobytes()) if tt.size <= 4096 else None, make)


def _harmonic_solve(A, s, G):
    """X (n_x, n) with (s_k I − A) X_k = G_k for the complex s (n,) in one batched solve. When A is
    a first-order form of a second-order system, A = [[0, I], [A21, A22]] exactly (x = [q; v],
    q̇ = v), the position part solves the half-size system (s² I − s A22 − A21) Q = G2 + (s I − A22) G1
    and V = s Q − G1: the same solution (block elimination), with an eighth of the LU's work."""
    n_x = A.shape[0]
    h = n_x // 2
    if n_x == 2 * h and h and not A[:h, :h].any() and np.array_equal(A[:h, h:], np.eye(h)):
        A21, A22 = A[h:, :h], A[h:, h:]
        G1, G2 = G[:h].T[:, :, None], G[h:].T[:, :, None]  # (n, h, 1)
        sk = s[:, None, None]
        M = sk**2 * np.eye(h)[None] - sk * A22[None] - A21[None]
        Q = np.linalg.solve(M, G2 + sk * G1 - A22[None] @ G1)
        return np.concatenate([Q, sk * Q - G1], axis=1)[:, :, 0].T
    Mn = s[:, None, None] * np.eye(n_x)[None] - A[None]
    return np.linalg.solve(Mn, G.T[:, :, None])[:, :, 0].T


def solve_periodic(rhs: Callable, n_x: int, period: float, p, u_fun: Callable, *, n_intervals: int = 40,
                   degree: int = 3, eps: float = 1e-3, guess=None, x0=None, scheme: str = "legendre",
                   solver: str = "newton", x_scale=None, eps_start: float | None = None, tol: float = 1e-10,
                   max_iter: int = 50, what: str = "periodic steady state", fallback: bool = True,
                   null=None, floquet: bool = True) -> PeriodicSolution:
    """Periodic solution of ẋ = rhs(x, u(t), p, ε) over the period T, by collocation.

    Parameters
    ----------
    rhs : callable
        ``rhs(x, u, p, eps)``; must accept CasADi symbols.
    n_x : int
        Number of states.
    period : float
        T [s].
    p : array_like
        Parameters.
    u_fun : callable
        ``u_fun(t) -> (n_u, n)`` excitation at times ``t`` [s] (numpy; evaluated outside the graph).
    n_intervals, degree, scheme : int, int, str
        Collocation grid.
    eps : float
        Final dead-zone smoothing width.
    guess : PeriodicSolution | ndarray (n_x, N, d+1) | callable t -> (n_x, n) | None
        Initial guess: a neighbouring solution (its node values are reused phase by phase, or its
        polynomial is evaluated on the new grid), node values, or a function of time. None: the
        linearised harmonic solution about ``x0`` (required then).
    eps_start : float, optional
        Start an ε-continuation at this width, reducing by 10× per solve down to ``eps`` (for
        hard contact-loss cases); default: solve at ``eps`` directly, falling back to the
        continuations from 100·ε and from 1000·ε if the direct solve fails.
    fallback : bool
        Retry a failed Newton solve with IPOPT before giving up.
    null : (b, a), optional
        An ignorable mode (a free rigid-body rotation): ẋ = f − α b with the unknown constant α,
        and the anchor a·x(0) = 0 (b, a (n_x,) vectors). Its multipliers are left out of the
        Floquet multipliers.
    floquet : bool
        Compute the Floquet multipliers (see :meth:`PeriodicProblem.solve`).
    """
    p = np.asarray(p, dtype=float).ravel()
    grid = CollocationGrid.make(n_intervals, degree, scheme)
    t_c = grid.collocation_phase * period
    U = np.asarray(u_fun(t_c), dtype=float)
    n_u = U.shape[0]
    prob = get_problem(rhs, int(n_x), n_u, p.size, grid.n_intervals, grid.degree, scheme, solver, eps,
                       null is not None)
    if isinstance(guess, PeriodicSolution) and x_scale is None:
        x_scale = guess.x_scale
    if guess is None:
        if x0 is None:
            raise InputError("x0", None, "a state vector (needed when no guess is given)")
        g0 = guess_from_function(grid, period, harmonic_guess(rhs, x0, p, period, u_fun, max(eps, 1e-12)))
    else:
        g0 = guess_nodes(grid, period, guess)

    def attempt(e, g):
        return prob.solve(period, p, U, e, g, x_scale=x_scale, tol=tol, max_iter=max_iter, what=what,
                          fallback=fallback, null=null, floquet=floquet)

    if prob.fixed_eps is not None or eps_start is not None:
        if prob.fixed_eps is not None:
            return attempt(eps, g0)
        return _eps_continuation(attempt, g0, float(eps_start), float(eps))
    try:
        return attempt(eps, g0)
    except SolverError as exc:
        err = exc
    for factor in (100.0, 1000.0):  # ε-continuation from a strongly smoothed dead-zone
        try:
            return _eps_continuation(attempt, g0, factor * eps, float(eps), err)
        except SolverError as exc:
            err = exc
    raise err


def _eps_continuation(attempt, g0, eps_start, eps, first_error=None, ratio=10.0, max_failures=8):
    """Solve at ε_start, then reduce ε geometrically to ``eps`` starting each solve from the last;
    a failed step is retried with the ratio's square root. Total iterations are reported."""
    try:
        sol = attempt(max(eps_start, eps), g0)
    except SolverError as exc:
        raise SolverError(exc.solver, exc.what, exc.status,
                          f"{exc.detail}; also failed at the start of the eps continuation") from first_error
    total, steps, failures = sol.iterations, 1, 0
    e, r = max(eps_start, eps), ratio
    while e > eps:
        e_try = max(e / r, eps)
        try:
            new = attempt(e_try, sol.nodes)
        except SolverError:
            failures += 1
            if failures > max_failures:
                raise
            r = np.sqrt(r)
            continue
        sol, e = new, e_try
        total += sol.iterations
        steps += 1
        r = min(r * r, ratio) if r < ratio else ratio
    return dataclasses.replace(sol, iterations=total, eps_steps=steps)


# --------------------------------------------------------------------------------------------
# Independent check of the multipliers
# --------------------------------------------------------------------------------------------
def monodromy_by_integration(rhs: Callable, solution: PeriodicSolution, u_fun: Callable, eps: float | None = None,
                             rtol: float = 1e-10, atol: float = 1e-12) -> np.ndarray:
    """Floquet multipliers by integrating the state and the variational equations Φ' = A(t) Φ
    over one period with scipy ``solve_ivp`` (DOP853), starting on the periodic solution.
    Uses the CasADi Jacobian of the smooth rhs (``eps`` defaults to the solution's)."""
    from scipy.integrate import solve_ivp

    e = solution.eps if eps is None else eps
    n_x = solution.nodes.shape[0]
    p = solution.p
    n_u = np.asarray(u_fun(np.zeros(1))).shape[0]
    f = _rhs_functions(rhs, n_x, n_u, p.size, float(e))

    def ode(t, y):
        x = y[:n_x]
        Phi = y[n_x:].reshape(n_x, n_x)
        u = np.asarray(u_fun(np.array([t])), dtype=float)[:, 0]
        fv, A = f(x, u, p)
        return np.concatenate([np.array(fv).ravel(), (np.array(A) @ Phi).ravel()])

    y0 = np.concatenate([solution.state(0.0)[:, 0], np.eye(n_x).ravel()])
    out = solve_ivp(ode, (0.0, solution.period), y0, method="DOP853", rtol=rtol, atol=atol)
    if not out.success:
        raise SolverError("scipy solve_ivp", "variational equations", out.status, out.message)
    return np.linalg.eigvals(out.y[n_x:, -1].reshape(n_x, n_x))


# --------------------------------------------------------------------------------------------
# Model-level interface (the 8-DOF gear model and the KS91 benchmark)
# --------------------------------------------------------------------------------------------
def model_rhs(model):
    """(rhs, n_x) of a model: its ``rhs``/``N_X`` attributes, else those of
    :mod:`gearopt.dynamics.model` (the 8-DOF gear model)."""
    rhs = getattr(model, "rhs", None)
    n_x = getattr(model, "N_X", None)
    if rhs is None or n_x is None:
        from gearopt.dynamics import model as gear_model

        rhs = rhs or gear_model.rhs
        n_x = n_x or gear_model.N_X
    return rhs, int(n_x)


def null_mode(model):
    """(b, a) of the gear model's free rigid-body rotation (``model.rigid_mode`` v, masses M):
    b = [0; v] (acceleration along the mode), a = [M v / (vᵀ M v); 0] (its coordinate); None if
    the model has no such mode."""
    v = getattr(model, "rigid_mode", None)
    if v is None:
        return None
    v = np.asarray(v, dtype=float)
    mv = np.asarray(model.masses, dtype=float) * v
    z = np.zeros_like(v)
    return np.concatenate([z, v]), np.concatenate([mv / (mv @ v), z])  # (np.r_ costs 10x)


def model_state_scale(model):
    """Typical magnitude of each state (n_x,) for scaling the unknowns: the model's
    ``state_scale()`` if it has one; for the gear model the static mesh deflection d0 = P/k̄ [m]
    (d0/rb [rad] for the rotations) and d0·2π fm for the velocities; None otherwise (then the
    magnitudes of the initial guess are used)."""
    if hasattr(model, "state_scale"):
        return np.asarray(model.state_scale(), dtype=float)
    if hasattr(model, "mean_stiffness") and hasattr(model, "static_load") and hasattr(model, "rigid_mode"):
        from gearopt.dynamics.integrate import _state_scale  # the time integrator's, one formula

        return _state_scale(model)
    return None


#: Largest default ε as a fraction of the static mesh deflection P/k̄: the smooth dead-zone then
#: differs from the exact one by ε·log1p(e^(−d0/ε)) ≤ 2e-22·d0 at the static deflection.
EPS_MAX_FRACTION = 0.02


def default_eps(model) -> float:
    """Dead-zone smoothing width of a model: its ``smoothing_width`` or ``smoothing`` [m or -],
    capped at :data:`EPS_MAX_FRACTION` of the static mesh deflection d0 = P/k̄ when the model
    has one (the setting [dynamics].smoothing_um is absolute; a light-load design has a small d0,
    and ε must stay small against it — the convergence table of
    studies/convergence_collocation.py shows ε = 0.14·d0 off by 1% in the γ̈ harmonics on the seed
    pair, ε = 0.014·d0 converged)."""
    e = getattr(model, "smoothing_width", None)
    if e is None:
        e = getattr(model, "smoothing", None)
    if callable(e):
        e = e()
    if e is None:
        raise InputError("eps", None, "a positive dead-zone smoothing width (the model gives no default)")
    e = float(e)
    load, k = getattr(model, "static_load", None), getattr(model, "mean_stiffness", None)
    if load is not None and k is not None and load > 0 and k > 0:
        e = min(e, EPS_MAX_FRACTION * float(load) / float(k))
    return e


def periodic_solution(model, friction=None, *, n_intervals: int = 40, degree: int = 3, eps: float | None = None,
                      guess=None, direct: bool = False, scheme: str = "legendre", solver: str = "newton",
                      fallback: bool = True, eps_start: float | None = None, tol: float = 1e-10,
                      max_iter: int = 50, transient_fallback: bool = True,
                      transient_periods: int = 40, floquet: bool = True) -> PeriodicSolution:
    """The periodic steady state of ``model`` (at its speed) by collocation.

    Parameters
    ----------
    model : DynamicModel or KahramanSingh
        Provides ``period`` [s], ``params()``, ``excitation_values(t, friction)``,
        ``static_state()`` (and optionally ``smoothing_width``, ``state_scale()``).
    friction : FrictionTerms, optional
        Friction terms for the gear model's excitation (None: the model's own default).
    n_intervals, degree, scheme : collocation grid.
    eps : float, optional
        Dead-zone smoothing width (default :func:`default_eps`).
    guess : PeriodicSolution, ndarray (n_x, N, d+1), callable or None
        Initial guess; None: the linearised harmonic solution about the static state.
    direct : bool
        Solve at ``eps`` directly, without the fallback ε-continuation (for continuation steps,
        where a failure should be seen by the caller).
    transient_fallback, transient_periods :
        From a cold start (``guess`` None), if the harmonic guess and the ε-continuations fail,
        start from the last period of a ``transient_periods``-period time integration of the
        smooth model from the static state.
    floquet : bool
        Compute the Floquet multipliers (False for iterates; :func:`with_multipliers`).

    The static state (a Newton iteration with finite-difference Jacobians) is computed only when it
    is used: for the harmonic guess of a cold start (``guess`` None) and its transient fallback.
    """
    rhs, n_x = model_rhs(model)
    from gearopt.guards import check_collocation_memory

    check_collocation_memory(n_x, n_intervals, degree)
    e = default_eps(model) if eps is None else float(eps)
    x_scale = model_state_scale(model)
    if isinstance(guess, PeriodicSolution) and x_scale is None:
        x_scale = guess.x_scale

    def u_fun(t):
        return model.excitation_values(t, friction)

    what = f"the periodic steady state of {type(model).__name__} (period {model.period:.6g})"
    null = null_mode(model)
    kw = dict(n_intervals=n_intervals, degree=degree, eps=e, scheme=scheme, solver=solver, x_scale=x_scale,
              tol=tol, max_iter=max_iter, what=what, fallback=fallback, null=null, floquet=floquet)
    if direct and guess is not None:
        grid = CollocationGrid.make(n_intervals, degree, scheme)
        p = np.asarray(model.params(), dtype=float).ravel()
        U = np.asarray(u_fun(grid.collocation_phase * model.period), dtype=float)
        prob = get_problem(rhs, n_x, U.shape[0], p.size, n_intervals, degree, scheme, solver, e, null is not None)
        g = guess_nodes(grid, model.period, guess)
        return prob.solve(model.period, p, U, e, g, x_scale=x_scale, tol=tol, max_iter=max_iter, what=what,
                          fallback=fallback, null=null, floquet=floquet)
    try:
        return solve_periodic(rhs, n_x, model.period, model.params(), u_fun, guess=guess,
                              x0=model.static_state() if guess is None else None, eps_start=eps_start, **kw)
    except SolverError as exc:
        if guess is not None or not transient_fallback:
            raise
        err = exc
    # last resort from a cold start: the state a short time integration from the static
    # deflection reaches (the attractor the reference integration would find)
    g = transient_guess(model, model.static_state(), friction, n_periods=transient_periods, eps=e)
    try:
        return solve_periodic(rhs, n_x, model.period, model.params(), u_fun, guess=g, **kw)
    except SolverError as exc:
        raise SolverError(exc.solver, exc.what, exc.status,
                          exc.detail + f"; also from a {transient_periods}-period transient") from err


def with_multipliers(model, sol: PeriodicSolution, *, solver: str = "newton") -> PeriodicSolution:
    """``sol`` (a periodic solution of ``model`` solved with ``floquet=False``) with its Floquet
    multipliers, from the cached problem of its structure; ``sol`` itself if it has them."""
    if sol.multipliers is not None:
        return sol
    rhs, n_x = model_rhs(model)
    null = null_mode(model)
    prob = get_problem(rhs, n_x, sol.U.shape[0], sol.p.size, sol.grid.n_intervals, sol.grid.degree, sol.grid.scheme,
                       solver, sol.eps, null is not None)
    return dataclasses.replace(sol, multipliers=prob.multipliers(sol, null))


def solution_samples(model, sol: PeriodicSolution, friction=None, n_samples: int | None = None):
    """(time [s], state (n_x, n), u (n_u, n)) of a periodic solution at n uniform times over one
    period (default 8 samples per collocation node, at least 256)."""
    n = n_samples or max(256, 8 * sol.grid.n_intervals * (sol.grid.degree + 1))
    t, x = sol.uniform(n)
    return t, x, np.asarray(model.excitation_values(t, friction), dtype=float)


def solution_summary(model, sol: PeriodicSolution, friction=None) -> dict:
    """Per-speed figures of a periodic solution: the model's ``summarize(time, state, u)`` if it
    has one, else those of the gear model's :class:`DynamicResponse` (:func:`response_summary`)."""
    if hasattr(model, "summarize"):
        t, x, u = solution_samples(model, sol, friction)
        return model.summarize(t, x, u)
    out = {"speed_rpm": float(model.input_speed) * 30.0 / np.pi}
    out.update(response_summary(response_from_solution(model, sol, friction, 256)))
    return out


def response_summary(resp) -> dict:
    """Sweep figures of a gear-model :class:`DynamicResponse` (boundary units): speed_rpm,
    mesh_frequency_Hz, dte_rms_um, dynamic_factor, contact_loss, back_contact and the γ̈
    amplitudes of mesh orders 1-3 (``gamma_ddot_h{n}_m_per_s2``)."""
    h = resp.harmonics(3)
    out = {
        "mesh_frequency_Hz": float(resp.mesh_frequency),
        "dte_rms_um": resp.dte_rms * 1e6,
        "dynamic_factor": resp.dynamic_factor,
        "contact_loss": bool(resp.contact_loss),
        "back_contact": bool(resp.back_contact),
    }
    for r in h.itertuples():
        out[f"gamma_ddot_h{int(round(r.order))}_m_per_s2"] = float(r.amplitude_m_per_s2)
    return out


def periodic_response(model, friction=None, *, n_intervals: int = 40, degree: int = 3, eps: float | None = None,
                      guess=None, n_samples: int | None = None, **solve_kw):
    """The periodic steady state of the 8-DOF gear model by collocation, as a
    :class:`~gearopt.dynamics.response.DynamicResponse` (the same type the time integrator
    returns, so every output is derived the same way, with the exact dead-zones).

    ``info`` of the response: status, iterations, residual, floquet_max_abs, stable,
    n_intervals, degree, eps_m, build_time_s, solve_time_s, and ``solution`` (the
    :class:`PeriodicSolution`, reusable as the guess of a neighbouring solve). ``n_samples``:
    output samples per period (default the model's ``samples_per_period`` setting, else 256).
    """
    import time as _t

    t0 = _t.perf_counter()
    sol = periodic_solution(model, friction, n_intervals=n_intervals, degree=degree, eps=eps, guess=guess,
                            **solve_kw)
    n = n_samples or int(getattr(model, "settings", {}).get("samples_per_period", 256))
    return response_from_solution(model, sol, friction, n, solve_time=_t.perf_counter() - t0)


def response_from_solution(model, sol: PeriodicSolution, friction=None, n_samples: int = 256, solve_time=None,
                           extra: dict | None = None):
    """:class:`DynamicResponse` of a collocation solution at ``n_samples`` uniform times."""
    from gearopt.dynamics.response import DynamicResponse

    t, x, u = solution_samples(model, sol, friction, n_samples)
    info = {
        "status": sol.status, "iterations": sol.iterations, "residual": sol.residual,
        "floquet_max_abs": sol.floquet_max_abs, "stable": sol.stable,
        "n_intervals": sol.grid.n_intervals, "degree": sol.grid.degree, "scheme": sol.grid.scheme,
        "eps_m": sol.eps, "rigid_mode_acceleration": sol.alpha, "build_time_s": sol.build_time,
        "solve_time_s": float(sol.solve_time if solve_time is None else solve_time),
        "friction_iterations": 0, "friction_residual": 0.0, "solution": sol,
    }
    info.update(extra or {})
    return DynamicResponse.from_samples(model, t, x, u, method="collocation", info=info)


def _collocation_method(model, friction, options: dict):
    """``gearopt dynamics --method collocation``: ``options`` may hold n_intervals, degree, eps,
    and ``friction_context`` (a :class:`gearopt.friction.FrictionContext`) to close the friction
    loop (:func:`gearopt.dynamics.friction_loop.friction_loop`); friction_tol, relaxation."""
    import time as _t

    opts = dict(options or {})
    ctx = opts.pop("friction_context", None)
    t0 = _t.perf_counter()
    if ctx is None:
        return periodic_response(model, friction, **opts)
    from gearopt.dynamics.friction_loop import friction_loop

    loop_kw = {k: opts.pop(k) for k in ("tol", "relaxation", "max_iter") if k in opts}
    if "friction_tol" in opts:
        loop_kw["tol"] = opts.pop("friction_tol")
    n = opts.pop("n_samples", None) or int(getattr(model, "settings", {}).get("samples_per_period", 256))
    res = friction_loop(model, ctx, initial=friction, **loop_kw, **opts)
    return response_from_solution(model, res.solution, res.friction, n, solve_time=_t.perf_counter() - t0,
                                  extra={"friction_iterations": res.iterations, "friction_residual": res.residual,
                                         "friction_history": list(res.history), "friction": res.friction})


def _register():
    try:
        from gearopt.dynamics import register_method
    except ImportError:  # pragma: no cover - the package without the registry
        return
    register_method("collocation", _collocation_method)


_register()


def transient_guess(model, start, friction=None, *, n_periods: int = 30, eps: float | None = None,
                    method: str = "LSODA", rtol: float = 1e-6) -> Callable:
    """A guess from a short time integration: integrate the smooth model (ε) over ``n_periods``
    periods from ``start`` (a state vector or a :class:`PeriodicSolution`, whose state at t = 0 is
    used), and return the last period as a function of time ``fun(t) -> (n_x, n)``, t in [0, T).

    Used where continuation fails (past a fold of the branch, where the response jumps): the
    transient carries the state toward the attractor a time integration would find.
    """
    from scipy.integrate import solve_ivp

    rhs, n_x = model_rhs(model)
    e = default_eps(model) if eps is None else float(eps)
    x0 = start.state(0.0)[:, 0] if isinstance(start, PeriodicSolution) else np.asarray(start, dtype=float)
    p = np.asarray(model.params(), dtype=float).ravel()
    T = float(model.period)
    n_u = np.asarray(model.excitation_values(np.zeros(1), friction)).shape[0]
    f = _rhs_functions(rhs, n_x, n_u, p.size, e)
    scale = model_state_scale(model)
    atol = 1e-8 * (scale if scale is not None else np.maximum(np.abs(x0), 1e-12).max())

    if hasattr(model, "excitation"):  # the gear model: series coefficients set up once
        from gearopt.dynamics.integrate import excitation_function

        u_at = excitation_function(model, friction)
    else:
        def u_at(t):
            return model.excitation_values(np.array([t]), friction)[:, 0]

    from gearopt.guards import check_transient_span, transient_budget

    check_transient_span(model, n_periods, "the transient for an initial guess")
    budget, calls = transient_budget("scipy solve_ivp", "the transient for an initial guess"), [0]

    def ode(t, y):
        calls[0] += 1
        if calls[0] % 256 == 0:
            budget.check(f"at t = {t:.4g} s of {n_periods * T:.4g} s")
        return np.array(f(y, u_at(t), p)[0]).ravel()

    def jac(t, y):
        return np.array(f(y, u_at(t), p)[1])

    kw = {"jac": jac} if method in ("BDF", "Radau", "LSODA") else {}
    out = solve_ivp(ode, (0.0, n_periods * T), x0, method=method, rtol=rtol, atol=atol, dense_output=True, **kw)
    if not out.success:
        raise SolverError("scipy solve_ivp", "the transient for an initial guess", out.status, out.message)
    t_last = (n_periods - 1) * T

    def fun(t):
        return out.sol(t_last + np.mod(np.asarray(t, dtype=float), T))

    return fun


@functools.lru_cache(maxsize=32)
def _rhs_map(rhs, n_x, n_u, n_p, eps, n):
    """The rhs alone (without its Jacobian) mapped over n points, cached (the harmonic guess)."""
    xs, us, ps = ca.SX.sym("x", n_x), ca.SX.sym("u", n_u), ca.SX.sym("p", n_p)
    fx = rhs(xs, us, ps, float(eps))
    fx = ca.vertcat(*fx) if isinstance(fx, (list, tuple)) else fx
    return ca.Function("f_only", [xs, us, ps], [fx]).map(int(n))


@functools.lru_cache(maxsize=32)
def _rhs_functions(rhs, n_x, n_u, n_p, eps):
    """CasADi function (x, u, p) -> (f, ∂f/∂x) of the smooth rhs, cached."""
    xs, us, ps = ca.SX.sym("x", n_x), ca.SX.sym("u", n_u), ca.SX.sym("p", n_p)
    fx = rhs(xs, us, ps, float(eps))
    fx = ca.vertcat(*fx) if isinstance(fx, (list, tuple)) else fx
    return ca.Function("f", [xs, us, ps], [fx, ca.jacobian(fx, xs)])
