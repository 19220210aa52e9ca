"""Plain NumPy implementations of what the Rust core computes: the tests' oracle.

Written from docs/model.md independently of ``rust/src``, for clarity rather than speed: no Newton
step, no fast paths, no batching tricks. Each function handles one set of points.
"""

from __future__ import annotations

import itertools

import numpy as np


def objective(points: np.ndarray, weights: np.ndarray, x: np.ndarray) -> float:
    """``f(x) = sum_j w_j |P_j - x|``."""
    return float(np.sum(weights * np.linalg.norm(np.asarray(points) - x, axis=-1)))


def _merge(points: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop zero weights and merge coincident points by adding their weights."""
    keep = weights > 0
    uniq, inverse = np.unique(points[keep], axis=0, return_inverse=True)
    merged = np.zeros(len(uniq))
    np.add.at(merged, inverse.reshape(-1), weights[keep])
    return uniq, merged


def vertex_optimal(points: np.ndarray, weights: np.ndarray, i: int, pull: np.ndarray | float = 0.0) -> bool:
    """Kuhn's test: distinct point ``P_i`` is optimal iff ``|R_i + pull| <= w_i`` (``pull``:
    the linear term's gradient, 0 for the geometric median)."""
    diff = np.delete(points, i, axis=0) - points[i]
    w = np.delete(weights, i)
    r = np.sum(w[:, None] * diff / np.linalg.norm(diff, axis=1)[:, None], axis=0) if len(diff) else 0.0
    return bool(np.linalg.norm(r + pull) <= weights[i])


def weighted_median_1d(t: np.ndarray, weights: np.ndarray) -> tuple[float, float]:
    """Minimizers of ``sum w_j |t_j - s|`` on a line: the segment ``(lo, hi)`` (lo == hi if unique)."""
    order = np.argsort(t)
    t, w = t[order], weights[order] / weights.sum()
    cum = np.cumsum(w)
    k = int(np.searchsorted(cum, 0.5 - 1e-13))
    if abs(cum[k] - 0.5) <= 1e-13 and k + 1 < len(t):
        return float(t[k]), float(t[k + 1])
    return float(t[k]), float(t[k])


def geometric_median(
    points: np.ndarray, weights: np.ndarray | None = None, *, tol: float = 1e-12, max_iter: int = 200_000
) -> np.ndarray:
    """Weighted geometric median of one set, shape (M, D) -> (D,).

    Vertex test on every (merged) data point, the exact 1-D median for collinear sets, else
    Weiszfeld's iteration with the Vardi–Zhang step, stopped by the hull bound
    ``|grad f| * max_j |P_j - x| <= tol * f``.
    """
    points = np.asarray(points, dtype=float)
    weights = np.ones(len(points)) if weights is None else np.asarray(weights, dtype=float)
    p, w = _merge(points, weights)
    if len(p) == 1:
        return p[0].copy()
    for i in range(len(p)):
        if vertex_optimal(p, w, i):
            return p[i].copy()
    # Collinear: project on the line through the two farthest-apart points.
    centre = p.mean(axis=0)
    far = p[np.argmax(np.linalg.norm(p - centre, axis=1))]
    e = (far - centre) / np.linalg.norm(far - centre)
    t = (p - centre) @ e
    scale = np.max(np.abs(t))
    if np.max(np.linalg.norm((p - centre) - np.outer(t, e), axis=1)) <= 1e-12 * scale:
        lo, hi = weighted_median_1d(t, w)
        return centre + 0.5 * (lo + hi) * e
    return _weiszfeld(p, w, np.zeros(p.shape[1]), tol, max_iter)


def _weiszfeld(p: np.ndarray, w: np.ndarray, pull: np.ndarray, tol: float, max_iter: int, scale: float | None = None) -> np.ndarray:
    """Weiszfeld's fixed point for ``sum_j w_j |P_j - x| - pull . x``,
    ``x <- (sum_j (w_j/d_j) P_j + pull) / sum_j w_j/d_j``, with the Vardi–Zhang step off a data
    point that failed the vertex test; stopped when ``|grad f| * scale <= tol * sum_j w_j d_j``
    (``scale``: the data's, or by default the farthest point's distance)."""
    x = np.average(p, axis=0, weights=w)
    for _ in range(max_iter):
        d = np.linalg.norm(p - x, axis=1)
        at = d == 0
        if at.any():
            k = int(np.argmax(at))
            dd, pp, ww = d[~at], p[~at], w[~at]
            r = np.sum((ww / dd)[:, None] * (pp - x), axis=0) + pull
            t_tilde = x + r / np.sum(ww / dd)
            gamma = min(1.0, w[k] / np.linalg.norm(r))
            x = (1 - gamma) * t_tilde + gamma * x
            continue
        grad = np.sum((w / d)[:, None] * (x - p), axis=0) - pull
        if np.linalg.norm(grad) * (d.max() if scale is None else scale) <= tol * np.sum(w * d):
            break
        x = (np.sum((w / d)[:, None] * p, axis=0) + pull) / np.sum(w / d)
    return x


def fermat_point(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Fermat–Torricelli point of a triangle, by construction: a vertex with an angle of at
    least 120 degrees, else the crossing of the lines from two vertices to the apexes of the
    equilateral triangles erected outward on the opposite sides."""
    tri = [np.asarray(v, dtype=float) for v in (a, b, c)]
    for i in range(3):
        u, v = tri[(i + 1) % 3] - tri[i], tri[(i + 2) % 3] - tri[i]
        if u @ v <= -0.5 * np.linalg.norm(u) * np.linalg.norm(v):
            return tri[i].copy()
    # Work in the triangle's plane.
    o = tri[0]
    e1 = (tri[1] - o) / np.linalg.norm(tri[1] - o)
    r = (tri[2] - o) - ((tri[2] - o) @ e1) * e1
    e2 = r / np.linalg.norm(r)
    p2 = [np.array([(v - o) @ e1, (v - o) @ e2]) for v in tri]

    def apex(i: int) -> np.ndarray:
        s, t = p2[(i + 1) % 3], p2[(i + 2) % 3]
        mid, side = 0.5 * (s + t), t - s
        normal = np.array([-side[1], side[0]]) / np.linalg.norm(side)
        if normal @ (p2[i] - mid) > 0:
            normal = -normal
        return mid + normal * np.linalg.norm(side) * np.sqrt(3) / 2

    a0, a1 = apex(0), apex(1)
    # p2[0] + s (a0 - p2[0]) = p2[1] + t (a1 - p2[1])
    s, _ = np.linalg.solve(np.column_stack([a0 - p2[0], p2[1] - a1]), p2[1] - p2[0])
    y = p2[0] + s * (a0 - p2[0])
    return o + y[0] * e1 + y[1] * e2


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def quadrilateral_median(points: np.ndarray) -> np.ndarray:
    """Thesis Proposition 1 for four coplanar equal-weight points in 2-D: the point inside the
    triangle of the other three if there is one, else the crossing of the diagonals."""
    p = np.asarray(points, dtype=float)
    for i in range(4):
        others = np.delete(p, i, axis=0)
        total = abs(_cross(others[1] - others[0], others[2] - others[0]))
        parts = sum(abs(_cross(others[j] - p[i], others[(j + 1) % 3] - p[i])) for j in range(3))
        if parts <= total * (1 + 1e-12):
            return p[i].copy()
    for (a, b), (c, d) in (((0, 1), (2, 3)), ((0, 2), (1, 3)), ((0, 3), (1, 2))):
        mat = np.column_stack([p[b] - p[a], p[c] - p[d]])
        if abs(np.linalg.det(mat)) <= 1e-12 * np.abs(mat).max() ** 2:
            continue  # parallel sides
        s, t = np.linalg.solve(mat, p[c] - p[a])
        if 0 < s < 1 and 0 < t < 1:
            return p[a] + s * (p[b] - p[a])
    raise ValueError("points: degenerate quadrilateral")


# ---------------------------------------------------------------- motion and scenarios


def relative_speed(u: np.ndarray, leader_speed: float, max_speed: float) -> float:
    """Leader-frame speed along ``u``: the length of the relative velocity ``s * u_hat`` whose
    Earth velocity ``s * u_hat + V_l e_x`` has length ``V_max`` (the positive root)."""
    u = np.asarray(u, dtype=float) / np.linalg.norm(u)
    # |s u + V_l e_x|^2 = V_max^2  ->  s^2 + 2 s V_l u_x + V_l^2 - V_max^2 = 0
    b, c = 2 * leader_speed * u[0], leader_speed**2 - max_speed**2
    return float((-b + np.sqrt(b * b - 4 * c)) / 2)


def move_time(d: np.ndarray, leader_speed: float, max_speed: float, acceleration: float | None = None) -> float:
    """``|d| / s(d/|d|)``, or the trapezoidal rest-to-rest profile with an acceleration."""
    dist = float(np.linalg.norm(d))
    if dist == 0:
        return 0.0
    v = relative_speed(d, leader_speed, max_speed)
    if acceleration is None:
        return dist / v
    if dist >= v * v / acceleration:
        return dist / v + v / acceleration
    return 2 * float(np.sqrt(dist / acceleration))


def scenarios(commands: list[int], starts: list[int]) -> list[tuple[int, tuple[int, ...]]]:
    """Every (start, distinct permutation of the commands), in order; formations from 1."""
    import itertools

    perms = sorted(set(itertools.permutations(sorted(commands))))
    return [(s, p) for s in sorted(set(starts)) for p in perms]


def scenario_times(
    c: np.ndarray, c0: np.ndarray, commands: list[int], starts: list[int]
) -> tuple[np.ndarray, float | np.ndarray]:
    """Approach 1's ``t_p`` of every scenario (in order) and Approach 2's ``t_0`` for one cost
    set: a float for a standby vector ``c0`` (M,), one per scenario for a matrix ``C0`` (M, M)."""
    tps, t0s = [], []
    for s, seq in scenarios(commands, starts):
        prev, tp, t0 = s, 0.0, 0.0
        for x in seq:
            tp += c[prev - 1, x - 1]
            if c0.ndim == 2:
                t0 += c0[prev - 1, x - 1]
            prev = x
        tps.append(tp)
        t0s.append(t0)
    if c0.ndim == 2:
        return np.array(tps), np.array(t0s)
    return np.array(tps), float(sum(c0[x - 1] for x in commands))


def expected_time(points: np.ndarray, weights: np.ndarray, x: np.ndarray, leader_speed: float, max_speed: float,
                  acceleration: float | None = None) -> float:
    """``sum_j q_j T(P_j - x)`` with ``q`` the normalized weights."""
    q = np.asarray(weights, dtype=float) / np.sum(weights)
    return float(sum(qj * move_time(p - x, leader_speed, max_speed, acceleration) for p, qj in zip(points, q)))


def time_standby(points: np.ndarray, weights: np.ndarray, leader_speed: float, max_speed: float,
                 *, tol: float = 1e-12, max_iter: int = 200_000) -> np.ndarray:
    """Time-optimal standby point by the scaling reduction (docs/model.md): in ``y = A x`` the objective is a
    Fermat–Weber problem plus ``-beta y_x``; vertex test ``|R_i + beta e_x| <= q_i`` on every
    point, else the fixed point ``y <- (sum w_j Q_j + beta e_x) / sum w_j`` (Vardi–Zhang off data
    points), stopped on the gradient."""
    points = np.asarray(points, dtype=float)
    k = max_speed**2 - leader_speed**2
    a = np.r_[max_speed, np.full(points.shape[1] - 1, np.sqrt(k))]
    p, w = _merge(points * a, np.asarray(weights, dtype=float))
    beta = leader_speed / max_speed * w.sum()
    pull = np.zeros(points.shape[1])
    pull[0] = beta
    for i in range(len(p)):
        if vertex_optimal(p, w, i, pull):
            return p[i] / a
    y0 = np.average(p, axis=0, weights=w)
    return _weiszfeld(p, w, pull, tol, max_iter, scale=float(np.max(np.linalg.norm(p - y0, axis=1)))) / a


def integrate(state0: np.ndarray, u: np.ndarray, dt: float, speed: np.ndarray, *, delay: float = 0.0,
              omega_max: float = np.inf, v_min: float = 0.0, v_max: float = np.inf, accel_max: float = np.inf,
              speed0: float | None = None, substeps: int = 400) -> np.ndarray:
    """The same model by brute force: each step is cut where the delayed command switches,
    each piece integrated by RK4 with many substeps (the speed moved toward its command at
    ``accel_max``), the delayed command looked up by time (zero before t = 0). One UAV;
    states (n + 1, 3)."""
    n = len(u)
    x, y, psi = (float(v) for v in state0)
    v = float(speed[0] if speed0 is None else speed0)
    out = [(x, y, psi)]
    offset = delay - np.floor(delay / dt + 1e-9) * dt  # where the delayed command switches in a step
    for k in range(n):
        vc = float(np.clip(speed[k], v_min, v_max))
        cuts = [0.0, offset, dt] if offset > 1e-12 else [0.0, dt]
        for a, b in zip(cuts, cuts[1:]):
            t_mid = k * dt + 0.5 * (a + b)
            j = int(np.floor((t_mid - delay) / dt))
            w = float(np.clip(u[j], -omega_max, omega_max)) if 0 <= j < n else 0.0
            h = (b - a) / substeps
            for _ in range(substeps):
                v_next = vc if abs(vc - v) <= accel_max * h else v + np.sign(vc - v) * accel_max * h
                vm = 0.5 * (v + v_next)
                k1, k2 = (vm * np.cos(psi), vm * np.sin(psi)), (vm * np.cos(psi + h / 2 * w), vm * np.sin(psi + h / 2 * w))
                k4 = (vm * np.cos(psi + h * w), vm * np.sin(psi + h * w))
                x += h / 6 * (k1[0] + 4 * k2[0] + k4[0])
                y += h / 6 * (k1[1] + 4 * k2[1] + k4[1])
                psi += h * w
                v = v_next
        out.append((x, y, psi))
    return np.array(out)


def power(v: float, weight: float, wing_area: float, air_density: float, cd0: float, span_efficiency: float,
          aspect_ratio: float, cd0l: float = 0.0) -> float:
    """Eq. 3.21 written from the drag polar: ``P = D V`` with ``C_L = 2 W / (rho S V^2)`` and
    ``C_D = C_D0 + C_D0,L C_L + C_L^2 / (pi e AR)`` (thesis eq. 5.1-5.3)."""
    cl = 2 * weight / (air_density * wing_area * v * v)
    cd = cd0 + cd0l * cl + cl * cl / (np.pi * span_efficiency * aspect_ratio)
    return float(cd / cl * weight * v)


def mission_flights(slots: np.ndarray, sd: np.ndarray, start: int, sequence: tuple[int, ...], *, leader_speed: float,
                    max_speed: float, return_speed: float, idle_time: float, power_of=None) -> dict[str, float]:
    """One UAV flies one scenario, step by step (docs/model.md, "Energy", "Finite idle time"): before each command it flies from
    where it is toward ``sd`` at ``return_speed`` for at most ``idle_time``, then switches at
    ``max_speed``. Returns Approach 1's and 2's times and (with ``power_of(speed)``) energies."""
    pos1 = slots[start - 1]
    pos2 = slots[start - 1].astype(float)
    out = {"tp": 0.0, "t0": 0.0, "e1": 0.0, "e2": 0.0}
    for b in sequence:
        target = slots[b - 1]
        # Approach 2's idle period: fly toward the SD point, as far as the idle time allows.
        d = sd - pos2
        full = move_time(d, leader_speed, return_speed)
        flown = min(full, idle_time)
        if full > 0:
            pos2 = pos2 + d * (flown / full)
        t1 = move_time(target - pos1, leader_speed, max_speed)
        t2 = move_time(target - pos2, leader_speed, max_speed)
        out["tp"] += t1
        out["t0"] += t2
        if power_of is not None:
            hold, top = power_of(leader_speed), power_of(max_speed)
            out["e1"] += hold * idle_time + top * t1
            out["e2"] += power_of(return_speed) * flown + hold * (idle_time - flown) + top * t2
        pos1 = pos2 = target.astype(float)
    return out


def separation_by_sampling(paths: np.ndarray, times: np.ndarray, samples: int = 20001) -> np.ndarray:
    """Least pairwise distance (N, N) of piecewise-linear paths (T, N, D), sampled finely."""
    fine = np.linspace(times[0], times[-1], samples)
    pos = np.stack([np.stack([np.interp(fine, times, paths[:, i, c]) for c in range(paths.shape[2])], -1)
                    for i in range(paths.shape[1])], 1)
    diff = pos[:, :, None, :] - pos[:, None, :, :]
    dist = np.linalg.norm(diff, axis=-1).min(axis=0)
    np.fill_diagonal(dist, np.inf)
    return dist


def stationary_by_power_iteration(t: np.ndarray, iterations: int = 100_000) -> np.ndarray:
    """``pi <- pi L`` from the uniform distribution with the lazy chain ``L = (T + I) / 2``
    (same stationary distribution, aperiodic, so periodic chains converge too)."""
    lazy = 0.5 * (t + np.eye(t.shape[0]))
    p = np.full(t.shape[0], 1.0 / t.shape[0])
    for _ in range(iterations):
        nxt = p @ lazy
        if np.max(np.abs(nxt - p)) < 1e-16:
            return nxt
        p = nxt
    return p


def assignment(start: np.ndarray, target: np.ndarray, leader_speed: float, max_speed: float,
               acceleration: float | None = None, objective: str = "bottleneck") -> tuple[float, float, tuple[int, ...]]:
    """The optimal assignment by trying every permutation: ``(makespan, total, perm)``, UAV i
    to slot ``perm[i]``; bottleneck is lexicographic (makespan, then sum); sum and capt (the
    squared distances) break ties by the least makespan."""
    n = len(start)
    c = np.array([[move_time(np.asarray(b) - np.asarray(a), leader_speed, max_speed, acceleration) for b in target] for a in start])
    sq = np.array([[float(np.sum((np.asarray(b) - np.asarray(a)) ** 2)) for b in target] for a in start])
    rows = []
    for p in itertools.permutations(range(n)):
        times = [c[i, p[i]] for i in range(n)]
        primary = {"bottleneck": max(times), "sum": sum(times), "capt": sum(sq[i, p[i]] for i in range(n))}[objective]
        rows.append((primary, max(times), sum(times), p))
    least = min(r[0] for r in rows)
    # Ties within rounding on the objective, then the least makespan (bottleneck: the sum).
    near = [r for r in rows if r[0] <= least + 1e-9 * max(1.0, abs(least))]
    pick = min(near, key=lambda r: r[2] if objective == "bottleneck" else r[1])
    return pick[1], pick[2], pick[3]


def assigned_costs(slots: np.ndarray, standby: np.ndarray, leader_speed: float, max_speed: float,
                   objective: str = "bottleneck") -> tuple[np.ndarray, np.ndarray]:
    """Interchangeable UAVs' formation costs: ``C[a][b]``, the assignment's makespan from
    formation a's slots to b's, and ``c0[b]``, from the standby set to b's (slots (N, M, D))."""
    m = slots.shape[1]
    c = np.array([[assignment(slots[:, a], slots[:, b], leader_speed, max_speed, None, objective)[0] for b in range(m)]
                  for a in range(m)])
    c0 = np.array([assignment(standby, slots[:, b], leader_speed, max_speed, None, objective)[0] for b in range(m)])
    return c, c0


def _mod(a: float) -> float:
    return a % (2 * np.pi)


def dubins_words(dx: float, dy: float, radius: float) -> dict[str, float]:
    """Lengths (m) of the Dubins words from ``(0, 0)`` heading 0 to ``(dx, dy)`` heading 0,
    by the classic normalized formulas (Shkel and Lumelsky): ``d = D / r``, both headings
    ``-theta`` relative to the line of the ends. The CCC words in both variants (middle arc
    longer and shorter than a half turn). Words that do not exist are left out."""
    dist, theta = float(np.hypot(dx, dy)) / radius, float(np.arctan2(dy, dx))
    a = b = _mod(-theta)
    sa, sb, ca, cb, cab = np.sin(a), np.sin(b), np.cos(a), np.cos(b), np.cos(a - b)
    out: dict[str, float] = {}
    p2 = 2 + dist**2 - 2 * cab + 2 * dist * (sa - sb)
    if p2 >= 0:
        tmp = np.arctan2(cb - ca, dist + sa - sb)
        out["LSL"] = _mod(-a + tmp) + np.sqrt(p2) + _mod(b - tmp)
    p2 = 2 + dist**2 - 2 * cab + 2 * dist * (sb - sa)
    if p2 >= 0:
        tmp = np.arctan2(ca - cb, dist - sa + sb)
        out["RSR"] = _mod(a - tmp) + np.sqrt(p2) + _mod(-b + tmp)
    p2 = -2 + dist**2 + 2 * cab + 2 * dist * (sa + sb)
    if p2 >= 0:
        p = np.sqrt(p2)
        tmp = np.arctan2(-ca - cb, dist + sa + sb) - np.arctan2(-2.0, p)
        out["LSR"] = _mod(-a + tmp) + p + _mod(-b + tmp)
    p2 = -2 + dist**2 + 2 * cab - 2 * dist * (sa + sb)
    if p2 >= 0:
        p = np.sqrt(p2)
        tmp = np.arctan2(ca + cb, dist - sa - sb) - np.arctan2(2.0, p)
        out["RSL"] = _mod(a - tmp) + p + _mod(b - tmp)
    c = (6 - dist**2 + 2 * cab + 2 * dist * (sa - sb)) / 8
    if abs(c) <= 1:
        for k, p in enumerate((_mod(2 * np.pi - np.arccos(c)), float(np.arccos(c)))):
            t = _mod(a - np.arctan2(ca - cb, dist - sa + sb) + p / 2)
            out[f"RLR{k}"] = t + p + _mod(a - b - t + p)
    c = (6 - dist**2 + 2 * cab + 2 * dist * (sb - sa)) / 8
    if abs(c) <= 1:
        for k, p in enumerate((_mod(2 * np.pi - np.arccos(c)), float(np.arccos(c)))):
            t = _mod(-a - np.arctan2(ca - cb, dist + sa - sb) + p / 2)
            out[f"LRL{k}"] = t + p + _mod(b - a - t + p)
    return {w: radius * v for w, v in out.items()}


def turn_time(d: np.ndarray, leader_speed: float, max_speed: float, omega_max: float, delay: float = 0.0,
              grid: int = 3000) -> float:
    """Turn-aware time, matched heading (docs/model.md): after the straight flight of the delay,
    the least ``s`` with ``V s = L_word(d' + V_l s e_x) + k 2 pi r`` for some word and k >= 0,
    found by brute force: every word's ``V s - L`` on a grid of ``grid`` times from the
    straight-line time, the first level crossed between two neighbours with no jump in
    between, refined by bisection."""
    d = np.asarray(d, dtype=float)
    vl, v, r = leader_speed, max_speed, max_speed / omega_max
    if not np.any(d):
        return 0.0
    if d[1] == 0 and d[0] > 0 and move_time(d, vl, v) <= delay:
        return move_time(d, vl, v)
    start = d - [(v - vl) * delay, 0.0]
    lap = 2 * np.pi * r

    def h(word: str, s: float) -> float:
        length = dubins_words(start[0] + vl * s, start[1], r).get(word)
        return np.nan if length is None else v * s - length

    lo = move_time(start, vl, v)
    hi = (np.hypot(*start) + (8 * np.pi + 1) * r) / (v - vl)
    words = ("LSL", "RSR", "LSR", "RSL", "RLR0", "RLR1", "LRL0", "LRL1")
    if any(abs(h(w, lo)) <= 1e-9 * (v * lo + r) for w in words):
        return delay + lo  # as long as the straight line: no turn needed
    s = np.linspace(lo, hi, grid)
    lengths = [dubins_words(start[0] + vl * x, start[1], r) for x in s]
    best = np.inf
    for word in words:
        values = np.array([v * x - ls.get(word, np.nan) for x, ls in zip(s, lengths)])
        for i in range(grid - 1):
            h0, h1 = values[i], values[i + 1]
            if not (np.isfinite(h0) and np.isfinite(h1)) or abs(h1 - h0) > np.pi * r:
                continue  # missing, or a turning angle wrapped
            level = 0.0 if h0 < 0 else (np.floor(h0 / lap) + 1) * lap
            if h1 < level:
                continue
            a, b = s[i], s[i + 1]
            for _ in range(100):
                m = 0.5 * (a + b)
                a, b = (a, m) if h(word, m) >= level else (m, b)
            if abs(h(word, b) - level) <= 1e-6 * (v * b + r):
                best = min(best, b)
            break
    return delay + best


def polygon_grid(vertices: np.ndarray, n: int) -> np.ndarray:
    """The centres of an n x n grid of cells over the polygon's bounding box that lie inside
    the polygon (even-odd ray casting): equal-weight samples of the uniform density."""
    v = np.asarray(vertices, dtype=float)
    lo, hi = v.min(axis=0), v.max(axis=0)
    h = (hi - lo) / n
    gx, gy = np.meshgrid(lo[0] + h[0] * (np.arange(n) + 0.5), lo[1] + h[1] * (np.arange(n) + 0.5))
    x, y = gx.ravel(), gy.ravel()
    inside = np.zeros(x.shape, dtype=bool)
    for (x1, y1), (x2, y2) in zip(v, np.roll(v, -1, axis=0)):
        crosses = (y1 > y) != (y2 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            at = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
        inside ^= crosses & (x < at)
    return np.column_stack([x[inside], y[inside]])


def grid_minimum(samples: np.ndarray, centre: np.ndarray, half_width: float, n: int) -> tuple[np.ndarray, float]:
    """The candidate of least mean distance to ``samples`` on an n x n grid of candidates
    within ``half_width`` of ``centre``, and that mean distance."""
    t = np.linspace(-half_width, half_width, n)
    cand = np.stack(np.meshgrid(centre[0] + t, centre[1] + t), axis=-1).reshape(-1, 2)
    f = np.array([np.mean(np.linalg.norm(samples - c, axis=1)) for c in cand])
    i = int(np.argmin(f))
    return cand[i], float(f[i])


def family_mission_times(base: np.ndarray, scale: tuple[float, float], rotation: tuple[float, float],
                         start: np.ndarray, standby: np.ndarray, horizon: int, samples: int, rng: np.random.Generator,
                         leader_speed: float, max_speed: float) -> tuple[np.ndarray, np.ndarray]:
    """t_0 and t_p of ``samples`` scenarios of a formation family, drawn with numpy: every
    command scales the base by ``U[scale]`` and turns it by ``U[rotation]`` about the leader;
    a command lasts until its last UAV arrives (closed-form move time, thesis eq. 3.7)."""
    s = rng.uniform(*scale, size=(samples, horizon))
    t = rng.uniform(*rotation, size=(samples, horizon))
    c, si = np.cos(t)[..., None], np.sin(t)[..., None]
    x, y = s[..., None] * base[:, 0], s[..., None] * base[:, 1]
    slots = np.stack([c * x - si * y, si * x + c * y], axis=-1)  # (samples, horizon, N, 2)
    if base.shape[1] > 2:
        slots = np.concatenate([slots, s[..., None, None] * base[:, 2:]], axis=-1)

    def tau(d: np.ndarray) -> np.ndarray:
        k = max_speed**2 - leader_speed**2
        return (leader_speed * d[..., 0] + np.sqrt(max_speed**2 * d[..., 0] ** 2 + k * (d[..., 1:] ** 2).sum(-1))) / k

    t0 = tau(slots - standby).max(axis=-1).sum(axis=-1)
    before = np.concatenate([np.broadcast_to(start, (samples, 1) + start.shape), slots[:, :-1]], axis=1)
    tp = tau(slots - before).max(axis=-1).sum(axis=-1)
    return t0, tp
