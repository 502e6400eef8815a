"""The compiled kernel of the sampled closed loop (the only compiled code of the library).

The loop is one linear discrete system ``z+ = F z + G w`` with a state jump on the
reset states (see :class:`~resetlab.sim.discrete.ClosedLoopMatrices`), which no
simulation library runs at this speed (``make bench`` compares it with
python-control's ``input_output_response``, a plain numpy loop and a hand-written C
step). How it is fast:

- **Generated per sparsity pattern.** For each pattern of nonzero entries of
  ``[F; H F]``, ``[G; H G]`` and ``J`` (with the position and number of reset states, and
  whether the reset element's input ``e_r`` needs a row of its own: only with a ``C_pre``
  other than 1; otherwise the jump uses ``e`` and the code is that of a loop without
  ``C_pre``) the kernel's Python source is generated with every size and index as a literal: the
  state lives in local variables (registers) and each step is straight-line code with one
  multiply and one add per nonzero entry (a 30-state paper loop has 320 nonzero entries
  in ``[F; H F]`` out of 1050, the delay buffer being mostly zeros). The entries are
  *values* passed at run time, so all loops of one pattern share one compiled function
  (the paper's seven cases on one plant have three patterns). The sums are taken in one
  fixed order, that of a dense sweep over four columns at a time (``_Layout``), and no
  multiply-add is fused, so a loop gives the dense sweep's results bit for bit (zero
  entries are left out: adding an exact zero changes no sum). That matters where a trigger
  hovers at rounding level (a noiseless 1 Hz triangle: ``e_s`` of 1e-17 for long
  stretches), where any other order of the sums moves reset instants. In one call of loops
  of different sizes no loop is padded to another's size, so every loop keeps its own
  sums, whatever it is run with.
- **Compiled once per machine.** The source goes to a cache folder
  (:func:`cache_dir`), named by the hash of its text, and is imported from there with
  numba's ``cache=True``: a new pattern compiles once (1.5 s for 5 states, 3-5 s for
  the paper's 21-30), later processes load it in milliseconds; a compilation says so in
  one line on standard error. Nothing but numba and numpy is needed, and the folder can
  be deleted at any time.
- **Divergence checked every 64 steps.** Each run checks the largest state magnitude
  (and finiteness) every :data:`CHECK_EVERY` steps and at its end; when a check fails it
  replays those steps from the last good check, checking each one, so the failing step
  and the state magnitude reported are exactly those of a check at every step.
- **An input-nonlinearity variant.** With a Prandtl-Ishlinskii operator between ``u`` and
  the plant (``nonlinearity`` of :func:`run`), each pattern gets a second generated function
  (key suffix ``-pi``): after the reset the plant's input ``u_p = Phi(u)`` is computed, play
  by play, and ``u_p - u`` enters the state update through the input-disturbance column, so
  the plant sees ``u_p`` while the controllers' equations are untouched. The plays are part
  of the checked state (restored on a replay). The function without the operator does the
  plain step's arithmetic line for line (four more arguments, unread); with the
  identity operator (no plays, unit weights) the variant gives the same numbers bit for bit
  (it adds exactly 0). The clamps are branch-free (one loop the compiler vectorises, the sum
  in index order after it): with 64 plays a step of the paper's loop costs about 1.5 times
  the plain one (``make bench``).
- **A ring buffer for a long plant delay.** A delay of more than
  :data:`~resetlab.sim.discrete.STATE_DELAY_LIMIT` samples leaves most of its buffer out of
  the state (``ClosedLoopMatrices.ring_delay``): the generated
  code keeps those samples in an array of the delay plus :data:`CHECK_EVERY` values (so that
  a replay from the last good check finds its inputs unchanged), writes the state before
  the ring into it each step and reads the state after it from the sample written ``delay``
  steps before; the divergence check takes the ring's samples too. The delay is a value of
  the loop, not a literal: every long delay of one loop pattern shares one compiled kernel.
  A loop without a ring gets the code it always had, character for character.
- **Threads, not OpenMP.** A single run executes in the calling thread. Many runs are
  split into chunks and run by a pool of Python threads (the kernel releases the GIL),
  one per core: nothing spin-waits when a parallel region ends, so a call costs the
  same with the other cores busy.

Called by :mod:`resetlab.sim.run`, not meant to be called directly.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import tempfile
import threading
import weakref
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np
from numpy.typing import NDArray

from .discrete import ClosedLoopMatrices

__all__ = ["CHECK_EVERY", "PackedLoop", "cache_dir", "pack", "run"]

#: Steps between two divergence checks of a run (a failing check replays them one by one).
CHECK_EVERY = 64

#: Version of the generated source: part of its hash, so a change recompiles.
_TEMPLATE_VERSION = "6.1"

#: Below this many steps in one call, the runs execute in the calling thread.
_PARALLEL_MIN_STEPS = 50_000


# -- the layout of one pattern ------------------------------------------------------------
_OUT = ("y", "e", "es", "ur", "u")  # rows of H, J; then "er" (H_er, J_er) if the jump needs it


@dataclass(frozen=True)
class _Layout:
    """The terms of the generated step, in the order of the dense column sweep's sums.

    The state is ``za = (z, H z)`` (``n + 5`` values; ``n + 6`` with ``H_er z`` when the
    reset element's input ``e_r`` is not ``e``, see :func:`_needs_er`) and one step computes
    ``za+ = [F; H F] z + [G; H G] w`` row by row in the dense column sweep's order: first
    ``(g_0 w_0 + g_1 w_1) + g_2 w_2``, then each block of four columns ``j..j+3`` as
    ``(c_j z_j + c_j+1 z_j+1) + (c_j+2 z_j+2 + c_j+3 z_j+3)``, then the last ``n % 4``
    columns one by one. Zero entries are left out, which changes no sum (adding an exact
    zero is exact), so the results are the dense sweep's bit for bit.

    ``start[i]`` / ``start_nd[i]``: the ``(position, variable)`` input terms of row ``i``
    without / with noise or disturbance; ``blocks[i]``: per block, its terms; ``rest[i]``:
    the last columns' terms; ``outs[o]`` / ``outs_nd[o]``: the ``J`` terms of output ``o``.
    ``entries[p]`` is ``(matrix, i, j)`` of value ``p``; ``no`` is the number of output
    rows carried in ``za`` (5, or 6 with ``e_r``). With a ring buffer (a long plant delay,
    :attr:`~resetlab.sim.discrete.ClosedLoopMatrices.ring_delay`), state ``ring_target``
    is updated to state ``ring_source`` of ``ring_delay`` samples before, and the delay
    (a whole number) is the value after the entries.
    """

    n: int
    r0: int
    nr: int
    no: int
    start: list
    start_nd: list
    blocks: list
    rest: list
    outs: list
    outs_nd: list
    hr: int
    entries: list
    ring_source: int = -1
    ring_target: int = -1


def _needs_er(m: ClosedLoopMatrices) -> bool:
    """True when the jump needs its own row for ``e_r``: a reset element whose input is not
    ``e`` itself (a ``C_pre`` other than 1). Otherwise the jump uses ``e``, and the generated
    code is the one of a loop without ``C_pre`` (the same sums: the same numbers)."""
    return m.reset_states > 0 and not m.reset_input_is_error


def _stacked(m: ClosedLoopMatrices) -> dict[str, NDArray]:
    """``[F; H F]``, ``[G; H G]``, ``J`` and ``H`` stacked row-wise (``np.vstack``),
    with the rows ``H_er F``, ``H_er G`` and ``J_er`` after them when :func:`_needs_er`
    (the ``e_r`` row is a product of its own, so ``H F`` is the same with or without it)."""
    FA, GA, J = [m.F, m.H @ m.F], [m.G, m.H @ m.G], [m.J]
    if _needs_er(m):
        FA.append((m.H_er @ m.F)[None, :])
        GA.append((m.H_er @ m.G)[None, :])
        J.append(m.J_er[None, :])
    return {"FA": np.vstack(FA), "GA": np.vstack(GA), "J": np.vstack(J), "H": m.H}


def _layout(m: ClosedLoopMatrices) -> _Layout:
    n, r0, nr = m.n_states, m.reset_start, m.reset_states
    no = 6 if _needs_er(m) else 5
    mats = _stacked(m)
    FA, GA, J = mats["FA"], mats["GA"], mats["J"]
    entries: list[tuple[str, int, int]] = []

    def term(name, i, j, var):
        entries.append((name, i, j))
        return (len(entries) - 1, var)

    n4 = n - n % 4
    start, start_nd, blocks, rest = [], [], [], []
    for i in range(n + no):
        g = {c: term("GA", i, c, f"w{c}") for c in range(3) if GA[i, c] != 0}
        start.append([g[0]] if 0 in g else [])
        start_nd.append([g[c] for c in range(3) if c in g])
        blocks.append([[term("FA", i, j, f"z{j}") for j in range(b, b + 4) if FA[i, j] != 0]
                       for b in range(0, n4, 4)])
        rest.append([term("FA", i, j, f"z{j}") for j in range(n4, n) if FA[i, j] != 0])
    outs = [[term("J", o, 0, "w0")] if J[o, 0] != 0 else [] for o in range(no)]
    outs_nd = [[term("J", o, c, f"w{c}") for c in range(3) if J[o, c] != 0] for o in range(no)]
    hr = len(entries)
    for o in (3, 4):  # u_r and u corrected by the change of the reset states
        for i in range(nr):
            entries.append(("H", o, r0 + i))
    return _Layout(n, r0, nr, no, start, start_nd, blocks, rest, outs, outs_nd, hr, entries,
                   m.ring_source if m.ring_delay else -1, m.ring_target if m.ring_delay else -1)


def _key(m: ClosedLoopMatrices) -> str:
    """Hash of the pattern: sizes, reset position, whether the jump has its own ``e_r`` row,
    and the nonzero masks of the stacked ``[F; H F]``, ``[G; H G]`` and ``J`` (the variant
    with an input nonlinearity appends ``-pi`` to it, :func:`run`)."""
    ring = f" ring {m.ring_source} {m.ring_target}" if m.ring_delay else ""  # not the delay
    h = hashlib.sha256(f"{_TEMPLATE_VERSION} {m.n_states} {m.reset_start} "
                       f"{m.reset_states} {int(_needs_er(m))}{ring}".encode())
    mats = _stacked(m)
    for name in ("FA", "GA", "J"):
        h.update(np.ascontiguousarray(mats[name] != 0).tobytes())
    return h.hexdigest()[:20]


# -- the generated source -----------------------------------------------------------------
_SIGNATURE = ("void(f8[:, ::1], f8[:, :, ::1], f8[:, :, ::1], f8[:, ::1], f8[:, ::1], "
              "i8[::1], i8[::1], i8[::1], i8[::1], f8[::1], f8[::1], f8[::1], f8, "
              "f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], i8[::1], i8[::1], i8[::1], f8[::1], "
              "f8[::1], f8[::1], f8[::1], f8[::1])")


def _sum(parts: list[str]) -> str:
    """``parts`` summed left to right (``((a + b) + c)``), each part parenthesised."""
    return " + ".join(f"({x})" if " " in x else x for x in parts)


def _products(terms) -> list[str]:
    return [f"v[{p}] * {x}" for p, x in terms]


def _block(terms, cols) -> str | None:
    """One block of four columns in the column sweep's order: ``(p0 + p1) + (p2 + p3)``."""
    left = [f"v[{p}] * {x}" for p, x in terms if int(x[1:]) % 4 < 2]
    right = [f"v[{p}] * {x}" for p, x in terms if int(x[1:]) % 4 >= 2]
    halves = [_sum(h) for h in (left, right) if h]
    return _sum(halves) if halves else None


def _source(lay: _Layout, cache: bool, act: bool = False) -> str:
    """Python source of the kernel of one pattern (the docstring of :func:`run` says what it
    computes); every size and index is a literal. With ``act`` the plant's input passes
    through the Prandtl-Ishlinskii operator of the arguments ``thr, wts, apar`` (the input
    disturbance column carries ``Phi(u) - u``); without it those arguments are not read
    and the code does the plain step's arithmetic, line for line."""
    n, r0, nr, no = lay.n, lay.r0, lay.nr, lay.no
    names = _OUT + ("er",) * (no - 5)
    e_r = "er" if no > 5 else "e"  # the reset element's input
    ring = lay.ring_target >= 0  # a ring buffer of the plant's delay (module discrete)
    lines: list[str] = []

    def emit(indent: int, text: str) -> None:
        lines.append(" " * indent + text)

    emit(0, f'"""resetlab kernel, generated (template {_TEMPLATE_VERSION}): n={n}, r0={r0}, '
            f'nr={nr}{", e_r" if no > 5 else ""}{", input nonlinearity" if act else ""}'
            f'{", ring buffer" if ring else ""}."""')
    emit(0, "import numba")
    emit(0, "import numpy as np")
    emit(0, "")
    emit(0, "")
    emit(0, f'@numba.njit("{_SIGNATURE}", cache={cache}, nogil=True, error_model="numpy")')
    emit(0, "def run(V, T, M, h, gam, run_loop, offset, length, runs, R, Nz, Dz, bound,")
    emit(0, "        Y, E, ES, UR, U, RIDX, NRES, fail_step, fail_norm, thr, wts, apar, UP):")
    emit(4, "use_n = Nz.shape[0] > 0")
    emit(4, "use_d = Dz.shape[0] > 0")
    emit(4, "use_nd = use_n or use_d")
    emit(4, f"cp = np.zeros({n + no + 2})")
    if act:  # the operator's plays, and their copy at the last good check
        emit(4, "npl = thr.shape[0]")
        emit(4, "plays = np.zeros(npl)")
        emit(4, "cpl = np.zeros(npl)")
        emit(4, "lw = apar[0]")
        emit(4, "ag = apar[1]")
    emit(4, "for q in range(runs.shape[0]):")
    emit(8, "i = runs[q]")
    emit(8, "li = run_loop[i]")
    emit(8, "v = V[li]")
    if ring:  # the delay's samples; CHECK_EVERY more, so that a replay finds its inputs
        emit(8, f"dly = int(v[{len(lay.entries)}])")
        emit(8, f"nring = dly + {CHECK_EVERY}")
        emit(8, "ring = np.zeros(nring)")
    if nr:
        emit(8, "Ti = T[li]")
        emit(8, "Mi = M[li]")
        emit(8, "hi = h[li]")
        emit(8, "gi = gam[li]")
    for j in range(n):
        emit(8, f"z{j} = 0.0")
    for o in range(no):
        emit(8, f"h{o} = 0.0")
    emit(8, "prev = 0.0")
    emit(8, "nres = 0")
    emit(8, "k0 = offset[i]")
    emit(8, "k1 = k0 + length[i]")
    emit(8, "k = k0")
    emit(8, "kc = k0")  # last good check: the state after step kc - 1 is in cp
    emit(8, f"for j in range({n + no + 2}):")
    emit(12, "cp[j] = 0.0")
    if act:
        emit(8, "for p in range(npl):")
        emit(12, "plays[p] = 0.0")
        emit(12, "cpl[p] = 0.0")
    emit(8, f"every = {CHECK_EVERY}")
    emit(8, "fail_step[i] = -1")
    emit(8, "fail_norm[i] = 0.0")
    emit(8, "while k < k1:")
    ind = 12
    emit(ind, "w0 = R[k]")
    emit(ind, "w1 = Nz[k] if use_n else 0.0")
    emit(ind, "w2 = Dz[k] if use_d else 0.0")
    # outputs before the reset: za[n + o] + J[o, 0] w0 + J[o, 1] w1 + J[o, 2] w2
    emit(ind, "if use_nd:")
    for o, nm in enumerate(names):
        emit(ind + 4, f"{nm} = {_sum([f'h{o}'] + _products(lay.outs_nd[o]))}")
    emit(ind, "else:")
    for o, nm in enumerate(names):
        emit(ind + 4, f"{nm} = {_sum([f'h{o}'] + _products(lay.outs[o]))}")
    if nr:
        # the reset: x = M^-1 x_d + h e_r, x <- A_rho x, x_d = M (x - h e_r) (module discrete)
        emit(ind, "s = 1.0 if es > 0 else (-1.0 if es < 0 else prev)")
        emit(ind, "if s * prev < 0:")
        emit(ind + 4, "changed = False")
        for a in range(nr):
            emit(ind + 4, f"x = hi[{a}] * {e_r}")
            for b in range(nr):
                emit(ind + 4, f"x += Ti[{a}, {b}] * z{r0 + b}")
            emit(ind + 4, f"xc{a} = gi[{a}] * x - hi[{a}] * {e_r}")
            emit(ind + 4, f"changed = changed or gi[{a}] * x != x")
        emit(ind + 4, "if changed:")
        for a in range(nr):
            emit(ind + 8, "xd = 0.0")
            for b in range(nr):
                emit(ind + 8, f"xd += Mi[{a}, {b}] * xc{b}")
            emit(ind + 8, f"dx = xd - z{r0 + a}")
            emit(ind + 8, f"z{r0 + a} = xd")
            emit(ind + 8, f"ur += v[{lay.hr + a}] * dx")
            emit(ind + 8, f"u += v[{lay.hr + nr + a}] * dx")
        emit(ind + 8, "RIDX[k0 + nres] = k - k0")
        emit(ind + 8, "nres += 1")
        emit(ind, "prev = s")
    for nm, arr in zip(_OUT, ("Y", "E", "ES", "UR", "U"), strict=True):
        emit(ind, f"{arr}[k] = {nm}")
    if act:
        # the plant's input u_p = gain (lw u + sum_p w_p play_p), plays clamped to
        # [u - r_p, u + r_p] in index order; the disturbance column carries u_p - u
        emit(ind, "for p in range(npl):")  # branch-free clamps (vectorised)
        emit(ind + 4, "plays[p] = min(max(plays[p], u - thr[p]), u + thr[p])")
        emit(ind, "acc = lw * u")
        emit(ind, "for p in range(npl):")
        emit(ind + 4, "acc += wts[p] * plays[p]")
        emit(ind, "up = ag * acc")
        emit(ind, "UP[k] = up")
        emit(ind, "w2 = w2 + (up - u)")
    if ring:  # the state before the ring, dly samples ago (0 before the start), then now
        emit(ind, "kk = k - k0")
        emit(ind, "rv = ring[(kk + nring - dly) % nring]")
        emit(ind, f"ring[kk % nring] = z{lay.ring_source}")
    # the sweep: za+ = [F; H F] z + [G; H G] w, row by row in the column sweep's order
    with_start = [i for i in range(n + no) if lay.start_nd[i]]
    if with_start and act:  # w2 carries the operator's part at every step
        for i in with_start:
            emit(ind, f"a{i} = {_sum(_products(lay.start_nd[i]))}")
    elif with_start:
        emit(ind, "if use_nd:")
        for i in with_start:
            emit(ind + 4, f"a{i} = {_sum(_products(lay.start_nd[i]))}")
        emit(ind, "else:")
        for i in with_start:
            emit(ind + 4, f"a{i} = {_sum(_products(lay.start[i])) if lay.start[i] else '0.0'}")
    for i in range(n + no):
        parts = [f"a{i}"] if lay.start_nd[i] else []
        parts += [b for b in (_block(t, None) for t in lay.blocks[i]) if b is not None]
        parts += _products(lay.rest[i])
        if i == lay.ring_target:
            parts = ["rv"]  # its row is zero: the ring feeds it
        emit(ind, f"n{i} = {_sum(parts) if parts else '0.0'}")
    for i in range(n):
        emit(ind, f"z{i} = n{i}")
    for o in range(no):
        emit(ind, f"h{o} = n{n + o}")
    emit(ind, "k += 1")
    emit(ind, "if k - kc >= every or k == k1:")
    emit(ind + 4, "big = 0.0")
    emit(ind + 4, "total = 0.0")
    for i in range(n):
        emit(ind + 4, f"a = abs(z{i})")
        emit(ind + 4, "total += a")
        emit(ind + 4, "big = max(big, a)")
    if ring:  # the ring's samples are states of the loop: the last dly values written
        emit(ind + 4, "kk = k - k0")
        emit(ind + 4, "for j in range(1, dly + 1):")
        emit(ind + 8, "a = abs(ring[(kk - j + nring) % nring])")
        emit(ind + 8, "total += a")
        emit(ind + 8, "big = max(big, a)")
    emit(ind + 4, "if big > bound or not np.isfinite(total):")
    emit(ind + 8, "if every == 1:")
    emit(ind + 12, "fail_step[i] = k - 1 - k0")
    emit(ind + 12, "fail_norm[i] = big if np.isfinite(total) else np.inf")
    emit(ind + 12, "break")
    for i in range(n):  # replay from the last good check, checking every step
        emit(ind + 8, f"z{i} = cp[{i}]")
    for o in range(no):
        emit(ind + 8, f"h{o} = cp[{n + o}]")
    emit(ind + 8, f"prev = cp[{n + no}]")
    emit(ind + 8, f"nres = int(cp[{n + no + 1}])")
    if act:
        emit(ind + 8, "for p in range(npl):")
        emit(ind + 12, "plays[p] = cpl[p]")
    emit(ind + 8, "k = kc")
    emit(ind + 8, "every = 1")
    emit(ind + 8, "continue")
    for i in range(n):
        emit(ind + 4, f"cp[{i}] = z{i}")
    for o in range(no):
        emit(ind + 4, f"cp[{n + o}] = h{o}")
    emit(ind + 4, f"cp[{n + no}] = prev")
    emit(ind + 4, f"cp[{n + no + 1}] = nres")
    if act:
        emit(ind + 4, "for p in range(npl):")
        emit(ind + 8, "cpl[p] = plays[p]")
    emit(ind + 4, "kc = k")
    emit(8, "NRES[i] = nres")
    return "\n".join(lines) + "\n"


# -- compiling and caching ------------------------------------------------------------------
_FUNCTIONS: dict[str, object] = {}
_LOCK = threading.Lock()


def cache_dir() -> Path | None:
    """The folder of the generated kernels (created if needed), or None if none is writable.

    ``$RESETLAB_KERNEL_CACHE`` if set, else ``$XDG_CACHE_HOME/resetlab/kernels`` (default
    ``~/.cache/resetlab/kernels``), else a folder in the system's temporary directory.
    Without a writable folder the kernels are compiled in every process (not cached).

    Returns
    -------
    pathlib.Path or None
        The folder.
    """
    env = os.environ.get("RESETLAB_KERNEL_CACHE")
    if env:
        candidates = [Path(env)]
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                               ".cache")
        uid = os.getuid() if hasattr(os, "getuid") else "user"
        candidates = [Path(base) / "resetlab" / "kernels",
                      Path(tempfile.gettempdir()) / f"resetlab-kernels-{uid}"]
    for folder in candidates:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            if os.access(folder, os.W_OK | os.X_OK):
                return folder
        except OSError:
            continue
    return None


