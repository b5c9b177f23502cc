"""Numba kernels: the contact forces and the time loop.  Arrays and scalars in, arrays out.

Contact model (Ristow 1998, eqs. fn and fs).  For a contact with overlap
h > 0, unit normal n (from the particle to the wall, or from particle i to j) and tangent
t = z x n:

    f_n = k_n h + gamma_n dh/dt                       (eq. fn; optionally clamped at 0)
    F_s = -sign(v_rel) min(gamma_s |v_rel|, mu |f_n|)  (eq. fs), along t
    wall:  v_rel = v_i.t + w_i r - Omega(t) R_drum,      force on i: -f_n n + F_s t
    pair:  v_rel = (v_i - v_j).t + (w_i + w_j) r,        force on i: -f_n n + F_s t, on j: the opposite
    torque on each partner: r F_s (same sign for both partners of a pair).

These are the paper's laws, the default.  ``contact.normal: hertz``, ``contact.tangential:
spring`` and ``contact.rolling_friction`` > 0 replace them (docs/contact-laws.md has the
equations): each law is a type (``LinearNormal``, ``HertzNormal``, ``HertzMaterialNormal``,
``ViscousShear``, ``SpringShear`` with its options ``ConstantStiffness`` / ``MindlinStiffness`` and
``SpringSlip`` / ``SpringAndDashpotSlip``, ``NoRolling``, ``ConstantTorqueRolling``,
``EpsdRolling``), and so is the load that caps the shear and rolling forces (``AbsoluteLoad``
|f_n|, the paper's; ``CompressiveLoad`` max(f_n, 0), ``contact.friction_cap``); the kernels take
a ``ContactLaws`` tuple of them, and the overloaded ``normal_law`` / ``friction_load`` /
``shear_coefficients`` / ``tangential_law`` / ``rolling_law`` and the per-contact constants
(``wall_contact_constants``, ``pair_contact_constants``: each contact's own k_h under
``HertzMaterialNormal``) pick their code from it while numba compiles, so every combination is
its own cached kernel and the paper's compiles only the paper's code.  Laws with a memory (the spring's
xi, epsd's rolling-spring torque) keep it in a ``ContactHistory``: one row per particle for
its wall contact, one per neighbour-list row for a pair, moved with the pair when the list
is rebuilt (``rebuild_keeping_history``) and zeroed when the contact opens.

The shell is a field of the laws too, ``laws.shell`` (a ``Shell``): its geometry, ``SmoothShell``
(the paper's circle) or ``LiftedShell`` (the circle and ``P_LIFTER_COUNT`` lifter bars that turn
with it: ``lifter_geometry``, ``lifter_feature``), and its meter, ``Unmetered`` or ``Metered``.
A particle touches at most one lifter at a time (the scene keeps a particle diameter between
neighbouring lifters), the nearest by angle, so its lifter contact is found in O(1) without the
neighbour list, and has its own history row (N + i of ``ContactHistory.wall``); the contact has
the wall's laws and constants, the lifter's surface moving at Omega z x c at the contact point c
(``surface_contact``, which the shell's contact calls too).  A metered shell adds, every step,
its work (its forces times its surface's velocity, its couples times Omega), its torque about
the axis, the energy every contact dissipated (``contact_dissipation``: the dashpots', the
friction's and the rolling resistance's power on the relative motion, less what the springs
store) and the charge's gravity moment sum m_i g x_i into ``ContactHistory.shell`` (``M_*``);
the time loop zeroes these sums at the sample where the observation window opens
(``I_METER_FROM``, ``open_meter``) and copies them into the summary at the end
(``close_meter``).  The smooth, unmetered shell compiles none of this: the paper's code.

Particles of unequal size (``particles.size_distribution``) are a second type argument,
``sizes``: ``Monodisperse`` (the parameters' r, m, I for every particle; the paper's code) or
``Polydisperse`` (per-particle radius, dt/2m, dt/2I, weight, and the mass ratios that scale
each contact's dashpot, so that every contact keeps the scene's e_n with its own m_eff =
m_i m_j / (m_i + m_j)).  The accessors ``radius_of``, ``kick_rates``, ``weight_of``,
``wall_damping_of``, ``pair_geometry``, ``pair_damping_of``, ``surface_speed`` and
``particle_radii`` pick their code from the type, like the laws.  For a pair, v_rel =
(v_i - v_j).t + w_i r_i + w_j r_j, the overlap r_i + r_j - |x_j - x_i| and the torques r_i F_s
and r_j F_s.

A step (velocity Verlet), in this order:
    1. ``kick``   v += a dt/2, w += alpha dt/2       (spin only if rotating)
    2. ``drift``  x += v dt
    3. forces at the new x and the half-step v, w  (``wall_contact``; pairs only if N > 1)
    4. ``kick``   v += a dt/2, w += alpha dt/2
``advance_many`` (N particles, arrays, neighbour list) and ``advance_one`` (one particle, its
state in registers, no pair search) each run ``n_steps`` of them, both of the same helpers
``step_constants``, ``kick``, ``drift``, ``wall_contact``.  The one-particle path stays
specialised, its state in registers: the N = 1 case of the array step pays the store-to-load
round trips of the arrays at every step (``scripts/bench_kernels.py --steps`` times both).

Time loop (``integrate``, inlined into one kernel per step function: ``integrate_one`` calls
``advance_one``, ``integrate_many`` ``advance_many``, so compiling one path never compiles the
other's step): sample 0 is the start; then, until the run ends, advance one sample interval
(``steps_per_sample`` steps of ``advance_one`` / ``advance_many``) and observe the new sample,
each observer a small kernel run once per sample: ``record_sample`` (sample arrays, unwrapped
phi, wall gap), ``free_flight``, ``stability_guard``, ``observe_state`` (the centrifugal
state), ``periodic_oscillation`` (state in one array, ``periodic_detector``), ``settled``.
``integrate_one`` compiles ``advance_one`` within its own compile, which lets LLVM inline it
(a step function compiled beforehand stays a call per sample, with a dozen arrays;
tests/test_compile.py checks the IR of a cold compile).  The run stops early if the
outcome is decided; at time.end it stops if the state is decided, else it goes on until it
is, up to the cap.  The run's record (status, failed particle, free-flight time, largest
overlap) lives in ``summary`` while it runs.

The drum turns at Omega(t) (``drum_omega``): a constant, a linear spin-up, or a ramp up and
back down (hysteresis); every criterion counts drum revolutions as the angle it turned.

Forces, in layers: ``normal_law`` / ``tangential_law`` / ``rolling_law`` (the laws;
``normal_force`` / ``tangential_force`` call the paper's from Python), ``wall_contact`` /
``pair_contact`` (one contact), ``wall_forces`` / ``pair_forces`` (all particles / listed pairs,
on arrays), ``many_forces`` (both; used by ``integrate`` for the start and, inlined, by
``advance_many`` every step).  ``advance_one`` calls ``wall_contact`` directly (and
``lifter_contact`` for a lifted shell).

Parameters travel in two small arrays whose slots are the ``P_*`` (float) and ``I_*``
(integer) constants below; ``engine.kernel_parameters`` fills them from one table of what
each slot holds (``engine.PARAMETER_SLOTS``).  The step loops read
what they need once into a ``StepConstants`` tuple; the observers read their own slots.

Performance (numba):
    - The force loops, and the kernels that inline them, use ``error_model="numpy"``: a float
      division by zero (coincident particle centres) gives inf/nan and the stability guard
      fails the run, instead of raising ZeroDivisionError.  This is for speed.  Inlining a
      function that takes arrays binds them to new variables: an NRT_incref/NRT_decref pair
      per array per call, i.e. per step.  llvmlite's reference-count pruner deletes such a
      pair only if the decref post-dominates the incref, or if every other path is a raise
      exit within 15 basic blocks; the ZeroDivisionError exit that the default error model
      adds at every ``/`` defeats both, and 18 atomic refcount calls stayed in every step.
      So keep the inlined force code free of other ways to raise (integer ``//`` and ``%``,
      ``raise``, calls to jitted functions that are not inlined).  Check: with an empty
      NUMBA_CACHE_DIR, ``advance_many.inspect_llvm(sig)`` calls NRT_incref/NRT_decref only in
      its entry and exit blocks (``advance_one`` not at all).  The observers are called once
      per sample, outside the step loops, so they may raise and refcount freely.
    - Pair indices are read as unsigned, so indexing the six per-particle arrays skips numba's
      negative-index wrap-around.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit, prange
from numba.extending import overload


def kernel(**options):
    """``numba.njit`` as every kernel here is compiled: cached on disk and without the cfunc
    wrapper (no kernel is passed as a first-class function, and the wrappers are compile time
    of a cold start).  ``options``: ``inline="always"``, ``error_model="numpy"``."""
    return njit(cache=True, no_cfunc_wrapper=True, **options)

#: Neighbour-list skin, in particle radii: pairs closer than 2r + skin are listed.
NEIGHBOUR_SKIN = 0.5

# Slots of the float parameters (``params``) and of the integer ones (``iparams``).  What fills
# each slot is one table, ``engine.PARAMETER_SLOTS``; docs/architecture.md lists it.
P_STIFFNESS = 0  # k_n of a wall contact [N/m] (Hertz law: k_h [N/m^1.5])
P_DAMPING_WALL = 1  # gamma_n of a wall contact [N s/m] (Hertz law: its prefactor)
P_DAMPING_PAIR = 2  # gamma_n of a pair contact [N s/m] (Hertz law: its prefactor)
P_TANGENTIAL_DAMPING = 3  # gamma_s of a wall contact [N s/m] (Mindlin's spring: its dashpot / the normal one's)
P_WALL_FRICTION = 4  # mu_w
P_FRICTION = 5  # mu
P_DRUM_RADIUS = 6  # [m]
P_OMEGA = 7  # the plateau of the drum's profile Omega(t) (``drum_omega``) [rad/s]
P_SPIN_UP_TIME = 8  # [s]
P_GRAVITY = 9  # g [m/s^2]
P_RADIUS_MAX = 10  # the largest particle's radius [m] (every particle's if monodisperse)
P_INV_MASS = 11  # 1 / m of the reference particle [1/kg]
P_INV_INERTIA = 12  # 1 / I of the reference particle, 0 if not rotating [1/(kg m^2)]
P_DT = 13  # [s]
P_GAP_TOLERANCE = 14  # on the wall while the gap is at most this [m]
P_FREE_FLIGHT_GAP = 15  # [m]
P_MIN_ORBIT_RATE = 16  # the centrifugal window's orbital advance / drum turn
P_PERIODIC_TOLERANCE = 17  # [rad]
P_RADIUS_MIN = 18  # the smallest particle's radius [m]: an overlap beyond it fails the run
P_SPEED_LIMIT = 19  # a speed above it fails the run [m/s]
P_SETTLED_SPEED = 20  # [m/s]
P_OMEGA_START = 21  # Omega at t = 0 when the profile ramps [rad/s]
P_OMEGA_END = 22  # Omega after the ramp down (= P_OMEGA without one) [rad/s]
P_RAMP_END = 23  # end of the ramp down (= P_SPIN_UP_TIME without one) [s]
P_WINDOW_ANGLE = 24  # drum angle of the centrifugal window [rad]
P_HOLD_ANGLE = 25  # drum angle the state must hold beyond its first window [rad]
P_DRIFT_TOLERANCE = 26  # rise of the mean orbit rate over a hold that counts as still changing
# the contact laws beyond the paper's (read only by the kernel paths of those laws)
P_TANGENTIAL_STIFFNESS = 27  # k_t of the spring law [N/m] (Mindlin's: k_t / (k_h sqrt(h)), dimensionless)
P_WALL_FRICTION_STATIC = 28  # mu_w,static of the spring law
P_FRICTION_STATIC = 29  # mu_static of the spring law
P_ROLLING_FRICTION = 30  # mu_r
P_ROLLING_STIFFNESS_WALL = 31  # k_r of a wall contact [N m/rad]
P_ROLLING_STIFFNESS_PAIR = 32  # k_r of a pair contact [N m/rad]
P_ROLLING_DAMPING_WALL = 33  # C_r of a wall contact [N m s/rad]
P_ROLLING_DAMPING_PAIR = 34  # C_r of a pair contact [N m s/rad]
P_WALL_SPEED_RADIUS = 35  # the wall's speed is Omega(t) times this [m]: R_drum, or R (``contact.wall_speed_at``)
P_HOLD_TIME = 36  # Omega stays at P_OMEGA_START this long before the profile's first ramp [s]
P_CO_ROTATION_RATE = 37  # the second reading of the state: orbital advance / drum turn of co-rotation
P_TANGENTIAL_DAMPING_PAIR = 38  # gamma_s of a pair contact [N s/m] (Mindlin's spring: as P_TANGENTIAL_DAMPING)
P_STIFFNESS_PAIR = 39  # k_n of a pair contact [N/m] (Hertz law: k_h [N/m^1.5])
P_HERTZ_MODULUS = 40  # 4/3 E* of the Hertz law from E and nu [Pa]: k_h = this sqrt(R_eff) per contact
# the lifter bars of a lifted shell (read only by the kernel paths of ``LiftedShell``; ``lifter_geometry``)
P_LIFTER_COUNT = 41  # lifters, evenly spaced round the shell
P_LIFTER_HEIGHT = 42  # their height inward from the shell [m]
P_LIFTER_WIDTH = 43  # the width of their top [m]
P_LIFTER_FACE_ANGLE = 44  # the angle of each face from the radial direction [rad]
N_FLOAT_PARAMS = 45

I_STEPS = 0  # steps to time.end
I_STEPS_PER_SAMPLE = 1
I_STEPS_CAP = 2  # an undecided run may go on to this many steps
I_PERIODIC_CYCLES = 3
I_STOP_ON = 4  # bit mask of STOP_* below
I_ROTATING = 5  # 1 if the particles spin
I_CLAMP = 6  # 1 if f_n is clamped at 0
I_CELL_LIST = 7  # 1: neighbour search by cell list (``build_neighbours_cells``), 0: all pairs
I_OBSERVE_STATE = 8  # 1: observe the centrifugal state (0 while settling: nothing reads it)
I_METER_FROM = 9  # a metered shell: the step (a sample's) at which the observation window opens (-1: never)
N_INT_PARAMS = 10

# what may stop a run early (bits of I_STOP_ON)
STOP_CENTRIFUGAL = 1
STOP_PERIODIC = 2
STOP_SETTLED = 4
STOP_NOT_FORMED = 8  # with a hold: the state had not formed by the hold's end

# summary slots
S_STATUS = 0
S_STEPS = 1
S_SAMPLES = 2
S_STOP = 3
S_T_CENTRIFUGAL = 4
S_T_FREE_FLIGHT = 5
S_MAX_OVERLAP = 6
S_FAILED_PARTICLE = 7
S_STATE = 8  # STATE_* code of the run's end
S_WINDOW_START = 9  # first sample of the last full window (-1: the drum never turned one)
S_PHI_MAX = 10  # largest unwrapped angle of any particle so far [rad]
S_PHI_MIN = 11  # smallest [rad]
S_ONSET_DRUM = 12  # drum angle at the onset of the held centrifugal state [rad] (nan if none)
S_FIRST_DRUM = 13  # drum angle of sample 0 [rad]
S_STATE_CO = 14  # STATE_* code of the run's end under the co-rotation reading (``P_CO_ROTATION_RATE``)
S_T_CO_ROTATION = 15  # onset of its held state [s] (nan if not co-rotating)
S_STATE_AT_HOLD_END = 16  # the state at the first sample at or after the hold (-1 without a hold)
# a metered shell (``Metered``): sums over the observation window, from I_METER_FROM to the run's end (nan
# if the window never opened or the shell is not metered); ``close_meter`` copies them from ``history.shell``
S_METER_TIME = 17  # the window's length [s]
S_SHELL_WORK = 18  # the work the shell and its lifters did on the particles [J]
S_SHELL_TORQUE = 19  # the integral of their torque about the axis [N m s]
S_WALL_DISSIPATION = 20  # the energy the shell's and the lifters' contacts dissipated [J]
S_PAIR_DISSIPATION = 21  # the energy the pair contacts dissipated [J]
S_GRAVITY_MOMENT = 22  # the integral of the charge's weight times the x of its centre of mass, sum m_i g x_i [N m s]
N_SUMMARY = 23

# what a call of the time loop returns: the run has ended, or it stopped to hand over a full
# chunk of samples, or its state ring is full (the caller grows it, ``engine``) and goes on
RETURN_DONE = 0
RETURN_CHUNK_FULL = 1
RETURN_RING_FULL = 2

# slots of the time loop's own state (``Workspace.loop``, int64), kept between the calls of one run
L_STARTED = 0  # 1 once the start's forces are taken
L_SAMPLE = 1  # the sample to observe next
L_STEP = 2  # steps taken
L_N_PAIRS = 3  # pairs found by the last neighbour search
L_CHUNK_START = 4  # the run's index of the chunk's first sample
L_CHUNK_COUNT = 5  # samples in the chunk
L_DONE = 6  # 1 once the run has ended
N_LOOP = 7

# status codes
STATUS_OK = 0
STATUS_NAN = 1
STATUS_ESCAPE = 2
STATUS_OVERLAP = 3
STATUS_SPEED = 4
STATUS_NAMES = ("ok", "nan", "escape", "overlap", "speed")

# stop codes
STOPPED_AT_END = 0
STOPPED_CENTRIFUGAL = 1
STOPPED_PERIODIC = 2
STOPPED_SETTLED = 3
STOPPED_FAILED = 4
STOPPED_EXTENDED = 5  # undecided at time.end, decided later
STOPPED_CAP = 6  # undecided at time.end and still at the cap
STOPPED_NOT_FORMED = 7  # a hold that ended without the held centrifugal state (the run is undecided)
STOP_NAMES = ("end", "centrifugal", "periodic", "settled", "failed", "extended", "cap", "not_formed")

# state of a run at a sample (``observe_state``)
STATE_NOT_CENTRIFUGAL = 0
STATE_CENTRIFUGAL = 1
STATE_UNDECIDED = 2
STATE_NAMES = ("not_centrifugal", "centrifugal", "undecided")

# slots of the observer's integer state (``observe_state``)
T_WINDOW_START = 0  # latest sample at least one window angle behind (-1: none yet)
T_HOLD_START = 1  # latest sample at least one hold angle behind
T_ONSET = 2  # first sample of the first window of the current passing streak (-1: failing)
T_LAST_PASS = 3  # last sample whose window passed (-1: never)
T_LAST_OFF_WALL = 4  # last sample at which some particle was off the wall (-1: never)
T_ONSET_CO = 5  # T_ONSET of the co-rotation reading
T_LAST_PASS_CO = 6  # T_LAST_PASS of the co-rotation reading
N_TRACK = 7

# slots of the observer's float state (``observe_state``)
F_ONSET_DRUM = 0  # drum angle at T_ONSET [rad]
F_LAST_PASS_DRUM = 1  # drum angle at T_LAST_PASS [rad]
F_ONSET_DRUM_CO = 2  # ... at T_ONSET_CO
F_LAST_PASS_DRUM_CO = 3  # ... at T_LAST_PASS_CO
N_FTRACK = 4


# slots of a contact's history (``ContactHistory``; one row per particle for its wall contact,
# one per row of the neighbour list for a pair)
H_SHEAR = 0  # accumulated tangential displacement xi of the spring law [m]
H_SLIDING = 1  # 1.0 while the spring law slides, else 0.0
H_ROLLING = 2  # the rolling spring's torque M_k of the epsd law [N m]
N_HISTORY = 3

# slots of the shell's state (``ContactHistory.shell``): the drum angle of the step a lifted shell's lifters
# are at, and a metered shell's running sums since the observation window opened (``open_meter``)
M_ANGLE = 0  # the drum angle of the step being taken [rad] (``LiftedShell``)
M_OPEN = 1  # 1.0 once the observation window has opened
M_TIME = 2  # sum of dt [s]
M_WORK = 3  # sum of the shell's power dt: its forces times its surface's velocity, its couples times Omega [J]
M_TORQUE = 4  # sum of the shell's torque about the axis dt [N m s]
M_WALL_DISSIPATION = 5  # the energy its contacts dissipated [J]
M_PAIR_DISSIPATION = 6  # the energy the pair contacts dissipated [J]
M_GRAVITY_MOMENT = 7  # sum of (sum_i m_i g x_i) dt [N m s]
N_SHELL = 8

# --------------------------------------------------------------------------- law types
# Each law is a type: the kernels take a ``ContactLaws`` tuple of them, and the overloads below
# pick each law's code from the type when numba compiles, so every combination of laws is its
# own specialised kernel (one cache entry per combination) and the paper's laws compile only
# the paper's code.  A Python value picks nothing at run time.
LinearNormal = namedtuple("LinearNormal", ())  # f_n = k_n h + gamma_n dh/dt (eq. fn)
HertzNormal = namedtuple("HertzNormal", ())  # f_n = k_h h^1.5 + alpha sqrt(m_eff k_h) h^0.25 dh/dt, one k_h
HertzMaterialNormal = namedtuple("HertzMaterialNormal", ())  # the same, k_h = 4/3 E* sqrt(R_eff) per contact
ViscousShear = namedtuple("ViscousShear", ())  # eq. fs
#: Cundall-Strack spring and dashpot, Coulomb-truncated: ``stiffness`` ``ConstantStiffness()`` (k_t) or
#: ``MindlinStiffness()`` (k_t = 8 G* sqrt(R_eff h)); ``slip`` ``SpringSlip()`` or ``SpringAndDashpotSlip()``
SpringShear = namedtuple("SpringShear", ("stiffness", "slip"))
ConstantStiffness = namedtuple("ConstantStiffness", ())
MindlinStiffness = namedtuple("MindlinStiffness", ())
SpringSlip = namedtuple("SpringSlip", ())  # on slip the spring alone carries the Coulomb cap
SpringAndDashpotSlip = namedtuple("SpringAndDashpotSlip", ())  # spring and dashpot together (LAMMPS, Luding)
NoRolling = namedtuple("NoRolling", ())
ConstantTorqueRolling = namedtuple("ConstantTorqueRolling", ())  # Ai et al. 2011, model A (stopping in one step)
EpsdRolling = namedtuple("EpsdRolling", ())  # Ai et al. 2011, model C
AbsoluteLoad = namedtuple("AbsoluteLoad", ())  # shear and rolling caps mu |f_n| (the paper's)
CompressiveLoad = namedtuple("CompressiveLoad", ())  # mu max(f_n, 0): no friction in tension
#: The shell the particles' wall contacts are with: its ``geometry``, ``SmoothShell()`` (the paper's circle) or
#: ``LiftedShell()`` (the circle and P_LIFTER_COUNT lifter bars turning with it, ``lifter_geometry``), and its
#: ``meter``, ``Unmetered()`` or ``Metered()`` (the shell's work and torque, the contacts' dissipation and the
#: charge's gravity moment summed into ``ContactHistory.shell`` every step, ``close_meter``).
Shell = namedtuple("Shell", ("geometry", "meter"))
SmoothShell = namedtuple("SmoothShell", ())
LiftedShell = namedtuple("LiftedShell", ())
Unmetered = namedtuple("Unmetered", ())
Metered = namedtuple("Metered", ())
#: The paper's shell: a smooth circle, nothing metered.
SMOOTH_SHELL = Shell(SmoothShell(), Unmetered())
#: The laws of every contact, and the ``Shell`` the wall contacts are with (the smooth one unless given).
ContactLaws = namedtuple("ContactLaws", ("normal", "tangential", "rolling", "load", "shell"),
                         defaults=(SMOOTH_SHELL,))
#: The paper's laws: the default, and the path the reference runs pin.
PAPER_LAWS = ContactLaws(LinearNormal(), ViscousShear(), NoRolling(), AbsoluteLoad())

#: What a contact reads of the parameters (``wall_constants`` / ``pair_constants``).  Under the
#: Hertz law ``stiffness`` is k_h [N/m^1.5] and ``damping`` the prefactor alpha sqrt(m_eff k_h);
#: under Mindlin's spring ``tangential_stiffness`` is k_t / (k_h sqrt(h)) and ``tangential_damping``
#: its dashpot over the normal one (``shear_coefficients``).
ContactConstants = namedtuple("ContactConstants", (
    "stiffness", "damping", "tangential_damping", "friction", "friction_static", "tangential_stiffness",
    "rolling_friction", "rolling_radius", "rolling_stiffness", "rolling_damping", "dt", "hertz_modulus"))

#: The history a run carries from step to step (made by ``engine.contact_workspace``):
#: ``wall`` (N, N_HISTORY; a lifted shell 2N: row N + i is particle i's lifter contact), ``pair``
#: (rows of the neighbour list, N_HISTORY) and, for the rebuild, a copy of the old list and its
#: history (``old_pairs``, ``old_pair``); ``shell`` (N_SHELL,): the shell's state, its angle and
#: its meter (``M_*``), which only a lifted or a metered shell reads.
ContactHistory = namedtuple("ContactHistory", ("wall", "pair", "old_pairs", "old_pair", "shell"),
                            defaults=(None,))

#: The arrays a time loop works in, made by its caller (``engine.contact_workspace``), so that
#: the loop compiles none of numpy's allocators.
#: ``force`` (N, 2), ``torque``, ``wall_normal`` (N,) and ``contacts`` (N,) int32, zeroed;
#: ``pairs`` (rows, 2) int64, the neighbour list (no rows for one particle, ``pair_capacity``
#: rows otherwise); ``reference`` (N, 2), the positions at the list's last build; ``grid``, the
#: cell list's workspace (``build_neighbours_cells``), or one unused entry to test all pairs;
#: ``history``, a zeroed ``ContactHistory`` of those rows; ``radii`` (N,) [m]; the observers'
#: state: ``phi_wrapped`` and ``phi_unwrapped`` (N,) zeros (the angles of the last sample),
#: ``last_off_wall`` (N,) int64, ``track`` (N_TRACK,) int64 at -1 and ``ftrack`` (N_FTRACK,)
#: (``observe_state``: both readings), ``detector`` (``periodic_detector``); the loop's own
#: state ``loop`` (N_LOOP,) int64 zeroed and ``overlap`` (1,) (the largest overlap of the last
#: interval); the ``Ring`` of the samples the state's windows reach back to, and the ``Chunk``
#: the samples are handed over in.
Workspace = namedtuple("Workspace", (
    "force", "torque", "wall_normal", "contacts", "pairs", "reference", "grid", "history", "radii", "phi_wrapped",
    "phi_unwrapped", "last_off_wall", "track", "ftrack", "detector", "loop", "overlap", "ring", "chunk", "bed"))

#: The samples the centrifugal state reads back (``observe_state``): row ``ring_index(k)`` of
#: each array holds sample k: samples 1, 2, ... cycle through the first ``capacity`` rows and
#: sample 0 (the start) keeps the last row.  ``phi``, ``spin`` (capacity + 1, N): unwrapped angle
#: [rad] and spin [rad/s]; ``drum`` (capacity + 1,): drum angle [rad]; ``rate``: the window's
#: mean orbit rate.  The loop never overwrites a sample a window still reaches: it returns
#: ``RETURN_RING_FULL`` instead, and the caller grows the ring.
Ring = namedtuple("Ring", ("phi", "spin", "drum", "rate"))

#: The samples of one call of the time loop, handed to its caller (``engine``: outcomes that
#: read every sample, the trajectory): row c holds sample ``loop[L_CHUNK_START] + c``.  ``pos``,
#: ``vel`` (C, N, 2); ``spin``, ``phi`` (unwrapped), ``wall_normal`` (C, N) float64;
#: ``contacts`` (C, N) int32 (wall contact in bit 0: gap <= tolerance; the number of contacts
#: above); ``drum`` (C,) drum angle [rad]; ``step`` (C,) int64, the steps taken at the sample.
Chunk = namedtuple("Chunk", ("pos", "vel", "spin", "phi", "wall_normal", "contacts", "drum", "step"))


# --------------------------------------------------------------------------- particle sizes
# Like the laws, the particles' sizes are a type: ``Monodisperse`` (every particle the
# parameters' radius, mass and inertia: the paper's scenes, whose code is what it was) or
# ``Polydisperse`` (per-particle arrays, ``engine.particle_sizes``).  The accessors below
# (``radius_of``, ``kick_rates``, ``weight_of``, ``wall_damping_of``, ``pair_geometry``, ...)
# pick their code from the type when numba compiles.
Monodisperse = namedtuple("Monodisperse", ())
#: Per particle i: ``radius`` [m], ``half_dt_inv_mass`` dt/2m [s/kg], ``half_dt_inv_inertia``
#: dt/2I (0 if not rotating), ``weight`` m g [N], ``mass_ratio`` m / m_ref and
#: ``wall_damping_scale`` sqrt(m / m_ref), m_ref the mass the parameters' dashpots are for.
Polydisperse = namedtuple("Polydisperse", (
    "radius", "half_dt_inv_mass", "half_dt_inv_inertia", "weight", "mass_ratio", "wall_damping_scale"))
MONODISPERSE = Monodisperse()


# --------------------------------------------------------------------------- force laws
@kernel()
def normal_force(overlap, overlap_rate, stiffness, damping, clamp):
    """Linear spring-dashpot f_n = k_n h + gamma_n dh/dt [N], > 0 pushes apart (eq. fn): ``normal_law``
    of the paper's law, for calls from Python.

    Parameters
    ----------
    overlap, overlap_rate : float
        h [m] and dh/dt [m/s] (h > 0 while the surfaces overlap).
    stiffness, damping : float
        k_n [N/m] and gamma_n [N s/m].
    clamp : bool
        Whether f_n is clamped at 0 (no attraction while the dashpot pulls).
    """
    return normal_law(LinearNormal(), overlap, overlap_rate, stiffness, damping, clamp)


@kernel()
def tangential_force(relative_velocity, normal, damping, friction):
    """Viscous shear capped by Coulomb: -sign(v_rel) min(gamma_s |v_rel|, mu |f_n|) [N] (eq. fs):
    ``tangential_law`` of the paper's law, for calls from Python.

    Parameters
    ----------
    relative_velocity : float
        Tangential speed of the contact point [m/s].
    normal : float
        f_n [N].
    damping, friction : float
        gamma_s [N s/m] and mu.
    """
    c = ContactConstants(0.0, 0.0, damping, friction, friction, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return tangential_law(ViscousShear(), relative_velocity, abs(normal), c, 0.0, damping, 0.0, 0.0)[0]


# The law functions below are stubs that numba replaces by the implementation their first
# argument's type selects (``numba.extending.overload``, inlined); they run only inside kernels.
def normal_law(law, overlap, overlap_rate, stiffness, damping, clamp):
    """f_n [N] of the normal law ``law`` (> 0 pushes apart)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(normal_law, inline="always")
