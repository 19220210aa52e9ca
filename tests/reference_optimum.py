"""An independent reference optimum for least-time switch plans, for tests and benches only.

The aircraft model, in the leader's frame (the leader flies along +x at ``leader_speed``)::

    x' = V cos(psi) - V_l,   y' = V sin(psi),   psi' = omega,   V' = u

with ``|omega| <= omega_max``, ``-a_down <= u <= a_up`` and ``min_speed <= V <= max_speed``.
The turn command is delayed: ``omega = 0`` on ``[0, delay]``, while ``u`` is free from t = 0.
The plan ends at the target point at a free final time T; with heading "matched" it also ends
at heading ``2 pi k`` (k an integer) and at the slot speed ``clamp(V_l, min_speed, max_speed)``.

How it is solved: direct multiple shooting with CasADi + IPOPT. The delay piece has its own
constant u (flown in closed form: no turn), then N = 40 equal intervals of piecewise-constant
(omega, u) with shooting nodes, RK4 with SUBSTEPS substeps each, and T free. Several starts
(guidance-law flights, left/right turns toward the target, a straight line, short and long
time guesses, each heading multiple k, random controls from a fixed seed, and an optional
warm start) run one after the other; every result is flown again by ``fly`` (NumPy,
Gauss-Legendre on the exact integral) and only a plan that passes that check counts. The best passing plan is flyable, so its time
is an upper estimate of the least time (piecewise-constant plans are a subset of all plans).

Choices and why:

* SUBSTEPS = 12. Psi and V are linear within an interval, so RK4 reduces to Simpson's rule
  on x and y, with an end-point error near T h^4 |f''''| / 2880 for a substep h. Measured
  against ``fly`` on plans turning at the full 0.5 rad/s all along: 2e-8 m at T = 20 s and
  1.2e-6 m at T = 50 s (the longest plans here) with 12 substeps, but 8e-6 m with 8, too
  close to the check's 1e-5 m. A case still takes about a second.
* 12 starts by default: on 120 generated cases, 36 starts never found a shorter plan than
  the first 12; the first 8 missed one case (by under 1 %), the first 4 missed three.
  The starts that win most are guidance-law flights toward the target (``_pursuit_plan``).
* IPOPT with ``bound_relax_factor = 0``: IPOPT otherwise widens every bound by 1e-8, which
  lets the speed leave the envelope by more than the check's 1e-9.

CasADi is imported only inside ``solve``, so tests that only read plans need no CasADi.
"""

from __future__ import annotations

import math

import numpy as np

N = 40
SUBSTEPS = 12
STARTS = 12
TWO_PI = 2.0 * math.pi

# What the independent check accepts (see the module docstring).
END_TOL = 1e-5
SPEED_TOL = 1e-9
MATCH_TOL = 1e-6
RATE_TOL = 1e-12

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)
_SOLVERS: dict[int, object] = {}


# ----------------------------------------------------------------------------------------------
# Input handling


def envelope_of(envelope: dict) -> dict:
    """The envelope with defaults filled in and the acceleration split into up and down."""
    acc = envelope["acceleration"]
    a_up, a_down = (float(acc), float(acc)) if np.isscalar(acc) else (float(acc[0]), float(acc[1]))
    env = {
        "leader_speed": float(envelope["leader_speed"]),
        "max_speed": float(envelope["max_speed"]),
        "min_speed": float(envelope["min_speed"]),
        "a_up": a_up,
        "a_down": a_down,
        "omega_max": float(envelope["omega_max"]),
        "delay": float(envelope.get("delay", 0.0)),
        "heading": envelope.get("heading", "matched"),
    }
    if env["heading"] not in ("matched", "free"):
        raise ValueError(f"heading: must be 'matched' or 'free', not {env['heading']!r}")
    if not (0 < env["min_speed"] < env["max_speed"]) or min(a_up, a_down, env["omega_max"]) <= 0:
        raise ValueError("envelope: needs 0 < min_speed < max_speed and positive rates")
    env["slot_speed"] = min(max(env["leader_speed"], env["min_speed"]), env["max_speed"])
    return env