def _write_once(path: Path, text: str) -> None:
    """Create ``path`` with ``text`` unless it already holds it (never rewritten in place:
    numba's cache keys on the file's modification time)."""
    try:
        if path.read_text() == text:
            return
    except OSError:
        pass
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        try:
            os.link(tmp, path)  # atomic, and never replaces a file another process wrote
        except FileExistsError:
            if path.read_text() != text:  # a damaged file: replace it
                os.replace(tmp, path)
        except OSError:  # no hard links on this file system
            os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _compile(key: str, lay: _Layout, act: bool):
    folder = cache_dir()
    name = f"resetlab_kernel_{key}"
    if folder is None:
        namespace: dict = {"__name__": name}
        exec(compile(_source(lay, cache=False, act=act), f"<{name}>", "exec"),  # noqa: S102
             namespace)
        return namespace["run"]
    path = folder / f"{name}.py"
    _write_once(path, _source(lay, cache=True, act=act))
    if not any((folder / "__pycache__").glob(f"{name}.run-*.nbi")):  # numba's cache index
        print(f"resetlab: compiling the simulation kernel of a new loop pattern ({key}); once "
              f"per machine, cached in {folder}", file=sys.stderr)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # numba's cache finds the module by its name
    spec.loader.exec_module(module)
    return module.run