def _normal_law(law, overlap, overlap_rate, stiffness, damping, clamp):
    # (the implementations assign each variable once: numba's inliner warns about a variable
    # reassigned in a branch of an inlined overload)
    if law.instance_class is HertzNormal or law.instance_class is HertzMaterialNormal:
        def hertz(law, overlap, overlap_rate, stiffness, damping, clamp):
            # k_h h^1.5 + (alpha sqrt(m_eff k_h) h^0.25) dh/dt: the dashpot grows with the contact
            # area as the spring stiffens, which keeps e_n the same at every impact speed
            root = math.sqrt(overlap)
            force = root * stiffness * overlap + math.sqrt(root) * damping * overlap_rate
            if clamp and force < 0.0:
                return 0.0
            return force
        return hertz

    def linear(law, overlap, overlap_rate, stiffness, damping, clamp):
        # eq. fn
        force = stiffness * overlap + damping * overlap_rate
        if clamp and force < 0.0:
            return 0.0
        return force
    return linear


def friction_load(rule, normal):
    """The normal load that caps the shear and rolling forces of a contact whose f_n is ``normal``
    (``rule``: ``AbsoluteLoad`` |f_n|, ``CompressiveLoad`` max(f_n, 0)) [N]."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(friction_load, inline="always")
def _friction_load(rule, normal):
    if rule.instance_class is CompressiveLoad:
        return lambda rule, normal: max(normal, 0.0)
    return lambda rule, normal: abs(normal)


def shear_coefficients(law, c, damping, overlap):
    """(k_t [N/m], gamma_s [N s/m]) of a contact of the tangential law ``law``: the constants ``c``, or
    Mindlin's, which grow with the contact (``c.stiffness`` its k_h, ``damping`` its normal dashpot's prefactor)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(shear_coefficients, inline="always")
def _shear_coefficients(law, c, damping, overlap):
    if law.instance_class is SpringShear and law.types[0].instance_class is MindlinStiffness:
        def mindlin(law, c, damping, overlap):
            # k_t = 8 G* sqrt(R_eff h) = (k_t / (k_h sqrt h)) k_h sqrt(h), and a dashpot a fixed multiple of the
            # normal one, alpha sqrt(m_eff k_h) h^0.25: both grow as the contact does, so that its tangential
            # damping ratio is the same at every overlap and for every contact
            root = math.sqrt(overlap)
            return c.tangential_stiffness * c.stiffness * root, c.tangential_damping * damping * math.sqrt(root)
        return mindlin
    return lambda law, c, damping, overlap: (c.tangential_stiffness, c.tangential_damping)


