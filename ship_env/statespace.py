"""The linear-model value type: continuous-time state space, connection, discretization.

A :class:`LinearModel` is ``x' = A x + B u``, ``y = C x + D u`` with named states,
inputs and outputs. In this project the input is almost always unit-intensity
white noise (``E[w(t) w(s)'] = I delta(t - s)``), so the one-sided output
spectrum is ``S_y(w) = |G(i w)|^2 / pi`` and the stationary covariance solves
``A P + P A' + B B' = 0``.

Composition and discretization are methods, so the rest of the code never
juggles block matrices by hand.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.linalg

# One Van Loan implementation serves both layers (predictors must not import ship_env).
from predictors.discretize import van_loan


def _names(prefix: str, count: int) -> tuple[str, ...]:
    return tuple(f"{prefix}{i}" for i in range(count))


@dataclass(frozen=True, eq=False)
class DiscreteModel:
    """Exact zero-order discretization of a :class:`LinearModel` driven by white noise.

    ``x[k+1] = Ad x[k] + w[k]``, ``w[k] ~ N(0, Qd)``; ``y[k] = C x[k]``.

    Attributes
    ----------
    Ad
        state transition over one step, shape (n, n).
    Qd
        covariance of the integrated process noise over one step, shape (n, n).
    C
        output matrix, shape (p, n).
    dt
        step, s.
    """

    Ad: np.ndarray
    Qd: np.ndarray
    C: np.ndarray
    dt: float
    state_names: tuple[str, ...]
    output_names: tuple[str, ...]

    @property
    def noise_factor(self) -> np.ndarray:
        """A matrix L with L L' = Qd (Cholesky where possible, eigen otherwise), shape (n, n)."""
        return psd_factor(self.Qd)


def psd_factor(Q: np.ndarray) -> np.ndarray:
    """Factor a symmetric positive semi-definite matrix as L L' (robust to exact zeros)."""
    Q = 0.5 * (Q + Q.T)
    try:
        return np.linalg.cholesky(Q)
    except np.linalg.LinAlgError:
        vals, vecs = np.linalg.eigh(Q)
        return vecs * np.sqrt(np.clip(vals, 0.0, None))