def _start_of(start: dict) -> tuple[float, float, float, float]:
    x0, y0 = start["position"]
    return float(x0), float(y0), float(start["heading"]), float(start["speed"])


# ----------------------------------------------------------------------------------------------
# The independent flight


def flight_states(pieces, start: dict, leader_speed: float) -> np.ndarray:
    """The state (t, x, y, psi, V) at the start and at the end of every piece.

    Within a piece psi and V are linear in time, so x and y are the exact integral of
    (V0 + u s) e^{i(psi0 + omega s)}; Gauss-Legendre with 8 nodes on chunks of at most 1 rad
    of turn integrates it to rounding (the integrand is degree 1 times a slow exponential).
    """
    t, x, y, psi, v = 0.0, *_start_of(start)
    out = [(t, x, y, psi, v)]
    for omega, u, dur in pieces:
        omega, u, dur = float(omega), float(u), float(dur)
        chunks = max(1, math.ceil(abs(omega) * dur))
        step = dur / chunks
        for c in range(chunks):
            s = step * (c + 0.5 * (_GL_X + 1.0))
            ang = psi + omega * s
            speed = v + u * s
            x += 0.5 * step * float(_GL_W @ (speed * np.cos(ang))) - leader_speed * step
            y += 0.5 * step * float(_GL_W @ (speed * np.sin(ang)))
        # Psi and V from the piece's start, not summed chunk by chunk.
        psi, v, t = psi + omega * dur, v + u * dur, t + dur
        out.append((t, x, y, psi, v))
    return np.array(out)


def fly(pieces, start: dict, leader_speed: float) -> dict:
    """Fly pieces of constant (omega, u, duration) from ``start``: end state and speed range.

    Returns ``x, y, psi, V, time`` at the end and ``v_min, v_max`` along the way (V is linear
    within a piece, so its extremes are at the piece ends).
    """
    s = flight_states(pieces, start, leader_speed)
    return {
        "time": float(s[-1, 0]),
        "x": float(s[-1, 1]),
        "y": float(s[-1, 2]),
        "psi": float(s[-1, 3]),
        "V": float(s[-1, 4]),
        "v_min": float(s[:, 4].min()),
        "v_max": float(s[:, 4].max()),
    }


def check(pieces, envelope: dict, start: dict, target) -> dict:
    """Whether a plan is flyable in the envelope and ends where it must; with the errors."""
    env = envelope_of(envelope)
    end = fly(pieces, start, env["leader_speed"])
    p = np.asarray(pieces, float).reshape(-1, 3)
    err = math.hypot(end["x"] - float(target[0]), end["y"] - float(target[1]))
    # The turn must be zero for the whole delay: count the leading no-turn time.
    no_turn = 0.0
    for omega, _, dur in p:
        if omega != 0.0:
            break
        no_turn += dur
    rates = bool(
        np.all(np.abs(p[:, 0]) <= env["omega_max"] + RATE_TOL)
        and np.all(p[:, 1] <= env["a_up"] + RATE_TOL)
        and np.all(p[:, 1] >= -env["a_down"] - RATE_TOL)
        and np.all(p[:, 2] >= 0.0)
    )
    speeds = end["v_min"] >= env["min_speed"] - SPEED_TOL and end["v_max"] <= env["max_speed"] + SPEED_TOL
    k = round(end["psi"] / TWO_PI)
    heading_error = abs(end["psi"] - TWO_PI * k)
    speed_error = abs(end["V"] - env["slot_speed"])
    matched = env["heading"] == "free" or (heading_error <= MATCH_TOL and speed_error <= MATCH_TOL)
    ok = err <= END_TOL and rates and speeds and no_turn >= env["delay"] - 1e-12 and matched
    return {
        "ok": bool(ok),
        "end_error": err,
        "heading_error": heading_error,
        "speed_error": speed_error,
        "k": int(k),
        "v_min": end["v_min"],
        "v_max": end["v_max"],
        "time": end["time"],
    }