def tangential_law(law, relative_velocity, load, c, stiffness, damping, shear, sliding):
    """(F_s [N] along t, new shear displacement [m], new sliding flag) of the tangential law ``law``
    (``load`` the friction load, ``friction_load``; ``stiffness``, ``damping`` the contact's k_t, gamma_s)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


def slip_displacement(rule, force, dashpot, stiffness):
    """The shear displacement xi [m] a sliding spring keeps when its force is the Coulomb cap ``force``
    (``dashpot`` the dashpot's force gamma_s v_t)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(slip_displacement, inline="always")
def _slip_displacement(rule, force, dashpot, stiffness):
    if rule.instance_class is SpringAndDashpotSlip:
        # LAMMPS's and Luding's: spring and dashpot together carry the cap, -k_t xi - gamma_s v_t = force
        return lambda rule, force, dashpot, stiffness: -(force + dashpot) / stiffness
    # the spring alone carries the cap, so xi stays along the slip
    return lambda rule, force, dashpot, stiffness: -force / stiffness


@overload(tangential_law, inline="always")
def _tangential_law(law, relative_velocity, load, c, stiffness, damping, shear, sliding):
    if law.instance_class is SpringShear:
        def spring(law, relative_velocity, load, c, stiffness, damping, shear, sliding):
            # Cundall-Strack: xi grows with the slip of the contact point over the step; the trial
            # force -k_t xi - gamma_s v sticks up to mu_static load (a sliding contact: up to
            # mu load, so it slides at the dynamic cap until it stops or turns back)
            grown = shear + relative_velocity * c.dt
            force = -stiffness * grown - damping * relative_velocity
            limit = load * (c.friction * sliding + c.friction_static * (1.0 - sliding))  # sliding is 0 or 1
            if abs(force) <= limit:
                return force, grown, 0.0
            cap = c.friction * load
            dashpot = damping * relative_velocity
            if force > 0.0:
                return cap, slip_displacement(law.slip, cap, dashpot, stiffness), 1.0
            return -cap, slip_displacement(law.slip, -cap, dashpot, stiffness), 1.0
        return spring

    def viscous(law, relative_velocity, load, c, stiffness, damping, shear, sliding):
        # eq. fs: -sign(v_rel) min(gamma_s |v_rel|, mu |f_n|), no history
        cap = c.friction * load
        viscous_force = damping * abs(relative_velocity)
        # min and an exact product with -1 or +1 instead of branches: the sign of v_rel and
        # whether a contact slides are a coin toss in a flowing bed, and the mispredicted
        # branches cost the pair loop more than its arithmetic (min(a, b) is b if b < a else a:
        # the same as the branches, NaN included)
        magnitude = min(viscous_force, cap)
        direction = 1.0 - 2.0 * (relative_velocity > 0.0)
        return direction * magnitude, shear, sliding
    return viscous


def rolling_law(law, torque_i, torque_j, omega_rel, load, c, moment):
    """(torque on i, torque on j, new rolling-spring torque) with the rolling resistance of ``law``
    added to the shear torques ``torque_i``, ``torque_j``: M_r on i, -M_r on j, w_rel = w_i - w_j
    (``load`` the friction load, ``friction_load``)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(rolling_law, inline="always")
def _rolling_law(law, torque_i, torque_j, omega_rel, load, c, moment):
    if law.instance_class is EpsdRolling:
        def epsd(law, torque_i, torque_j, omega_rel, load, c, moment):
            # Ai et al. model C: the spring torque M_k turns with the relative rotation and is
            # capped at mu_r r_eff |f_n|; the dashpot acts only below the cap (their f = 0)
            cap = c.rolling_friction * c.rolling_radius * load
            spring = moment - c.rolling_stiffness * omega_rel * c.dt
            if spring > cap:
                return torque_i + cap, torque_j - cap, cap
            if spring < -cap:
                return torque_i - cap, torque_j + cap, -cap
            applied = spring - c.rolling_damping * omega_rel
            return torque_i + applied, torque_j - applied, spring
        return epsd
    if law.instance_class is ConstantTorqueRolling:
        def constant_torque(law, torque_i, torque_j, omega_rel, load, c, moment):
            # Ai et al. model A, -mu_r r_eff |f_n| sign(w_rel), as a static friction of rolling: below
            # the cap the torque that stops the relative rolling within the step.  That torque cancels
            # this contact's shear torques on w_rel (torque_i at the wall, where torque_j = 0; nothing
            # for a pair of equal particles, whose shear torques are equal) and brakes w_rel by the
            # dashpot C_r = f I_eff / dt (f <= 1, ``scene.stability.constant_torque_damping``), so a
            # held contact does not creep and no rolling mode overshoots (no chatter)
            cap = c.rolling_friction * c.rolling_radius * load
            stop = c.rolling_damping * omega_rel + torque_i - torque_j
            applied = min(max(stop, -cap), cap)
            return torque_i - applied, torque_j + applied, moment
        return constant_torque

    def none(law, torque_i, torque_j, omega_rel, load, c, moment):
        return torque_i, torque_j, moment
    return none


def keeps_history(laws):
    """Whether the laws carry a contact history from step to step (a constant for numba)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(keeps_history, inline="always")
def _keeps_history(laws):
    keeps = laws.types[1].instance_class is SpringShear or laws.types[2].instance_class is EpsdRolling
    if keeps:
        return lambda laws: True
    return lambda laws: False


def lifted(shell):
    """Whether the ``Shell`` has lifters (a constant for numba)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(lifted, inline="always")
def _lifted(shell):
    if shell.types[0].instance_class is LiftedShell:
        return lambda shell: True
    return lambda shell: False


def metered(shell):
    """Whether the ``Shell`` is metered (a constant for numba)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(metered, inline="always")
def _metered(shell):
    if shell.types[1].instance_class is Metered:
        return lambda shell: True
    return lambda shell: False


def normal_spring(law, overlap, stiffness):
    """The spring's share of f_n [N] under the normal law ``law``: k_n h, or k_h h^1.5."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(normal_spring, inline="always")
def _normal_spring(law, overlap, stiffness):
    if law.instance_class is HertzNormal or law.instance_class is HertzMaterialNormal:
        return lambda law, overlap, stiffness: math.sqrt(overlap) * stiffness * overlap
    return lambda law, overlap, stiffness: stiffness * overlap


def shear_energy_change(law, stiffness, shear, grown):
    """The change of the energy the tangential spring holds, 1/2 k_t (xi_new^2 - xi_old^2) [J] (0 without one)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(shear_energy_change, inline="always")
def _shear_energy_change(law, stiffness, shear, grown):
    if law.instance_class is SpringShear:
        return lambda law, stiffness, shear, grown: 0.5 * stiffness * (grown * grown - shear * shear)
    return lambda law, stiffness, shear, grown: 0.0


def rolling_energy_change(law, c, moment, grown):
    """The change of the energy the epsd rolling spring holds, (M_new^2 - M_old^2) / (2 k_r) [J] (0 without one)."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(rolling_energy_change, inline="always")
def _rolling_energy_change(law, c, moment, grown):
    if law.instance_class is EpsdRolling:
        return lambda law, c, moment, grown: 0.5 * (grown * grown - moment * moment) / c.rolling_stiffness
    return lambda law, c, moment, grown: 0.0


@kernel(inline="always")
def contact_dissipation(laws, c, overlap, rate, stiffness, f_n, slip, k_t, f_s, shear, new_shear, spin_rel, couple,
                        moment, new_moment):
    """The energy one contact dissipates over this step [J] (0 unless the shell is metered): the power its
    dashpots, its friction and its rolling resistance take from the relative motion, times dt,
    (f_n - spring) dh/dt - F_s v_rel - M_r w_rel, less what its springs store of it (the tangential
    spring's and the epsd rolling spring's energy; a spring that slips gives its energy up).  ``stiffness``
    is the normal law's k of this contact, ``k_t`` its tangential spring, ``couple`` M_r its rolling torque
    on the first partner and ``spin_rel`` w_rel."""
    if not metered(laws.shell):
        return 0.0
    spring = normal_spring(laws.normal, overlap, stiffness)
    lost = c.dt * ((f_n - spring) * rate - f_s * slip - couple * spin_rel)
    return (lost - shear_energy_change(laws.tangential, k_t, shear, new_shear)
            - rolling_energy_change(laws.rolling, c, moment, new_moment))


def _polydisperse(sizes) -> bool:
    return sizes.instance_class is Polydisperse


def radius_of(sizes, radius, i):
    """Radius of particle i [m] (``radius``, the parameters' one, if monodisperse)."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(radius_of, inline="always")
def _radius_of(sizes, radius, i):
    if _polydisperse(sizes):
        return lambda sizes, radius, i: sizes.radius[i]
    return lambda sizes, radius, i: radius


def kick_rates(sizes, c, i):
    """(dt/2m, dt/2I) of particle i (``c`` the ``StepConstants``)."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(kick_rates, inline="always")
def _kick_rates(sizes, c, i):
    if _polydisperse(sizes):
        return lambda sizes, c, i: (sizes.half_dt_inv_mass[i], sizes.half_dt_inv_inertia[i])
    return lambda sizes, c, i: (c.half_dt_inv_mass, c.half_dt_inv_inertia)


def weight_of(sizes, weight, i):
    """m g of particle i [N] (``weight``, the parameters' one, if monodisperse)."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(weight_of, inline="always")
def _weight_of(sizes, weight, i):
    if _polydisperse(sizes):
        return lambda sizes, weight, i: sizes.weight[i]
    return lambda sizes, weight, i: weight


def wall_damping_of(sizes, damping, i):
    """The normal dashpot of particle i's wall contact: the parameters' ``damping`` (for m_ref)
    times sqrt(m_i / m_ref), so that every particle keeps the same restitution."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(wall_damping_of, inline="always")
def _wall_damping_of(sizes, damping, i):
    if _polydisperse(sizes):
        return lambda sizes, damping, i: damping * sizes.wall_damping_scale[i]
    return lambda sizes, damping, i: damping


def pair_geometry(sizes, radius, i, j):
    """(r_i + r_j, r_i, r_j) of pair (i, j)."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(pair_geometry, inline="always")
def _pair_geometry(sizes, radius, i, j):
    if _polydisperse(sizes):
        def polydisperse(sizes, radius, i, j):
            r_i = sizes.radius[i]
            r_j = sizes.radius[j]
            return r_i + r_j, r_i, r_j
        return polydisperse
    return lambda sizes, radius, i, j: (2.0 * radius, radius, radius)


def pair_damping_of(sizes, damping, i, j):
    """The normal dashpot of pair (i, j): the parameters' pair ``damping`` (for two particles of
    m_ref) times sqrt(m_eff / (m_ref / 2)), m_eff = m_i m_j / (m_i + m_j): the same restitution
    for every pair."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(pair_damping_of, inline="always")
def _pair_damping_of(sizes, damping, i, j):
    if _polydisperse(sizes):
        def polydisperse(sizes, damping, i, j):
            a_i = sizes.mass_ratio[i]
            a_j = sizes.mass_ratio[j]
            return damping * math.sqrt(2.0 * a_i * a_j / (a_i + a_j))
        return polydisperse
    return lambda sizes, damping, i, j: damping


def surface_speed(sizes, spin_i, spin_j, r_i, r_j):
    """w_i r_i + w_j r_j [m/s]: what the spins add to the slip of a pair's contact point."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(surface_speed, inline="always")
def _surface_speed(sizes, spin_i, spin_j, r_i, r_j):
    if _polydisperse(sizes):
        return lambda sizes, spin_i, spin_j, r_i, r_j: spin_i * r_i + spin_j * r_j
    return lambda sizes, spin_i, spin_j, r_i, r_j: (spin_i + spin_j) * r_i


def particle_radii(sizes, radius, n):
    """The N radii as an array [m] (the observers' view of the sizes)."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(particle_radii, inline="always")
def _particle_radii(sizes, radius, n):
    if _polydisperse(sizes):
        return lambda sizes, radius, n: sizes.radius
    return lambda sizes, radius, n: np.full(n, radius)


@kernel(inline="always")
def wall_constants(params):
    """The ``ContactConstants`` of a wall contact, from ``params`` ((N_FLOAT_PARAMS,) float64, the
    ``P_*`` slots)."""
    return ContactConstants(params[P_STIFFNESS], params[P_DAMPING_WALL], params[P_TANGENTIAL_DAMPING],
                            params[P_WALL_FRICTION], params[P_WALL_FRICTION_STATIC], params[P_TANGENTIAL_STIFFNESS],
                            params[P_ROLLING_FRICTION], params[P_RADIUS_MAX], params[P_ROLLING_STIFFNESS_WALL],
                            params[P_ROLLING_DAMPING_WALL], params[P_DT], params[P_HERTZ_MODULUS])


@kernel(inline="always")
def pair_constants(params):
    """The ``ContactConstants`` of a pair contact (rolling radius r/2: two equal particles)."""
    return ContactConstants(params[P_STIFFNESS_PAIR], params[P_DAMPING_PAIR], params[P_TANGENTIAL_DAMPING_PAIR],
                            params[P_FRICTION], params[P_FRICTION_STATIC], params[P_TANGENTIAL_STIFFNESS],
                            params[P_ROLLING_FRICTION], 0.5 * params[P_RADIUS_MAX], params[P_ROLLING_STIFFNESS_PAIR],
                            params[P_ROLLING_DAMPING_PAIR], params[P_DT], params[P_HERTZ_MODULUS])


@kernel(inline="always")
def with_stiffness(c, stiffness):
    """``c`` with the normal stiffness ``stiffness``."""
    return ContactConstants(stiffness, c.damping, c.tangential_damping, c.friction, c.friction_static,
                            c.tangential_stiffness, c.rolling_friction, c.rolling_radius, c.rolling_stiffness,
                            c.rolling_damping, c.dt, c.hertz_modulus)


def _material_polydisperse(law, sizes) -> bool:
    return law.instance_class is HertzMaterialNormal and _polydisperse(sizes)


def wall_contact_constants(law, sizes, c, i, radius, drum_radius):
    """(constants, normal dashpot) of particle i's wall contact (``radius`` its radius): ``c`` and
    ``wall_damping_of``, or, for unequal particles under the Hertz law from E and nu, its own
    k_h = 4/3 E* sqrt(R_eff), R_eff = r R_drum / (R_drum - r), and a dashpot scaled by sqrt(k_h) with it."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(wall_contact_constants, inline="always")
def _wall_contact_constants(law, sizes, c, i, radius, drum_radius):
    if _material_polydisperse(law, sizes):
        def own(law, sizes, c, i, radius, drum_radius):
            stiffness = c.hertz_modulus * math.sqrt(radius * drum_radius / (drum_radius - radius))
            damping = wall_damping_of(sizes, c.damping, i) * math.sqrt(stiffness / c.stiffness)
            return with_stiffness(c, stiffness), damping
        return own
    return lambda law, sizes, c, i, radius, drum_radius: (c, wall_damping_of(sizes, c.damping, i))


def pair_contact_constants(law, sizes, c, i, j, r_i, r_j):
    """(constants, normal dashpot) of pair (i, j): ``c`` and ``pair_damping_of``, or, for unequal
    particles under the Hertz law from E and nu, the pair's own k_h = 4/3 E* sqrt(r_i r_j / (r_i + r_j))
    and a dashpot scaled by sqrt(k_h) with it."""
    raise NotImplementedError("a kernel accessor: call it from a jitted kernel")


@overload(pair_contact_constants, inline="always")
def _pair_contact_constants(law, sizes, c, i, j, r_i, r_j):
    if _material_polydisperse(law, sizes):
        def own(law, sizes, c, i, j, r_i, r_j):
            stiffness = c.hertz_modulus * math.sqrt(r_i * r_j / (r_i + r_j))
            damping = pair_damping_of(sizes, c.damping, i, j) * math.sqrt(stiffness / c.stiffness)
            return with_stiffness(c, stiffness), damping
        return own
    return lambda law, sizes, c, i, j, r_i, r_j: (c, pair_damping_of(sizes, c.damping, i, j))


#: The drum's profile Omega(t): Omega stays at ``omega_start`` for ``hold_time``, then ramps
#: linearly to ``omega`` over ``spin_up_time``, then linearly to ``omega_end`` until
#: ``ramp_end`` (an absolute time), constant after.  A constant drum has every time 0 and
#: omega_end = omega; a spin-up ramp_end = hold_time + spin_up_time and omega_end = omega.
DrumProfile = namedtuple("DrumProfile", ("omega_start", "omega", "omega_end", "hold_time", "spin_up_time",
                                         "ramp_end"))


@kernel(inline="always")
def drum_omega(time, profile):
    """Omega(t) [rad/s] at ``time`` [s] (float) of the drum's ``DrumProfile``."""
    if time < profile.hold_time:
        return profile.omega_start
    since = time - profile.hold_time
    if since < profile.spin_up_time:
        return profile.omega_start + (profile.omega - profile.omega_start) * since / profile.spin_up_time
    if time < profile.ramp_end:
        return profile.omega + (profile.omega_end - profile.omega) * (since - profile.spin_up_time) / (
            profile.ramp_end - profile.hold_time - profile.spin_up_time)
    return profile.omega_end


@kernel(inline="always")
def drum_angle(time, profile):
    """Angle the wall has turned since t = 0 [rad] at ``time`` [s] (float): the integral of
    ``drum_omega`` over the ``DrumProfile``."""
    if time < profile.hold_time:
        return profile.omega_start * time
    held = profile.omega_start * profile.hold_time
    since = time - profile.hold_time
    omega_start, omega, spin_up_time = profile.omega_start, profile.omega, profile.spin_up_time
    if since < spin_up_time:
        return held + (omega_start * since + 0.5 * (omega - omega_start) * since * since / spin_up_time)
    turned = 0.5 * (omega_start + omega) * spin_up_time
    ramp = profile.ramp_end - profile.hold_time
    omega_end = profile.omega_end
    if since < ramp:
        after = since - spin_up_time
        return held + (turned + omega * after + 0.5 * (omega_end - omega) * after * after / (ramp - spin_up_time))
    return held + (turned + 0.5 * (omega + omega_end) * (ramp - spin_up_time) + omega_end * (since - ramp))


@kernel()
def drum_omegas(time, profile):
    """``drum_omega`` at every entry of ``time``: ``time`` (S,) float64 [s] and a ``DrumProfile``
    in, (S,) float64 [rad/s] out.

    Parameters
    ----------
    time : (S,) float64
        Times since t = 0 [s].
    profile : DrumProfile
        The drum's Omega(t) (``drum_profile`` of the parameters; ``outcome.profile`` of a scene).

    Returns
    -------
    (S,) float64
        Omega at each time [rad/s].
    """
    out = np.empty(time.size)
    for i in range(time.size):
        out[i] = drum_omega(time[i], profile)
    return out


@kernel()
def drum_angles(time, profile):
    """``drum_angle`` at every entry of ``time``: ``time`` (S,) float64 [s] and a ``DrumProfile``
    in, (S,) float64 [rad] out.

    Parameters
    ----------
    time : (S,) float64
        Times since t = 0 [s].
    profile : DrumProfile
        As ``drum_omegas``.

    Returns
    -------
    (S,) float64
        The angle the wall has turned since t = 0 at each time [rad].
    """
    out = np.empty(time.size)
    for i in range(time.size):
        out[i] = drum_angle(time[i], profile)
    return out


# --------------------------------------------------------------------------- contacts
@kernel(inline="always")
def surface_contact(nx, ny, overlap, rate, slip, spin_rel, radius, c, damping, clamp, laws, shear, sliding, moment):
    """Force of a surface that turns with the drum (the shell, a lifter) on one particle touching it:
    (f_x, f_y, torque, f_n, F_s, energy dissipated this step [J], new shear, sliding, moment).

    ``nx``, ``ny`` the unit normal from the particle to the surface, ``overlap`` h > 0, ``rate`` dh/dt,
    ``slip`` the tangential speed of the particle's surface at the contact relative to the surface's
    (along t = z x n, its spin's r w included), ``spin_rel`` w - Omega; ``c`` and ``damping`` the
    contact's constants (``wall_contact_constants``).  The force on the particle is -f_n n + F_s t;
    the dissipation is 0 unless the shell is metered (``contact_dissipation``).
    """
    f_n = normal_law(laws.normal, overlap, rate, c.stiffness, damping, clamp)
    load = friction_load(laws.load, f_n)
    k_t, gamma_s = shear_coefficients(laws.tangential, c, damping, overlap)
    f_s, new_shear, new_sliding = tangential_law(laws.tangential, slip, load, c, k_t, gamma_s, shear, sliding)
    torque, _, new_moment = rolling_law(laws.rolling, radius * f_s, 0.0, spin_rel, load, c, moment)
    lost = contact_dissipation(laws, c, overlap, rate, c.stiffness, f_n, slip, k_t, f_s, shear, new_shear, spin_rel,
                               torque - radius * f_s, moment, new_moment)
    return -f_n * nx - f_s * ny, -f_n * ny + f_s * nx, torque, f_n, f_s, lost, new_shear, new_sliding, new_moment


@kernel(inline="always")
def wall_contact(x, y, vx, vy, spin, radius, drum_radius, c, damping, clamp, wall_speed, wall_omega, laws, shear,
                 sliding, moment):
    """Force of the wall on one particle: (f_x, f_y, torque, f_n, overlap) and the contact's new
    history (shear, sliding, moment), then F_s and the energy dissipated this step [J] (0 unless
    metered, ``surface_contact``); zeros without contact (a separated contact forgets its history).

    ``c`` the ``ContactConstants`` of this contact, ``damping`` the normal dashpot of this particle
    (``wall_contact_constants``); the rolling rate is w_i - Omega(t) (``wall_omega``).
    """
    dist = math.sqrt(x * x + y * y)
    overlap = dist + radius - drum_radius
    if overlap <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, overlap, 0.0, 0.0, 0.0, 0.0, 0.0
    nx = x / dist
    ny = y / dist
    v_rel = -vx * ny + vy * nx + spin * radius - wall_speed  # t = (-n_y, n_x)
    fx, fy, torque, f_n, f_s, lost, shear, sliding, moment = surface_contact(
        nx, ny, overlap, vx * nx + vy * ny, v_rel, spin - wall_omega, radius, c, damping, clamp, laws, shear, sliding,
        moment)
    return fx, fy, torque, f_n, overlap, shear, sliding, moment, f_s, lost


#: What a lifted shell's contacts read of its lifters (``lifter_geometry``): ``count`` L and their
#: ``spacing`` 2 pi / L [rad]; ``top`` R_drum - H, the distance of their tops from the axis [m];
#: ``half_width`` w / 2 [m]; the direction of a face from its top corner to the shell, ``face_sin`` and
#: ``face_cos`` of its angle alpha from the radial; ``face_length`` from the top corner to the shell [m];
#: ``cos_angle``, ``sin_angle`` of the drum angle they stand at.
LifterGeometry = namedtuple("LifterGeometry", (
    "count", "spacing", "top", "half_width", "face_sin", "face_cos", "face_length", "cos_angle", "sin_angle"))


@kernel(inline="always")
def lifter_geometry(params, angle):
    """The ``LifterGeometry`` of the lifters in ``params`` (``P_LIFTER_*``) at drum angle ``angle`` [rad].

    A lifter is a bar on the shell, symmetric about its centre line: a top of width w at H inward of the
    shell, two faces leaning out from its corners at alpha from the radial direction down to the shell (so
    its base is the wider).  Lifter k's centre line is at the drum-frame angle (k + 1/2) 2 pi / L in phi's
    convention (from the downward vertical, counter-clockwise), so that at t = 0 none is at the bottom.
    """
    drum_radius = params[P_DRUM_RADIUS]
    count = max(params[P_LIFTER_COUNT], 1.0)
    top = drum_radius - params[P_LIFTER_HEIGHT]
    half_width = 0.5 * params[P_LIFTER_WIDTH]
    face_sin = math.sin(params[P_LIFTER_FACE_ANGLE])
    face_cos = math.cos(params[P_LIFTER_FACE_ANGLE])
    # |corner + l (sin a, cos a)| = R_drum: l^2 + 2 b l + (w^2/4 + top^2 - R_drum^2) = 0
    b = half_width * face_sin + top * face_cos
    length = -b + math.sqrt(b * b - (half_width * half_width + top * top - drum_radius * drum_radius))
    return LifterGeometry(count, 2.0 * math.pi / count, top, half_width, face_sin, face_cos, length,
                          math.cos(angle), math.sin(angle))


@kernel(inline="always")
def lifter_feature(x, y, dist, g):
    """The nearest lifter seen from the point (x, y) at ``dist`` > 0 from the axis (``g`` a
    ``LifterGeometry``): (signed distance d to its surface [m], < 0 inside it; the unit normal (m_x, m_y)
    from the surface toward the point; the surface's nearest point (c_x, c_y)).

    The point is taken into the frame of the lifter whose centre line is nearest in angle, (s, rho)
    along its tangent and its radial, and folded onto the right half (|s|); the nearest feature is the
    face, the top or the corner between them (whichever region the point is in), or, inside the
    lifter, the nearer of the top's and the face's lines.
    """
    qx = g.cos_angle * x + g.sin_angle * y  # the point in the drum's frame
    qy = g.cos_angle * y - g.sin_angle * x
    psi = math.atan2(qx, -qy)
    delta = psi - (math.floor(psi / g.spacing) + 0.5) * g.spacing
    sin_d = math.sin(delta)
    cos_d = math.cos(delta)
    side = 1.0 if sin_d >= 0.0 else -1.0
    along = side * dist * sin_d - g.half_width  # from the top's corner, along the top
    out = dist * cos_d - g.top  # ... and outward
    d_top = -out
    d_face = along * g.face_cos - out * g.face_sin
    t_face = along * g.face_sin + out * g.face_cos
    d, ms, mr = lifter_region(along, out, d_top, d_face, t_face, g)
    ms = side * ms
    # the normal in the lab frame: the lifter's axes are the point's own radial and tangent turned by -delta
    radial = ms * sin_d + mr * cos_d
    tangential = ms * cos_d - mr * sin_d
    mx = (radial * x - tangential * y) / dist
    my = (radial * y + tangential * x) / dist
    return d, mx, my, x - d * mx, y - d * my


@kernel(inline="always")
def lifter_region(along, out, d_top, d_face, t_face, g):
    """(d, m_s, m_rho) of ``lifter_feature``'s folded point: its distance to the lifter's nearest feature
    and the feature's normal toward it (face, top, corner, or inside: the nearer line's)."""
    if t_face >= 0.0 and d_face > 0.0:
        if t_face <= g.face_length:
            return d_face, g.face_cos, -g.face_sin
        far_s = along - g.face_length * g.face_sin  # beyond the face's end on the shell
        far_r = out - g.face_length * g.face_cos
        far = math.sqrt(far_s * far_s + far_r * far_r)
        return far, far_s / far, far_r / far
    if along <= 0.0 and d_top > 0.0:
        return d_top, 0.0, -1.0
    if d_top > 0.0 or d_face > 0.0:
        corner = math.sqrt(along * along + out * out)
        return corner, along / corner, out / corner
    if d_face > d_top:
        return d_face, g.face_cos, -g.face_sin
    return d_top, 0.0, -1.0


@kernel(inline="always")
def lifter_contact(x, y, vx, vy, spin, radius, c, damping, clamp, wall_omega, laws, g, shear, sliding, moment):
    """Force of the nearest lifter on one particle: (f_x, f_y, torque, its torque about the axis, overlap,
    energy dissipated this step [J]) and the contact's new history (shear, sliding, moment); zeros
    without contact.  The lifter's surface moves at Omega z x c at the contact point c, and turns at
    Omega (the rolling rate is w - Omega); the laws and constants are the wall's (``surface_contact``)."""
    dist = math.sqrt(x * x + y * y)
    if dist + radius <= g.top:
        return 0.0, 0.0, 0.0, 0.0, -radius, 0.0, 0.0, 0.0, 0.0
    d, mx, my, cx, cy = lifter_feature(x, y, dist, g)
    overlap = radius - d
    if overlap <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, overlap, 0.0, 0.0, 0.0, 0.0
    ux = vx + wall_omega * cy  # the particle's velocity relative to the lifter's surface at c
    uy = vy - wall_omega * cx
    fx, fy, torque, f_n, f_s, lost, shear, sliding, moment = surface_contact(
        -mx, -my, overlap, -(ux * mx + uy * my), ux * my - uy * mx + spin * radius, spin - wall_omega, radius, c,
        damping, clamp, laws, shear, sliding, moment)
    axis_torque = cx * fy - cy * fx + (torque - radius * f_s)
    return fx, fy, torque, axis_torque, overlap, lost, shear, sliding, moment


@kernel()
def lifter_clearances(pos, params, angle, radii):
    """Each particle's gap to the nearest lifter, d - r_i [m] (< 0: it overlaps one; inf without lifters),
    the lifters of ``params`` at drum angle ``angle``: for placing particles and for tests.

    Parameters
    ----------
    pos : (N, 2) float64
        Particle centres [m].
    params : (N_FLOAT_PARAMS,) float64
        The ``P_*`` slots; read are ``P_DRUM_RADIUS`` and the lifters' ``P_LIFTER_*``.
    angle : float
        The drum angle the lifters stand at [rad] (``drum_angle``).
    radii : (N,) float64
        Particle radii [m] (zeros give the centres' own distances d).

    Returns
    -------
    (N,) float64
        d - r_i of each particle [m]; inf everywhere without lifters (``P_LIFTER_COUNT`` < 1 or
        ``P_LIFTER_HEIGHT`` <= 0), and for a centre on the axis.
    """
    out = np.full(pos.shape[0], np.inf)
    if params[P_LIFTER_COUNT] < 1.0 or params[P_LIFTER_HEIGHT] <= 0.0:
        return out
    g = lifter_geometry(params, angle)
    for i in range(pos.shape[0]):
        dist = math.sqrt(pos[i, 0] ** 2 + pos[i, 1] ** 2)
        if dist > 0.0:
            out[i] = lifter_feature(pos[i, 0], pos[i, 1], dist, g)[0] - radii[i]
    return out


@kernel(inline="always")
def pair_contact(dx, dy, dist_sq, dvx, dvy, spin_speed, spin_diff, radius_sum, arm_i, arm_j, c, damping, clamp, laws,
                 shear, sliding, moment):
    """Force of particle j on i for centres dx, dy apart: (f_x, f_y, torque on i, torque on j,
    overlap) and the contact's new history (shear, sliding, moment), then the energy it dissipated
    this step [J] (0 unless the shell is metered, ``contact_dissipation``).  ``spin_speed`` is
    w_i r_i + w_j r_j (``surface_speed``), ``radius_sum`` r_i + r_j, ``arm_i``, ``arm_j`` the
    radii the shear force turns, ``c`` the pair's constants and ``damping`` its normal dashpot
    (``pair_contact_constants``); the rolling rate is ``spin_diff`` = w_i - w_j."""
    dist = math.sqrt(dist_sq)
    overlap = radius_sum - dist
    nx = dx / dist
    ny = dy / dist
    rate = dvx * nx + dvy * ny
    f_n = normal_law(laws.normal, overlap, rate, c.stiffness, damping, clamp)
    load = friction_load(laws.load, f_n)
    k_t, gamma_s = shear_coefficients(laws.tangential, c, damping, overlap)
    v_rel = -dvx * ny + dvy * nx + spin_speed
    f_s, new_shear, new_sliding = tangential_law(laws.tangential, v_rel, load, c, k_t, gamma_s, shear, sliding)
    torque_i, torque_j, new_moment = rolling_law(laws.rolling, arm_i * f_s, arm_j * f_s, spin_diff, load, c, moment)
    lost = contact_dissipation(laws, c, overlap, rate, c.stiffness, f_n, v_rel, k_t, f_s, shear, new_shear, spin_diff,
                               torque_i - arm_i * f_s, moment, new_moment)
    return (-f_n * nx - f_s * ny, -f_n * ny + f_s * nx, torque_i, torque_j, overlap, new_shear, new_sliding,
            new_moment, lost)


@kernel()
def pair_capacity(n, size_ratio):
    """Rows of a pair list that cannot overflow while every pair overlap stays within the
    overlap limit (the smallest radius r_min).

    ``size_ratio`` is r_max / r_min (1 if monodisperse).  A run fails once an overlap exceeds
    r_min, so in a live run centres are at least r_min apart: disks of radius r_min/2 about
    them are disjoint.  The neighbours within the reach (2 + skin) r_max of a centre then have
    their disks inside a disk of radius reach + r_min/2, less the centre's own: at most
    ((2 reach / r_min + 1)^2 - 1) of them (35 for equal particles at a skin of r/2), so the
    list holds at most half that many pairs per particle, and never more than all pairs.

    Parameters
    ----------
    n : int
        Number of particles.
    size_ratio : float
        r_max / r_min (>= 1).

    Returns
    -------
    int
        Rows to allocate for the pair list (``Workspace.pairs``: (rows, 2) int64).
    """
    per_particle = (2.0 * (2.0 + NEIGHBOUR_SKIN) * size_ratio + 1.0) ** 2 - 1.0
    bound = int(math.ceil(0.5 * per_particle * n))
    return max(1, min(n * (n - 1) // 2, bound))


@kernel(error_model="numpy")
def build_neighbours(pos, reach, pairs):
    """Pairs closer than ``reach`` into ``pairs`` (M, 2), rows (i, j), i < j, in lexicographic
    order, by testing all pairs; returns their number, which exceeds M if they did not fit
    (the rows beyond M are dropped).

    Parameters
    ----------
    pos : (N, 2) float64
        Particle centres [m].
    reach : float
        The list's reach [m]: pairs of centres closer than it are listed (``neighbour_reach``:
        two radii and the skin).
    pairs : (M, 2) int64
        Receives the rows (i, j) as particle indices; the rows beyond those found are left as they were.

    Returns
    -------
    int
        Number of pairs found (> M: the list overflowed, and holds the first M).
    """
    reach_sq = reach * reach
    capacity = pairs.shape[0]
    count = 0
    n = pos.shape[0]
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            if dx * dx + dy * dy < reach_sq:
                if count < capacity:
                    pairs[count, 0] = i
                    pairs[count, 1] = j
                count += 1
    return count


@kernel()
def cell_grid_size(drum_radius, reach):
    """Cells per side (int) of the square grid over the drum whose cells are at least ``reach`` wide
    (``drum_radius``, ``reach`` [m]).

    Parameters
    ----------
    drum_radius : float
        R_drum [m]: the grid covers the square [-R_drum, R_drum]^2.
    reach : float
        The neighbour list's reach [m] (``neighbour_reach``).

    Returns
    -------
    int
        Cells per side, side >= 1: the cell list's workspace has side^2 + 1 + 2 N entries
        (``build_neighbours_cells``).
    """
    return max(1, int(2.0 * drum_radius / reach))


@kernel(inline="always")
def bucket_by_cell(pos, drum_radius, side, starts, order, cell_of):
    """Counting sort of the particles into the ``side`` x ``side`` cells over the drum: each
    particle's cell into ``cell_of``, the particles in cell order (each cell ascending in i)
    into ``order``, and each cell's first slot into ``starts`` (cells + 1 entries, the last the
    end).  A centre outside the square, or NaN, goes to the nearest edge cell."""
    n = pos.shape[0]
    inv_cell = side / (2.0 * drum_radius)
    starts[:] = 0
    for i in range(n):
        fx = (pos[i, 0] + drum_radius) * inv_cell
        fy = (pos[i, 1] + drum_radius) * inv_cell
        if not fx >= 0.0:  # also NaN
            fx = 0.0
        if not fy >= 0.0:
            fy = 0.0
        cx = min(int(fx), side - 1)
        cy = min(int(fy), side - 1)
        cell = cy * side + cx
        cell_of[i] = cell
        starts[cell] += 1
    total = 0
    for cell in range(side * side + 1):  # starts[c] = end of cell c ...
        total += starts[cell]
        starts[cell] = total
    for i in range(n - 1, -1, -1):  # ... and, filled backwards, its start; each cell ascending in i
        cell = cell_of[i]
        starts[cell] -= 1
        order[starts[cell]] = i


@kernel(inline="always")
def sort_partners(pairs, first, count):
    """Insertion sort of the partners j of rows ``first`` to ``count`` of ``pairs`` (one particle's: a handful)."""
    for a in range(first + 1, count):
        j = pairs[a, 1]
        b = a - 1
        while b >= first and pairs[b, 1] > j:
            pairs[b + 1, 1] = pairs[b, 1]
            b -= 1
        pairs[b + 1, 1] = j


@kernel(error_model="numpy")
def build_neighbours_cells(pos, reach, drum_radius, pairs, grid):
    """``build_neighbours`` in O(N): the same rows in the same order, from a cell list.

    The square [-R_drum, R_drum]^2 is cut into ``cell_grid_size`` cells per side, each at least
    ``reach`` wide, so a partner closer than ``reach`` sits in the same or an adjacent cell.
    Particles are bucketed by a counting sort (``bucket_by_cell``; a run whose centre left the
    square fails at its next sample anyway).  For each i in turn the partners j > i of the
    3 x 3 cells around it are collected and sorted, so the rows are those of
    ``build_neighbours``, row for row, and the pair forces add up in the same order.

    ``grid`` (int64) is the workspace: cell starts (cells + 1), then the particles in cell
    order (N), then each particle's cell (N); ``engine.contact_workspace`` sizes it.

    Parameters
    ----------
    pos : (N, 2) float64
        Particle centres [m].
    reach : float
        The list's reach [m], as ``build_neighbours``.
    drum_radius : float
        R_drum [m].
    pairs : (M, 2) int64
        Receives the rows, as ``build_neighbours``.
    grid : (side^2 + 1 + 2 N,) int64
        The workspace above, side = ``cell_grid_size(drum_radius, reach)``; overwritten.

    Returns
    -------
    int
        Number of pairs found (> M: the list overflowed, and the rows that fit are not all
        ``build_neighbours``').
    """
    n = pos.shape[0]
    side = cell_grid_size(drum_radius, reach)
    n_cells = side * side
    starts = grid[:n_cells + 1]
    order = grid[n_cells + 1:n_cells + 1 + n]
    cell_of = grid[n_cells + 1 + n:n_cells + 1 + 2 * n]
    bucket_by_cell(pos, drum_radius, side, starts, order, cell_of)

    reach_sq = reach * reach
    capacity = pairs.shape[0]
    count = 0
    for i in range(n):
        cell = cell_of[i]
        cx = cell % side
        cy = cell // side
        first = count
        for gy in range(max(cy - 1, 0), min(cy + 2, side)):
            for gx in range(max(cx - 1, 0), min(cx + 2, side)):
                other = gy * side + gx
                for slot in range(starts[other], starts[other + 1]):
                    j = order[slot]
                    if j <= i:
                        continue
                    dx = pos[j, 0] - pos[i, 0]
                    dy = pos[j, 1] - pos[i, 1]
                    if dx * dx + dy * dy < reach_sq:
                        if count < capacity:
                            pairs[count, 0] = i
                            pairs[count, 1] = j
                        count += 1
        if count <= capacity:
            sort_partners(pairs, first, count)
    return count


@kernel()
def overflow_overlap(overlap, n_pairs, pairs, pos, params, sizes):
    """The largest overlap to report: ``overlap``, or, if the pair list overflowed, at least the
    overlap limit.  An overflow is only possible once some pair overlapped by more than the
    limit (``pair_capacity``), and the forces since have missed pairs, so the run must fail as
    overlapping; the closest pair, found by testing all pairs, says by how much."""
    if n_pairs <= pairs.shape[0]:
        return overlap
    radii = particle_radii(sizes, params[P_RADIUS_MAX], pos.shape[0])
    return max(overlap, closest_pair_overlap(pos, radii), (1.0 + 1e-9) * params[P_RADIUS_MIN])


@kernel()
def closest_pair_overlap(pos, radii):
    """The largest pair overlap r_i + r_j - |x_i - x_j| over all pairs [m] (all pairs tested)."""
    largest = 0.0
    n = pos.shape[0]
    for i in range(n - 1):
        for j in range(i + 1, n):
            dx = pos[j, 0] - pos[i, 0]
            dy = pos[j, 1] - pos[i, 1]
            overlap = radii[i] + radii[j] - math.sqrt(dx * dx + dy * dy)
            if overlap > largest:
                largest = overlap
    return largest


@kernel(inline="always")
def find_neighbours(pos, reach, drum_radius, pairs, grid):
    """``build_neighbours_cells`` if ``grid`` is the cell list's workspace (more than one entry),
    else ``build_neighbours``: the same rows either way."""
    if grid.shape[0] > 1:
        return build_neighbours_cells(pos, reach, drum_radius, pairs, grid)
    return build_neighbours(pos, reach, pairs)


@kernel()
def rebuild_keeping_history(pos, reach, drum_radius, pairs, n_pairs, grid, history):
    """``find_neighbours``, carrying each pair's history (``history.pair``, row-aligned with
    ``pairs``) to the pair's row in the new list; returns the new number of pairs (beyond the
    rows of ``pairs`` if they did not fit: the rows that fit keep their history).

    Both lists are sorted by (i, j), so one merge pass finds every pair's old row.  Every
    touching pair is in both lists (the list's reach exceeds 2r), so no live history is lost;
    pairs new to the list start from zero, and so do the rows beyond the new list (so that a
    nonzero history is always a listed pair's: ``engine.ContactState`` reads them by that).

    Parameters
    ----------
    pos : (N, 2) float64
        Particle centres [m].
    reach, drum_radius : float
        The list's reach and R_drum [m], as ``build_neighbours_cells``.
    pairs : (M, 2) int64
        In: the old list, rows (i, j), i < j, sorted by (i, j); out: the new one (``find_neighbours``).
    n_pairs : int
        Pairs of the old list as found (only its first M rows are read if more).
    grid : (side^2 + 1 + 2 N,) or (1,) int64
        The cell list's workspace (``build_neighbours_cells``), or one entry to test all pairs.
    history : ContactHistory
        ``pair`` (M, N_HISTORY) float64, row-aligned with ``pairs``: moved to the new rows;
        ``old_pairs`` (M, 2) int64 and ``old_pair`` (M, N_HISTORY) float64: work space, overwritten.
        ``wall`` and ``shell`` are not read.

    Returns
    -------
    int
        Number of pairs found (> M: the list overflowed).
    """
    old_pairs = history.old_pairs
    old = history.old_pair
    current = history.pair
    n_pairs = min(n_pairs, pairs.shape[0])
    for p in range(n_pairs):
        old_pairs[p, 0] = pairs[p, 0]
        old_pairs[p, 1] = pairs[p, 1]
        for h in range(N_HISTORY):
            old[p, h] = current[p, h]
    count = find_neighbours(pos, reach, drum_radius, pairs, grid)
    q = 0
    for p in range(min(count, pairs.shape[0])):
        i = pairs[p, 0]
        j = pairs[p, 1]
        while q < n_pairs and (old_pairs[q, 0] < i or (old_pairs[q, 0] == i and old_pairs[q, 1] < j)):
            q += 1
        same = q < n_pairs and old_pairs[q, 0] == i and old_pairs[q, 1] == j
        for h in range(N_HISTORY):
            current[p, h] = old[q, h] if same else 0.0
    for p in range(min(count, pairs.shape[0]), n_pairs):
        for h in range(N_HISTORY):
            current[p, h] = 0.0
    return count


@kernel(inline="always", error_model="numpy")
def wall_forces(pos, vel, spin, force, torque, wall_normal, contacts, params, clamp, wall_speed, gravity_force,
                wall_omega, laws, history, sizes):
    """Gravity and the wall force on every particle; returns the largest wall overlap [m].

    Overwrites force, torque, wall_normal and contacts (1 if touching the wall, else 0; a lifted
    shell adds 1 for a lifter), and ``history.wall`` if the laws keep one.  ``gravity_force`` is
    m g of a monodisperse particle (``sizes`` gives each particle's otherwise).  A lifted shell
    (``laws.shell``) adds each particle's contact with its nearest lifter, the lifters standing at
    ``history.shell[M_ANGLE]``; a metered one adds this step's work, torque, dissipation and gravity
    moment to ``history.shell`` (``add_to_meter``).
    """
    radius = params[P_RADIUS_MAX]
    drum_radius = params[P_DRUM_RADIUS]
    c = wall_constants(params)
    wall_history = history.wall
    n = pos.shape[0]
    lifters = lifter_geometry(params, history.shell[M_ANGLE]) if lifted(laws.shell) else NO_LIFTERS
    largest = 0.0
    work = 0.0
    axis_torque = 0.0
    lost = 0.0
    moment_of_weight = 0.0
    for i in range(n):
        if keeps_history(laws):
            shear, sliding, moment = wall_history[i, H_SHEAR], wall_history[i, H_SLIDING], wall_history[i, H_ROLLING]
        else:
            shear, sliding, moment = 0.0, 0.0, 0.0
        r_i = radius_of(sizes, radius, i)
        c_i, damping = wall_contact_constants(laws.normal, sizes, c, i, r_i, drum_radius)
        fx, fy, tq, f_n, overlap, shear, sliding, moment, f_s, wall_lost = wall_contact(
            pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], spin[i], r_i, drum_radius, c_i, damping, clamp, wall_speed,
            wall_omega, laws, shear, sliding, moment)
        if keeps_history(laws):
            wall_history[i, H_SHEAR], wall_history[i, H_SLIDING], wall_history[i, H_ROLLING] = shear, sliding, moment
        weight = weight_of(sizes, gravity_force, i)
        if metered(laws.shell):
            couple = tq - r_i * f_s
            axis_torque += drum_radius * f_s + couple
            work += f_s * wall_speed + couple * wall_omega
            lost += wall_lost
            moment_of_weight += weight * pos[i, 0]
        if lifted(laws.shell):
            row = n + i
            if keeps_history(laws):
                shear, sliding, moment = (wall_history[row, H_SHEAR], wall_history[row, H_SLIDING],
                                          wall_history[row, H_ROLLING])
            lfx, lfy, ltq, lifter_torque, lifter_overlap, lifter_lost, shear, sliding, moment = lifter_contact(
                pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], spin[i], r_i, c_i, damping, clamp, wall_omega, laws,
                lifters, shear, sliding, moment)
            if keeps_history(laws):
                wall_history[row, H_SHEAR], wall_history[row, H_SLIDING], wall_history[row, H_ROLLING] = (
                    shear, sliding, moment)
            if metered(laws.shell):
                axis_torque += lifter_torque
                work += lifter_torque * wall_omega
                lost += lifter_lost
            force[i, 0] = fx + lfx
            force[i, 1] = fy + lfy - weight
            torque[i] = tq + ltq
            contacts[i] = (1 if overlap > 0.0 else 0) + (1 if lifter_overlap > 0.0 else 0)
            if lifter_overlap > largest:
                largest = lifter_overlap
        else:
            force[i, 0] = fx
            force[i, 1] = fy - weight
            torque[i] = tq
            contacts[i] = 1 if overlap > 0.0 else 0
        wall_normal[i] = f_n
        if overlap > largest:
            largest = overlap
    if metered(laws.shell):
        dt = params[P_DT]
        add_to_meter(history.shell, dt, work * dt, axis_torque * dt, lost, moment_of_weight * dt)
    return largest


#: The ``LifterGeometry`` a smooth shell's kernels carry (never read).
NO_LIFTERS = LifterGeometry(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)


@kernel(inline="always")
def turned(g, angle):
    """The ``LifterGeometry`` ``g`` at drum angle ``angle`` [rad]."""
    return LifterGeometry(g.count, g.spacing, g.top, g.half_width, g.face_sin, g.face_cos, g.face_length,
                          math.cos(angle), math.sin(angle))


@kernel(inline="always")
def add_to_meter(shell, time, work, torque_integral, lost, moment_integral):
    """Add steps to a metered shell's sums (``M_*``): their ``time`` [s], the shell's ``work`` [J], the
    integral of its torque [N m s], the energy its contacts dissipated, ``lost`` [J], and the integral of
    the charge's gravity moment sum m_i g x_i [N m s]."""
    shell[M_TIME] += time
    shell[M_WORK] += work
    shell[M_TORQUE] += torque_integral
    shell[M_WALL_DISSIPATION] += lost
    shell[M_GRAVITY_MOMENT] += moment_integral


@kernel(inline="always", error_model="numpy")
def pair_forces(pos, vel, spin, force, torque, contacts, pairs, n_pairs, params, clamp, laws, history, sizes):
    """Add the forces of the touching pairs among the first ``n_pairs`` rows of ``pairs`` to
    force, torque and contacts (+1 per touching pair); returns the largest pair overlap [m].
    Row p of ``history.pair`` is the history of row p of ``pairs`` (reset when apart).  A metered
    shell adds the energy the pairs dissipated to ``history.shell[M_PAIR_DISSIPATION]``.
    """
    radius = params[P_RADIUS_MAX]
    c = pair_constants(params)
    pair_history = history.pair
    largest = 0.0
    lost = 0.0
    for p in range(n_pairs):
        i = np.uint64(pairs[p, 0])  # unsigned: indexing needs no negative-index wrap-around
        j = np.uint64(pairs[p, 1])
        dx = pos[j, 0] - pos[i, 0]
        dy = pos[j, 1] - pos[i, 1]
        dist_sq = dx * dx + dy * dy
        radius_sum, r_i, r_j = pair_geometry(sizes, radius, i, j)
        if dist_sq >= radius_sum * radius_sum:
            if keeps_history(laws):
                pair_history[p, H_SHEAR], pair_history[p, H_SLIDING], pair_history[p, H_ROLLING] = 0.0, 0.0, 0.0
            continue
        if keeps_history(laws):
            shear, sliding, moment = pair_history[p, H_SHEAR], pair_history[p, H_SLIDING], pair_history[p, H_ROLLING]
        else:
            shear, sliding, moment = 0.0, 0.0, 0.0
        c_ij, damping = pair_contact_constants(laws.normal, sizes, c, i, j, r_i, r_j)
        fx, fy, tq_i, tq_j, overlap, shear, sliding, moment, pair_lost = pair_contact(
            dx, dy, dist_sq, vel[i, 0] - vel[j, 0], vel[i, 1] - vel[j, 1],
            surface_speed(sizes, spin[i], spin[j], r_i, r_j), spin[i] - spin[j], radius_sum, r_i, r_j, c_ij,
            damping, clamp, laws, shear, sliding, moment)
        lost += pair_lost  # a metered shell's: the energy the pair contacts dissipated (0 otherwise)
        if keeps_history(laws):
            pair_history[p, H_SHEAR], pair_history[p, H_SLIDING], pair_history[p, H_ROLLING] = shear, sliding, moment
        force[i, 0] += fx
        force[i, 1] += fy
        force[j, 0] -= fx
        force[j, 1] -= fy
        torque[i] += tq_i
        torque[j] += tq_j
        contacts[i] += 1
        contacts[j] += 1
        if overlap > largest:
            largest = overlap
    if metered(laws.shell):
        history.shell[M_PAIR_DISSIPATION] += lost
    return largest


@kernel(inline="always", error_model="numpy")
def many_forces(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, clamp,
                wall_speed, gravity_force, wall_omega, laws, history, sizes):
    """Gravity, wall and pair forces on every particle; returns the largest overlap [m].

    Pairs come from the neighbour list: every pair that can touch before the next rebuild.
    ``wall_omega`` is Omega(t) (the rolling laws' wall rate), ``history`` a ``ContactHistory``
    (advanced here if the laws keep one).
    """
    largest = wall_forces(pos, vel, spin, force, torque, wall_normal, contacts, params, clamp, wall_speed,
                          gravity_force, wall_omega, laws, history, sizes)
    pair_largest = pair_forces(pos, vel, spin, force, torque, contacts, pairs, n_pairs, params, clamp, laws, history,
                               sizes)
    if pair_largest > largest:
        largest = pair_largest
    return largest


# --------------------------------------------------------------------------- integrator
#: What a step reads of the parameters, read once before a time loop (``step_constants``).
StepConstants = namedtuple("StepConstants", (
    "dt", "radius", "drum_radius", "half_dt_inv_mass", "half_dt_inv_inertia", "gravity_force", "profile",
    "half_skin_sq", "wall_speed_radius"))


@kernel(inline="always")
def step_constants(params):
    """The ``StepConstants`` of ``params``: dt, r, R_drum, dt/2m, dt/2I, m g, the drum profile
    (``drum_profile``), the square of half the neighbour-list skin (the move that triggers a
    rebuild) and the wall speed's radius."""
    dt = params[P_DT]
    skin = NEIGHBOUR_SKIN * params[P_RADIUS_MAX]
    return StepConstants(dt, params[P_RADIUS_MAX], params[P_DRUM_RADIUS], 0.5 * dt * params[P_INV_MASS],
                         0.5 * dt * params[P_INV_INERTIA], params[P_GRAVITY] / params[P_INV_MASS],
                         drum_profile(params), 0.25 * skin * skin, params[P_WALL_SPEED_RADIUS])


@kernel(inline="always")
def drum_profile(params):
    """The ``DrumProfile`` of ``params``."""
    return DrumProfile(params[P_OMEGA_START], params[P_OMEGA], params[P_OMEGA_END], params[P_HOLD_TIME],
                       params[P_SPIN_UP_TIME], params[P_RAMP_END])


@kernel(inline="always")
def wall_omega_at(step, c):
    """Omega(t) of the wall [rad/s] after ``step`` steps."""
    return drum_omega(step * c.dt, c.profile)


@kernel(inline="always")
def neighbour_reach(radius):
    """The neighbour list's reach [m] for particles of (largest) radius ``radius``: two radii
    and the skin."""
    return 2.0 * radius + NEIGHBOUR_SKIN * radius


@kernel(inline="always")
def list_neighbours(pos, params, pairs, grid, reference):
    """Build the neighbour list of ``pos`` into ``pairs``, by the cell list if ``grid`` is its
    workspace (more than one entry), else by testing all pairs, and copy ``pos`` to
    ``reference``; returns the number of pairs found (more than the rows: it overflowed)."""
    n_pairs = find_neighbours(pos, neighbour_reach(params[P_RADIUS_MAX]), params[P_DRUM_RADIUS], pairs, grid)
    for i in range(pos.shape[0]):  # not reference[:, :] = pos: that compiles its shape check's error message
        reference[i, 0] = pos[i, 0]
        reference[i, 1] = pos[i, 1]
    return n_pairs


@kernel(inline="always")
def at_rest(params):
    """``params`` with dt = 0, for the forces of the start state: a step of zero length moves
    nothing, Omega is that of t = 0, and the laws that keep a history add no slip to it (as
    LAMMPS's setup computes the first forces without updating the contact history)."""
    frozen = params.copy()
    frozen[P_DT] = 0.0
    return frozen


@kernel(inline="always")
def start_many(pos, vel, spin, params, iparams, clamp, laws, sizes, work):
    """The start of ``integrate`` for N particles: the neighbour list (``list_neighbours``) and the
    start's forces (``many_forces``, the pairs included) in the ``Workspace`` ``work``, taken
    ``at_rest``: no contact has slipped or rolled yet.

    Parameters
    ----------
    pos, vel : (N, 2) float64
        The start state [m], [m/s] (not changed).
    spin : (N,) float64
        Spins [rad/s].
    params, iparams : (N_FLOAT_PARAMS,) float64, (N_INT_PARAMS,) int64
        The parameter slots (``P_*``, ``I_*``).
    clamp : bool
        Whether normal forces are clamped at 0.
    laws : ContactLaws
        The contact laws (they pick the compiled code).
    sizes : Monodisperse or Polydisperse
        Equal or unequal particles.
    work : Workspace
        Receives the forces, torques, wall forces, contact flags and the pair list.

    Returns
    -------
    (int, float)
        Number of pairs found, largest overlap [m].
    """
    n_pairs = list_neighbours(pos, params, work.pairs, work.grid, work.reference)
    start_omega = wall_omega_at(0, step_constants(params))
    overlap = many_forces(pos, vel, spin, work.force, work.torque, work.wall_normal, work.contacts, work.pairs,
                          min(n_pairs, work.pairs.shape[0]), at_rest(params), clamp,
                          start_omega * params[P_WALL_SPEED_RADIUS],
                          params[P_GRAVITY] / params[P_INV_MASS], start_omega, laws, work.history, sizes)
    return n_pairs, overflow_overlap(overlap, n_pairs, work.pairs, pos, params, sizes)


@kernel(inline="always")
def start_one(pos, vel, spin, params, iparams, clamp, laws, sizes, work):
    """``start_many`` of one particle: the start's wall force in ``work``, whose list has no rows.

    A step of zero length of ``advance_one`` (``at_rest``: its kicks and drift add zeros to a
    state whose force and torque are zero) gives the force ``wall_forces`` would, from code the
    time loop compiles anyway: the one-particle path compiles the wall contact once, not twice,
    and none of the pair search.  Arguments and returns as ``start_many`` (N = 1).
    """
    # int64 step counts, not literals: the signature the time loop calls (else a second compile)
    overlap = advance_one(pos, vel, spin, work.force, work.torque, work.wall_normal, work.contacts, at_rest(params),
                          iparams[I_ROTATING] != 0, clamp, np.int64(0), np.int64(1), laws, work.history)
    return 0, overlap


@kernel(inline="always")
def kick(vx, vy, w, fx, fy, tq, half_dt_inv_mass, half_dt_inv_inertia, rotating):
    """Half a kick of one particle: v += F dt/2m, and w += T dt/2I if ``rotating``."""
    vx += half_dt_inv_mass * fx
    vy += half_dt_inv_mass * fy
    if rotating:
        w += half_dt_inv_inertia * tq
    return vx, vy, w


@kernel(inline="always")
def drift(x, y, vx, vy, c):
    """A drift of one particle: x += v dt."""
    return x + c.dt * vx, y + c.dt * vy


@kernel()
def advance_one(pos, vel, spin, force, torque, wall_normal, contacts, params, rotating, clamp, step, n_steps, laws,
                history):
    """``n_steps`` steps of one particle (no pair search), its state held in registers.

    The step of ``advance_many`` for N = 1 without pairs, of the same helpers (``kick``,
    ``drift``, ``wall_contact``).  Spin is integrated only for a rotating particle.  The wall
    contact's history (``history.wall[0]``) is held in registers too, if the laws keep one, and
    so are a lifted shell's lifter contact (row 1, the lifters at the step's drum angle) and a
    metered shell's sums (added to ``history.shell`` at the end, ``add_to_meter``).

    Parameters
    ----------
    pos, vel : (1, 2) float64
        The state [m], [m/s], advanced in place.
    spin : (1,) float64
        The spin [rad/s], advanced in place.
    force : (1, 2) float64
        The force [N] at the start of the steps (of the last step's end), updated.
    torque, wall_normal : (1,) float64
        Torque [N m] and wall normal force [N], updated likewise.
    contacts : (1,) int32
        1 while the particle touches the wall, else 0.
    params : (N_FLOAT_PARAMS,) float64
        The ``P_*`` slots.
    rotating, clamp : bool
        Whether the particle spins; whether f_n is clamped at 0.
    step : int
        The index of the first step (the drum's speed is taken at its time).
    n_steps : int
        Steps to take.
    laws : ContactLaws
        The contact laws.
    history : ContactHistory
        The contact history (``history.wall`` (1 or 2, H) float64), updated if the laws keep one;
        ``history.shell`` the shell's meter.

    Returns
    -------
    float
        The largest wall overlap over the steps [m].
    """
    c = step_constants(params)
    cw = wall_constants(params)
    x, y, vx, vy, w = pos[0, 0], pos[0, 1], vel[0, 0], vel[0, 1], spin[0]
    fx, fy, tq = force[0, 0], force[0, 1], torque[0]
    f_n = wall_normal[0]
    wall_history = history.wall
    if keeps_history(laws):
        shear, sliding, moment = wall_history[0, H_SHEAR], wall_history[0, H_SLIDING], wall_history[0, H_ROLLING]
    else:
        shear, sliding, moment = 0.0, 0.0, 0.0
    lifters = lifter_geometry(params, 0.0) if lifted(laws.shell) else NO_LIFTERS
    if lifted(laws.shell) and keeps_history(laws):
        l_shear, l_sliding, l_moment = wall_history[1, H_SHEAR], wall_history[1, H_SLIDING], wall_history[1, H_ROLLING]
    else:
        l_shear, l_sliding, l_moment = 0.0, 0.0, 0.0
    lifter_overlap = 0.0
    time_sum, work_sum, torque_sum, lost_sum, moment_sum = 0.0, 0.0, 0.0, 0.0, 0.0
    overlap = 0.0
    largest = 0.0
    for s in range(step + 1, step + n_steps + 1):
        vx, vy, w = kick(vx, vy, w, fx, fy, tq, c.half_dt_inv_mass, c.half_dt_inv_inertia, rotating)
        x, y = drift(x, y, vx, vy, c)
        wall_omega = wall_omega_at(s, c)
        wall_speed = wall_omega * c.wall_speed_radius
        fx, fy, tq, f_n, overlap, shear, sliding, moment, f_s, wall_lost = wall_contact(
            x, y, vx, vy, w, c.radius, c.drum_radius, cw, cw.damping, clamp, wall_speed, wall_omega, laws, shear,
            sliding, moment)
        if metered(laws.shell):
            couple = tq - c.radius * f_s
            time_sum += c.dt
            work_sum += (f_s * wall_speed + couple * wall_omega) * c.dt
            torque_sum += (c.drum_radius * f_s + couple) * c.dt
            lost_sum += wall_lost
            moment_sum += c.gravity_force * x * c.dt
        if lifted(laws.shell):
            lfx, lfy, ltq, lifter_torque, lifter_overlap, lifter_lost, l_shear, l_sliding, l_moment = lifter_contact(
                x, y, vx, vy, w, c.radius, cw, cw.damping, clamp, wall_omega, laws,
                turned(lifters, drum_angle(s * c.dt, c.profile)), l_shear, l_sliding, l_moment)
            fx += lfx
            fy += lfy
            tq += ltq
            if lifter_overlap > largest:
                largest = lifter_overlap
            if metered(laws.shell):
                work_sum += lifter_torque * wall_omega * c.dt
                torque_sum += lifter_torque * c.dt
                lost_sum += lifter_lost
        fy -= c.gravity_force
        if overlap > largest:
            largest = overlap
        vx, vy, w = kick(vx, vy, w, fx, fy, tq, c.half_dt_inv_mass, c.half_dt_inv_inertia, rotating)
    pos[0, 0], pos[0, 1], vel[0, 0], vel[0, 1], spin[0] = x, y, vx, vy, w
    force[0, 0], force[0, 1], torque[0] = fx, fy, tq
    wall_normal[0] = f_n
    contacts[0] = (1 if overlap > 0.0 else 0) + (1 if lifter_overlap > 0.0 else 0)
    if keeps_history(laws):
        wall_history[0, H_SHEAR], wall_history[0, H_SLIDING], wall_history[0, H_ROLLING] = shear, sliding, moment
    if lifted(laws.shell) and keeps_history(laws):
        wall_history[1, H_SHEAR], wall_history[1, H_SLIDING], wall_history[1, H_ROLLING] = l_shear, l_sliding, l_moment
    if lifted(laws.shell):
        history.shell[M_ANGLE] = drum_angle((step + n_steps) * c.dt, c.profile)
    if metered(laws.shell):
        add_to_meter(history.shell, time_sum, work_sum, torque_sum, lost_sum, moment_sum)
    return largest


@kernel(error_model="numpy")
def advance_many(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid, params,
                 rotating, clamp, step, n_steps, laws, history, sizes):
    """``n_steps`` steps of N particles with a neighbour list (skin ``NEIGHBOUR_SKIN`` radii).

    The list is rebuilt when some particle has moved half the skin since the last build: by
    the cell list (``build_neighbours_cells``) if ``grid`` is its workspace (more than one
    entry), else by testing all pairs; both give the same rows, and the pairs' history moves
    with them to their new rows if the laws keep one.  Returns (largest overlap [m], number
    of pairs found).  That number exceeds the rows of ``pairs`` only if some pair overlapped
    by more than a radius (``pair_capacity``); the forces then use the rows that fit, and
    ``integrate`` fails the run.

    Parameters
    ----------
    pos, vel : (N, 2) float64
        The state [m], [m/s], advanced in place.
    spin : (N,) float64
        Spins [rad/s], advanced in place (changed only if ``rotating``).
    force : (N, 2) float64
        The forces [N] (contacts and gravity) at the start of the steps (of the last step's end:
        ``start_many``'s or the last call's), updated.
    torque, wall_normal : (N,) float64
        Torques [N m] and the wall contacts' normal forces [N], updated likewise.
    contacts : (N,) int32
        Each particle's contacts at the last step: 1 if it touches the wall (and 1 for a lifter of a
        lifted shell), plus 1 per touching pair.
    pairs : (M, 2) int64
        The neighbour list (``list_neighbours``; M = ``pair_capacity`` rows): rows (i, j), i < j, sorted
        by (i, j); rebuilt in place.
    n_pairs : int
        Pairs found by the list's last build (> M: it overflowed).
    reference : (N, 2) float64
        The positions at the list's last build [m], updated at each rebuild.
    grid : (side^2 + 1 + 2 N,) or (1,) int64
        The cell list's workspace (``build_neighbours_cells``), or one entry to test all pairs.
    params, rotating, clamp, step, n_steps, laws
        As ``advance_one``.
    history : ContactHistory
        ``wall`` (N, N_HISTORY) float64 (a lifted shell (2 N, N_HISTORY): row N + i is particle i's
        lifter contact) and ``pair`` (M, N_HISTORY) float64, row-aligned with ``pairs``, updated if the
        laws keep one; ``old_pairs``, ``old_pair`` the rebuild's work space; ``shell`` (N_SHELL,)
        float64, the lifters' angle and the meter (``M_*``).
    sizes : Monodisperse or Polydisperse
        Equal or unequal particles (a ``Polydisperse``'s arrays (N,) float64, by particle index).

    Returns
    -------
    (float, int)
        The largest overlap over the steps (wall, lifter or pair) [m], number of pairs found.
    """
    n = pos.shape[0]
    c = step_constants(params)
    reach = neighbour_reach(c.radius)
    capacity = pairs.shape[0]
    largest = 0.0
    for s in range(step + 1, step + n_steps + 1):
        moved = 0.0
        for i in range(n):
            half_dt_inv_mass, half_dt_inv_inertia = kick_rates(sizes, c, i)
            vel[i, 0], vel[i, 1], spin[i] = kick(vel[i, 0], vel[i, 1], spin[i], force[i, 0], force[i, 1], torque[i],
                                                 half_dt_inv_mass, half_dt_inv_inertia, rotating)
            pos[i, 0], pos[i, 1] = drift(pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], c)
            ddx = pos[i, 0] - reference[i, 0]
            ddy = pos[i, 1] - reference[i, 1]
            if ddx * ddx + ddy * ddy > moved:
                moved = ddx * ddx + ddy * ddy
        if moved > c.half_skin_sq:
            if keeps_history(laws):
                n_pairs = rebuild_keeping_history(pos, reach, c.drum_radius, pairs, n_pairs, grid, history)
            else:
                n_pairs = find_neighbours(pos, reach, c.drum_radius, pairs, grid)
            for i in range(n):  # not reference[:, :] = pos: that compiles its shape check's error message
                reference[i, 0] = pos[i, 0]
                reference[i, 1] = pos[i, 1]
        wall_omega = wall_omega_at(s, c)
        if lifted(laws.shell):  # the lifters stand where the drum has turned them at this step
            history.shell[M_ANGLE] = drum_angle(s * c.dt, c.profile)
        overlap = many_forces(pos, vel, spin, force, torque, wall_normal, contacts, pairs, min(n_pairs, capacity),
                              params, clamp, wall_omega * c.wall_speed_radius, c.gravity_force, wall_omega, laws,
                              history, sizes)
        if overlap > largest:
            largest = overlap
        for i in range(n):
            half_dt_inv_mass, half_dt_inv_inertia = kick_rates(sizes, c, i)
            vel[i, 0], vel[i, 1], spin[i] = kick(vel[i, 0], vel[i, 1], spin[i], force[i, 0], force[i, 1], torque[i],
                                                 half_dt_inv_mass, half_dt_inv_inertia, rotating)
    return largest, n_pairs


# --------------------------------------------------------------------------- the bed path
# A bed (N >= ``CELL_LIST_MIN_COUNT``: ``engine.step_path``) steps in a layout of its own, ``Bed``:
# the particles in cell order, re-sorted at every rebuild of the neighbour list, their state one
# row of ``body`` per particle, and the forces of a step in two passes, one over the listed pairs
# and one over the particles.  ``Bed.order`` maps a slot to the particle it holds (the index of
# pos, vel, ... and of the sizes' arrays); the run's arrays stay in the particles' order, copied
# in and out at each call.
#
# Each particle's force adds up in the order of ``advance_many`` (its wall contact, then its pairs
# in the order of the partner's index), so the two paths give the same bits.  A row of the list
# is the pair (i, j), i < j as particles, as in ``advance_many``'s list, so its contact comes from
# the same numbers by the same arithmetic.  ``bed_rows`` computes the contact of every listed row,
# once: it gathers the two particles' state into ``row_in``, then a loop of arithmetic alone over
# contiguous arrays (vectorised) writes what the pair adds to each partner into ``row_out``: the
# force, or -0.0 where the pair does not touch (x + -0.0 is x, to the bit, also for x = +-0: no
# branch, no select).  ``bed_particles`` then sums each particle's forces: the wall, then its rows
# (``entries``: each the place of what the row adds to it, sorted by the partner's index), kicks
# and drifts it.  No particle's sum depends on another's, nor a row's contact on another row: the
# passes split into ranges of particles and of rows over threads (``advance_bed_threads``),
# race-free and with the same bits for any number of them.

# columns of ``Bed.body``, one row per slot
B_X = 0  # [m]
B_Y = 1
B_VX = 2  # [m/s]
B_VY = 3
B_SPIN = 4  # [rad/s]
B_FX = 5  # [N]
B_FY = 6
B_TORQUE = 7  # [N m]
N_BODY = 8

# rows of ``Bed.row_in``: what ``bed_rows`` gathers of a block of listed pairs (i, j)
R_DX = 0  # x_j - x_i [m]
R_DY = 1
R_DVX = 2  # v_i - v_j [m/s]
R_DVY = 3
R_SPIN_SPEED = 4  # w_i r_i + w_j r_j (``surface_speed``) [m/s]
R_SPIN_DIFF = 5  # w_i - w_j [rad/s]
R_BLOCK_OVERLAP = 6  # the pair's overlap if it touches and overlaps, else 0.0 [m]
N_ROW_IN = 7
#: Rows ``bed_rows`` gathers and computes at a time: its ``row_in`` stays in the L1 cache.
ROW_BLOCK = 256

# rows of ``Bed.row_out``: what a listed pair (i, j) adds to i and to j (-0.0 where it does not touch)
R_FX_I = 0  # force of j on i [N]
R_FY_I = 1
R_TORQUE_I = 2  # torque on i [N m]
R_FX_J = 3  # force of i on j: j's block is i's shifted by ROW_SIDE rows
R_FY_J = 4
R_TORQUE_J = 5
R_TOUCHING = 6  # 1.0 if the pair touches, else 0.0
R_LOST = 7  # the energy the pair dissipated this step [J] (a metered shell's; not written otherwise)
N_ROW_OUT = 8
ROW_SIDE = R_FX_J - R_FX_I

#: A centre closer to the drum's axis than sqrt(this) (R_drum - r) is off the wall for certain, rounding
#: included (the overlap is |x| + r - R_drum): ``bed_particles`` skips the wall contact's arithmetic there.
WALL_CLEAR = 1.0 - 1e-9

# columns of ``Bed.chunk_meter``: a metered shell's sums of a step over one chunk of a pass (``wall_forces``'
# and ``pair_forces``' sums, which ``advance_bed_steps`` adds to ``history.shell`` chunk by chunk)
CM_WORK = 0  # the shell's power [W]
CM_TORQUE = 1  # its torque about the axis [N m]
CM_WALL_LOST = 2  # the energy its contacts dissipated [J]
CM_MOMENT = 3  # sum m_i g x_i [N m]
CM_PAIR_LOST = 4  # the energy the pair contacts dissipated [J]
N_CHUNK_METER = 5

# slots of ``Bed.state`` (int64)
BS_READY = 0  # 1 once the layout holds the run's particles (the first call of a run builds it)
BS_REBUILDS = 1  # rebuilds of the list so far
N_BED_STATE = 2

#: The layout of a bed's time loop (``advance_bed``), made by ``engine.bed_layout`` (empty for the
#: other paths) and kept between the loop's calls.  Per slot: ``order`` (N,) int64, the particle
#: it holds; ``slot`` (N,), the inverse; ``body`` (N, N_BODY), its state; ``reference`` (N, 2), its
#: position at the last rebuild; ``wall_normal`` (N,) and ``contacts`` (N,) int32 of the last step
#: (``contacts`` only at a call's last step: nothing reads it in between); ``out_start`` (N + 1,):
#: its rows as i are ``out_start[s]`` to ``out_start[s + 1]`` (``rows`` are grouped by the slot of i,
#: each group sorted by j); ``entry_start`` (N + 1,) and ``entries`` (2 M,): its rows as i or j,
#: ``entries[entry_start[s]:entry_start[s + 1]]``, sorted by the partner's particle index, each the
#: place in ``row_out`` (flat) of the force the row adds to it.  Per row of the list (M =
#: ``pair_capacity`` rows): ``rows`` (M, 2) int64, the pair (i, j) as slots (``Workspace.pairs``
#: holds the same pairs as particles, and ``ContactHistory.pair`` their history, row for row);
#: ``row_out`` (N_ROW_OUT, M).  Work space: ``row_in`` (chunks, N_ROW_IN, ROW_BLOCK), ``scratch_body`` (N, N_BODY),
#: ``cells`` (the cell list's: cells + 1 + 2 N), ``scratch`` (N + 1 + M) int64.  Per chunk of a pass
#: (one per thread): ``chunk_moved`` int64, ``chunk_largest`` float64, ``chunk_meter`` (chunks,
#: N_CHUNK_METER).  ``state`` (N_BED_STATE,).
Bed = namedtuple("Bed", (
    "order", "slot", "body", "reference", "wall_normal", "contacts", "out_start", "entry_start", "entries", "rows",
    "row_in", "row_out", "scratch_body", "cells", "scratch", "chunk_moved", "chunk_largest", "chunk_meter", "state"))


def flat_laws(laws):
    """The ``ContactLaws`` of a smooth shell as six types without a tuple inside (the shell's meter
    last; ``joined_laws`` puts them together again):
    numba's threads (the body of a ``prange`` loop) take no tuple of tuples, the laws, as an argument.
    (In Python too, for callers of ``advance_bed``.)"""
    meter = laws.shell.meter
    if isinstance(laws.tangential, SpringShear):
        return laws.normal, laws.tangential.stiffness, laws.tangential.slip, laws.rolling, laws.load, meter
    return laws.normal, laws.tangential, laws.tangential, laws.rolling, laws.load, meter


@overload(flat_laws, inline="always")
def _flat_laws(laws):
    if laws.types[1].instance_class is SpringShear:
        return lambda laws: (laws.normal, laws.tangential.stiffness, laws.tangential.slip, laws.rolling, laws.load,
                             laws.shell.meter)
    return lambda laws: (laws.normal, laws.tangential, laws.tangential, laws.rolling, laws.load, laws.shell.meter)


def joined_laws(normal, stiffness, slip, rolling, load, meter):
    """The ``ContactLaws`` of ``flat_laws``' six types: a smooth shell (the bed path's), metered or not."""
    raise NotImplementedError("a kernel law: call it from a jitted kernel")


@overload(joined_laws, inline="always")
def _joined_laws(normal, stiffness, slip, rolling, load, meter):
    if stiffness.instance_class is ViscousShear:
        return lambda normal, stiffness, slip, rolling, load, meter: ContactLaws(
            normal, stiffness, rolling, load, Shell(SmoothShell(), meter))
    return lambda normal, stiffness, slip, rolling, load, meter: ContactLaws(
        normal, SpringShear(stiffness, slip), rolling, load, Shell(SmoothShell(), meter))


@kernel(inline="always")
def bed_resort(bed, n, drum_radius, side):
    """Put the slots into cell order (``bucket_by_cell`` of their positions; each cell keeps its
    slots' order): their ``body`` rows, ``order`` and ``slot`` move with them.  Leaves the cells'
    slot ranges in ``bed.cells[:cells + 1]`` and each slot's cell in ``bed.cells[cells + 1 + n:]``."""
    n_cells = side * side
    starts = bed.cells[:n_cells + 1]
    moved_from = bed.cells[n_cells + 1:n_cells + 1 + n]
    cell_of = bed.cells[n_cells + 1 + n:n_cells + 1 + 2 * n]
    body, scratch, order = bed.body, bed.scratch_body, bed.order
    bucket_by_cell(body, drum_radius, side, starts, moved_from, cell_of)
    carried = bed.scratch[:n]
    for s in range(n):
        old = moved_from[s]
        for f in range(N_BODY):
            scratch[s, f] = body[old, f]
        carried[s] = order[old]
    for s in range(n):
        for f in range(N_BODY):
            body[s, f] = scratch[s, f]
        order[s] = carried[s]
        bed.slot[carried[s]] = s
    for cell in range(n_cells):  # each slot's cell, now that the slots are in cell order
        for s in range(starts[cell], starts[cell + 1]):
            cell_of[s] = cell


@kernel(inline="always", error_model="numpy")
def bed_search(bed, found, n, side, reach):
    """The pairs of slots closer than ``reach`` (``bed_resort`` done) into ``found`` (M, 2), each as
    (i, j) by particle index; returns their number, beyond the rows if they did not fit (the rows
    beyond are dropped).  Each pair once: a slot's partners in its own cell come after it, and
    the other cells searched are the four of the 3 x 3 around it that come later."""
    n_cells = side * side
    starts = bed.cells[:n_cells + 1]
    cell_of = bed.cells[n_cells + 1 + n:n_cells + 1 + 2 * n]
    body, order = bed.body, bed.order
    reach_sq = reach * reach
    capacity = found.shape[0]
    count = 0
    for a in range(n):
        cell = cell_of[a]
        cx = cell % side
        cy = cell // side
        for k in range(5):  # this cell (from a + 1 on), then (+1, 0), (-1, +1), (0, +1), (+1, +1)
            gx = cx + (0 if k == 0 else (1 if k == 1 else k - 3))
            gy = cy + (0 if k < 2 else 1)
            if gx < 0 or gx >= side or gy >= side:
                continue
            other = gy * side + gx
            first = a + 1 if k == 0 else starts[other]
            for b in range(first, starts[other + 1]):
                dx = body[b, B_X] - body[a, B_X]
                dy = body[b, B_Y] - body[a, B_Y]
                if dx * dx + dy * dy < reach_sq:
                    if count < capacity:
                        lower = order[a] < order[b]
                        found[count, 0] = a if lower else b
                        found[count, 1] = b if lower else a
                    count += 1
    return count


@kernel(inline="always")
def bed_sort_rows(bed, found, pairs, n, count):
    """The ``count`` pairs of slots ``found`` into ``bed.rows``, grouped by the slot of i (a counting
    sort; ``out_start``), each group sorted by j's particle index, and as particles into ``pairs``;
    then each slot's ``entries``: its rows as j, sorted by i's particle index, then its rows as i
    (the order in which ``pair_forces`` adds a particle's pairs to it)."""
    rows, order = bed.rows, bed.order
    out_start, entry_start, entries = bed.out_start, bed.entry_start, bed.entries
    capacity = rows.shape[0]
    cursor = bed.scratch[:n]
    for s in range(n + 1):
        out_start[s] = 0
        entry_start[s] = 0
    for r in range(count):
        out_start[found[r, 0] + 1] += 1
        entry_start[found[r, 0] + 1] += 1
        entry_start[found[r, 1] + 1] += 1
    for s in range(n):
        out_start[s + 1] += out_start[s]
        entry_start[s + 1] += entry_start[s]
        cursor[s] = out_start[s]
    for r in range(count):
        s = found[r, 0]
        rows[cursor[s], 0] = s
        rows[cursor[s], 1] = found[r, 1]
        cursor[s] += 1
    for s in range(n):  # insertion sorts: a handful of rows per slot
        for a in range(out_start[s] + 1, out_start[s + 1]):
            j = rows[a, 1]
            b = a - 1
            while b >= out_start[s] and order[rows[b, 1]] > order[j]:
                rows[b + 1, 1] = rows[b, 1]
                b -= 1
            rows[b + 1, 1] = j
        cursor[s] = entry_start[s]
    for r in range(count):  # rows as j first, in the order of the rows ...
        pairs[r, 0] = order[rows[r, 0]]
        pairs[r, 1] = order[rows[r, 1]]
        s = rows[r, 1]
        entries[cursor[s]] = ROW_SIDE * capacity + r
        cursor[s] += 1
    for s in range(n):  # ... sorted by i; then the rows as i
        first = entry_start[s]
        for a in range(first + 1, cursor[s]):
            code = entries[a]
            b = a - 1
            while b >= first and pairs[entries[b] - ROW_SIDE * capacity, 0] > pairs[code - ROW_SIDE * capacity, 0]:
                entries[b + 1] = entries[b]
                b -= 1
            entries[b + 1] = code
        for r in range(out_start[s], out_start[s + 1]):
            entries[cursor[s]] = r
            cursor[s] += 1


@kernel(inline="always")
def rank_by_pair(pairs, count, n, starts, ranked):
    """The rows ``0`` to ``count`` of ``pairs`` (i, j) sorted by (i, j) into ``ranked`` (their indices):
    a counting sort by i (``starts`` (n + 1,): the first of each i's rows in ``ranked``), then an
    insertion sort by j within each i (a handful)."""
    for i in range(n + 1):
        starts[i] = 0
    for q in range(count):
        starts[pairs[q, 0] + 1] += 1
    for i in range(n):
        starts[i + 1] += starts[i]
    for q in range(count):  # starts[i] ends at the start of i + 1: shifted back below
        i = pairs[q, 0]
        ranked[starts[i]] = q
        starts[i] += 1
    for i in range(n, 0, -1):
        starts[i] = starts[i - 1]
    starts[0] = 0
    for i in range(n):
        for a in range(starts[i] + 1, starts[i + 1]):
            q = ranked[a]
            b = a - 1
            while b >= starts[i] and pairs[ranked[b], 1] > pairs[q, 1]:
                ranked[b + 1] = ranked[b]
                b -= 1
            ranked[b + 1] = q


@kernel(inline="always")
def bed_carry_history(bed, history, n, n_old, count):
    """Move each pair's history from its row in the old list (``history.old_pairs``, ``old_pair``,
    ``n_old`` rows in any order) to its row in the new one (``history.pair``, rows of ``bed.rows``);
    pairs new to the list, and the rows beyond it, start from zero.

    The old rows are sorted by (i, j) (``rank_by_pair``), the new ones are so within each slot's
    group (``bed_sort_rows``): one merge per particle."""
    old_pairs, old, current = history.old_pairs, history.old_pair, history.pair
    starts = bed.scratch[:n + 1]
    ranked = bed.scratch[n + 1:n + 1 + n_old]
    rank_by_pair(old_pairs, n_old, n, starts, ranked)
    for r in range(max(count, n_old)):
        for h in range(N_HISTORY):
            current[r, h] = 0.0
    for i in range(n):
        s = bed.slot[i]
        a = starts[i]
        for r in range(bed.out_start[s], bed.out_start[s + 1]):
            j = bed.order[bed.rows[r, 1]]
            while a < starts[i + 1] and old_pairs[ranked[a], 1] < j:
                a += 1
            if a < starts[i + 1] and old_pairs[ranked[a], 1] == j:
                for h in range(N_HISTORY):
                    current[r, h] = old[ranked[a], h]


@kernel(error_model="numpy")
def bed_rebuild(bed, pairs, n_pairs, history, params, laws):
    """Rebuild a bed's neighbour list at the slots' positions: re-sort the slots into cell order
    (``bed_resort``), list the pairs (``bed_search``, into ``pairs`` as its work space) and sort them
    (``bed_sort_rows``), carry the pairs' history (``bed_carry_history``) if the laws keep one, and
    take the positions as the reference; returns the number of pairs found (beyond the rows: the
    list overflowed).  ``n_pairs``: the rows of the list it replaces (``pairs``, ``history.pair``).

    Parameters
    ----------
    bed : Bed
        The layout, its slots' positions in ``body[:, B_X]``, ``body[:, B_Y]`` [m]; re-sorted and
        its list (``rows``, ``out_start``, ``entry_start``, ``entries``) and ``reference`` rebuilt in
        place, ``state[BS_REBUILDS]`` counted.
    pairs : (M, 2) int64
        In: the old list as particles, rows (i, j), i < j, in any order; out: the new one, row for row
        with ``bed.rows`` (M = ``bed.rows.shape[0]``).
    n_pairs : int
        Pairs of the old list as found (only its first M rows are read if more).
    history : ContactHistory
        ``pair`` (M, N_HISTORY) float64, row-aligned with ``pairs``: moved to the new rows if the laws
        keep one (``old_pairs``, ``old_pair`` the work space); untouched otherwise.
    params : (N_FLOAT_PARAMS,) float64
        The ``P_*`` slots; read are ``P_RADIUS_MAX`` (the list's reach, ``neighbour_reach``) and
        ``P_DRUM_RADIUS``.
    laws : ContactLaws
        The contact laws: whether they keep a history.

    Returns
    -------
    int
        Number of pairs found (> M: the list overflowed).
    """
    n = bed.body.shape[0]
    capacity = bed.rows.shape[0]
    radius, drum_radius = params[P_RADIUS_MAX], params[P_DRUM_RADIUS]
    reach = neighbour_reach(radius)
    side = cell_grid_size(drum_radius, reach)
    n_old = min(n_pairs, capacity)
    if keeps_history(laws):
        for q in range(n_old):
            history.old_pairs[q, 0] = pairs[q, 0]
            history.old_pairs[q, 1] = pairs[q, 1]
            for h in range(N_HISTORY):
                history.old_pair[q, h] = history.pair[q, h]
    bed_resort(bed, n, drum_radius, side)
    found = bed_search(bed, pairs, n, side, reach)
    count = min(found, capacity)
    bed_sort_rows(bed, pairs, pairs, n, count)
    if keeps_history(laws):
        bed_carry_history(bed, history, n, n_old, count)
    for s in range(n):
        bed.reference[s, 0] = bed.body[s, B_X]
        bed.reference[s, 1] = bed.body[s, B_Y]
    bed.state[BS_REBUILDS] += 1
    return found


@kernel(inline="always")
def bed_load(bed, pos, vel, spin, force, torque):
    """The run's arrays (particle order) into the slots' ``body``."""
    order, body = bed.order, bed.body
    for s in range(body.shape[0]):
        i = order[s]
        body[s, B_X] = pos[i, 0]
        body[s, B_Y] = pos[i, 1]
        body[s, B_VX] = vel[i, 0]
        body[s, B_VY] = vel[i, 1]
        body[s, B_SPIN] = spin[i]
        body[s, B_FX] = force[i, 0]
        body[s, B_FY] = force[i, 1]
        body[s, B_TORQUE] = torque[i]


@kernel(inline="always")
def bed_store(bed, pos, vel, spin, force, torque, wall_normal, contacts):
    """The slots' state back into the run's arrays (particle order)."""
    order, body = bed.order, bed.body
    for s in range(body.shape[0]):
        i = order[s]
        pos[i, 0] = body[s, B_X]
        pos[i, 1] = body[s, B_Y]
        vel[i, 0] = body[s, B_VX]
        vel[i, 1] = body[s, B_VY]
        spin[i] = body[s, B_SPIN]
        force[i, 0] = body[s, B_FX]
        force[i, 1] = body[s, B_FY]
        torque[i] = body[s, B_TORQUE]
        wall_normal[i] = bed.wall_normal[s]
        contacts[i] = bed.contacts[s]


@kernel(error_model="numpy")
def bed_rows(bed, pairs, history, lo, hi, params, clamp, normal, stiffness, slip, rolling, load, meter, sizes, chunk):
    """The contacts of listed rows ``lo`` to ``hi`` into ``bed.row_out`` (and their history, reset
    where apart), ``ROW_BLOCK`` rows at a time in the block of ``bed.row_in`` of chunk ``chunk``;
    returns their largest overlap [m] and, for a metered shell, the energy they dissipated [J] (else
    0).  The laws: ``flat_laws``."""
    laws = joined_laws(normal, stiffness, slip, rolling, load, meter)
    largest = 0.0
    lost = 0.0
    block = bed.row_in[chunk]
    for first in range(lo, hi, ROW_BLOCK):
        end = min(first + ROW_BLOCK, hi)
        block_largest = bed_row_block(bed, pairs, history, first, end, params, clamp, laws, sizes, block)
        if block_largest > largest:
            largest = block_largest
        if metered(laws.shell):  # summed here, not in the vectorised loop: a float sum there would stop it
            for r in range(first, end):
                lost += bed.row_out[R_LOST, r]
    return largest, lost


@kernel(inline="always", error_model="numpy")
def bed_row_block(bed, pairs, history, lo, hi, params, clamp, laws, sizes, block):
    """``bed_rows`` of rows ``lo`` to ``hi`` (at most ``ROW_BLOCK``), in ``block`` (N_ROW_IN ROW_BLOCK,):
    its row k, ``block[k ROW_BLOCK:(k + 1) ROW_BLOCK]``, holds quantity k of the rows (``R_DX``, ...).

    Two loops: each row's relative state into ``block``, then the contacts, arithmetic alone
    over contiguous arrays (LLVM vectorises it: each quantity is a row of ``block`` or of
    ``row_out``, sliced from ``lo`` so that its indices count from 0 and numba's negative-index
    wrap-around is provably not needed; and the selects are of the forms it can vectorise)."""
    radius = params[P_RADIUS_MAX]
    body, rows, row_out = bed.body, bed.rows[lo:hi], bed.row_out
    # one array, its rows ROW_BLOCK apart: a constant offset from one pointer (numba's arrays have runtime
    # strides, and a pointer per row would not fit the registers of the gathering loop)
    dx_, dy_ = block[R_DX * ROW_BLOCK:], block[R_DY * ROW_BLOCK:]
    dvx_, dvy_ = block[R_DVX * ROW_BLOCK:], block[R_DVY * ROW_BLOCK:]
    spin_speed_, spin_diff_ = block[R_SPIN_SPEED * ROW_BLOCK:], block[R_SPIN_DIFF * ROW_BLOCK:]
    overlap_ = block[R_BLOCK_OVERLAP * ROW_BLOCK:]
    fx_i_, fy_i_, tq_i_ = row_out[R_FX_I, lo:hi], row_out[R_FY_I, lo:hi], row_out[R_TORQUE_I, lo:hi]
    fx_j_, fy_j_, tq_j_ = row_out[R_FX_J, lo:hi], row_out[R_FY_J, lo:hi], row_out[R_TORQUE_J, lo:hi]
    touching_ = row_out[R_TOUCHING, lo:hi]
    lost_ = row_out[R_LOST, lo:hi]
    particles = pairs[lo:hi]
    pair_history = history.pair[lo:hi]
    for q in range(hi - lo):
        a = np.uint64(rows[q, 0])
        b = np.uint64(rows[q, 1])
        _, r_i, r_j = pair_geometry(sizes, radius, particles[q, 0], particles[q, 1])
        block[R_DX * ROW_BLOCK + q] = body[b, B_X] - body[a, B_X]
        block[R_DY * ROW_BLOCK + q] = body[b, B_Y] - body[a, B_Y]
        block[R_DVX * ROW_BLOCK + q] = body[a, B_VX] - body[b, B_VX]
        block[R_DVY * ROW_BLOCK + q] = body[a, B_VY] - body[b, B_VY]
        block[R_SPIN_SPEED * ROW_BLOCK + q] = surface_speed(sizes, body[a, B_SPIN], body[b, B_SPIN], r_i, r_j)
        block[R_SPIN_DIFF * ROW_BLOCK + q] = body[a, B_SPIN] - body[b, B_SPIN]
    c = pair_constants(params)
    for q in range(hi - lo):
        dx = dx_[q]
        dy = dy_[q]
        dist_sq = dx * dx + dy * dy
        radius_sum, r_i, r_j = pair_geometry(sizes, radius, particles[q, 0], particles[q, 1])
        touching = dist_sq < radius_sum * radius_sum
        if keeps_history(laws):
            shear, sliding, moment = pair_history[q, H_SHEAR], pair_history[q, H_SLIDING], pair_history[q, H_ROLLING]
        else:
            shear, sliding, moment = 0.0, 0.0, 0.0
        c_ij, damping = pair_contact_constants(laws.normal, sizes, c, particles[q, 0], particles[q, 1], r_i, r_j)
        fx, fy, tq_i, tq_j, overlap, shear, sliding, moment, lost = pair_contact(
            dx, dy, dist_sq, dvx_[q], dvy_[q], spin_speed_[q], spin_diff_[q], radius_sum, r_i, r_j, c_ij, damping,
            clamp, laws, shear, sliding, moment)
        if metered(laws.shell):
            lost_[q] = lost if touching else 0.0
        if keeps_history(laws):
            pair_history[q, H_SHEAR] = shear if touching else 0.0
            pair_history[q, H_SLIDING] = sliding if touching else 0.0
            pair_history[q, H_ROLLING] = moment if touching else 0.0
        fx_i_[q] = fx if touching else -0.0
        fy_i_[q] = fy if touching else -0.0
        tq_i_[q] = tq_i if touching else -0.0
        fx_j_[q] = -fx if touching else -0.0
        fy_j_[q] = -fy if touching else -0.0
        tq_j_[q] = tq_j if touching else -0.0
        touching_[q] = 1.0 if touching else 0.0
        overlap_[q] = max(overlap if touching else 0.0, 0.0)
    largest = 0.0
    for q in range(hi - lo):
        if overlap_[q] > largest:
            largest = overlap_[q]
    return largest


@kernel(error_model="numpy")
def bed_first_drift(bed, lo, hi, params, rotating, sizes):
    """The first half of a call's first step for slots ``lo`` to ``hi``: kick and drift; returns 1 if
    one of them moved half the skin since the last rebuild, else 0."""
    c = step_constants(params)
    body, order, reference = bed.body, bed.order, bed.reference
    moved = 0
    for slot in range(lo, hi):
        s = np.uint64(slot)  # unsigned, as every index of the bed's loops: no negative-index wrap-around
        half_dt_inv_mass, half_dt_inv_inertia = kick_rates(sizes, c, np.uint64(order[s]))
        vx, vy, w = kick(body[s, B_VX], body[s, B_VY], body[s, B_SPIN], body[s, B_FX], body[s, B_FY],
                         body[s, B_TORQUE], half_dt_inv_mass, half_dt_inv_inertia, rotating)
        x, y = drift(body[s, B_X], body[s, B_Y], vx, vy, c)
        body[s, B_X], body[s, B_Y], body[s, B_VX], body[s, B_VY], body[s, B_SPIN] = x, y, vx, vy, w
        ddx = x - reference[s, 0]
        ddy = y - reference[s, 1]
        moved |= ddx * ddx + ddy * ddy > c.half_skin_sq
    return moved


@kernel(error_model="numpy")
def bed_particles(bed, history, lo, hi, params, clamp, normal, stiffness, slip, rolling, load, meter, sizes, wall_speed,
                  wall_omega, rotating, go_on, chunk):
    """The forces of a step on slots ``lo`` to ``hi`` (the wall contact and gravity, then what each
    slot's rows add to it, by ``entries``) and the kick that ends the step; if ``go_on``, also the
    kick and drift that begin the next, else the forces and the contacts the observers and the
    next call read.  Returns (1 if a slot moved half the skin since the last rebuild, else 0; the
    largest wall overlap [m]).  A metered shell's sums of the step over these slots go to row
    ``chunk`` of ``bed.chunk_meter`` (``wall_forces``' terms).  The laws: ``flat_laws``."""
    laws = joined_laws(normal, stiffness, slip, rolling, load, meter)
    c = step_constants(params)
    radius, drum_radius = params[P_RADIUS_MAX], params[P_DRUM_RADIUS]
    cw = wall_constants(params)
    body, order, reference, row_out = bed.body, bed.order, bed.reference, bed.row_out
    entry_start, entries = bed.entry_start, bed.entries
    flat = row_out.reshape(row_out.size)
    stride = np.uint64(row_out.shape[1])
    side_offset = np.uint64(ROW_SIDE) * stride
    one = np.uint64(1)
    wall_history = history.wall
    moved = 0
    largest = 0.0
    work, axis_torque, lost, moment_of_weight = 0.0, 0.0, 0.0, 0.0
    for slot in range(lo, hi):
        s = np.uint64(slot)  # unsigned, as every index of the bed's loops: no negative-index wrap-around
        i = np.uint64(order[s])
        x, y, vx, vy, w = body[s, B_X], body[s, B_Y], body[s, B_VX], body[s, B_VY], body[s, B_SPIN]
        f_s, wall_lost = 0.0, 0.0
        if keeps_history(laws):
            shear, sliding, moment = wall_history[i, H_SHEAR], wall_history[i, H_SLIDING], wall_history[i, H_ROLLING]
        else:
            shear, sliding, moment = 0.0, 0.0, 0.0
        r_i = radius_of(sizes, radius, i)
        clear = drum_radius - r_i
        if x * x + y * y < WALL_CLEAR * clear * clear:  # surely off the wall: wall_contact's zeros, without its sqrt
            fx, fy, tq, f_n, overlap, shear, sliding, moment = 0.0, 0.0, 0.0, 0.0, -clear, 0.0, 0.0, 0.0
        else:
            c_i, damping = wall_contact_constants(laws.normal, sizes, cw, i, r_i, drum_radius)
            fx, fy, tq, f_n, overlap, shear, sliding, moment, f_s, wall_lost = wall_contact(
                x, y, vx, vy, w, r_i, drum_radius, c_i, damping, clamp, wall_speed, wall_omega, laws, shear, sliding,
                moment)
        if keeps_history(laws):
            wall_history[i, H_SHEAR], wall_history[i, H_SLIDING], wall_history[i, H_ROLLING] = shear, sliding, moment
        weight = weight_of(sizes, c.gravity_force, i)
        if metered(laws.shell):
            couple = tq - r_i * f_s
            axis_torque += drum_radius * f_s + couple
            work += f_s * wall_speed + couple * wall_omega
            lost += wall_lost
            moment_of_weight += weight * x
        fy = fy - weight
        if overlap > largest:
            largest = overlap
        first, end = np.uint64(entry_start[s]), np.uint64(entry_start[s + one])
        for e in range(first, end):  # by the partner's index: the order of pair_forces
            at = np.uint64(entries[e])
            fx += flat[at]
            fy += flat[at + stride]
            tq += flat[at + stride + stride]
        bed.wall_normal[s] = f_n
        half_dt_inv_mass, half_dt_inv_inertia = kick_rates(sizes, c, i)
        vx, vy, w = kick(vx, vy, w, fx, fy, tq, half_dt_inv_mass, half_dt_inv_inertia, rotating)
        if go_on:
            vx, vy, w = kick(vx, vy, w, fx, fy, tq, half_dt_inv_mass, half_dt_inv_inertia, rotating)
            x, y = drift(x, y, vx, vy, c)
            ddx = x - reference[s, 0]
            ddy = y - reference[s, 1]
            moved |= ddx * ddx + ddy * ddy > c.half_skin_sq
        else:  # the call's last step: what the next call and the observers read
            body[s, B_FX], body[s, B_FY], body[s, B_TORQUE] = fx, fy, tq
            touching = 1 if overlap > 0.0 else 0
            for e in range(first, end):
                at = np.uint64(entries[e])
                row = at - side_offset if at >= side_offset else at
                touching += int(flat[np.uint64(R_TOUCHING) * stride + row])
            bed.contacts[s] = touching
        body[s, B_X], body[s, B_Y], body[s, B_VX], body[s, B_VY], body[s, B_SPIN] = x, y, vx, vy, w
    if metered(laws.shell):
        row = bed.chunk_meter[chunk]
        row[CM_WORK], row[CM_TORQUE], row[CM_WALL_LOST], row[CM_MOMENT] = work, axis_torque, lost, moment_of_weight
    return moved, largest


@kernel(inline="always")
def add_chunk_meters(shell, chunk_meter, dt):
    """A step of ``dt`` [s] of a metered shell: its chunks' sums (``Bed.chunk_meter``, in chunk order) into
    its meter (``add_to_meter``, ``M_PAIR_DISSIPATION``), as ``wall_forces`` and ``pair_forces`` add theirs."""
    work, torque, wall_lost, moment, pair_lost = 0.0, 0.0, 0.0, 0.0, 0.0
    for t in range(chunk_meter.shape[0]):
        work += chunk_meter[t, CM_WORK]
        torque += chunk_meter[t, CM_TORQUE]
        wall_lost += chunk_meter[t, CM_WALL_LOST]
        moment += chunk_meter[t, CM_MOMENT]
        pair_lost += chunk_meter[t, CM_PAIR_LOST]
    add_to_meter(shell, dt, work * dt, torque * dt, wall_lost, moment * dt)
    shell[M_PAIR_DISSIPATION] += pair_lost


@kernel(inline="always")
def chunk_range(chunk, n_chunks, count):
    """The first and the end of chunk ``chunk`` of ``n_chunks`` equal parts of ``range(count)``."""
    return chunk * count // n_chunks, (chunk + 1) * count // n_chunks


@kernel(inline="always", error_model="numpy")
def advance_bed_steps(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, rotating, clamp,
                      step, n_steps, normal, stiffness, slip, rolling, load, meter, history, sizes, bed):
    """``advance_bed``'s steps; its passes over chunks (``prange``: threads under ``parallel=True``)."""
    laws = joined_laws(normal, stiffness, slip, rolling, load, meter)
    c = step_constants(params)
    capacity = pairs.shape[0]
    n = pos.shape[0]
    # (not bed.chunk_moved[t] = ... in a prange loop: numba loses what it writes through the tuple there)
    chunk_moved, chunk_largest, chunk_meter = bed.chunk_moved, bed.chunk_largest, bed.chunk_meter
    chunks = chunk_moved.shape[0]
    if bed.state[BS_READY] == 0:  # the run's first call: the slots from the start's list
        for s in range(n):
            bed.order[s] = s
            bed.slot[s] = s
        bed_load(bed, pos, vel, spin, force, torque)
        n_pairs = bed_rebuild(bed, pairs, n_pairs, history, params, laws)
        bed.state[BS_READY] = 1
    else:
        bed_load(bed, pos, vel, spin, force, torque)
    largest = 0.0
    if n_steps <= 0:
        return largest, n_pairs
    for t in prange(chunks):
        lo, hi = chunk_range(t, chunks, n)
        chunk_moved[t] = bed_first_drift(bed, lo, hi, params, rotating, sizes)
        chunk_largest[t] = 0.0
    for s in range(step + 1, step + n_steps + 1):
        moved = 0
        for t in range(chunks):
            moved |= chunk_moved[t]
        if moved:
            n_pairs = bed_rebuild(bed, pairs, n_pairs, history, params, laws)
        count = min(n_pairs, capacity)
        for t in prange(chunks):  # (each chunk keeps its own largest overlap of the call: a prange loop
            lo, hi = chunk_range(t, chunks, count)  # reduces no variable assigned outside it)
            overlap, chunk_meter[t, CM_PAIR_LOST] = bed_rows(
                bed, pairs, history, lo, hi, params, clamp, normal, stiffness, slip, rolling, load, meter, sizes, t)
            chunk_largest[t] = overlap if overlap > chunk_largest[t] else chunk_largest[t]
        wall_omega = wall_omega_at(s, c)
        wall_speed = wall_omega * c.wall_speed_radius
        go_on = s < step + n_steps
        for t in prange(chunks):
            lo, hi = chunk_range(t, chunks, n)
            chunk_moved[t], overlap = bed_particles(
                bed, history, lo, hi, params, clamp, normal, stiffness, slip, rolling, load, meter, sizes, wall_speed,
                wall_omega, rotating, go_on, t)
            chunk_largest[t] = overlap if overlap > chunk_largest[t] else chunk_largest[t]
        if metered(laws.shell):
            add_chunk_meters(history.shell, chunk_meter, c.dt)
    for t in range(chunks):
        if chunk_largest[t] > largest:
            largest = chunk_largest[t]
    bed_store(bed, pos, vel, spin, force, torque, wall_normal, contacts)
    return largest, n_pairs


@kernel(error_model="numpy")
def advance_bed(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, rotating, clamp, step,
                n_steps, normal, stiffness, slip, rolling, load, meter, history, sizes, bed):
    """``advance_many`` of a bed, in its cell-ordered layout ``bed`` (``Bed``): the same steps and the
    same bits, on one thread.  The laws: ``flat_laws``.  Returns (largest overlap [m], number of pairs
    found).

    Parameters
    ----------
    pos, vel, spin, force, torque, wall_normal, contacts
        As ``advance_many`` (a smooth shell: no lifter), in the particles' order: copied into the
        slots at the call's start and back at its end.
    pairs : (M, 2) int64
        The neighbour list as particles, rows (i, j), i < j, row for row with ``bed.rows``: grouped by
        the slot of i, not sorted by (i, j); at a run's first call the start's (``start_many``).
        Rebuilt in place.
    n_pairs : int
        Pairs found by the list's last build (> M: it overflowed).
    params, rotating, clamp, step, n_steps
        As ``advance_one``.
    normal, stiffness, slip, rolling, load, meter
        The laws of a smooth shell, ``flat_laws(laws)``.
    history : ContactHistory
        As ``advance_many``'s (a smooth shell: ``wall`` (N, N_HISTORY)); ``pair`` row-aligned with ``pairs``.
    sizes : Monodisperse or Polydisperse
        As ``advance_many`` (by particle index, not slot).
    bed : Bed
        The layout (``engine.bed_layout``), kept between the calls of a run; a fresh one
        (``state[BS_READY]`` 0) is built at the first call from ``pos`` and the start's list.

    Returns
    -------
    (float, int)
        As ``advance_many``: the largest overlap [m], number of pairs found.
    """
    return advance_bed_steps(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, rotating,
                             clamp, step, n_steps, normal, stiffness, slip, rolling, load, meter, history, sizes, bed)


@kernel(error_model="numpy", parallel=True)
def advance_bed_threads(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, rotating, clamp,
                        step, n_steps, normal, stiffness, slip, rolling, load, meter, history, sizes, bed):
    """``advance_bed`` on numba's threads, one chunk of particles and of rows per entry of
    ``bed.chunk_moved``: the same bits as ``advance_bed``.  The laws arrive flat (``flat_laws``): numba
    passes a ``prange`` body no tuple of tuples, and finds a named tuple's type only for an argument.

    Parameters
    ----------
    pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, rotating, clamp, step
        As ``advance_bed``.
    n_steps, normal, stiffness, slip, rolling, load, meter, history, sizes
        As ``advance_bed``.
    bed : Bed
        As ``advance_bed``'s, its passes in ``chunk_moved.shape[0]`` chunks (``engine.bed_layout``'s
        ``chunks``: one per thread, numba's threads set by ``engine.use_threads``).

    Returns
    -------
    (float, int)
        As ``advance_bed``: the largest overlap [m], number of pairs found.
    """
    return advance_bed_steps(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, rotating,
                             clamp, step, n_steps, normal, stiffness, slip, rolling, load, meter, history, sizes, bed)


@kernel(inline="always")
def wrap_angle(angle):
    """A difference of two wrapped angles (float, in (-2 pi, 2 pi)) brought to (-pi, pi] [rad]."""
    if angle > math.pi:
        return angle - 2.0 * math.pi
    if angle <= -math.pi:
        return angle + 2.0 * math.pi
    return angle


@kernel()
def ring_spread(values, count):
    """max - min of the first ``count`` entries."""
    low = values[0]
    high = values[0]
    for k in range(1, count):
        if values[k] < low:
            low = values[k]
        if values[k] > high:
            high = values[k]
    return high - low


@kernel()
def extreme_indices(angle, hysteresis):
    """Turns of a sampled angle: (indices, kinds), kind +1 for a maximum, -1 for a minimum.

    Peak detection with a threshold: an extreme counts once the angle has moved
    ``hysteresis`` away from it; extremes at the first or last sample are boundaries, not turns.
    Two passes, the first counting them, so that the arrays hold the turns and no more.

    Parameters
    ----------
    angle : (S,) float64
        The sampled angle [rad or deg].
    hysteresis : float
        How far the angle must move back from an extreme for it to count (same unit).

    Returns
    -------
    indices : (K,) int64
        Sample index of each turn, in order.
    kinds : (K,) int64
        +1 for a maximum, -1 for a minimum.
    """
    count = scan_extremes(angle, hysteresis, np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64))
    indices = np.empty(count, dtype=np.int64)
    kinds = np.empty(count, dtype=np.int64)
    scan_extremes(angle, hysteresis, indices, kinds)
    return indices, kinds


@kernel(inline="always")
def scan_extremes(angle, hysteresis, indices, kinds):
    """The turns of ``extreme_indices`` into ``indices`` and ``kinds`` while they have room; their number."""
    n = angle.size
    count = 0
    high = -np.inf
    low = np.inf
    high_at = 0
    low_at = 0
    looking_for_max = True
    for index in range(n):
        value = angle[index]
        if value > high:
            high = value
            high_at = index
        if value < low:
            low = value
            low_at = index
        if looking_for_max and value < high - hysteresis:
            if 0 < high_at < n - 1:
                if count < indices.size:
                    indices[count] = high_at
                    kinds[count] = 1
                count += 1
            low = value
            low_at = index
            looking_for_max = False
        elif not looking_for_max and value > low + hysteresis:
            if 0 < low_at < n - 1:
                if count < indices.size:
                    indices[count] = low_at
                    kinds[count] = -1
                count += 1
            high = value
            high_at = index
            looking_for_max = True
    return count


@kernel(inline="always")
def parabola_vertex(before, middle, after):
    """Extreme value of the parabola through three equally spaced samples."""
    curvature = before - 2.0 * middle + after
    if curvature == 0.0:
        return middle
    return middle - (after - before) ** 2 / (8.0 * curvature)


@kernel(inline="always")
def parabola_shift(before, middle, after):
    """Position of that extreme, in sample spacings from the middle sample, within [-1, 1]."""
    curvature = before - 2.0 * middle + after
    if curvature == 0.0:
        return 0.0
    return min(max(0.5 * (before - after) / curvature, -1.0), 1.0)


@kernel()
def refine_extremes(time, angle, indices):
    """Times and values of the extremes at ``indices`` (not the first or last sample), parabola-refined.

    Parameters
    ----------
    time, angle : (S,) float64
        Sample times [s] and the sampled angle.
    indices : (K,) int64
        Samples of the extremes (``extreme_indices``).

    Returns
    -------
    times, values : (K,) float64
        The vertex of the parabola through each extreme and its two neighbours.
    """
    times = np.empty(indices.size)
    values = np.empty(indices.size)
    for k in range(indices.size):
        i = indices[k]
        shift = parabola_shift(angle[i - 1], angle[i], angle[i + 1])
        times[k] = time[i] + shift * (time[i + 1] - time[i])
        values[k] = parabola_vertex(angle[i - 1], angle[i], angle[i + 1])
    return times, values


@kernel()
def observe_state(sample, ring_phi, ring_drum, ring_rate, last_off_wall, window_angle, hold_angle, min_rate,
                  min_rate_co, drift_tolerance, track, ftrack):
    """The centrifugal state of a run at ``sample`` in both readings: (ring, co-rotation) ``STATE_*``
    codes.  Fills the rate of ``sample``.

    Parameters
    ----------
    sample : int
        The sample to judge; every sample from the windows' starts up to it is in the ring.
    ring_phi : (capacity + 1, N) float64
        Unwrapped angles [rad], row ``ring_index(k, capacity)`` for sample k (``Ring``).
    ring_drum : (capacity + 1,) float64
        Drum angles [rad], rows as ``ring_phi``.
    ring_rate : (capacity + 1,) float64
        The window's mean orbit rate of each sample: written here for ``sample``.
    last_off_wall : (N,) int64
        The last sample each particle was off the wall (-1: never).
    window_angle, hold_angle : float
        Drum angles of the window and of the hold [rad].
    min_rate, min_rate_co : float
        The window's least orbital advance per drum turn of the ring reading and of the
        co-rotation one: the windows are the same, only what passes differs.
    drift_tolerance : float
        The rise of the mean rate over a hold that counts as still changing.
    track : (N_TRACK,) int64
        The observer's state from sample to sample (start with -1 everywhere).
    ftrack : (N_FTRACK,) float64
        Its drum angles at each reading's onset and last passing window.

    Returns
    -------
    (int, int)
        The ``STATE_*`` codes at ``sample`` of the ring reading and of the co-rotation one.

    Notes
    -----
    Angles are counted in the drum's turning direction, so a drum turning either way (or
    ramping) is measured by how far it turned, not by time.

    * The **window** ending at ``sample`` starts at the latest sample at least ``window_angle``
      of drum turn behind.  It **passes** if every particle stayed on the wall over it and
      advanced by at least ``min_rate`` times the drum's turn.  Before the drum has turned one
      window, the span since the start is measured: failing it fails, passing it is undecided.
      The rate is the mean over particles of advance / drum turn over that span.
    * **centrifugal**: the window passes and every window has passed since the onset (the
      start of the first window of the current streak), for at least ``hold_angle`` beyond
      that first window.
    * **undecided**: the window passes but has not held that long; or it fails but a window
      passed less than ``hold_angle`` ago; or it fails while every particle stayed on the wall
      over the last ``hold_angle`` and the mean orbit rate rose by more than
      ``drift_tolerance`` over it (a ring lagging the wall that still catches up).
    * **not centrifugal**: otherwise.
    """
    capacity = ring_drum.shape[0] - 1
    n = ring_phi.shape[1]
    now_row = ring_index(sample, capacity)
    now = ring_drum[now_row]
    direction = 1.0 if now >= ring_drum[capacity] else -1.0
    window_start = track[T_WINDOW_START]
    while (window_start < sample
           and direction * (now - ring_drum[ring_index(window_start + 1, capacity)]) >= window_angle):
        window_start += 1
    hold_start = track[T_HOLD_START]
    while hold_start < sample and direction * (now - ring_drum[ring_index(hold_start + 1, capacity)]) >= hold_angle:
        hold_start += 1
    track[T_WINDOW_START] = window_start
    track[T_HOLD_START] = hold_start
    for i in range(n):
        if last_off_wall[i] > track[T_LAST_OFF_WALL]:
            track[T_LAST_OFF_WALL] = last_off_wall[i]

    start = window_start if window_start >= 0 else 0
    start_row = ring_index(start, capacity)
    turn = direction * (now - ring_drum[start_row])
    on_wall = turn > 0.0
    least = np.inf  # the smallest advance of any particle over the window
    if turn > 0.0:
        rate_sum = 0.0
        for i in range(n):
            advance = direction * (ring_phi[now_row, i] - ring_phi[start_row, i])
            rate_sum += advance / turn
            if last_off_wall[i] >= start:
                on_wall = False
            if advance < least:
                least = advance
        ring_rate[now_row] = rate_sum / n
    else:
        ring_rate[now_row] = np.nan
    drifting = (hold_start >= 0 and track[T_LAST_OFF_WALL] < hold_start
                and ring_rate[now_row] - ring_rate[ring_index(hold_start, capacity)] > drift_tolerance)
    state = reading_state(on_wall and least >= min_rate * turn, sample, start, now, ring_drum[start_row],
                          direction, window_start, window_angle, hold_angle, drifting, track, ftrack, T_ONSET,
                          T_LAST_PASS, F_ONSET_DRUM, F_LAST_PASS_DRUM)
    state_co = reading_state(on_wall and least >= min_rate_co * turn, sample, start, now, ring_drum[start_row],
                             direction, window_start, window_angle, hold_angle, drifting, track, ftrack, T_ONSET_CO,
                             T_LAST_PASS_CO, F_ONSET_DRUM_CO, F_LAST_PASS_DRUM_CO)
    return state, state_co


@kernel(inline="always")
def reading_state(passing, sample, start, now, start_drum, direction, window_start, window_angle, hold_angle,
                  drifting, track, ftrack, onset_slot, last_pass_slot, onset_drum_slot, last_pass_drum_slot):
    """The ``STATE_*`` code of one reading of ``observe_state`` whose window ``passing`` or not; its
    onset and last pass live in those slots of ``track`` and ``ftrack``."""
    if passing and window_start < 0:  # riding so far, but the drum has not turned one window yet
        return STATE_UNDECIDED
    if passing:
        if track[onset_slot] < 0:
            track[onset_slot] = start
            ftrack[onset_drum_slot] = start_drum
        track[last_pass_slot] = sample
        ftrack[last_pass_drum_slot] = now
        if direction * (now - ftrack[onset_drum_slot]) >= window_angle + hold_angle:
            return STATE_CENTRIFUGAL
        return STATE_UNDECIDED
    track[onset_slot] = -1
    if track[last_pass_slot] >= 0 and direction * (now - ftrack[last_pass_drum_slot]) < hold_angle:
        return STATE_UNDECIDED
    if drifting:
        return STATE_UNDECIDED
    return STATE_NOT_CENTRIFUGAL


@kernel(inline="always")
def ring_index(sample, capacity):
    """The row (int) of sample ``sample`` (int) in a ``Ring`` of ``capacity`` cycling rows (the start
    keeps the last row, ``capacity``)."""
    if sample == 0:
        return capacity
    return sample % capacity


@kernel(inline="always")
def oldest_needed(track, sample):
    """The oldest sample (int) an observer's windows still read (1 until the drum has turned a
    window: the window starts are found by walking from sample 0); ``sample`` if it reads none.
    ``track`` is ``observe_state``'s (N_TRACK,) int64 state."""
    oldest = sample
    for slot in (T_WINDOW_START, T_HOLD_START):
        start = track[slot]
        start = start if start >= 1 else 1
        if start < oldest:
            oldest = start
    return oldest


@kernel()
def replay_states(s_phi, s_drum, s_on_wall, window_angle, hold_angle, min_rate, drift_tolerance):
    """``observe_state`` over recorded samples: (state per sample, onset sample per sample, rate).

    Parameters
    ----------
    s_phi : (S, N) float64
        Unwrapped angles [rad] of every sample.
    s_drum : (S,) float64
        Drum angles [rad].
    s_on_wall : (S, N) bool
        Whether each particle is on the wall.
    window_angle, hold_angle, min_rate, drift_tolerance : float
        As ``observe_state``.

    Returns
    -------
    states, onsets : (S,) int64
        The state at each sample, and the onset sample of its passing streak (-1 where the
        window fails).
    rates : (S,) float64
        The window's mean orbit rate.

    Used to read the state a run would have had, had it ended at any earlier sample (one long
    run gives the state for every shorter run length), and by tests on made-up trajectories.
    """
    n_samples, n = s_phi.shape
    capacity = max(n_samples, 1)
    ring_phi = np.empty((capacity + 1, n))
    ring_drum = np.empty(capacity + 1)
    ring_rate = np.empty(capacity + 1)
    states = np.empty(n_samples, dtype=np.int64)
    onsets = np.empty(n_samples, dtype=np.int64)
    rates = np.empty(n_samples)
    last_off_wall = np.full(n, -1, dtype=np.int64)
    track = np.full(N_TRACK, -1, dtype=np.int64)
    ftrack = np.zeros(N_FTRACK)
    for sample in range(n_samples):
        row = ring_index(sample, capacity)
        for i in range(n):
            ring_phi[row, i] = s_phi[sample, i]
            if not s_on_wall[sample, i]:
                last_off_wall[i] = sample
        ring_drum[row] = s_drum[sample]
        states[sample] = observe_state(sample, ring_phi, ring_drum, ring_rate, last_off_wall, window_angle,
                                       hold_angle, min_rate, min_rate, drift_tolerance, track, ftrack)[0]
        onsets[sample] = track[T_ONSET]
        rates[sample] = ring_rate[row]
    return states, onsets, rates


# --------------------------------------------------------------------------- observers (once per sample)
# slots of the periodic detector's state (``periodic_detector``); three rings of cycles + 1 follow
PD_MEAN_1 = 0  # <phi> one sample back
PD_MEAN_2 = 1  # <phi> two samples back
PD_CYCLE_PEAK = 2  # largest |phi| of any particle since the last maximum of <phi>
PD_N_MAX = 3  # maxima of <phi> found so far
PD_N_MIN = 4  # minima of <phi> found so far
PD_RINGS = 5  # then maxima, minima and cycle peaks, each a ring of cycles + 1


@kernel(error_model="numpy")
def record_sample(sample, step, pos, vel, spin, wall_normal, contacts, params, radii, phi_wrapped, phi_unwrapped,
                  last_off_wall, chunk, row, ring, summary):
    """Write sample ``sample`` (the state after ``step`` steps) into row ``row`` of the ``Chunk``
    ``chunk`` and into the ``Ring`` ``ring``; returns the mean unwrapped angle <phi>.

    phi = atan2(x, -y) is unwrapped against ``phi_wrapped`` (the wrapped angles of the last
    sample) and added to ``phi_unwrapped`` (its unwrapped ones); both are updated here.  Bit 0
    of the contacts: on the wall (gap <= the gap tolerance; a lifted shell's wall is its pockets too,
    gap <= the tolerance plus the lifters' height), the number of contacts above;
    ``last_off_wall[i]`` becomes ``sample`` where particle i is off it.  ``radii`` (N,) are the
    particles' radii [m].  ``summary`` keeps the largest and smallest unwrapped angle so far.
    """
    drum_radius = params[P_DRUM_RADIUS]
    gap_tolerance = params[P_GAP_TOLERANCE] + params[P_LIFTER_HEIGHT]  # a lifted shell's pockets are its wall
    capacity = ring.drum.shape[0] - 1
    ring_row = ring_index(sample, capacity)
    n = pos.shape[0]
    mean_phi = 0.0
    for i in range(n):
        x = pos[i, 0]
        y = pos[i, 1]
        wrapped = math.atan2(x, -y)
        if sample == 0:
            phi = wrapped
        else:
            phi = phi_unwrapped[i] + wrap_angle(wrapped - phi_wrapped[i])
        phi_wrapped[i] = wrapped
        phi_unwrapped[i] = phi
        mean_phi += phi
        first = sample == 0 and i == 0
        if first or phi > summary[S_PHI_MAX]:
            summary[S_PHI_MAX] = phi
        if first or phi < summary[S_PHI_MIN]:
            summary[S_PHI_MIN] = phi
        chunk.phi[row, i] = phi
        chunk.pos[row, i, 0] = x
        chunk.pos[row, i, 1] = y
        chunk.vel[row, i, 0] = vel[i, 0]
        chunk.vel[row, i, 1] = vel[i, 1]
        chunk.spin[row, i] = spin[i]
        chunk.wall_normal[row, i] = wall_normal[i]
        ring.phi[ring_row, i] = phi
        ring.spin[ring_row, i] = spin[i]
        on_wall = drum_radius - radii[i] - math.sqrt(x * x + y * y) <= gap_tolerance
        chunk.contacts[row, i] = (contacts[i] << 1) | (1 if on_wall else 0)
        if not on_wall:
            last_off_wall[i] = sample
    angle = drum_angle(step * params[P_DT], drum_profile(params))
    chunk.drum[row] = angle
    chunk.step[row] = step
    ring.drum[ring_row] = angle
    return mean_phi / n


@kernel()
def free_flight(step, pos, contacts, params, radii, summary):
    """Note in ``summary[S_T_FREE_FLIGHT]`` (nan until then) the first time, after ``step``
    steps, that some particle is farther than the free-flight gap from the wall and touches nothing.
    """
    if not math.isnan(summary[S_T_FREE_FLIGHT]):
        return
    drum_radius = params[P_DRUM_RADIUS]
    for i in range(pos.shape[0]):
        gap = drum_radius - radii[i] - math.sqrt(pos[i, 0] * pos[i, 0] + pos[i, 1] * pos[i, 1])
        if gap > params[P_FREE_FLIGHT_GAP] and contacts[i] == 0:
            summary[S_T_FREE_FLIGHT] = step * params[P_DT]
            return


@kernel()
def stability_guard(pos, vel, spin, overlap, params, summary):
    """Whether the run blew up: a non-finite state, a particle outside the drum, a speed above
    the speed limit (the last such particle counts), or the largest overlap so far (``overlap``
    the latest one) above the overlap limit.  Writes S_STATUS, S_FAILED_PARTICLE, S_MAX_OVERLAP.
    """
    drum_radius = params[P_DRUM_RADIUS]
    speed_limit_sq = params[P_SPEED_LIMIT] ** 2
    status = STATUS_OK
    for i in range(pos.shape[0]):
        x = pos[i, 0]
        y = pos[i, 1]
        speed_sq = vel[i, 0] ** 2 + vel[i, 1] ** 2
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(speed_sq) and math.isfinite(spin[i])):
            status = STATUS_NAN
            summary[S_FAILED_PARTICLE] = i
        elif math.sqrt(x * x + y * y) > drum_radius:
            status = STATUS_ESCAPE
            summary[S_FAILED_PARTICLE] = i
        elif speed_sq > speed_limit_sq:
            status = STATUS_SPEED
            summary[S_FAILED_PARTICLE] = i
    if overlap > summary[S_MAX_OVERLAP]:
        summary[S_MAX_OVERLAP] = overlap
    if status == STATUS_OK and summary[S_MAX_OVERLAP] > params[P_RADIUS_MIN]:
        status = STATUS_OVERLAP
    summary[S_STATUS] = status
    return status != STATUS_OK


