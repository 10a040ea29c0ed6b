"""Control structures of Lecture 3.4: interface, tuning rules, safety behaviour, closed-loop ordering."""

from __future__ import annotations

import numpy as np
import pytest

from rki_manipulator.core.control import (
    STRUCTURES,
    AxisCascadeController,
    CommandMode,
    DecoupledController,
    LinearStateController,
    StateGains,
    default_drives,
    make_controller,
    small_time_constant,
)
from rki_manipulator.core.dynamics import PinocchioDynamics, with_payload
from rki_manipulator.core.errors import InvalidInput
from rki_manipulator.core.model import load_robot
from rki_manipulator.core.trajectory import JointReference, JointTrajectory, quintic_joint_move

Q0 = np.array([0.1, 0.4, 0.3, 0.2, 0.9, 0.1])


@pytest.fixture(scope='module')
def kr160():
    return load_robot('kr160')


def _ref(q: np.ndarray, qd=None, qdd=None) -> JointReference:
    z = np.zeros_like(q)
    return JointReference(q, z if qd is None else qd, z if qdd is None else qdd)


@pytest.mark.parametrize('name', STRUCTURES)
def test_every_structure_returns_a_finite_command(kr160, name: str) -> None:
    """step(t, q, qd, ref) returns a finite command of shape (n,) in the structure's mode."""
    ctrl = make_controller(name, kr160)
    out = ctrl.step(0.0, Q0, np.zeros(6), _ref(Q0 + 0.001))
    assert out.command.shape == (6,) and np.isfinite(out.command).all() and out.fault == ''
    assert out.mode is (CommandMode.CURRENT if name.startswith('axis') else CommandMode.EFFORT)


def test_feedforward_is_the_inverse_model(kr160) -> None:
    """The open-loop structure outputs tau_soll = RNEA(q_soll, q'_soll, q''_soll), independent of q."""
    ctrl = make_controller('feedforward', kr160)
    qd, qdd = np.full(6, 0.2), np.full(6, 0.5)
    out = ctrl.step(0.0, Q0 + 0.01, np.zeros(6), _ref(Q0, qd, qdd))
    np.testing.assert_allclose(out.command, PinocchioDynamics(kr160).inverse_dynamics(Q0, qd, qdd), rtol=1e-12)


def test_decoupled_is_h_u_plus_h(kr160) -> None:
    """With zero error the decoupled controller outputs H(q) q''_soll + h(q, q')."""
    ctrl = DecoupledController(kr160)
    qd, qdd = np.full(6, 0.2), np.full(6, 0.5)
    out = ctrl.step(0.0, Q0, qd, _ref(Q0, qd, qdd))
    dyn = PinocchioDynamics(kr160)
    np.testing.assert_allclose(out.command, dyn.mass_matrix(Q0) @ qdd + dyn.nonlinear_effects(Q0, qd), rtol=1e-10)


def test_linear_state_is_the_linearised_state_feedback(kr160) -> None:
    """linear_state: tau = g_0 + G_0 (q - q_0) + H_0 (K_P e - K_D q'), no q''_soll feedforward, no H(q).

    The reference enters as the set point q_soll only (prefilter); with velocity_reference the
    damping acts on e' = q'_soll - q'. On the model linearised at q_0 the closed loop has the
    decoupled controller's poles, 6 times, either way.
    """
    ctrl = LinearStateController(kr160, design_q=Q0)
    dyn = PinocchioDynamics(kr160)
    g = ctrl.gains
    q, qd = Q0 + 2e-4, np.full(6, 0.01)
    rq, rqd = Q0 + 1e-4, np.full(6, 0.015)
    out = ctrl.step(0.0, q, qd, _ref(rq, rqd, np.full(6, 5.0)))
    assert not out.saturated
    h0 = dyn.mass_matrix(Q0)
    g_lin = np.array([(dyn.gravity(Q0 + 1e-6 * d) - dyn.gravity(Q0 - 1e-6 * d)) / 2e-6 for d in np.eye(6)]).T
    expected = dyn.gravity(Q0) + g_lin @ (q - Q0) + h0 @ (g.kp * (rq - q) - g.kd * qd)
    np.testing.assert_allclose(out.command, expected, rtol=1e-6, atol=1e-6)
    with_velocity = make_controller('linear_state', kr160, design_q=Q0, velocity_reference=True)
    np.testing.assert_allclose(with_velocity.step(0.0, q, qd, _ref(rq, rqd, np.full(6, 5.0))).command,
                               expected + h0 @ (g.kd * rqd), rtol=1e-6, atol=1e-6)
    ctrl.reset()                                    # the reference acceleration does not enter
    np.testing.assert_allclose(ctrl.step(0.0, q, qd, _ref(rq, rqd, np.full(6, -5.0))).command, out.command,
                               rtol=1e-12, atol=1e-9)
    def by_value(p):
        return np.array(sorted(p, key=lambda z: (round(z.real, 3), round(z.imag, 3))))
    poles = np.linalg.eigvals(_linearised_closed_loop(ctrl, dyn))
    np.testing.assert_allclose(by_value(poles), by_value(np.tile(np.roots([1, g.kd, g.kp, g.ki]), 6)), rtol=1e-6)