def _function(key: str, lay: _Layout, act: bool = False):
    """The compiled kernel of pattern ``key`` (``key-pi``: with the input nonlinearity)."""
    key = f"{key}-pi" if act else key
    fn = _FUNCTIONS.get(key)
    if fn is None:
        with _LOCK:
            fn = _FUNCTIONS.get(key)
            if fn is None:
                fn = _FUNCTIONS[key] = _compile(key, lay, act)
    return fn


# -- packing a loop ---------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PackedLoop:
    """A closed loop as the kernel takes it: its pattern and the values of its entries.

    Attributes
    ----------
    key : str
        Hash of the sparsity pattern (loops with one key share one compiled function).
    values : ndarray
        The nonzero entries of ``F, G, H, J`` in the order of the generated code, then
        the ``u_r`` and ``u`` rows of ``H`` on the reset states (then the ring buffer's
        delay in samples, if the loop has one).
    to_continuous, to_discrete : ndarray
        The reset map ``M^-1`` and ``M``, ``(n_r, n_r)``.
    half_input, gamma : ndarray
        ``B_d/2`` and the reset factors, ``(n_r,)``.
    """

    key: str
    values: NDArray[np.float64]
    to_continuous: NDArray[np.float64]
    to_discrete: NDArray[np.float64]
    half_input: NDArray[np.float64]
    gamma: NDArray[np.float64]