@kernel()
def periodic_detector(cycles):
    """A fresh state of ``periodic_oscillation`` for ``cycles`` (int) cycles: (PD_RINGS + 3 (cycles
    + 1),) float64, the slots ``PD_*`` and the rings of the last turns.

    Parameters
    ----------
    cycles : int
        Cycles the oscillation must repeat over: its last cycles + 1 maxima, and minima, agree (``I_PERIODIC_CYCLES``).

    Returns
    -------
    (PD_RINGS + 3 (cycles + 1),) float64
        ``Workspace.detector``: zeros, but ``PD_CYCLE_PEAK`` at -1e300; then the rings of the last
        cycles + 1 maxima, minima and cycle peaks [rad].
    """
    detector = np.zeros(PD_RINGS + 3 * (cycles + 1))
    detector[PD_CYCLE_PEAK] = -1e300
    return detector


@kernel()
def periodic_oscillation(sample, mean_phi, phi, detector, cycles, tolerance, may_stop):
    """Feed sample ``sample`` (unwrapped angles ``phi`` (N,), their mean ``mean_phi``) to the
    detector; whether <phi> oscillates periodically: its last ``cycles`` + 1 maxima agree to
    ``tolerance``, and so do its minima, and no particle got beyond 90 degrees in those cycles.
    Only judged if ``may_stop``.

    A maximum (minimum) is a sample above (below) both neighbours, refined by a parabola; the
    largest |phi| of any particle is kept per cycle (up to and including its maximum).
    """
    ring = cycles + 1
    maxima = detector[PD_RINGS:PD_RINGS + ring]
    minima = detector[PD_RINGS + ring:PD_RINGS + 2 * ring]
    peaks = detector[PD_RINGS + 2 * ring:PD_RINGS + 3 * ring]
    for i in range(phi.shape[0]):
        if abs(phi[i]) > detector[PD_CYCLE_PEAK]:
            detector[PD_CYCLE_PEAK] = abs(phi[i])
    mean_1 = detector[PD_MEAN_1]
    mean_2 = detector[PD_MEAN_2]
    detector[PD_MEAN_2] = mean_1
    detector[PD_MEAN_1] = mean_phi
    if sample < 2:
        return False
    n_max = int(detector[PD_N_MAX])
    n_min = int(detector[PD_N_MIN])
    if mean_1 > mean_2 and mean_1 >= mean_phi:
        maxima[n_max % ring] = parabola_vertex(mean_2, mean_1, mean_phi)
        peaks[n_max % ring] = detector[PD_CYCLE_PEAK]
        detector[PD_CYCLE_PEAK] = -1e300
        n_max += 1
        detector[PD_N_MAX] = n_max
        if may_stop and n_max > cycles and n_min > cycles:
            if ring_spread(maxima, ring) < tolerance and ring_spread(minima, ring) < tolerance:
                highest = peaks[0]
                for k in range(1, ring):
                    if peaks[k] > highest:
                        highest = peaks[k]
                return highest < 0.5 * math.pi
    elif mean_1 < mean_2 and mean_1 <= mean_phi:
        minima[n_min % ring] = parabola_vertex(mean_2, mean_1, mean_phi)
        detector[PD_N_MIN] = n_min + 1
    return False