# ----------------------------------------------------------------------------------------------
# The NLP, built once per number of substeps; everything case-specific is a parameter or bound


def _build(substeps: int):
    import casadi as ca

    X = ca.SX.sym("X", 4)
    om, u, h, vl = ca.SX.sym("om"), ca.SX.sym("u"), ca.SX.sym("h"), ca.SX.sym("vl")

    def f(s):
        return ca.vertcat(s[3] * ca.cos(s[2]) - vl, s[3] * ca.sin(s[2]), om, u)

    dt = h / substeps
    s = X
    for _ in range(substeps):
        k1 = f(s)
        k2 = f(s + dt / 2 * k1)
        k3 = f(s + dt / 2 * k2)
        k4 = f(s + dt * k3)
        s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    step = ca.Function("step", [X, om, u, h, vl], [s])

    # Parameters: start (4), target (2), leader speed, delay, end heading, end speed.
    P = ca.SX.sym("P", 10)
    x0, y0, psi0, v0, qx, qy, vl_p, td, psi_end, v_end = (P[i] for i in range(10))
    T_rest, u_d = ca.SX.sym("T_rest"), ca.SX.sym("u_d")
    OM, U = ca.SX.sym("OM", N), ca.SX.sym("U", N)
    XS = ca.SX.sym("XS", 4, N + 1)
    # The delay piece in closed form: a straight line at a steadily changing speed.
    dist = v0 * td + 0.5 * u_d * td**2
    after = ca.vertcat(x0 + dist * ca.cos(psi0) - vl_p * td, y0 + dist * ca.sin(psi0), psi0, v0 + u_d * td)
    hh = T_rest / N
    g = [XS[:, 0] - after]
    for k in range(N):
        g.append(step(XS[:, k], OM[k], U[k], hh, vl_p) - XS[:, k + 1])
    end = XS[:, N]
    g.append(ca.vertcat(end[0] - qx, end[1] - qy))
    g.append(ca.vertcat(end[2] - psi_end, end[3] - v_end))
    w = ca.vertcat(T_rest, u_d, OM, U, ca.reshape(XS, -1, 1))
    nlp = {"x": w, "f": td + T_rest, "g": ca.vertcat(*g), "p": P}
    opts = {
        "print_time": False,
        "ipopt": {
            "print_level": 0,
            "sb": "yes",
            "max_iter": 600,
            "tol": 1e-10,
            "constr_viol_tol": 1e-11,
            "acceptable_tol": 1e-7,
            "acceptable_constr_viol_tol": 1e-10,
            "bound_relax_factor": 0.0,
            "mu_strategy": "adaptive",
        },
    }
    return ca.nlpsol("reference_switch", "ipopt", nlp, opts)


def _solver(substeps: int):
    if substeps not in _SOLVERS:
        _SOLVERS[substeps] = _build(substeps)
    return _SOLVERS[substeps]


# ----------------------------------------------------------------------------------------------
# Initial guesses: plans as pieces, resampled onto the grid and flown for the shooting nodes


def _wrap(a: float) -> float:
    return (a + math.pi) % TWO_PI - math.pi


def _straight_leg(env: dict, d: np.ndarray) -> tuple[float, float, float]:
    """Shortest time, heading and speed of one straight leg covering d in the leader's frame."""
    for tau in np.geomspace(0.05, 2000.0, 400):
        vel = np.array([env["leader_speed"], 0.0]) + d / tau
        speed = float(np.hypot(*vel))
        if env["min_speed"] <= speed <= env["max_speed"]:
            return float(tau), math.atan2(vel[1], vel[0]), speed
    return float(np.hypot(*d)) / env["max_speed"] + 1.0, math.atan2(d[1], d[0]), env["slot_speed"]


