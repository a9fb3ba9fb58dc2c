"""The typed records the compiled kernels take, and the codes they use.

Every kernel takes a few of these records instead of long positional lists
(numba types a namedtuple field by field, so a record of arrays costs nothing
in the loop). The planar single run (`afstik.fast.kernels.run`), the
planar batch (`afstik.fast.kernels.run_batch`, the same records with a
leading run axis on every field) and the URDF step
(`afstik.fast.urdf_step.urdf_step`, which keeps them in its structrefs)
hand them to the same step helpers (`afstik.fast.step`).

Units as everywhere in afstik: rad, m, s. Codes:

* method: ``CIK = 0`` (fixed PD), ``CSOSM = 1`` (super-twisting
  reconstruction), ``FUZZY = 2`` (a fuzzy supervisor);
* fuzzy input kinds (`afstik.fuzzy.spec.INPUT_KINDS` order): ``IN_E``,
  ``IN_E_DOT``, ``IN_ABS_E``, ``IN_ABS_E_DOT``, ``IN_D``;
* inverse: ``EXACT = 0``, ``DLS = 1``;
* path (batch only; single runs take sampled arrays): ``TRAJ_ARRAYS = -1``,
  ``FIGURE_EIGHT = 0``, ``CIRCLE = 1``, ``BUTTERFLY = 2``, ``ROSE = 3``;
* divergence: ``OK = 0``, ``BAD_Q = 1``, ``BAD_QD = 2``, ``BAD_QDD = 3``,
  ``BAD_E = 4`` (not finite), ``BIG_E = 5`` (``|e| > error_bound``);
* null-space task: ``NS_NONE``, ``NS_CENTRING``, ``NS_LIMITS``.
"""

from __future__ import annotations

from collections import namedtuple

from afstik.spec.defaults import MAX_SETS  # noqa: F401  (re-exported: the records size their tables by it)

CIK, CSOSM, FUZZY = 0, 1, 2
IN_E, IN_E_DOT, IN_ABS_E, IN_ABS_E_DOT, IN_D = 0, 1, 2, 3, 4
EXACT, DLS = 0, 1
TRAJ_ARRAYS, FIGURE_EIGHT, CIRCLE, BUTTERFLY = -1, 0, 1, 2
ROSE = 3
OK, BAD_Q, BAD_QD, BAD_QDD, BAD_E, BIG_E = 0, 1, 2, 3, 4, 5
NS_NONE, NS_CENTRING, NS_LIMITS = 0, 1, 2
#: Rows of the metrics buffer, per task axis: the error's, then the gains' after the
#: transient (`afstik.fast.step.accumulate_gain_metrics`): samples, first and last t, and
#: per gain (``G_KP``, ``G_KD`` offsets) the first value (the shift of the sums), the
#: previous value, the sums of the shifted values and of their squares, the total variation.
M_IAE, M_ISE, M_ITAE, M_MAX, M_LATE_SQ, M_LATE_N, M_LAST_ABOVE = range(7)
M_GN, M_GT0, M_GT1 = 7, 8, 9
G_KP, G_KD = 10, 15
G_REF, G_LAST, G_S1, G_S2, G_TV = range(5)
N_METRIC_ROWS = 20
#: A metrics buffer of ``2 * N_METRIC_ROWS`` rows (the batch's) keeps, under
#: measurement noise, those of the measured error at rows ``M_MEASURED + M_*``;
#: rows ``M_*`` are always those of the true error (x_d against the plant's x_e).
M_MEASURED = N_METRIC_ROWS
#: Rows of `PlantLimits` ``counts``.
SAT_QD, SAT_QDD = 0, 1
#: Rows of the per-step task array ``tk`` (T_ROWS, m) of `afstik.fast.step`: x, e, e_dot,
#: kp, kd, v, the previous ``|e|``; the supervisor's filter state (``T_FE``, ``T_FED``: the
#: filtered e and e_dot; ``T_FON[0]``: 1 once the first sample initialised it, 0 in a fresh
#: ``tk``); rows T_KP, T_KD double as the gain filter's state.
T_X, T_E, T_ED, T_KP, T_KD, T_V, T_PREV, T_FE, T_FED, T_FON = range(10)
T_ROWS = 10
#: Entries of a supervisor's ``fz_meta`` (int64): inputs, kinds, set counts, t-norm, Kd mode.
FZ_N, FZ_KIND, FZ_NP, FZ_MIN, FZ_CRIT = 0, 1, 3, 5, 6
FZ_META_SIZE = 7
#: Planes of a supervisor's ``fz_tab`` (4, MAX_SETS, MAX_SETS).
TB_PEAKS, TB_INV, TB_CP, TB_CD = 0, 1, 2, 3
#: Row of the ``TB_PEAKS`` plane (rows 0, 1 are the inputs') holding the supervisor's
#: filters: ``alpha = 1 - exp(-dt / tau)`` of the inputs at column ``FF_IN`` and of the
#: gains at ``FF_GAIN``; 0: that filter is off.
TB_FILT, FF_IN, FF_GAIN = 2, 0, 1