@kernel()
def settled(vel, spin, params, radii):
    """Whether every particle moves, and turns at its rim, slower than the settled speed."""
    settled_speed_sq = params[P_SETTLED_SPEED] ** 2
    for i in range(vel.shape[0]):
        if vel[i, 0] ** 2 + vel[i, 1] ** 2 > settled_speed_sq or (spin[i] * radii[i]) ** 2 > settled_speed_sq:
            return False
    return True


# --------------------------------------------------------------------------- the time loop
@kernel(inline="always")
def advance_one_interval(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid,
                         params, rotating, clamp, step, n_steps, laws, history, sizes, work):
    """``advance_one`` called like ``advance_many``: (largest overlap [m], ``n_pairs`` unchanged);
    one particle is always ``Monodisperse``."""
    return advance_one(pos, vel, spin, force, torque, wall_normal, contacts, params, rotating, clamp, step,
                       n_steps, laws, history), n_pairs


@kernel(inline="always")
def advance_many_interval(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid,
                          params, rotating, clamp, step, n_steps, laws, history, sizes, work):
    """``advance_many``, its overlap raised to the limit if the pair list overflowed
    (``overflow_overlap``): (largest overlap [m], number of pairs found)."""
    overlap, n_pairs = advance_many(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference,
                                    grid, params, rotating, clamp, step, n_steps, laws, history, sizes)
    return overflow_overlap(overlap, n_pairs, pairs, pos, params, sizes), n_pairs