_PACKED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_LAYOUTS: dict[str, _Layout] = {}  # pattern key -> the layout its code was generated from


def pack(m: ClosedLoopMatrices) -> PackedLoop:
    """The loop ``m`` packed for :func:`run` (computed once per matrices object).

    Parameters
    ----------
    m : ClosedLoopMatrices
        The assembled closed loop (its arrays are read-only).

    Returns
    -------
    PackedLoop
        Its pattern key and values.
    """
    p = _PACKED.get(m)
    if p is None:
        lay = _layout(m)
        mats = _stacked(m)
        values = np.array([mats[a][i, j] for a, i, j in lay.entries]
                          + ([float(m.ring_delay)] if m.ring_delay else []), dtype=float)
        q = m.reset_states
        key = _key(m)
        _LAYOUTS.setdefault(key, lay)
        p = PackedLoop(key, values, np.array(m.to_continuous, dtype=float).reshape(q, q),
                       np.array(m.to_discrete, dtype=float).reshape(q, q),
                       np.array(m.half_input, dtype=float).reshape(q),
                       np.array(m.gamma, dtype=float).reshape(q))
        _PACKED[m] = p
    return p


# -- running ----------------------------------------------------------------------------------
_POOL: tuple[int, int, ThreadPoolExecutor] | None = None