def _linearised_closed_loop(ctrl: LinearStateController, dyn: PinocchioDynamics) -> np.ndarray:
    """System matrix of the plant linearised at rest at q_0 under the controller, state (dq, q', integral e).

    Plant: H_0 dq'' = dtau - G_0 dq with G_0 from the model; reference x_soll = (q_0, 0), e = -dq.
    """
    n = ctrl.n
    h0_inv = np.linalg.inv(dyn.mass_matrix(ctrl.q0))
    g_plant = np.array([(dyn.gravity(ctrl.q0 + 1e-6 * d) - dyn.gravity(ctrl.q0 - 1e-6 * d)) / 2e-6
                        for d in np.eye(n)]).T
    kq, kqd = ctrl.k_x[:, :n], ctrl.k_x[:, n:]
    a = np.zeros((3 * n, 3 * n))
    a[:n, n:2 * n] = np.eye(n)
    a[n:2 * n, :n] = h0_inv @ (ctrl.gq0 - kq - g_plant)     # dtau = G_0 dq - K_q dq - K_qd q' + K_I z
    a[n:2 * n, n:2 * n] = -h0_inv @ kqd
    a[n:2 * n, 2 * n:] = h0_inv @ ctrl.k_i
    a[2 * n:, :n] = -np.eye(n)                              # z' = e = -dq
    return a


def _track(robot, plant: PinocchioDynamics, name: str, traj: JointTrajectory, settle: float) -> tuple[float, float]:
    """Closed loop at 1 kHz on a rigid plant (semi-implicit Euler): max |q_soll - q| and final |q_end - q| [rad]."""
    ctrl = make_controller(name, robot, design_q=traj.q[0])
    q, qd = traj.q[0].copy(), traj.qd[0].copy()
    worst = 0.0
    for k in range(traj.t.shape[0] + int(round(settle / traj.dt))):
        ref = traj.reference(k * traj.dt)
        out = ctrl.step(k * traj.dt, q, qd, ref)
        assert out.fault == '' and not out.saturated
        worst = max(worst, float(np.abs(ref[0] - q).max()))
        qd = qd + plant.forward_dynamics(q, qd, out.command) * traj.dt
        q = q + qd * traj.dt
    return worst, float(np.abs(traj.q[-1] - q).max())


def test_linear_state_tracks_a_slow_move_stably(kr160) -> None:
    """With an unmodelled 20 kg payload linear_state follows a slow move closely and settles on the goal."""
    plant = PinocchioDynamics(with_payload(kr160, 20.0, (0.0, 0.0, 0.1)))
    traj = quintic_joint_move(kr160, Q0, Q0 + 0.2 * np.array([1.0, 0.5, 1.0, 1.0, 1.0, 1.0]), 4.0)
    worst, final = _track(kr160, plant, 'linear_state', traj, settle=0.5)
    assert worst < 1e-4 and final < 1e-6


def test_linear_state_is_worse_than_decoupled_on_a_fast_move(kr160) -> None:
    """On the exact plant the decoupled controller is exact up to sampling; linear_state is measurably worse."""
    plant = PinocchioDynamics(kr160)
    traj = quintic_joint_move(kr160, Q0, Q0 + 0.8 * np.array([1.0, 0.5, 1.0, 1.0, 1.0, 1.0]), 1.0)
    worst_lin, final_lin = _track(kr160, plant, 'linear_state', traj, settle=0.3)
    worst_dec, _ = _track(kr160, plant, 'decoupled', traj, settle=0.3)
    assert worst_lin > 3.0 * worst_dec
    assert worst_lin < 1e-3 and final_lin < 1e-6