@kernel(inline="always")
def held_after_ramp(time, params):
    """Whether the drum has turned a window and a hold (``P_WINDOW_ANGLE`` + ``P_HOLD_ANGLE``)
    since its profile's last ramp ended: a centrifugal state a ramp carried over (formed at the
    start's speed) is judged at the final speed before a run may stop on it."""
    ramp_end = params[P_RAMP_END]
    if ramp_end <= 0.0:
        return True
    profile = drum_profile(params)
    turned = abs(drum_angle(time, profile) - drum_angle(ramp_end, profile))
    return turned >= params[P_WINDOW_ANGLE] + params[P_HOLD_ANGLE]


@kernel(inline="always")
def advance_bed_interval(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid,
                         params, rotating, clamp, step, n_steps, laws, history, sizes, work):
    """``advance_bed`` in ``work.bed``, its overlap raised as ``advance_many_interval``'s."""
    normal, stiffness, slip, rolling, load, meter = flat_laws(laws)
    overlap, n_pairs = advance_bed(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params,
                                   rotating, clamp, step, n_steps, normal, stiffness, slip, rolling, load, meter,
                                   history, sizes, work.bed)
    return overflow_overlap(overlap, n_pairs, pairs, pos, params, sizes), n_pairs


@kernel(inline="always")
def advance_bed_threads_interval(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference,
                                 grid, params, rotating, clamp, step, n_steps, laws, history, sizes, work):
    """``advance_bed_interval`` on numba's threads (``advance_bed_threads``)."""
    normal, stiffness, slip, rolling, load, meter = flat_laws(laws)
    overlap, n_pairs = advance_bed_threads(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs,
                                           params, rotating, clamp, step, n_steps, normal, stiffness, slip, rolling,
                                           load, meter, history, sizes, work.bed)
    return overflow_overlap(overlap, n_pairs, pairs, pos, params, sizes), n_pairs