def _turn_plan(env, start, target, turn, k, stretch):
    """Turn toward a straight leg (turn: 0 shortest, +1 left, -1 right), then (matched) back to
    heading 2 pi k at the slot speed. Durations are rough: only a starting point."""
    x0, y0, psi0, v0 = _start_of(start)
    d = np.array([target[0] - x0, target[1] - y0], float)
    tau, heading, speed = _straight_leg(env, d)
    d1 = _wrap(heading - psi0)
    if turn > 0 and d1 < 0:
        d1 += TWO_PI
    elif turn < 0 and d1 > 0:
        d1 -= TWO_PI
    W = env["omega_max"]
    pieces = [[0.0, 0.0, env["delay"]]]
    t1 = max(abs(d1) / (0.8 * W), 1e-3)
    acc = env["a_up"] if speed > v0 else env["a_down"]
    pieces.append([math.copysign(0.8 * W, d1), math.copysign(min(acc, abs(speed - v0) / t1), speed - v0), t1])
    pieces.append([0.0, 0.0, tau * stretch])
    if env["heading"] == "matched":
        d2 = TWO_PI * k - (psi0 + d1)
        t2 = max(abs(d2) / (0.8 * W), 1e-3)
        vs = env["slot_speed"]
        acc = env["a_up"] if vs > speed else env["a_down"]
        pieces.append([math.copysign(0.8 * W, d2), math.copysign(min(acc, abs(vs - speed) / t2), vs - speed), t2])
    return pieces


def _random_plan(env, rng, total):
    W, n = env["omega_max"], 8
    om = rng.uniform(-W, W, n)
    u = rng.uniform(-env["a_down"], env["a_up"], n) * 0.5
    return [[0.0, 0.0, env["delay"]]] + [[om[i], u[i], total / n] for i in range(n)]


def _resample(pieces, env):
    """The grid controls (u_d, omega[N], u[N]) and T_rest that average a plan's pieces."""
    p = np.asarray(pieces, float).reshape(-1, 3)
    p = p[p[:, 2] > 0]
    ends = np.concatenate([[0.0], np.cumsum(p[:, 2])])
    td = env["delay"]
    total = max(float(ends[-1]), td + 0.5)
    rest = total - td
    if ends[-1] < total:  # pad with a straight piece so the plan covers the grid
        p = np.vstack([p, [0.0, 0.0, total - ends[-1]]])
        ends = np.append(ends, total)
    cum_om = np.concatenate([[0.0], np.cumsum(p[:, 0] * p[:, 2])])
    cum_u = np.concatenate([[0.0], np.cumsum(p[:, 1] * p[:, 2])])
    grid = td + rest * np.arange(N + 1) / N
    h = rest / N
    om = np.diff(np.interp(grid, ends, cum_om)) / h
    u = np.diff(np.interp(grid, ends, cum_u)) / h
    u_d = float(np.interp(td, ends, cum_u)) / td if td > 0 else 0.0
    W = env["omega_max"]
    return (
        float(np.clip(u_d, -env["a_down"], env["a_up"])),
        np.clip(om, -W, W),
        np.clip(u, -env["a_down"], env["a_up"]),
        rest,
    )


def _grid_pieces(env, u_d, om, u, rest):
    head = [[0.0, u_d, env["delay"]]] if env["delay"] > 0 else []
    return head + [[float(om[i]), float(u[i]), rest / N] for i in range(N)]


def _initial_point(env, start, target, plan, blend):
    """The decision vector for a plan: its grid controls and the nodes of its flight; with
    ``blend`` the positions are shifted linearly so the last node sits on the target."""
    u_d, om, u, rest = _resample(plan, env)
    pieces = _grid_pieces(env, u_d, om, u, rest)
    states = flight_states(pieces, start, env["leader_speed"])[-(N + 1) :, 1:]
    if blend:
        miss = np.asarray(target, float) - states[-1, :2]
        states[:, :2] += np.linspace(0.0, 1.0, N + 1)[:, None] * miss
    states[:, 3] = np.clip(states[:, 3], env["min_speed"], env["max_speed"])
    return np.concatenate([[rest, u_d], om, u, states.reshape(-1)])