def test_axis_gains_follow_the_symmetric_optimum(kr160) -> None:
    """K_P,w = J_i / (2 T_sigma |G K_t|), T_N = 4 T_sigma, K_v = 1 / (8 T_sigma)."""
    ctrl = AxisCascadeController(kr160, design_q=Q0)
    ts = small_time_constant(default_drives(kr160), 1e-3)
    j = np.diag(PinocchioDynamics(kr160).mass_matrix(Q0))
    np.testing.assert_allclose(ctrl.kp_w, j / (2 * ts * np.abs(ctrl.gkt)))
    assert ctrl.t_n == pytest.approx(4 * ts) and ctrl.k_v == pytest.approx(1 / (8 * ts))


def test_axis_cascade_pushes_towards_the_reference(kr160) -> None:
    """A positive position error gives a current producing positive joint torque (sign of G respected)."""
    ctrl = make_controller('axis', kr160)
    out = ctrl.step(0.0, Q0, np.zeros(6), _ref(Q0 + 0.01))
    assert np.all(out.command * ctrl.gkt > 0.0)


def test_cascade_equivalent_gains_are_hurwitz() -> None:
    """The cascade-equivalent state gains give a stable s^3 + K_D s^2 + K_P s + K_I."""
    g = StateGains.cascade_equivalent(0.002)
    roots = np.roots([1.0, g.kd, g.kp, g.ki])
    assert np.all(roots.real < 0.0)
    with pytest.raises(InvalidInput, match='Hurwitz'):
        StateGains(1.0, 1.0, 10.0)


@pytest.mark.parametrize('name', STRUCTURES)
def test_nan_measurement_latches_a_safe_hold(kr160, name: str) -> None:
    """A NaN joint state makes the controller hold (finite gravity-compensating command) with a reason."""
    ctrl = make_controller(name, kr160)
    ctrl.step(0.0, Q0, np.zeros(6), _ref(Q0))
    bad = Q0.copy()
    bad[3] = np.nan
    out = ctrl.step(0.001, bad, np.zeros(6), _ref(Q0))
    assert 'not finite' in out.fault and np.isfinite(out.command).all()
    tau = out.command * ctrl.gkt if out.mode is CommandMode.CURRENT else out.command
    np.testing.assert_allclose(tau, PinocchioDynamics(kr160).gravity(Q0), rtol=1e-9, atol=1e-9)
    assert ctrl.step(0.002, Q0, np.zeros(6), _ref(Q0)).fault       # latched until reset
    ctrl.reset()
    assert ctrl.step(0.003, Q0, np.zeros(6), _ref(Q0)).fault == ''


def test_reference_jump_is_refused(kr160) -> None:
    """A reference that jumps between steps latches a fault naming the jump."""
    ctrl = make_controller('decoupled', kr160)
    ctrl.step(0.0, Q0, np.zeros(6), _ref(Q0))
    out = ctrl.step(0.001, Q0, np.zeros(6), _ref(Q0 + np.array([0, 0.2, 0, 0, 0, 0])))
    assert 'jumps' in out.fault


def test_reference_beyond_limits_is_refused(kr160) -> None:
    """A reference outside the position limits latches a fault naming the joint."""
    ctrl = make_controller('axis_feedforward', kr160)
    q = Q0.copy()
    q[1] = kr160.upper[1] + 0.1
    assert 'outside the limits' in ctrl.step(0.0, Q0, np.zeros(6), _ref(q)).fault


def test_trajectory_with_jump_is_refused_before_motion(kr160) -> None:
    """check_trajectory raises InvalidInput for a trajectory with a jump."""
    traj = quintic_joint_move(kr160, Q0, Q0 + 0.2, 1.0)
    q = traj.q.copy()
    q[500:, 2] += 0.1
    bad = JointTrajectory(traj.dt, traj.t, q, traj.qd, traj.qdd)
    with pytest.raises(InvalidInput, match='jumps'):
        make_controller('axis', kr160).check_trajectory(bad)


def test_torque_saturation_clips_and_stops_the_integrator(kr160) -> None:
    """Under a huge error the command is clipped to the limit and the integral does not wind up."""
    ctrl = DecoupledController(kr160)
    q_far = Q0 + 0.3
    for k in range(50):
        out = ctrl.step(k * 1e-3, Q0, np.zeros(6), _ref(q_far))
    assert out.saturated and np.all(np.abs(out.command) <= ctrl.tau_max + 1e-9)
    assert np.abs(ctrl.integral).max() < 0.3 * 50e-3


def test_unknown_structure_is_rejected(kr160) -> None:
    """make_controller names the valid structures for an unknown name."""
    with pytest.raises(InvalidInput, match='decoupled'):
        make_controller('pid', kr160)


def test_velocity_reference_is_refused_for_other_structures(kr160) -> None:
    with pytest.raises(InvalidInput, match='linear_state only'):
        make_controller('decoupled', kr160, velocity_reference=True)