@kernel(inline="always")
def stop_decision(state, state_co, sample, step, mean_phi, vel, spin, radii, params, iparams, work, summary):
    """Whether the run ends at this sample, and why: (``STOPPED_*`` code, or -1 to go on; the
    state, which a periodic stop or a hold without its state sets).  In this order: a hold
    that ended without the held state; the held centrifugal state once the co-rotation
    reading ``state_co`` is decided too and the drum has turned a window and a hold since
    its last ramp (an early stop, never while Omega still changes nor past time.end: both
    readings come from the same run); a periodic oscillation (which the
    detector is fed every sample); settling; time.end with the state decided, or the cap."""
    dt = params[P_DT]
    stop_on = iparams[I_STOP_ON]
    end_steps = iparams[I_STEPS]
    if summary[S_STATE_AT_HOLD_END] < 0.0 and params[P_HOLD_TIME] > 0.0 and step * dt >= params[P_HOLD_TIME]:
        summary[S_STATE_AT_HOLD_END] = state
        if state != STATE_CENTRIFUGAL and (stop_on & STOP_NOT_FORMED):
            return STOPPED_NOT_FORMED, STATE_UNDECIDED
    ramped = step * dt >= params[P_RAMP_END]
    if (state == STATE_CENTRIFUGAL and state_co != STATE_UNDECIDED and (stop_on & STOP_CENTRIFUGAL) and ramped
            and held_after_ramp(step * dt, params) and step < end_steps):
        return STOPPED_CENTRIFUGAL, state
    if periodic_oscillation(sample, mean_phi, work.phi_unwrapped, work.detector, iparams[I_PERIODIC_CYCLES],
                            params[P_PERIODIC_TOLERANCE], (stop_on & STOP_PERIODIC) != 0 and ramped):
        return STOPPED_PERIODIC, STATE_NOT_CENTRIFUGAL
    if (stop_on & STOP_SETTLED) and sample > 0 and settled(vel, spin, params, radii):
        return STOPPED_SETTLED, state
    if step >= end_steps and (state != STATE_UNDECIDED or step >= iparams[I_STEPS_CAP]):
        if step > end_steps:
            return (STOPPED_EXTENDED if state != STATE_UNDECIDED else STOPPED_CAP), state
        return STOPPED_AT_END, state
    return -1, state