def _pursuit_plan(env, start, target, tau, turn=0, dt=0.05, cap=300.0):
    """A guidance-law flight: aim the leader-frame velocity at the target, closing at
    distance / tau at most, turning and changing speed as fast as allowed; with ``turn`` +1
    (-1) it first turns left (right) at full rate until it faces the way the law wants. Cut at
    its closest approach. Its time and shape are near the optimum's, where the simple turn
    plans can leave IPOPT shrinking T onto its bound."""
    x, y, psi, v = _start_of(start)
    qx, qy = float(target[0]), float(target[1])
    vl, vmin, vmax, W = env["leader_speed"], env["min_speed"], env["max_speed"], env["omega_max"]
    pieces, t, best, best_n = [], 0.0, math.inf, 0
    while t < cap:
        dx, dy = qx - x, qy - y
        dist = math.hypot(dx, dy)
        if dist < best:
            best, best_n = dist, len(pieces)
        if dist < 0.02 or dist > best + 2000.0:
            break
        ex, ey = dx / dist, dy / dist
        # The fastest closing speed along (ex, ey) that max_speed allows.
        cmax = max(-vl * ex + math.sqrt(max(vl * vl * (ex * ex - 1.0) + vmax * vmax, 0.0)), 0.0)
        c = min(dist / tau, cmax)
        vx, vy = vl + c * ex, c * ey
        want = math.atan2(vy, vx) if math.hypot(vx, vy) > 1e-9 else 0.0
        speed = min(max(math.hypot(vx, vy), vmin), vmax)
        err = _wrap(want - psi)
        if turn and abs(err) < 0.2:
            turn = 0
        om = turn * W if turn else min(max(2.0 * err, -W), W)
        om = om if t >= env["delay"] else 0.0
        u = min(max((speed - v) / 0.5, -env["a_down"]), env["a_up"])
        pm, vm = psi + 0.5 * om * dt, v + 0.5 * u * dt
        x, y = x + (vm * math.cos(pm) - vl) * dt, y + vm * math.sin(pm) * dt
        psi, v, t = psi + om * dt, v + u * dt, t + dt
        pieces.append([om, u, dt])
    return pieces[: max(best_n, 1)]