def _threads() -> int:
    n = int(numba.config.NUMBA_NUM_THREADS)  # NUMBA_NUM_THREADS, else the number of cores
    try:
        n = min(n, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        pass
    return max(1, n)


def _pool(threads: int) -> ThreadPoolExecutor:
    """One pool per process (a fork gets its own) of ``threads`` worker threads."""
    global _POOL
    if _POOL is None or _POOL[0] != os.getpid() or _POOL[1] != threads:
        _POOL = (os.getpid(), threads, ThreadPoolExecutor(threads, "resetlab-kernel"))
    return _POOL[2]


def _chunks(runs: NDArray, length: NDArray, count: int) -> list[NDArray]:
    """``runs`` split into at most ``count`` chunks of similar total length (longest first)."""
    order = runs[np.argsort(-length[runs], kind="stable")]
    load = np.zeros(min(count, runs.size))
    parts: list[list[int]] = [[] for _ in range(load.size)]
    for i in order:
        c = int(np.argmin(load))
        parts[c].append(int(i))
        load[c] += length[i]
    return [np.array(sorted(p), dtype=np.int64) for p in parts if p]


def run(loops: Sequence[PackedLoop], run_loop: NDArray, offset: NDArray, length: NDArray,
        R: NDArray, Nz: NDArray, Dz: NDArray, bound: float, Y: NDArray, E: NDArray,
        ES: NDArray, UR: NDArray, U: NDArray, RIDX: NDArray, NRES: NDArray,
        fail_step: NDArray, fail_norm: NDArray, threads: int | None = None,
        nonlinearity: tuple[NDArray, NDArray, float, float] | None = None,
        UP: NDArray | None = None) -> None:
    """Run every reference through its loop; the outputs are written in place.

    Run ``i`` uses loop ``loops[run_loop[i]]`` on the samples ``offset[i]`` to
    ``offset[i] + length[i] - 1`` of the flat arrays, from rest. Per sample ``k``:
    ``(y, e, e_s, u_r, u) = H z + J w`` with ``w = (r, n, d)``; where the trigger ``e_s``
    changes sign (an exact zero carries the previous sign) the reset states jump
    (``x = M^-1 x_d + h e_r``, ``x <- A_rho x``, ``x_d = M (x - h e_r)``, with ``e_r`` the
    reset element's input, ``H_er z + J_er w``) if that changes them,
    ``u_r`` and ``u`` are corrected and ``k`` is recorded as a reset instant; then
    ``z <- F z + G w``.

    Parameters
    ----------
    loops : sequence of PackedLoop
        The loops (:func:`pack`).
    run_loop, offset, length : ndarray of int64
        Per run: its loop, its first sample in the flat arrays, its number of samples.
    R, Nz, Dz : ndarray
        Flat references, measurement noise and input disturbance (empty for none).
    bound : float
        Divergence bound on the largest state magnitude.
    Y, E, ES, UR, U : ndarray
        Flat outputs ``y``, ``e``, ``e_s``, ``u_r`` and ``u``, written in place.
    RIDX : ndarray of int64
        Flat: run ``i``'s reset instants (samples from its start, where a reset changed
        the state) are written to ``RIDX[offset[i]:offset[i] + NRES[i]]``.
    NRES : ndarray of int64
        Per run: its number of reset instants, written.
    fail_step, fail_norm : ndarray
        Per run: the step (from the run's start) whose update left the bound or was not
        finite (-1 if none), and the largest state magnitude then (inf if not finite).
    threads : int, optional
        Worker threads for many runs (default: one per core, or ``NUMBA_NUM_THREADS``).
    nonlinearity : tuple, optional
        ``(thresholds, weights, linear_weight, gain)`` of a Prandtl-Ishlinskii operator
        between ``u`` and the plant, the same for every run: after the reset, the
        plant's input is ``u_p = gain (linear_weight u + sum_p weights[p] play_p)`` with
        every play clamped to ``[u - thresholds[p], u + thresholds[p]]`` (from 0 at the
        run's start; summed in index order), and ``u_p - u`` is added to the input
        disturbance of the state update (not to the outputs of that sample: ``u`` is the
        commanded input). With it, ``UP`` (flat, written) receives ``u_p``.
    UP : ndarray, optional
        Flat plant input ``u_p``, written when ``nonlinearity`` is given.
    """
    run_loop = np.ascontiguousarray(run_loop, dtype=np.int64)
    offset = np.ascontiguousarray(offset, dtype=np.int64)
    length = np.ascontiguousarray(length, dtype=np.int64)
    groups: dict[str, list[int]] = {}
    for li, p in enumerate(loops):
        groups.setdefault(p.key, []).append(li)
    act = nonlinearity is not None
    if act:
        thr, wts, lw, gain = nonlinearity
        tail = (np.array(thr, dtype=float), np.array(wts, dtype=float),  # writable copies
                np.array([float(lw), float(gain)]), UP)
        if UP is None or UP.shape != R.shape or tail[0].shape != tail[1].shape:
            raise ValueError("nonlinearity needs UP of the references' shape and as many "
                             "weights as thresholds")
    else:
        empty = np.zeros(0)
        tail = (empty, empty, np.ones(2), empty)
    tasks = []
    for key, members in groups.items():
        first = loops[members[0]]
        fn = _function(key, _LAYOUTS[key], act)
        local = np.full(len(loops), -1, dtype=np.int64)
        local[members] = np.arange(len(members))
        q = first.gamma.size
        args = (np.ascontiguousarray(np.stack([loops[i].values for i in members])),
                np.ascontiguousarray(np.stack([loops[i].to_continuous for i in members])
                                     .reshape(len(members), q, q)),
                np.ascontiguousarray(np.stack([loops[i].to_discrete for i in members])
                                     .reshape(len(members), q, q)),
                np.ascontiguousarray(np.stack([loops[i].half_input for i in members])
                                     .reshape(len(members), q)),
                np.ascontiguousarray(np.stack([loops[i].gamma for i in members])
                                     .reshape(len(members), q)),
                local[run_loop], offset, length)
        runs = np.flatnonzero(local[run_loop] >= 0).astype(np.int64)
        tasks.append((fn, args, runs))
    rest = (R, Nz, Dz, float(bound), Y, E, ES, UR, U, RIDX, NRES, fail_step, fail_norm, *tail)
    threads = _threads() if threads is None else max(1, int(threads))
    if threads == 1 or run_loop.size == 1 or int(length.sum()) < _PARALLEL_MIN_STEPS:
        for fn, args, runs in tasks:
            fn(*args, runs, *rest)
        return
    futures = [_pool(threads).submit(fn, *args, chunk, *rest)
               for fn, args, runs in tasks for chunk in _chunks(runs, length, 4 * threads)]
    for f in futures:
        f.result()