@kernel(inline="always", error_model="numpy")
def integrate(start, advance, pos, vel, spin, params, iparams, work, summary, laws, sizes):
    """Run the time loop, one chunk of samples per call, until the run ends.

    Parameters
    ----------
    start : kernel
        Computes the start's forces in ``work`` (``start_one`` or ``start_many``).
    advance : kernel
        Steps one sample interval (``advance_one_interval`` or ``advance_many_interval``).
    pos, vel : (N, 2) float64
        The state [m], [m/s]; hold the start before the first call and are advanced in place.
    spin : (N,) float64
        The particles' spins [rad/s].
    params, iparams : (N_FLOAT_PARAMS,) float64, (N_INT_PARAMS,) int64
        The parameter slots (``P_*``, ``I_*``).
    work : Workspace
        Everything the loop keeps between its calls: forces, neighbour list, contact
        history, the observers' state, the loop's own state (``L_*``), the ``Ring`` and the
        ``Chunk``.  A fresh one starts a run; the same one continues it.
    summary : (N_SUMMARY,) float64
        The run's record (``S_*``), complete once the run has ended.
    laws : ContactLaws
        The contact laws: they pick the compiled code.
    sizes : Monodisperse or Polydisperse
        Equal or unequal particles: they pick the compiled code.

    Returns
    -------
    int
        ``RETURN_DONE`` once the run has ended; ``RETURN_CHUNK_FULL`` when the chunk holds
        its samples (``loop[L_CHUNK_COUNT]`` of them, the first ``loop[L_CHUNK_START]``): call
        again to go on; ``RETURN_RING_FULL`` when the next sample would overwrite one a
        window still reads: grow the ring (``engine``) and call again.

    Notes
    -----
    Sample 0 is the start; then, until the run ends: observe the sample (``record_sample``,
    ``free_flight``, ``stability_guard``, ``observe_state`` of both readings,
    ``periodic_oscillation``, ``settled``), then advance one sample interval.  The run ends at
    time.end (``I_STEPS``) if its state is decided there; an undecided run goes on until its
    state is decided or it reaches ``I_STEPS_CAP``.  No early stop while Omega still changes.
    ``start`` and ``advance`` are arguments, and this loop is inlined into one kernel per step
    function (``integrate_one``, ``integrate_many``), so that compiling a kernel compiles only
    the functions it calls: a sweep of one-particle runs compiles neither the pair forces nor
    the pair search.  ``laws`` (a ``ContactLaws``) picks the contact laws; the contact history
    of laws that keep one starts as ``work.history`` holds it (the start state's).
    """
    dt = params[P_DT]
    end_steps = iparams[I_STEPS]
    cap_steps = iparams[I_STEPS_CAP]
    per_sample = iparams[I_STEPS_PER_SAMPLE]
    rotating = iparams[I_ROTATING] != 0
    clamp = iparams[I_CLAMP] != 0
    observing = iparams[I_OBSERVE_STATE] != 0
    loop = work.loop
    force, torque, wall_normal, contacts, pairs = work.force, work.torque, work.wall_normal, work.contacts, work.pairs
    reference, grid, history, radii = work.reference, work.grid, work.history, work.radii
    ring, chunk = work.ring, work.chunk
    capacity = ring.drum.shape[0] - 1
    chunk_size = chunk.drum.shape[0]
    if loop[L_STARTED] == 0:
        n_pairs, overlap = start(pos, vel, spin, params, iparams, clamp, laws, sizes, work)
        summary[S_STATUS] = STATUS_OK
        summary[S_FAILED_PARTICLE] = -1
        summary[S_T_FREE_FLIGHT] = np.nan
        summary[S_MAX_OVERLAP] = 0.0
        summary[S_STATE_AT_HOLD_END] = -1.0
        loop[L_STARTED] = 1
        loop[L_N_PAIRS] = n_pairs
        work.overlap[0] = overlap
    # int64, not the literal 0: a literal start makes numba compile every callee of the loop
    # twice, once for Literal[int](0) and once for int64
    sample = np.int64(loop[L_SAMPLE])
    step = np.int64(loop[L_STEP])
    n_pairs = loop[L_N_PAIRS]
    overlap = work.overlap[0]
    loop[L_CHUNK_START] = sample
    stop = STOPPED_AT_END
    state = STATE_UNDECIDED
    state_co = STATE_UNDECIDED
    while True:
        # ---- hand over a full chunk, or a ring that cannot take the next sample
        if sample - loop[L_CHUNK_START] >= chunk_size:
            returned = RETURN_CHUNK_FULL
            break
        if observing and sample - oldest_needed(work.track, sample) >= capacity:
            returned = RETURN_RING_FULL
            break
        # ---- observe sample `sample` (sample 0 is the start)
        mean_phi = record_sample(sample, step, pos, vel, spin, wall_normal, contacts, params, radii, work.phi_wrapped,
                                 work.phi_unwrapped, work.last_off_wall, chunk, sample - loop[L_CHUNK_START], ring,
                                 summary)
        free_flight(step, pos, contacts, params, radii, summary)
        if stability_guard(pos, vel, spin, overlap, params, summary):
            stop = STOPPED_FAILED
            returned = RETURN_DONE
            break
        if metered(laws.shell) and step == iparams[I_METER_FROM]:
            open_meter(history.shell)
        if observing:
            state, state_co = observe_state(sample, ring.phi, ring.drum, ring.rate, work.last_off_wall,
                                            params[P_WINDOW_ANGLE], params[P_HOLD_ANGLE], params[P_MIN_ORBIT_RATE],
                                            params[P_CO_ROTATION_RATE], params[P_DRIFT_TOLERANCE], work.track,
                                            work.ftrack)
        stop, state = stop_decision(state, state_co, sample, step, mean_phi, vel, spin, radii, params, iparams, work,
                                    summary)
        if stop >= 0:
            returned = RETURN_DONE
            break

        # ---- advance one sample interval
        steps_now = min(per_sample, (end_steps if step < end_steps else cap_steps) - step)
        overlap, n_pairs = advance(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference,
                                   grid, params, rotating, clamp, step, steps_now, laws, history, sizes, work)
        step += steps_now
        sample += 1

    if returned == RETURN_DONE:
        loop[L_CHUNK_COUNT] = sample + 1 - loop[L_CHUNK_START]
        loop[L_DONE] = 1
        track = work.track
        summary[S_STEPS] = step
        summary[S_SAMPLES] = sample + 1
        summary[S_STOP] = stop
        summary[S_STATE] = state
        summary[S_T_CENTRIFUGAL] = track[T_ONSET] * per_sample * dt if state == STATE_CENTRIFUGAL else np.nan
        summary[S_ONSET_DRUM] = work.ftrack[F_ONSET_DRUM] if state == STATE_CENTRIFUGAL else np.nan
        summary[S_FIRST_DRUM] = ring.drum[capacity]
        summary[S_WINDOW_START] = track[T_WINDOW_START]
        summary[S_STATE_CO] = state_co if stop != STOPPED_PERIODIC else STATE_NOT_CENTRIFUGAL
        summary[S_T_CO_ROTATION] = (track[T_ONSET_CO] * per_sample * dt if state_co == STATE_CENTRIFUGAL
                                    else np.nan)
        close_meter(metered(laws.shell), history.shell, summary)
    else:
        loop[L_CHUNK_COUNT] = sample - loop[L_CHUNK_START]
    loop[L_SAMPLE] = sample
    loop[L_STEP] = step
    loop[L_N_PAIRS] = n_pairs
    work.overlap[0] = overlap
    return returned


@kernel(inline="always")
def open_meter(shell):
    """Open a metered shell's observation window: its sums (``M_*``) start from zero."""
    shell[M_OPEN] = 1.0
    for slot in (M_TIME, M_WORK, M_TORQUE, M_WALL_DISSIPATION, M_PAIR_DISSIPATION, M_GRAVITY_MOMENT):
        shell[slot] = 0.0


@kernel(inline="always")
def close_meter(is_metered, shell, summary):
    """The meter's sums into the summary (``S_METER_TIME`` ...): nan unless the shell ``is_metered`` and
    its observation window opened."""
    slots = ((S_METER_TIME, M_TIME), (S_SHELL_WORK, M_WORK), (S_SHELL_TORQUE, M_TORQUE),
             (S_WALL_DISSIPATION, M_WALL_DISSIPATION), (S_PAIR_DISSIPATION, M_PAIR_DISSIPATION),
             (S_GRAVITY_MOMENT, M_GRAVITY_MOMENT))
    opened = is_metered and shell[M_OPEN] > 0.0
    for target, source in slots:
        summary[target] = shell[source] if opened else np.nan


@kernel(error_model="numpy")
def integrate_one(pos, vel, spin, params, iparams, work, summary, laws, sizes):
    """``integrate`` of one particle (``advance_one``); see there for the arguments.

    Parameters
    ----------
    pos, vel, spin, params, iparams, work, summary, laws, sizes
        As ``integrate``, N = 1: ``work`` without list rows (``engine.contact_workspace(...,
        pairs=False)``); ``sizes`` is not read (one particle is ``Monodisperse``).

    Returns
    -------
    int
        As ``integrate`` (``RETURN_*``).
    """
    return integrate(start_one, advance_one_interval, pos, vel, spin, params, iparams, work, summary, laws, sizes)


@kernel(error_model="numpy")
def integrate_many(pos, vel, spin, params, iparams, work, summary, laws, sizes):
    """``integrate`` of N particles (``advance_many``, neighbour list); also right for N = 1, slower.

    Parameters
    ----------
    pos, vel, spin, params, iparams, work, summary, laws, sizes
        As ``integrate``: ``work`` with ``pair_capacity`` list rows and, if ``I_CELL_LIST``, the cell
        list's ``grid`` (``engine.contact_workspace``).

    Returns
    -------
    int
        As ``integrate`` (``RETURN_*``).
    """
    return integrate(start_many, advance_many_interval, pos, vel, spin, params, iparams, work, summary, laws, sizes)


@kernel(error_model="numpy")
def integrate_bed(pos, vel, spin, params, iparams, work, summary, laws, sizes):
    """``integrate`` of a bed (``advance_bed``, its cell-ordered layout in ``work.bed``): the same
    run as ``integrate_many``, to the bit.

    Parameters
    ----------
    pos, vel, spin, params, iparams, work, summary, laws, sizes
        As ``integrate_many``: ``laws`` of a smooth shell (metered or not), ``work`` with its ``Bed``
        (``engine.contact_workspace(..., bed=True)``).

    Returns
    -------
    int
        As ``integrate`` (``RETURN_*``).
    """
    return integrate(start_many, advance_bed_interval, pos, vel, spin, params, iparams, work, summary, laws, sizes)


@kernel(error_model="numpy")
def integrate_bed_threads(pos, vel, spin, params, iparams, work, summary, laws, sizes):
    """``integrate_bed`` with its steps on numba's threads (``advance_bed_threads``; as many chunks
    as ``work.bed.chunk_moved`` has entries): the same run, to the bit.

    Parameters
    ----------
    pos, vel, spin, params, iparams, work, summary, laws, sizes
        As ``integrate_bed``: ``work.bed`` with one chunk per thread (``engine.contact_workspace``'s
        ``threads``), numba's threads set (``engine.use_threads``).

    Returns
    -------
    int
        As ``integrate`` (``RETURN_*``).
    """
    return integrate(start_many, advance_bed_threads_interval, pos, vel, spin, params, iparams, work, summary, laws,
                     sizes)
