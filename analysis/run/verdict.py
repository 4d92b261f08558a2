"""The verdict of a relaxation: jammed, unjammed or undecided, and the evidence it rests on.

A relaxation cut at TMAX is *jammed* because its elastic energy has a plateau (U changed by
less than U_PLATEAU_RTOL over the last decade of time) and its network holds (a backbone of
non-rattlers at every checkpoint of that decade), not because K/U fell below a number; with
neither it is *undecided* unless the quench of its final state decides it
(:func:`relaxation_verdict`, :func:`minimised_verdict`).  numpy only: the runner
(workflow.run) applies these rules while LAMMPS runs, without the trajectory analysis of
:mod:`analysis.run.relaxation`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "plateau_evidence",
    "plateau_stop",
    "relaxation_verdict",
    "minimised_verdict",
    "ku_at_cut",
    "cut_state",
    "decided_by",
    "U_PLATEAU_RTOL",
    "KU_PAPER",
    "UNJAMMED_STOPS",
    "CUT_STOPS",
    "U_JAMMED",
    "KU_DECIDE",
    "NETWORK_MIN_FRACTION",
]

#: A relaxation's elastic energy has a plateau if it changed by less than this fraction of
#: its final value over the last decade of time, t_end/10 ... t_end.  Jammed packings cut at
#: TMAX = 100 near phi_c change by ~1e-4 there (U constant to 4-5 digits from t = 20 on); a
#: packing that is still losing contacts, or a dense gas, changes by far more.
U_PLATEAU_RTOL = 1e-3
#: The paper's criterion of a relaxed packing: K/U < 1e-6.
KU_PAPER = 1e-6
#: Stop reasons of a relaxation that ended below jamming (no contact left; a dense fluid).
UNJAMMED_STOPS = ("unjammed", "fluid")
#: Stop reasons of a relaxation cut before the paper's criterion K/U < 1e-6: at TMAX, on its
#: U plateau (U_PLATEAU > 0, :func:`plateau_stop`), or near rest as a scan's probe (KU_DECIDE,
#: stop reason decide).  Its chi(t) does not reach the end; its final state is quenched for
#: the verdict (workflow.decide, :func:`minimised_verdict`).
CUT_STOPS = ("tmax", "plateau", "decide")
#: A quenched packing is jammed if its elastic energy per particle at the minimum stays above
#: this [k_n sigma_L^2].  A packing delta phi above its jamming point keeps overlaps of about
#: delta phi sigma / 4, so U/N of order (delta phi)^2 / 10: the field's 1e-16 (O'Hern et al.,
#: PRE 68, 011306, 2003; JaxDEM) resolves delta phi of only about 3e-8 (a triangular lattice
#: 8.5e-9 above pi/(2 sqrt 3) keeps U/N = 3e-17: tests/test_certify.py).  An unjammed packing
#: loses every overlap (U = 0, or residual overlaps of the force tolerance, 1e-13 sigma_L,
#: U/N < 1e-26), so 1e-20 separates the two down to delta phi of about 3e-10.
U_JAMMED = 1e-20
#: The minimiser decides a relaxation cut with K/U below this only (the K/U the gate reads,
#: :func:`ku_at_cut`): from a state still moving faster, a quench finds the jamming point of
#: a fast quench, not the relaxation's.  Measured (tests/tools/decider_agreement.py,
#: results/decider/): checkpoint states of 225 relaxations that the paper's criterion
#: decided (N = 256 and 1024, quick preset), quenched, agree with it in 302 of 302 states
#: below K/U = 1e-2 and 51 of 52 in [1e-2, 0.1); from 0.1 on, unjammed runs quench to jammed.
#: After a hot start (results/decider/hot-start), 42 of 42 below 1e-2 and 5 of 5 in
#: [1e-2, 0.1).
KU_DECIDE = 1e-2
#: The quench's gate takes the network's K/U (:func:`ku_at_cut`) only for a state whose
#: network (non-rattlers) holds at least this share of the particles.  Measured after a hot
#: start (results/decider/hot-start): every quenched state at a cut held 73-95 % of them;
#: 15 checkpoint states of fluids and early relaxations held none (K_network/U = 0), and 4 of
#: those, of unjammed runs, quench to jammed.
NETWORK_MIN_FRACTION = 0.5


def plateau_evidence(time, U, K, n_backbone, rtol=U_PLATEAU_RTOL) -> dict:
    """What a relaxation's verdict rests on, from its checkpoint series.

    Parameters
    ----------
    time, U, K : array_like
        Checkpoint times [t_u] (from 0, increasing), elastic and kinetic energies.
    n_backbone : array_like
        Non-rattlers per checkpoint.
    rtol : float
        The plateau tolerance (relative change of U over the last decade).

    Returns
    -------
    dict
        ``U_change_last_decade``: |U(t_end) - U(t_ref)| / U(t_end), t_ref the last checkpoint
        at or before t_end/10 (nan without one: the run is shorter than a decade after its
        first checkpoint; inf if U(t_end) = 0); ``network_holds``: a backbone at every
        checkpoint from t_ref on; ``plateau``: both, and the change below ``rtol``;
        ``t_U_plateau``: the first checkpoint from which U stays within ``rtol`` of U(t_end)
        [t_u] (nan if U(t_end) = 0); ``t_KU_paper``: the first checkpoint with K/U < 1e-6
        (nan if none).
    """
    time, U, K = (np.asarray(a, float) for a in (time, U, K))
    n_backbone = np.asarray(n_backbone)
    t_end, u_end = float(time[-1]), float(U[-1])
    earlier = np.nonzero((time <= t_end / 10.0) & (time > 0))[0]
    if len(earlier) == 0:
        ref, change = None, float("nan")
    else:
        ref = int(earlier[-1])
        change = abs(u_end - U[ref]) / u_end if u_end > 0 else float("inf")
    holds = ref is not None and bool(np.all(n_backbone[ref:] > 0))
    t_plateau = float("nan")
    if u_end > 0:
        outside = np.nonzero(np.abs(U - u_end) > rtol * u_end)[0]
        t_plateau = float(time[outside[-1] + 1]) if len(outside) else float(time[0])
    with np.errstate(divide="ignore", invalid="ignore"):
        ku = np.where(U > 0, K / U, np.inf)
    relaxed = np.nonzero(ku < KU_PAPER)[0]
    return {
        "U_change_last_decade": float(change),
        "network_holds": holds,
        "plateau": bool(holds and change < rtol),
        "t_U_plateau": t_plateau,
        "t_KU_paper": float(time[relaxed[0]]) if len(relaxed) else float("nan"),
        "U_plateau_rtol": rtol,
    }


def plateau_stop(time, U, ppd: int, rtol: float, t_min: float) -> int | None:
    """The checkpoint at which a relaxation with U_PLATEAU = ``rtol`` ends on its U plateau:
    the template's rule (inputs/jamming2d/relaxation.lmp), applied to a recorded series.

    Parameters
    ----------
    time, U : array_like
        Time [t_u] and elastic energy [m_u l_u^2/t_u^2] of every checkpoint, from t = 0
        (frame 0; frame i >= 1 at T_FIRST 10^(i/PPD), or TMAX), as LAMMPS prints them
        (relax.dat).
    ppd : int
        Checkpoints per decade of time.
    rtol : float
        U_PLATEAU (> 0).
    t_min : float
        T_FLUID: the earliest time of the test [t_u].  Before a damping time or so, U barely
        moves because nothing has had time to move yet, not because the packing is at rest.

    Returns
    -------
    int or None
        The first frame i >= ppd + 2 with t_i >= t_min, U_i > 0 and U_i within rtol U_i of both U_(i-ppd)
        (a decade earlier) and U_(i-ppd-1) (a decade and one checkpoint earlier; so that the
        last decade before t_i, as :func:`plateau_evidence` takes it, is inside), or None.
        A relaxation stopped there is the recorded one up to frame i, to the bit: the rule
        only ends it.
    """
    time, U = np.asarray(time, float), np.asarray(U, float)
    for i in range(ppd + 2, len(U)):
        if (
            time[i] >= t_min
            and U[i] > 0
            and abs(U[i] - U[i - ppd]) < rtol * U[i]
            and abs(U[i] - U[i - ppd - 1]) < rtol * U[i]
        ):
            return i
    return None


def cut_state(ku: float, k_all: float, k_network: float, n_backbone: int, n: int) -> dict:
    """What the quench's gate reads of a state at the cut (:func:`ku_at_cut`): its K/U, its
    network's K_network/U and the share of particles in the network, from K/U, K and
    K_network [m_u l_u^2/t_u^2], the non-rattlers and the particles."""
    return {
        "K_over_U_start": ku,
        "K_network_over_U_start": ku * k_network / k_all if k_all > 0 else 0.0,
        "backbone_fraction_start": n_backbone / n,
    }


def ku_at_cut(minimised: dict) -> float:
    """K/U of a quenched state when its relaxation was cut: of its network only (K_network/U,
    rattlers excluded, as every measured quantity excludes them) if the network holds at
    least NETWORK_MIN_FRACTION of the particles, else of every particle (a fluid has almost
    no network, and its K_network/U says nothing of its motion), or of every particle for a
    record made before the network's share was kept.  The quench starts from the state's
    positions at rest (workflow.decide writes no velocities), and a rattler's position does
    not load the network, so it is the network's motion that can carry the relaxation
    somewhere else."""
    total = minimised.get("K_over_U_start", math.inf)
    total = math.inf if total is None else float(total)
    network = minimised.get("K_network_over_U_start")
    if network is None or not math.isfinite(network):
        return total
    if not minimised.get("backbone_fraction_start", 0.0) >= NETWORK_MIN_FRACTION:
        return total
    return float(network)


def minimised_verdict(minimised: dict | None, ku_cut: float | None = KU_DECIDE) -> str:
    """jammed, unjammed or undecided, from the quench of a cut relaxation's final state
    (workflow.decide: FIRE at eta_n = 0).

    jammed: U/N at the minimum above U_JAMMED k_n sigma_L^2; unjammed: at or below it, the
    quench converged; undecided: no quench, one that did not converge with U/N above the
    threshold, or (unless ``ku_cut`` is None) a state whose network moved at K/U >= ``ku_cut``
    when cut (:func:`ku_at_cut`).
    """
    if minimised is None:
        return "undecided"
    if ku_cut is not None and not ku_at_cut(minimised) < ku_cut:
        return "undecided"
    if minimised["U_per_particle"] > U_JAMMED:
        return "jammed" if minimised["converged"] else "undecided"
    return "unjammed"


def decided_by(stop_reason: str, evidence: dict | None, minimised: dict | None, verdict: str) -> str:
    """What decided a verdict: the relaxation (K/U < 1e-6, U = 0, a fluid), its U plateau, the
    quench of its final state, or nothing (undecided)."""
    if verdict == "undecided":
        return "nothing"
    if stop_reason not in CUT_STOPS:
        return "relaxation"
    if evidence is not None and evidence.get("plateau"):
        return "plateau"
    return "minimiser" if minimised is not None else "relaxation"


def relaxation_verdict(
    stop_reason: str, n_backbone: int, mean_overlap: float, evidence: dict | None, minimised: dict | None = None
) -> str:
    """jammed, unjammed or undecided, from how the relaxation ended and its evidence.

    unjammed: stopped with U = 0 or as a fluid, or no backbone or no overlap at the end;
    jammed: relaxed to the paper's K/U < 1e-6 (stop ku_stop), or cut at TMAX or on its U
    plateau (CUT_STOPS) with a U plateau and a network that holds (:func:`plateau_evidence`,
    which decides for a plateau stop as for any other); undecided: cut without that evidence
    (never counted as jammed) unless the quench of its final state decides it
    (``minimised``, :func:`minimised_verdict`).
    """
    if stop_reason in UNJAMMED_STOPS or n_backbone == 0 or not mean_overlap > 0:
        return "unjammed"
    if stop_reason == "ku_stop":
        return "jammed"
    if evidence is not None and evidence.get("plateau"):
        return "jammed"
    return minimised_verdict(minimised)