@dataclass(frozen=True, eq=False)
class LinearModel:
    """Continuous-time linear state-space model ``x' = A x + B u``, ``y = C x + D u``.

    Attributes
    ----------
    A
        (n, n) state matrix, 1/s.
    B
        (n, m) input matrix.
    C
        (p, n) output matrix.
    D
        (p, m) feed-through (zeros by default).
    state_names, input_names, output_names
        labels, used to pick outputs by name.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray | None = None
    state_names: tuple[str, ...] = field(default=())
    input_names: tuple[str, ...] = field(default=())
    output_names: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        A = np.atleast_2d(np.asarray(self.A, dtype=float))
        n = A.shape[0]
        B = np.asarray(self.B, dtype=float).reshape(n, -1)
        C = np.asarray(self.C, dtype=float).reshape(-1, n)
        m, p = B.shape[1], C.shape[0]
        D = np.zeros((p, m)) if self.D is None else np.asarray(self.D, dtype=float).reshape(p, m)
        if A.shape != (n, n):
            raise ValueError(f"A must be square, got shape {A.shape}")
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "B", B)
        object.__setattr__(self, "C", C)
        object.__setattr__(self, "D", D)
        for attr, count, prefix in (
            ("state_names", n, "x"),
            ("input_names", m, "u"),
            ("output_names", p, "y"),
        ):
            names = tuple(getattr(self, attr)) or _names(prefix, count)
            if len(names) != count:
                raise ValueError(f"{attr} has {len(names)} names for {count} entries")
            object.__setattr__(self, attr, names)

    # ------------------------------------------------------------------ sizes
    @property
    def n_states(self) -> int:
        return self.A.shape[0]

    @property
    def n_inputs(self) -> int:
        return self.B.shape[1]

    @property
    def n_outputs(self) -> int:
        return self.C.shape[0]

    def output_index(self, name: str) -> int:
        """Row of ``C`` for the output called ``name``."""
        try:
            return self.output_names.index(name)
        except ValueError:
            raise KeyError(f"no output {name!r}; outputs are {list(self.output_names)}") from None

    def output_matrix(self, names: Sequence[str]) -> np.ndarray:
        """Rows of ``C`` for the named outputs, shape (len(names), n). Requires D = 0 for them."""
        rows = [self.output_index(name) for name in names]
        if np.any(self.D[rows]):
            raise ValueError(f"outputs {list(names)} have feed-through; they are not functions of the state")
        return self.C[rows].copy()

    # ----------------------------------------------------------- composition
    def with_outputs(
        self, C: np.ndarray, names: Sequence[str], D: np.ndarray | None = None
    ) -> "LinearModel":
        """A copy with more outputs appended (rows of ``C``, optional ``D``)."""
        C = np.asarray(C, dtype=float).reshape(-1, self.n_states)
        D = np.zeros((C.shape[0], self.n_inputs)) if D is None else np.asarray(D, float).reshape(C.shape[0], -1)
        return LinearModel(
            self.A, self.B, np.vstack([self.C, C]), np.vstack([self.D, D]),
            self.state_names, self.input_names, self.output_names + tuple(names),
        )

    def select_outputs(self, names: Sequence[str]) -> "LinearModel":
        """A copy keeping only the named outputs, in that order."""
        rows = [self.output_index(name) for name in names]
        return LinearModel(
            self.A, self.B, self.C[rows], self.D[rows],
            self.state_names, self.input_names, tuple(names),
        )

    def series(self, downstream: "LinearModel", keep_outputs: bool = True) -> "LinearModel":
        """Connect ``self``'s outputs to ``downstream``'s inputs (``downstream`` after ``self``).

        ``downstream`` must have as many inputs as ``self`` has outputs. The result has
        ``self``'s inputs, the states of both (``self``'s first) and ``downstream``'s
        outputs, followed by ``self``'s outputs when ``keep_outputs`` (so the wave
        elevation of a sea filter stays observable after connecting the ship).
        """
        if downstream.n_inputs != self.n_outputs:
            raise ValueError(
                f"series: downstream has {downstream.n_inputs} inputs, upstream {self.n_outputs} outputs"
            )
        n1, n2 = self.n_states, downstream.n_states
        A = np.block([
            [self.A, np.zeros((n1, n2))],
            [downstream.B @ self.C, downstream.A],
        ])
        B = np.vstack([self.B, downstream.B @ self.D])
        C = np.hstack([downstream.D @ self.C, downstream.C])
        D = downstream.D @ self.D
        names = downstream.output_names
        if keep_outputs:
            C = np.vstack([C, np.hstack([self.C, np.zeros((self.n_outputs, n2))])])
            D = np.vstack([D, self.D])
            names = names + self.output_names
        return LinearModel(A, B, C, D, self.state_names + downstream.state_names, self.input_names, names)

    def parallel_outputs(self, other: "LinearModel") -> "LinearModel":
        """Stack two models driven by the *same* inputs (block-diagonal states, outputs of both)."""
        if other.n_inputs != self.n_inputs:
            raise ValueError("parallel_outputs: models must share their inputs")
        n1, n2 = self.n_states, other.n_states
        A = scipy.linalg.block_diag(self.A, other.A)
        B = np.vstack([self.B, other.B])
        C = np.block([
            [self.C, np.zeros((self.n_outputs, n2))],
            [np.zeros((other.n_outputs, n1)), other.C],
        ])
        D = np.vstack([self.D, other.D])
        return LinearModel(
            A, B, C, D, self.state_names + other.state_names, self.input_names,
            self.output_names + other.output_names,
        )

    # -------------------------------------------------------------- analysis
    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def is_stable(self) -> bool:
        return bool(np.all(self.poles().real < 0.0))

    def frequency_response(self, omega: np.ndarray) -> np.ndarray:
        """Complex response ``C (i w I - A)^-1 B + D`` at angular frequencies ``omega`` (rad/s).

        Returns shape (len(omega), p, m).
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        # A solve per frequency, not an eigen-decomposition: the papers' sea filter has a
        # triple pole, where eigenvectors are ill-conditioned (|H|^2 off by ~1e-5).
        eye = np.eye(self.n_states)
        systems = 1j * omega[:, None, None] * eye[None] - self.A[None]
        resolvent_B = np.linalg.solve(systems, np.broadcast_to(self.B, (len(omega),) + self.B.shape))
        return self.C[None] @ resolvent_B + self.D[None]

    def stationary_covariance(self) -> np.ndarray:
        """State covariance for unit-intensity white-noise input: solves A P + P A' + B B' = 0."""
        if not self.is_stable():
            raise ValueError("stationary covariance needs a stable model (all poles in the left half-plane)")
        P = scipy.linalg.solve_continuous_lyapunov(self.A, -self.B @ self.B.T)
        return 0.5 * (P + P.T)

    def output_std(self, names: Sequence[str] | None = None) -> np.ndarray:
        """Stationary standard deviation of the named outputs (all by default)."""
        names = list(self.output_names if names is None else names)
        C = self.output_matrix(names)
        return np.sqrt(np.einsum("ij,jk,ik->i", C, self.stationary_covariance(), C))

    # -------------------------------------------------------- discretization
    def discretize(self, dt: float) -> DiscreteModel:
        """Exact discretization for white-noise input (Van Loan's method).

        ``Ad = e^{A dt}``, ``Qd = int_0^dt e^{A s} B B' e^{A' s} ds``.
        """
        if not np.isfinite(dt) or dt <= 0:
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        Ad, Qd = van_loan(self.A, self.B @ self.B.T, dt)
        return DiscreteModel(Ad, Qd, self.C.copy(), float(dt), self.state_names, self.output_names)