#: The gain law of one run ([`afstik.fast.pack.pack_controller`][afstik.fast.pack.pack_controller]);
#: named so as not to be confused with
#: [`afstik.controllers.Controller`][afstik.controllers.base.Controller]: ``method`` (CIK, CSOSM or
#: FUZZY), ``gains`` (4, m): kp, kd, ki, k1 per axis (CIK, CSOSM), ``eps``, ``lmax``: the DLS
#: parameters; the fuzzy supervisor
#: ([`afstik.fuzzy.spec.SupervisorSpec`][afstik.fuzzy.spec.SupervisorSpec]) as two arrays:
#: ``fz_meta`` (int64, FZ_META_SIZE): ``FZ_N`` inputs (1 or 2), their kinds ``FZ_KIND + r``
#: (``IN_*``), set counts ``FZ_NP + r``, ``FZ_MIN`` (min t-norm), ``FZ_CRIT`` (kd = 2 sqrt(kp));
#: ``fz_tab`` (4, MAX_SETS, MAX_SETS): peaks ``[TB_PEAKS, r, :]``, inverse cell widths
#: ``[TB_INV, r, :]``, per-rule Kp and Kd centres in gain units ``[TB_CP]``, ``[TB_CD]`` (row 0 for
#: one input, ``k0`` already added in increment mode); the filters' factors at
#: ``[TB_PEAKS, TB_FILT, FF_IN]`` and ``[TB_PEAKS, TB_FILT, FF_GAIN]`` (they depend on dt).
GainLaw = namedtuple("GainLaw", ["method", "gains", "eps", "lmax", "fz_meta", "fz_tab"])

#: A supervisor as the fuzzy evaluation reads it (built in-kernel from ``fz_meta``, ``fz_tab``
#: once, before a loop over points or axes): ``tab`` (the ``fz_tab`` array), ``n_in`` (1 or 2),
#: and per input ``r`` (2-tuples, entry 1 unused for one input) its kind, set count, first and
#: last peak and first inverse cell width; ``tmin`` (min t-norm), ``crit`` (kd = 2 sqrt(kp)).
#: Held in SSA scalars, they are loop invariants LLVM hoists and unswitches on, where reading
#: ``meta`` / ``tab`` at every point reloaded them (a store into the output array may alias
#: them) and branched on them anew.
Supervisor = namedtuple(
    "Supervisor", ["tab", "n_in", "kind", "n_sets", "lo", "hi", "inv0", "tmin", "crit"]
)

#: Actuator limits and measurement delay: ``qd_max, qdd_max`` (n,) in rad/s and
#: rad/s^2 (``inf``: none), ``delay`` in samples (int), and the output ``counts``
#: (2, n) int64: row `SAT_QD` velocity-limit, row `SAT_QDD`
#: acceleration-limit saturations per joint.
PlantLimits = namedtuple("PlantLimits", ["qd_max", "qdd_max", "delay", "counts"])

#: A planar robot: model lengths ``a_m`` (m), offsets ``off_m`` (rad), Jacobian
#: scale ``S`` (m, n); plant ``a_p, off_p``; ``measure``: take ``x`` from the
#: plant (plus the noise) instead of the model.
PlanarRobot = namedtuple("PlanarRobot", ["a_m", "off_m", "S", "a_p", "off_p", "measure"])

#: The desired path: sampled ``XD, VD, AD`` (N, m) when ``code == TRAJ_ARRAYS``,
#: else a path code and its parameters ``P`` (8,), evaluated in the loop.
Path = namedtuple("Path", ["code", "P", "XD", "VD", "AD"])

#: Initial state ``q0, qd0`` (n,), period ``dt`` (s), ``n_samples``, the error
#: bound (m or rad) and the measurement ``noise`` (N, m; zero rows: none).
Setup = namedtuple("Setup", ["q0", "qd0", "dt", "n_samples", "bound", "noise"])

#: The recorded time series (``record``: whether to write them): ``QQ`` (2, N,
#: n): q, qd; ``XE`` (5, N, m): x, e, e_dot, kp, kd; ``LAM`` (N,): the damping
#: lambda^2 (each plane a contiguous (N, .) array).
Recording = namedtuple("Recording", ["record", "QQ", "XE", "LAM"])

#: What every run returns besides the time series: the on-the-fly ``metrics``
#: (N_METRIC_ROWS, m; or 2 N_METRIC_ROWS: `M_MEASURED`) of the true error, with
#: their ``transient`` (s) and ``settle_tol``, the last
#: state on divergence ``fail`` (4, max(n, m): q, qd, qdd, e) and the final
#: CSOSM integrator ``w_out`` (m,).
Summary = namedtuple("Summary", ["metrics", "transient", "settle_tol", "fail", "w_out"])

#: Batch outputs per run: samples computed, divergence code and axis.
Outcome = namedtuple("Outcome", ["last", "code", "axis"])

#: Compile-time sizes: tuples whose lengths are the joints ``n``, the task axes
#: ``m`` and the inverse + 1. A tuple length is a constant to the compiler, so
#: the small loops unroll (measured ~2x); ``inv`` may also be an int64 array,
#: whose length is a run-time value (one compilation for both inverses). The
#: step helpers take their sizes from a Dims too; the URDF step passes arrays
#: of ``n`` and ``m`` entries (run-time lengths) and an empty ``inv``.
Dims = namedtuple("Dims", ["n", "m", "inv"])

#: The secondary (null-space) task: ``kind`` (NS_*), gains ``kp`` (1/s^2) and
#: ``kd`` (1/s), centring target ``c`` (n,), or limits ``lo, hi`` and the
#: margin ``margin`` (n,) of limit avoidance (rad or m).
NullSpace = namedtuple("NullSpace", ["kind", "kp", "kd", "c", "lo", "hi", "margin"])