def _starts(env, start, target, count, seed, guess):
    """(plan, k, blend) for each start, the likeliest first: guidance-law flights, turn plans,
    a straight line; then random controls, first for each heading multiple k that no start
    above aims at (these take the last places within ``count``); the warm start goes first."""
    psi0 = _start_of(start)[2]

    def k_of(plan):
        return round(fly(plan, start, env["leader_speed"])["psi"] / TWO_PI)

    out = []
    for tau, turn in [(2.0, 0), (5.0, 0), (2.0, 1), (2.0, -1)]:
        plan = _pursuit_plan(env, start, target, tau, turn)
        out.append((plan, k_of(plan), True))
    k_near = out[0][1]
    for turn, stretch, blend in [(0, 1.0, True), (1, 1.0, True), (-1, 1.0, True), (0, 1.6, False)]:
        first = _turn_plan(env, start, target, turn, 0, 1.0)[1]
        k = round((psi0 + first[0] * first[2]) / TWO_PI)
        out.append((_turn_plan(env, start, target, turn, k, stretch), k, blend))
    base = sum(p[2] for p in out[4][0])
    out.append(([[0.0, 0.0, base]], round(psi0 / TWO_PI), True))
    plan = _pursuit_plan(env, start, target, 1.0)
    out.append((plan, k_of(plan), False))
    rng = np.random.default_rng(seed)
    ks = sorted({-1, 0, 1, math.floor(psi0 / TWO_PI), math.ceil(psi0 / TWO_PI)})
    missing = [k for k in ks if k not in {o[1] for o in out[:count]}][: max(count - 4, 0)]
    out = out[: count - len(missing)] + [(_random_plan(env, rng, base), k, True) for k in missing]
    j = 0
    while len(out) < count:
        k = k_near if j % 2 == 0 else ks[(j // 2) % len(ks)]
        out.append((_random_plan(env, rng, base * rng.uniform(0.6, 1.8)), k, j % 4 < 2))
        j += 1
    if guess is not None:
        out.insert(0, (guess, k_of(guess), False))
    return out


# ----------------------------------------------------------------------------------------------
# The solve


def solve(envelope: dict, start: dict, target, *, starts: int = STARTS, seed: int = 0, guess=None) -> dict:
    """The least-time plan from ``start`` to ``target`` over ``starts`` starts (plus ``guess``).

    ``envelope``: leader_speed, max_speed, min_speed, acceleration (a number, or [up, down]),
    omega_max, delay (default 0) and heading ("matched", default, or "free"). ``start``:
    position [x, y], heading (rad) and speed. ``guess``: an optional plan as pieces
    [omega, u, duration], resampled onto the grid as one more start.

    Returns ``time`` (None when no start passed the check), ``pieces`` (the delay piece first
    when there is a delay), ``converged`` (starts that passed the independent check),
    ``start_times`` (their times, sorted), ``attempted``, ``check`` (the best plan's) and
    ``runs`` (IPOPT's status and objective for every start, in order).
    """
    env = envelope_of(envelope)
    x0, y0, psi0, v0 = _start_of(start)
    if not env["min_speed"] - SPEED_TOL <= v0 <= env["max_speed"] + SPEED_TOL:
        raise ValueError("start: speed outside the envelope")
    solver = _solver(SUBSTEPS)
    W, td = env["omega_max"], env["delay"]
    lbx = np.concatenate([[1e-3, -env["a_down"]], -W * np.ones(N), -env["a_down"] * np.ones(N)])
    ubx = np.concatenate([[1e4, env["a_up"]], W * np.ones(N), env["a_up"] * np.ones(N)])
    if td == 0:
        lbx[1] = ubx[1] = 0.0  # no delay piece: its speed rate is no variable
    big = np.inf
    node_lb = np.tile([-big, -big, -big, env["min_speed"]], N + 1)
    node_ub = np.tile([big, big, big, env["max_speed"]], N + 1)
    lbx, ubx = np.concatenate([lbx, node_lb]), np.concatenate([ubx, node_ub])
    ng = 4 * (N + 1) + 4
    lbg, ubg = np.zeros(ng), np.zeros(ng)
    if env["heading"] == "free":
        lbg[-2:], ubg[-2:] = -big, big
    best, times, attempted, runs = None, [], 0, []
    for plan, k, blend in _starts(env, start, target, starts, seed, guess):
        attempted += 1
        w0 = np.clip(_initial_point(env, start, target, plan, blend), lbx, ubx)
        p = [x0, y0, psi0, v0, float(target[0]), float(target[1])]
        p += [env["leader_speed"], td, TWO_PI * k, env["slot_speed"]]
        sol = solver(x0=w0, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, p=p)
        status = solver.stats()["return_status"]
        runs.append((status, float(sol["f"])))
        if status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
            continue
        w = np.asarray(sol["x"]).ravel()
        rest, u_d = float(w[0]), float(np.clip(w[1], -env["a_down"], env["a_up"]))
        om = np.clip(w[2 : 2 + N], -W, W)
        u = np.clip(w[2 + N : 2 + 2 * N], -env["a_down"], env["a_up"])
        pieces = _grid_pieces(env, u_d, om, u, rest)
        result = check(pieces, envelope, start, target)
        if not result["ok"]:
            continue
        total = td + rest
        times.append(total)
        if best is None or total < best["time"]:
            best = {"time": total, "pieces": pieces, "check": result}
    out = {"time": None, "pieces": None, "check": None} if best is None else best
    out.update(converged=len(times), start_times=sorted(times), attempted=attempted, runs=runs)
    return out

